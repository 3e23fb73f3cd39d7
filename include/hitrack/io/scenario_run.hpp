#pragma once
// Running a loaded Scenario without the command-line tool: builds a fresh
// controller and plant, simulates, and condenses the run into per-task
// statistics of the error norms ‖x̃_i‖, the ranks of J̄_i and the singular
// values closest to the SVD threshold.
//
//   hitrack::Scenario s = hitrack::load_scenario("scenarios/fig4d.yaml");
//   hitrack::RunOutcome out = hitrack::run_scenario(s);
//   out.simulation.completed, out.tasks[0].final_error, ...

#include <limits>
#include <string>
#include <vector>

#include "hitrack/io/scenario.hpp"
#include "hitrack/reference/frame_trajectory.hpp"
#include "hitrack/sim/simulator.hpp"

namespace hitrack {

struct TaskStatistics {
  std::string name, type;
  int dim = 0;
  /// ‖x̃_i‖ at the last step, and its maximum over the run (NaN if never finite).
  double final_error = std::numeric_limits<double>::quiet_NaN();
  double max_error = std::numeric_limits<double>::quiet_NaN();
  /// How often rank(J̄_i) changed from one step to the next; its minimum and last value.
  int rank_changes = 0;
  int min_rank = 0;
  int final_rank = 0;
  /// Over the run, the singular value of J̄_i R⁻¹ (smallest retained or largest
  /// discarded) that came closest to the threshold ε (NaN if none was seen).
  double closest_singular_value_to_threshold = std::numeric_limits<double>::quiet_NaN();
};

/// Accumulates TaskStatistics from the controller's diagnostics, step by step.
class TaskStatisticsTracker {
 public:
  /// @param controller  the controller whose stack is tracked.
  /// @param threshold   the ε the decomposition truncates at (0 for the [13] baseline).
  /// @setup
  TaskStatisticsTracker(const TrackingController& controller, double threshold);
  /// Adds the controller's last step.
  /// @param controller  the controller given to the constructor.
  /// @realtime
  void observe(const TrackingController& controller);
  const std::vector<TaskStatistics>& statistics() const { return stats_; }

