#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "hitrack/baselines/inverse_extended_jacobian.hpp"
#include "hitrack/common/enum_names.hpp"
#include "hitrack/control/controller.hpp"
#include "hitrack/control/hierarchy.hpp"

namespace hitrack {

namespace {
constexpr EnumName<StepStatus> kStepStatusNames[] = {
    {StepStatus::ok, "ok"},
    {StepStatus::degraded, "degraded"},
    {StepStatus::singular, "singular"},
    {StepStatus::non_finite_input, "non_finite_input"},
    {StepStatus::non_finite_output, "non_finite_output"},
    {StepStatus::invalid_input, "invalid_input"}};
}  // namespace

const char* to_string(StepStatus status) { return enum_name(status, kStepStatusNames); }

TaskGains TaskGains::defaults(int dim) {
  TaskGains g;
  g.stiffness = 100.0 * Eigen::MatrixXd::Identity(dim, dim);
  g.damping_factor = 5.0;
  return g;
}

namespace {

bool positive_definite(const Eigen::MatrixXd& A) {
  if (!A.allFinite() || !A.isApprox(A.transpose(), 1e-12)) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff() > 0.0;
}

std::vector<int> dims_of(const std::vector<StackEntry>& stack) {
  std::vector<int> d;
  for (std::size_t i = 0; i < stack.size(); ++i) {
    if (!stack[i].task)
      throw std::invalid_argument("stack level " + std::to_string(i + 1) + " has no task");
    d.push_back(stack[i].task->dim());
  }
  return d;
}

}  // namespace

TrackingController::TrackingController(std::string name, std::shared_ptr<RobotModel> model,
                                       std::vector<StackEntry> stack,
                                       std::unique_ptr<TaskSpaceDecomposition> decomposition,
                                       ControlLaw law)
    : name_(std::move(name)),
      model_(std::move(model)),
      stack_(std::move(stack)),
      decomposition_(std::move(decomposition)),
      law_(law) {
  if (!model_) throw std::invalid_argument("controller '" + name_ + "': no robot model");
  if (stack_.empty()) throw std::invalid_argument("controller '" + name_ + "': the stack is empty");
  if (!decomposition_) throw std::invalid_argument("controller '" + name_ + "': no decomposition");
  const int n = model_->dof();
  const StackLayout& L = decomposition_->layout();
  if (decomposition_->dof() != n || L.count() != static_cast<int>(stack_.size()))
    throw std::invalid_argument("controller '" + name_ +
                                "': decomposition sized for another stack");
  const int m = L.total;
  std::vector<LawGains> law_gains;
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    const StackEntry& e = stack_[i];
    const std::string where =
        "task '" + e.task->name() + "' (stack level " + std::to_string(i + 1) + ")";
    const int mi = e.task->dim();
    if (mi != L.dims[i]) throw std::invalid_argument(where + ": dimension differs from the layout");
    if (e.task->dof() != n)
      throw std::invalid_argument(where + ": built for " + std::to_string(e.task->dof()) +
                                  " joints, the model has " + std::to_string(n));
    if (!e.reference) throw std::invalid_argument(where + ": no reference");
    if (e.reference->dim() != mi)
      throw std::invalid_argument(where + ": reference has dimension " +
                                  std::to_string(e.reference->dim()) + ", the task " +
                                  std::to_string(mi));
    if (e.gains.stiffness.rows() != mi || e.gains.stiffness.cols() != mi)
      throw std::invalid_argument(where + ": stiffness K' must be " + std::to_string(mi) + "x" +
                                  std::to_string(mi) + ", got " +
                                  std::to_string(e.gains.stiffness.rows()) + "x" +
                                  std::to_string(e.gains.stiffness.cols()));
    if (!positive_definite(e.gains.stiffness))
      throw std::invalid_argument(where + ": stiffness K' must be symmetric positive definite");
    const bool from_lambda = e.gains.damping.size() == 0;
    law_gains.push_back({e.gains.stiffness, e.gains.damping, e.gains.damping_factor,
                         e.gains.max_feedback_velocity});
    if (!(e.gains.max_feedback_velocity > 0.0))
      throw std::invalid_argument(where + ": max_feedback_velocity must be > 0 (+inf for none)");
    if (from_lambda) {
      if (!(e.gains.damping_factor > 0.0) || !std::isfinite(e.gains.damping_factor))
        throw std::invalid_argument(where + ": damping factor must be > 0");
    } else {
      if (e.gains.damping.rows() != mi || e.gains.damping.cols() != mi)
        throw std::invalid_argument(where + ": damping D' must be " + std::to_string(mi) + "x" +
                                    std::to_string(mi));
      if (!positive_definite(e.gains.damping))
        throw std::invalid_argument(where + ": damping D' must be symmetric positive definite");
    }
  }
  if (m < n)
    warnings_.push_back("total task dimension m = " + std::to_string(m) +
                        " is less than the number of joints n = " + std::to_string(n) +
                        " (Assumption 1): " + std::to_string(n - m) +
                        " DoF are left uncontrolled; consider a joint task x_r = q last");

