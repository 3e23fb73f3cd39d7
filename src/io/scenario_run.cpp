#include "hitrack/io/scenario_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "hitrack/baselines/damped_hierarchy.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/math/orientation_error.hpp"
#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/gated_task.hpp"

namespace hitrack {

double decomposition_threshold(const TrackingController& controller) {
  if (const auto* h = dynamic_cast<const Hierarchy*>(&controller.decomposition()))
    return h->threshold();
  if (const auto* h = dynamic_cast<const DampedHierarchy*>(&controller.decomposition()))
    return h->band();
  return 0.0;
}

TaskStatisticsTracker::TaskStatisticsTracker(const TrackingController& controller, double threshold)
    : threshold_(threshold) {
  for (const StackEntry& e : controller.stack()) {
    TaskStatistics s;
    s.name = e.task->name();
    s.type = e.task->type();
    s.dim = e.task->dim();
    stats_.push_back(s);
    closest_distance_.push_back(std::numeric_limits<double>::infinity());
  }
}

void TaskStatisticsTracker::observe(const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  const StackLayout& layout = controller.layout();
  for (int i = 0; i < layout.count(); ++i) {
    TaskStatistics& s = stats_[i];
    if (d.error.size() == layout.total) {
      const double e = d.error.segment(layout.offsets[i], layout.dims[i]).norm();
      if (std::isfinite(e)) {
        s.final_error = e;
        if (!(s.max_error >= e)) s.max_error = e;  // also replaces the initial NaN
      }
    }
    if (i < static_cast<int>(d.ranks.size())) {
      const int r = d.ranks[i];
      if (observed_ > 0 && r != s.final_rank) ++s.rank_changes;
      if (observed_ == 0 || r < s.min_rank) s.min_rank = r;
      s.final_rank = r;
    }
    // the singular values nearest to ε on either side of it
    auto consider = [&](const std::vector<double>& values) {
      if (i >= static_cast<int>(values.size())) return;
      const double sigma = values[i];
      if (!std::isfinite(sigma)) return;
      const double distance = std::abs(sigma - threshold_);
      if (distance < closest_distance_[i]) {
        closest_distance_[i] = distance;
        s.closest_singular_value_to_threshold = sigma;
      }
    };
    consider(d.smallest_retained);
    // a discarded value of exactly 0 means "nothing discarded" (or a rank-
    // deficient task far from the threshold), not a value near it
    if (i < static_cast<int>(d.largest_discarded.size()) && d.largest_discarded[i] > 0)
      consider(d.largest_discarded);
  }
  ++observed_;
}

RunMetricsTracker::RunMetricsTracker(const Scenario& scenario, const TrackingController& controller)
    : scenario_(scenario), dt_(scenario.simulation.dt) {
  metrics_.enabled = scenario.metrics.enabled;
  for (int i = 0; i < static_cast<int>(controller.stack().size()); ++i)
    if (const auto* g = dynamic_cast<const GatedTask*>(controller.stack()[i].task.get())) {
      gated_index_.push_back(i);
      GateStatistics s;
      s.task = g->name();
      metrics_.gates.push_back(s);
      last_switches_.push_back(0);
    }
  for (int i = 0; i < static_cast<int>(controller.stack().size()); ++i)
    if (const auto* b = dynamic_cast<const BoundTask*>(controller.stack()[i].task.get())) {
      bound_index_.push_back(i);
      BoundStatistics s;
      s.task = b->name();
      metrics_.bounds.push_back(s);
      last_bound_switches_.push_back(b->activations() + b->releases());
    }
  tau_previous_.setZero(controller.model().dof());
}

void RunMetricsTracker::sample(ErrorNormStatistics& s, double t, double value) {
  // the step nearest to 1 s and to 3 s (the first at or after, within dt/2)
  const double half = 0.5 * dt_;
  if (std::isnan(s.at_1s) && t >= 1.0 - half) s.at_1s = value;
  if (std::isnan(s.at_3s) && t >= 3.0 - half) s.at_3s = value;
  if (t >= 3.0 - half && !(s.max_after_3s >= value)) s.max_after_3s = value;
  s.final = value;
}

void RunMetricsTracker::observe(double t, const Eigen::VectorXd& q,
                                const TrackingController& controller) {
  const RobotModel& model = controller.model();
  const Eigen::VectorXd& tau = controller.diagnostics().tau;
  // gate switches at this step and the torque jump they cause
  bool switched = false;
  for (std::size_t k = 0; k < gated_index_.size(); ++k) {
    const auto& g = static_cast<const GatedTask&>(*controller.stack()[gated_index_[k]].task);
    GateStatistics& s = metrics_.gates[k];
    if (g.switch_count() != last_switches_[k]) {
      s.switches += g.switch_count() - last_switches_[k];
      last_switches_[k] = g.switch_count();
      switched = true;
      if (has_previous_ && tau.size() == tau_previous_.size()) {
        const double jump = (tau - tau_previous_).cwiseAbs().maxCoeff();
        if (!(s.max_tau_jump >= jump)) {
          s.max_tau_jump = jump;
          s.max_tau_jump_time = t;
        }
      }
    }
  }
  // bound rows switched at this step (activation or release)
  bool bound_switched = false;
  const bool stepped = has_previous_ && tau.size() == tau_previous_.size();
  for (std::size_t k = 0; k < bound_index_.size(); ++k) {
    const auto& b = static_cast<const BoundTask&>(*controller.stack()[bound_index_[k]].task);
    BoundStatistics& s = metrics_.bounds[k];
    const int count = b.activations() + b.releases();
    s.activations = b.activations();
    s.releases = b.releases();
    if (b.active_count() > 0) s.active_time += dt_;
    for (int a = 0; a < b.dim(); ++a) {
      const double margin = b.margin()(a);
      if (!(margin >= s.min_margin)) {
        s.min_margin = std::isnan(margin) ? -std::numeric_limits<double>::infinity() : margin;
        s.min_margin_time = t;
      }
    }
    if (count != last_bound_switches_[k]) {
      last_bound_switches_[k] = count;
      bound_switched = true;
      if (stepped) {
        const double jump = (tau - tau_previous_).cwiseAbs().maxCoeff();
        if (!(s.max_tau_jump >= jump)) {
          s.max_tau_jump = jump;
          s.max_tau_jump_time = t;
        }
        if (!(metrics_.max_tau_jump_at_bound_switch >= jump))
          metrics_.max_tau_jump_at_bound_switch = jump;
      }
    }
  }
  // torque limits
  const ControllerDiagnostics& d = controller.diagnostics();
  TorqueLimitStatistics& tl = metrics_.torque_limits;
  if (d.torque_limit.exceeded) {
    ++tl.exceeded_steps;
    tl.max_excess = std::max(tl.max_excess, d.torque_limit.excess);
  }
  if (d.torque_limit.first_scaled_level >= 0) {
    ++tl.scaled_steps;
    if (tl.highest_scaled_level < 0 || d.torque_limit.first_scaled_level < tl.highest_scaled_level)
      tl.highest_scaled_level = d.torque_limit.first_scaled_level;
  }
  if (d.torque_limit.clipped_joints > 0) ++tl.clipped_steps;
  if (stepped && !bound_switched) {
    const double jump = (tau - tau_previous_).cwiseAbs().maxCoeff();
    if (switched) {
      if (!(metrics_.max_tau_jump_at_switch >= jump)) metrics_.max_tau_jump_at_switch = jump;
    } else if (jump > metrics_.max_tau_jump_elsewhere) {
      metrics_.max_tau_jump_elsewhere = jump;
    }
  }
  if (tau.size() == tau_previous_.size()) {
    tau_previous_ = tau;
    has_previous_ = true;
  }
  // joint limits
  for (int j = 0; j < model.dof(); ++j) {
    const double margin =
        std::min(q[j] - model.position_lower()[j], model.position_upper()[j] - q[j]);
    if (margin < metrics_.min_joint_limit_margin) {
      metrics_.min_joint_limit_margin = margin;
      metrics_.min_margin_joint = j;
      metrics_.min_margin_time = t;
    }
  }
  if (!metrics_.enabled) return;
  // the controller's model was updated at q
  const Eigen::Vector3d e = chart_free_errors(scenario_.metrics, model, t, q, controller, desired_);
  sample(metrics_.e_O, t, e(0));
  sample(metrics_.e_p, t, e(1));
  if (!std::isnan(e(2))) sample(metrics_.e_q, t, e(2));
}

Eigen::Vector3d chart_free_errors(const MetricsSpec& spec, const RobotModel& model, double t,
                                  const Eigen::VectorXd& q, const TrackingController& controller,
                                  FrameSample& desired) {
  const FrameKinematics& frame = model.frame(spec.frame_index);
  spec.path->evaluate(t, desired);
  Eigen::Vector3d e(orientation_error(frame.pose.linear(), desired.rotation).norm(),
                    (frame.pose.translation() - desired.position).norm(),
                    std::numeric_limits<double>::quiet_NaN());
  const StackLayout& layout = controller.layout();
  const ControllerDiagnostics& d = controller.diagnostics();
  if (spec.posture_task >= 0 && d.x_desired.size() == layout.total)
    e(2) = (q - d.x_desired.segment(layout.offsets[spec.posture_task], model.dof())).norm();
  return e;
}

RunOutcome run_scenario(const Scenario& scenario, const RunOptions& options) {
  std::unique_ptr<TrackingController> controller = make_controller(scenario, options.controller);
  std::unique_ptr<Plant> plant = make_plant(scenario);

  RunOutcome out;
  out.scenario = scenario.name;
  out.controller = controller->name();
  out.law = controller->law_name();
  out.plant = plant->name();
  out.integrator = to_string(scenario.integrator);
  out.svd_threshold = decomposition_threshold(*controller);
  out.warnings = scenario.warnings;
  for (const std::string& w : controller->warnings()) {
    bool seen = false;
    for (const std::string& existing : out.warnings) seen = seen || existing == w;
    if (!seen) out.warnings.push_back(w);
  }

  TaskStatisticsTracker tracker(*controller, out.svd_threshold);
  RunMetricsTracker metrics(scenario, *controller);
  const StepObserver& user = options.observer;
  StepObserver observer = [&tracker, &metrics, &user](double t, const Eigen::VectorXd& q,
                                                      const Eigen::VectorXd& qd,
                                                      const TrackingController& c) {
    tracker.observe(c);
    metrics.observe(t, q, c);
    if (user) user(t, q, qd, c);
  };
  const auto start = std::chrono::steady_clock::now();
  out.simulation = simulate(*controller, *plant, scenario.simulation, observer, options.progress);
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.tasks = tracker.statistics();
  out.metrics = metrics.metrics();
  return out;
}

}  // namespace hitrack
