#include "hitrack/tasks/gated_task.hpp"

#include <limits>
#include <stdexcept>

#include "hitrack/common/enum_names.hpp"
#include "hitrack/tasks/euler_task.hpp"

namespace hitrack {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int inner_dim(const std::unique_ptr<Task>& inner, const std::string& name) {
  if (!inner) throw std::invalid_argument("gated task '" + name + "': no inner task");
  return inner->dim();
}

int inner_dof(const std::unique_ptr<Task>& inner, const std::string& name) {
  if (!inner) throw std::invalid_argument("gated task '" + name + "': no inner task");
  return inner->dof();
}

// An EulerSingularityGate must measure the singularity of the chart it reads.
void check_euler_chart(const std::string& name, const GateRule& rule, const Task& signal) {
  const auto* gate = dynamic_cast<const EulerSingularityGate*>(&rule);
  const auto* chart = dynamic_cast<const EulerTask*>(&signal);
  if (gate && chart && gate->sequence() != chart->sequence())
    throw std::invalid_argument("gated task '" + name + "': the euler_singularity gate is for " +
                                to_string(gate->sequence()) + " angles, the task '" +
                                chart->name() + "' it reads is a " + to_string(chart->sequence()) +
                                " chart");
}

}  // namespace

namespace {
constexpr EnumName<GateSource> kGateSourceNames[] = {
    {GateSource::current, "current"}, {GateSource::desired, "desired"}, {GateSource::both, "both"}};
}  // namespace

const char* to_string(GateSource source) { return enum_name(source, kGateSourceNames, "?"); }

GateSource gate_source_from_string(const std::string& name) {
  if (auto source = enum_from_name(name, kGateSourceNames)) return *source;
  throw std::invalid_argument("unknown gate source '" + name +
                              "' (expected current, desired or both)");
}

GatedTask::GatedTask(std::string name, std::unique_ptr<Task> inner,
                     std::shared_ptr<const GateRule> rule, GateSource source,
                     std::shared_ptr<Reference> desired_signal,
                     std::unique_ptr<Task> current_signal)
    : Task(name, inner_dim(inner, name), inner_dof(inner, name)),
      inner_(std::move(inner)),
      rule_(std::move(rule)),
      source_(source),
      desired_signal_(std::move(desired_signal)),
      signal_task_(std::move(current_signal)),
      last_switch_time_(kNaN) {
  const std::string what = "gated task '" + this->name() + "'";
  if (!rule_) throw std::invalid_argument(what + ": no gate rule");
  const bool reads_current = source_ != GateSource::desired;
  const bool reads_desired = source_ != GateSource::current;
  int signal_dim = 0;

  if (reads_current) {
    if (signal_task_ && signal_task_->dof() != inner_->dof())
      throw std::invalid_argument(what + ": the signal task '" + signal_task_->name() +
                                  "' was built for " + std::to_string(signal_task_->dof()) +
                                  " joints, the inner task for " + std::to_string(inner_->dof()));
    signal_dim = signal_task().dim();
    if (!rule_->accepts(signal_dim))
      throw std::invalid_argument(what + ": the " + rule_->type() + " rule expects " +
                                  rule_->expected_signal() + ", the signal task '" +
                                  signal_task().name() + "' has dimension " +
                                  std::to_string(signal_dim));
    check_euler_chart(this->name(), *rule_, signal_task());
  } else if (signal_task_) {
    throw std::invalid_argument(what + ": a current-signal task '" + signal_task_->name() +
                                "' was given but the source is 'desired'");
  }

  if (reads_desired) {
    if (!desired_signal_)
      throw std::invalid_argument(what + ": source '" + to_string(source_) +
                                  "' needs a reference of the signal chart, none was given");
    if (!rule_->accepts(desired_signal_->dim()))
      throw std::invalid_argument(
          what + ": the " + rule_->type() + " rule expects " + rule_->expected_signal() +
          ", the desired-signal reference has dimension " + std::to_string(desired_signal_->dim()));
    if (reads_current && desired_signal_->dim() != signal_dim)
      throw std::invalid_argument(what + ": the current signal has dimension " +
                                  std::to_string(signal_dim) + ", the desired-signal reference " +
                                  std::to_string(desired_signal_->dim()));
    signal_dim = desired_signal_->dim();
    if (!signal_task_) check_euler_chart(this->name(), *rule_, *inner_);
  } else if (desired_signal_) {
    throw std::invalid_argument(what +
                                ": a desired-signal reference was given but the source "
                                "is 'current'");
  }

  current_signal_value_.setZero(reads_current ? signal_dim : 0);
  const int desired_dim = reads_desired ? signal_dim : 0;
  desired_signal_value_.setZero(desired_dim);
  desired_signal_rate_.setZero(desired_dim);
  desired_signal_acceleration_.setZero(desired_dim);
  last_switch_signal_.setZero(signal_dim);
}

GatedTask::GatedTask(const GatedTask& other)
    : Task(other),
      inner_(other.inner_->clone()),
      rule_(other.rule_),
      source_(other.source_),
      desired_signal_(other.desired_signal_),
      signal_task_(other.signal_task_ ? other.signal_task_->clone() : nullptr),
      coefficient_(other.coefficient_),
      initialised_(other.initialised_),
      switch_count_(other.switch_count_),
      last_switch_time_(other.last_switch_time_),
      last_switch_coefficient_(other.last_switch_coefficient_),
      current_signal_value_(other.current_signal_value_),
      desired_signal_value_(other.desired_signal_value_),
      desired_signal_rate_(other.desired_signal_rate_),
      desired_signal_acceleration_(other.desired_signal_acceleration_),
      last_switch_signal_(other.last_switch_signal_) {}

std::unique_ptr<Task> GatedTask::clone() const {
  return std::unique_ptr<Task>(new GatedTask(*this));
}

void GatedTask::update(const RobotModel& model, double t) {
  inner_->update(model, t);
  // the rule on each signal the source asks for; both: on only if both are valid
  double beta = 1.0;
  if (source_ != GateSource::desired) {
    if (signal_task_) signal_task_->update(model, t);
    current_signal_value_ = signal_task().value();
    if (rule_->evaluate(current_signal_value_) == 0.0) beta = 0.0;
  }
  if (source_ != GateSource::current) {
    desired_signal_->evaluate(t, desired_signal_value_, desired_signal_rate_,
                              desired_signal_acceleration_);
    if (rule_->evaluate(desired_signal_value_) == 0.0) beta = 0.0;
  }

  if (initialised_ && beta != coefficient_) {
    ++switch_count_;
    last_switch_time_ = t;
    last_switch_coefficient_ = beta;
    last_switch_signal_ =
        source_ == GateSource::desired ? desired_signal_value_ : current_signal_value_;
  }
  coefficient_ = beta;
  initialised_ = true;

  if (beta != 0.0) {
    value_ = inner_->value();
    jacobian_ = inner_->jacobian();
    jacobian_dot_ = inner_->jacobian_dot();
  } else {
    value_.setZero();
    jacobian_.setZero();
    jacobian_dot_.setZero();
  }
}

void GatedTask::difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& xd,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  if (coefficient_ == 0.0)
    out.setZero();
  else
    inner_->difference(x, xd, out);
}

void GatedTask::reset_switch_record() {
  switch_count_ = 0;
  last_switch_time_ = kNaN;
  last_switch_coefficient_ = 0.0;
  last_switch_signal_.setZero();
}

}  // namespace hitrack