  J_.setZero(m, n);
  Jdot_.setZero(m, n);
  nn_.setZero(n, n);
  tracking_law_ = std::make_unique<TrackingLaw>(n, L, law_gains, law_);
  // the law reads and writes buffers owned here and by the model, sized once
  law_inputs_.M = &model_->inertia();
  law_inputs_.C = &model_->coriolis();
  law_inputs_.g = &model_->gravity();
  law_inputs_.qd = &model_->qd();
  law_inputs_.J = &J_;
  law_inputs_.Jdot = &Jdot_;
  law_inputs_.xd_d = &diag_.xd_desired;
  law_inputs_.xdd_d = &diag_.xdd_desired;
  law_inputs_.error = &diag_.error;
  law_outputs_ = {&diag_.v, &diag_.v_r, &diag_.s, &diag_.tau};
  tau_last_.setZero(n);
  for (Eigen::VectorXd* v : {&diag_.x, &diag_.x_desired, &diag_.xd_desired, &diag_.xdd_desired,
                             &diag_.error, &diag_.v, &diag_.v_r, &diag_.s})
    v->setZero(m);
  diag_.tau.setZero(n);
  diag_.ranks.assign(stack_.size(), 0);
  diag_.smallest_retained.assign(stack_.size(), 0.0);
  diag_.largest_discarded.assign(stack_.size(), 0.0);
}

StepStatus TrackingController::step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    Eigen::Ref<Eigen::VectorXd> tau) {
  // Sizes first: writing a τ of another size, or reading q past its end, is
  // out of bounds in a Release build. Nothing is touched, not even the status.
  const int n = model_->dof();
  if (q.size() != n || qd.size() != n || tau.size() != n) return StepStatus::invalid_input;
  auto finish = [&](StepStatus s) {
    diag_.status = s;
    if (usable(s)) tau_last_ = diag_.tau;
    tau = tau_last_;
    return s;
  };
  if (!q.allFinite() || !qd.allFinite() || !std::isfinite(t))
    return finish(StepStatus::non_finite_input);

  // model → tasks and references
  model_->update(q, qd);  // sizes checked above
  const StackLayout& L = decomposition_->layout();
  for (std::size_t i = 0; i < stack_.size(); ++i) {
    const int o = L.offsets[i], mi = L.dims[i];
    Task& task = *stack_[i].task;
    task.update(*model_, t);
    diag_.x.segment(o, mi) = task.value();
    J_.middleRows(o, mi) = task.jacobian();
    Jdot_.middleRows(o, mi) = task.jacobian_dot();
    stack_[i].reference->evaluate(t, diag_.x_desired.segment(o, mi),
                                  diag_.xd_desired.segment(o, mi),
                                  diag_.xdd_desired.segment(o, mi));
    task.difference(diag_.x.segment(o, mi), diag_.x_desired.segment(o, mi),
                    diag_.error.segment(o, mi));
  }
  if (!diag_.x_desired.allFinite() || !diag_.xd_desired.allFinite() ||
      !diag_.xdd_desired.allFinite())
    return finish(StepStatus::non_finite_input);

  // tasks → decomposition (Ṁ = C + Cᵀ)
  nn_ = model_->coriolis();
  nn_ += model_->coriolis().transpose();
  const bool exists = decomposition_->compute(model_->inertia(), nn_, J_, Jdot_);
  const StackDecomposition& d = decomposition_->result();
  diag_.ranks = d.ranks;
  diag_.smallest_retained = d.smallest_retained;
  diag_.largest_discarded = d.largest_discarded;
  diag_.total_rank = d.total_rank;
  if (!exists) return finish(StepStatus::singular);

  // decomposition → law
  tracking_law_->evaluate(d, law_inputs_, law_outputs_);
  if (!diag_.tau.allFinite()) return finish(StepStatus::non_finite_output);
  return finish(d.total_rank < n ? StepStatus::degraded : StepStatus::ok);
}

namespace {

// The two factories differ only in the decomposition and its one parameter.
template <class Decomposition>
std::unique_ptr<TrackingController> make_tracker(const char* factory, const char* name,
                                                 std::shared_ptr<RobotModel> model,
                                                 std::vector<StackEntry> stack, ControlLaw law,
                                                 double parameter) {
  if (!model) throw std::invalid_argument(std::string(factory) + ": no robot model");
  auto dec = std::make_unique<Decomposition>(model->dof(), StackLayout(dims_of(stack)), parameter);
  return std::make_unique<TrackingController>(name, std::move(model), std::move(stack),
                                              std::move(dec), law);
}

}  // namespace

std::unique_ptr<TrackingController> make_hierarchical_tracker(std::shared_ptr<RobotModel> model,
                                                              std::vector<StackEntry> stack,
                                                              const ControllerSettings& settings) {
  return make_tracker<Hierarchy>("make_hierarchical_tracker", "hierarchical", std::move(model),
                                 std::move(stack), settings.law, settings.svd_threshold);
}

std::unique_ptr<TrackingController> make_inverse_tracker(std::shared_ptr<RobotModel> model,
                                                         std::vector<StackEntry> stack,
                                                         const ControllerSettings& settings) {
  return make_tracker<InverseExtendedJacobian>("make_inverse_tracker", "dietrich_ott",
                                               std::move(model), std::move(stack), settings.law,
                                               settings.singular_tolerance);
}

std::unique_ptr<TrackingController> make_controller(const std::string& name,
                                                    std::shared_ptr<RobotModel> model,
                                                    std::vector<StackEntry> stack,
                                                    const ControllerSettings& settings) {
  if (name == "hierarchical")
    return make_hierarchical_tracker(std::move(model), std::move(stack), settings);
  if (name == "dietrich_ott")
    return make_inverse_tracker(std::move(model), std::move(stack), settings);
  throw std::invalid_argument("unknown controller '" + name +
                              "' (expected 'hierarchical' or 'dietrich_ott')");
}

}  // namespace hitrack