 private:
  double threshold_;
  std::vector<TaskStatistics> stats_;
  std::vector<double> closest_distance_;
  long observed_ = 0;
};

/// One chart-free error norm of Fig. 7 sampled over a run (NaN where not reached).
struct ErrorNormStatistics {
  double at_1s = std::numeric_limits<double>::quiet_NaN();
  double at_3s = std::numeric_limits<double>::quiet_NaN();
  double final = std::numeric_limits<double>::quiet_NaN();
  double max_after_3s = std::numeric_limits<double>::quiet_NaN();
};

/// The switches of one gated task (β or b of Section VII).
struct GateStatistics {
  std::string task;
  int switches = 0;
  /// Largest max_j |τ_j(t_k) − τ_j(t_{k−1})| over the steps at which this
  /// gate switched (Nm), and when; NaN while it never switched.
  double max_tau_jump = std::numeric_limits<double>::quiet_NaN();
  double max_tau_jump_time = std::numeric_limits<double>::quiet_NaN();
};

/// The active set of one bound task (BoundTask: joint limits, ...).
struct BoundStatistics {
  std::string task;
  int activations = 0, releases = 0;
  /// Seconds with at least one row active.
  double active_time = 0.0;
  /// Smallest min(x − x_lo, x_hi − x) over rows and steps (negative: crossed),
  /// and when. Kept while the task is switched off too.
  double min_margin = std::numeric_limits<double>::infinity();
  double min_margin_time = std::numeric_limits<double>::quiet_NaN();
  /// Largest max_j |τ_j(t_k) − τ_j(t_{k−1})| over the steps at which a row
  /// switched, and when; NaN while none did.
  double max_tau_jump = std::numeric_limits<double>::quiet_NaN();
  double max_tau_jump_time = std::numeric_limits<double>::quiet_NaN();
};

/// What the controller's torque limits did over a run.
struct TorqueLimitStatistics {
  int exceeded_steps = 0;         // the law's τ was beyond a limit
  int scaled_steps = 0;           // scale: a task's share was scaled below 1
  int clipped_steps = 0;          // a joint was clipped
  double max_excess = 0.0;        // largest max_j (|τ_law,j| − τ_max,j), N m
  int highest_scaled_level = -1;  // the highest-priority level ever scaled (0-based), −1: none
};

/// Chart-free errors (scenario `metrics`), gate switches and joint-limit margin.
struct RunMetrics {
  bool enabled = false;               // a `metrics` section was given
  ErrorNormStatistics e_O, e_p, e_q;  // e_q NaN without a posture task
  std::vector<GateStatistics> gates;  // one per gated task, in stack order
  /// Largest torque jump at any switch, and the largest between two steps
  /// without a switch (for comparison).
  double max_tau_jump_at_switch = std::numeric_limits<double>::quiet_NaN();
  double max_tau_jump_elsewhere = 0.0;
  std::vector<BoundStatistics> bounds;  // one per bound task, in stack order
  /// Largest torque jump at a bound switch (NaN: none); bound switches are
  /// not part of max_tau_jump_at_switch and not "elsewhere" either.
  double max_tau_jump_at_bound_switch = std::numeric_limits<double>::quiet_NaN();
  TorqueLimitStatistics torque_limits;
  /// Smallest distance of q to a joint limit over the run (rad), which joint, when.
  double min_joint_limit_margin = std::numeric_limits<double>::infinity();
  int min_margin_joint = -1;
  double min_margin_time = std::numeric_limits<double>::quiet_NaN();
};

/// The chart-free errors of Fig. 7 at one instant (scenario `metrics`): e_O
/// and e_p of the metrics frame against its path, e_q = ‖q − q_d‖ of the
/// posture task (NaN without one, or before the controller's first step).
/// @param spec        the scenario's metrics (enabled).
/// @param model       a model of the scenario updated at q (the frame requested).
/// @param t           time, s.
/// @param q           the joint positions the errors are taken at, size n.
/// @param controller  the controller, after its step at t (for q_d).
/// @param desired     scratch for the path's sample (no allocation).
/// @return (e_O, e_p, e_q).
/// @realtime
Eigen::Vector3d chart_free_errors(const MetricsSpec& spec, const RobotModel& model, double t,
                                  const Eigen::VectorXd& q, const TrackingController& controller,
                                  FrameSample& desired);

/// Accumulates RunMetrics step by step (setup allocates; observe() does not).
class RunMetricsTracker {
 public:
  /// @param scenario    the scenario (kept by reference: it must outlive the tracker).
  /// @param controller  the controller of the run.
  /// @setup
  RunMetricsTracker(const Scenario& scenario, const TrackingController& controller);
  /// Adds the step at t.
  /// @param t           time, s.
  /// @param q           the state the step was computed from, size n.
  /// @param controller  the controller, after its step at (t, q).
  /// @realtime
  void observe(double t, const Eigen::VectorXd& q, const TrackingController& controller);
  const RunMetrics& metrics() const { return metrics_; }

 private:
  void sample(ErrorNormStatistics& s, double t, double value);
  const Scenario& scenario_;
  RunMetrics metrics_;
  std::vector<int> gated_index_;  // stack indices of the gated tasks
  std::vector<int> bound_index_;  // ... and of the bound tasks
  std::vector<int> last_bound_switches_;
  std::vector<int> last_switches_;
  Eigen::VectorXd tau_previous_;
  bool has_previous_ = false;
  double dt_;
  FrameSample desired_;
};

struct RunOptions {
  /// Replaces the scenario's controller name if non-empty.
  std::string controller;
  /// Called after every step (in addition to the statistics).
  StepObserver observer;
  /// Called about once per wall-clock second with the fraction done.
  ProgressCallback progress;
};

struct RunOutcome {
  std::string scenario, controller, law, plant, integrator;
  /// The ε the decomposition truncated at (0 for the [13] baseline).
  double svd_threshold = 0.0;
  SimulationResult simulation;
  /// In stack order.
  std::vector<TaskStatistics> tasks;
  RunMetrics metrics;
  /// The scenario's and the controller's setup remarks.
  std::vector<std::string> warnings;
  double wall_seconds = 0.0;
};

/// The truncation threshold a controller's decomposition uses (ε for the
/// proposed hierarchy, 0 for the [13] baseline).
/// @realtime
double decomposition_threshold(const TrackingController& controller);

/// Runs the scenario on a fresh controller and plant.
/// @param scenario  a loaded scenario.
/// @param options   controller override, observer, progress callback.
/// @throws ScenarioError if the controller or plant cannot be built (e.g. an
///         override of the controller that does not fit the stack).
/// @setup
RunOutcome run_scenario(const Scenario& scenario, const RunOptions& options = {});

}  // namespace hitrack
