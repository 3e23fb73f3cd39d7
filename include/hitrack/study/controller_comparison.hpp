#pragma once
// One scenario run once per controller, condensed into one table: the
// outcome of each run (completed or why not, max |τ|, the largest torque step,
// wall time) and, per task, its error statistics and its priority leakage.
// docs/compare.md defines every column.
//
// Priority leakage of level i: how much task i's commanded motion changes
// when the tasks below it ask for something else. At every step k of the run
// of controller C at (t, q, q̇), a second instance C_i of the same controller
// (its own model, tasks and controller state) whose references of every level
// j > i are offset, x_d,j(t) + δ (ẋ_d,j and ẍ_d,j unchanged), is stepped at
// the same (t, q, q̇). With τ from C and τ′ from C_i,
//
//   Δa_i = J_i(q) M(q)⁻¹ (τ − τ′),      leakage_i = max_k ‖Δa_i‖
//
// (task-acceleration units), the instantaneous change of ẍ_i: q̈ = M⁻¹(τ −
// C q̇ − g) and the state is the same, so only τ differs. In a strict
// hierarchy the offset changes only the lower levels' forces (T⁻¹ is lower
// block-triangular, and Λ, Γ_d, D are block-diagonal), which act through
// J̄_jᵀ, j > i; while the levels 0 … i have full rank, J_i = Σ_{k≤i} T_ik J̄_k
// and J̄_k M⁻¹ J̄_jᵀ = 0 (12), so Δa_i = 0 up to round-off. Where a level ≤ i
// has lost rank the freed directions go to the levels below by design, so
// the figure is reported twice: over every step, and over the steps at which
// every level ≤ i has the rank it asks for.
//
// Why the references are changed and the tasks below are not deleted:
// deleting them changes the stack's rank (J̄ and its inverse change for every
// level once m − m_lower < n) and, in law (20), removes the Γ_s v terms that
// compensate the lower tasks' velocities; neither is a priority violation.
// Changing only x_d,j keeps J, J̄, Λ, Γ and v identical in C and C_i.
//
//   hitrack::Scenario s = hitrack::load_scenario("scenarios/fig4d.yaml");
//   hitrack::ControllerComparison c = hitrack::compare_controllers(s, {"hierarchical"});
//   c.controllers[0].tasks[0].leakage.max_full_rank   // ≈ 1e-14

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

namespace hitrack {

/// x_d(t) + δ of a wrapped reference; ẋ_d and ẍ_d are the wrapped one's.
/// Evaluates the wrapped reference, which may be shared with other
/// controllers (the references of this library give the same values at the
/// same t).
class OffsetReference final : public Reference {
 public:
  /// @param inner   the reference offset; not null.
  /// @param offset  δ, size inner->dim(), finite.
  /// @throws std::invalid_argument for a null reference or an offset of
  ///         another size or not finite.
  /// @setup
  OffsetReference(std::shared_ptr<Reference> inner, Eigen::VectorXd offset);
  /// δ = `offset` in every row.
  /// @setup
  OffsetReference(std::shared_ptr<Reference> inner, double offset);
  /// @realtime As long as the wrapped reference is.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;
  const Eigen::VectorXd& offset() const { return offset_; }

 private:
  std::shared_ptr<Reference> inner_;
  Eigen::VectorXd offset_;
};

/// How the leakage is measured.
struct LeakageOptions {
  /// false: no second instances (the table's leakage columns are null).
  bool enabled = true;
  /// δ added to every row of the references of the levels below (task units).
  double offset = 0.1;
  /// Measure at every `every`-th step only (1: every step). The instances are
  /// stepped at those steps only, so that their cost drops by the same factor;
  /// the controllers of this library keep no state between steps that such a
  /// gap would change, except a gated task's switch record and a bound task's
  /// active set, which then follow the primary run with a lag of up to
  /// `every` − 1 steps.
  int every = 1;
};

/// The leakage of one stack level (see the header comment).
struct LevelLeakage {
  /// False if no level below this one has a reference (the last level, or
  /// only bound tasks below): nothing to offset, the figures stay NaN.
  bool measured = false;
  /// max ‖Δa_i‖ over the compared steps, and when (NaN before any).
  double max = std::numeric_limits<double>::quiet_NaN();
  double max_time = std::numeric_limits<double>::quiet_NaN();
  /// The same over the full-rank steps only: every level j ≤ i had the rank
  /// it asks for (rank J̄_j = m_j; a gated task with its gate off and a level
  /// switched off ask for none, a bound task for its active rows) in both C
  /// and C_i, with the same bound rows active.
  double max_full_rank = std::numeric_limits<double>::quiet_NaN();
  double max_full_rank_time = std::numeric_limits<double>::quiet_NaN();
  /// Steps compared, of them at full rank, and steps not compared because
  /// C_i's status was not usable() (or C's own).
  long steps = 0, full_rank_steps = 0, skipped_steps = 0;
};

/// The second instances of one controller and the leakage they measure.
/// Setup builds one instance per measured level; observe() steps each once
/// and allocates nothing.
class PriorityLeakageProbe {
 public:
  /// A fresh controller with the primary's stack (its own model and tasks),
  /// for the level it will measure; its references are offset by the probe.
  using InstanceFactory = std::function<std::unique_ptr<TrackingController>(int level)>;

  /// @param stack    the primary controller's stack (which levels have references).
  /// @param factory  builds the instances; each must have this stack's layout.
  /// @param options  δ and the sampling.
  /// @throws std::invalid_argument if an instance does not fit the stack, or
  ///         does not accept a replaced reference (set_reference() not ok:
  ///         the message names the level and the status).
  /// @setup
  PriorityLeakageProbe(const std::vector<StackEntry>& stack, const InstanceFactory& factory,
                       const LeakageOptions& options = {});
  PriorityLeakageProbe(const PriorityLeakageProbe&) = delete;
  PriorityLeakageProbe& operator=(const PriorityLeakageProbe&) = delete;

  /// Steps the instances at the primary's (t, q, q̇) (the state its model was
  /// updated at: what the controller measured, noise included) and adds
  /// ‖Δa_i‖ to the statistics.
  /// @param t        the time of the primary's last step, s.
  /// @param primary  the controller of the run, after its step at t.
  /// @param step     the step's index k (for LeakageOptions::every).
  /// @realtime Allocates nothing (the instances' steps do not).
  void observe(double t, const TrackingController& primary, long step);

  /// Per stack level.
  const std::vector<LevelLeakage>& levels() const { return levels_; }
  /// ‖Δa_i‖ at the last observe() per level (NaN: not measured then).
  const Eigen::VectorXd& last() const { return last_; }
  /// Per level, whether the last observe() was a full-rank step.
  const std::vector<char>& last_full_rank() const { return last_full_rank_; }
  /// Wall-clock seconds spent in the instances' steps.
  double seconds() const { return seconds_; }
  /// Steps taken by the instances (all levels together).
  long instance_steps() const { return instance_steps_; }
  /// Number of instances (measured levels).
  int instances() const;

 private:
  bool full_rank(const TrackingController& c, int level) const;
  bool same_active_rows(const TrackingController& a, const TrackingController& b, int level) const;
  LeakageOptions options_;
  std::vector<std::unique_ptr<TrackingController>> instances_;  // per level, null: not measured
  std::vector<LevelLeakage> levels_;
  Eigen::VectorXd last_;
  std::vector<char> last_full_rank_;
  Eigen::LLT<Eigen::MatrixXd> inertia_llt_;  // n×n
  Eigen::VectorXd tau_other_, dtau_, dq_acc_, da_;
  double seconds_ = 0.0;
  long instance_steps_ = 0;
};

/// The leakage over time, one sample per compared step.
struct LeakageSeries {
  std::vector<double> t;
  /// [level][sample]: ‖Δa_i‖ (NaN where not compared), and whether at full rank.
  std::vector<std::vector<double>> value;
  std::vector<std::vector<char>> full_rank;
};

/// One task of one controller's run.
struct TaskComparison {
  int level = 0;
  std::string name, type;
  int dim = 0;
  /// ‖x̃_i‖: maximum over the run and at the last step (NaN if never finite).
  double max_error = std::numeric_limits<double>::quiet_NaN();
  double final_error = std::numeric_limits<double>::quiet_NaN();
  /// dt × the number of steps with ‖x̃_i‖ > the threshold (or not finite), s.
  double time_above_threshold = 0.0;
  LevelLeakage leakage;
};

/// One controller's run.
struct ControllerRun {
  /// As requested (the names make_controller() accepts) and as the controller calls itself.
  std::string name, controller, law;
  bool completed = false;
  /// Why the run stopped early (SimulationResult::stop_reason; empty if completed) and when.
  std::string stop_reason;
  std::optional<double> stopped_at;
  long steps = 0;
  /// max_k max_j |τ_j| over the usable steps (N m).
  double max_abs_tau = 0.0;
  /// max_k max_j |τ_k,j − τ_k−1,j| over consecutive usable steps, and when
  /// (N m; NaN with fewer than two steps).
  double max_tau_step = std::numeric_limits<double>::quiet_NaN();
  double max_tau_step_time = std::numeric_limits<double>::quiet_NaN();
  /// The run's wall-clock time without the leakage instances (the plant,
  /// logging and recording included), and the instances' time.
  double wall_seconds = 0.0, leakage_seconds = 0.0;
  /// Mean wall time of one step() of this controller, measured on the
  /// leakage instances (NaN without them), µs.
  double step_microseconds = std::numeric_limits<double>::quiet_NaN();
  std::vector<TaskComparison> tasks;
  /// Per compared step (empty without leakage or when not recorded).
  LeakageSeries series;
};

struct ComparisonOptions {
  /// The error level of the time_above_threshold column.
  double error_threshold = 1e-3;
  LeakageOptions leakage;
  /// Keep the leakage per step (ControllerRun::series) for plots.
  bool record_series = true;
};

struct ControllerComparison {
  std::string scenario, source;
  double duration = 0.0, dt = 0.0;
  ComparisonOptions options;
  std::vector<ControllerRun> controllers;
};

/// Accumulates one ControllerRun step by step; its observer() goes into the
/// run's RunOptions::observer.
class ControllerRunTracker {
 public:
  /// Builds the leakage instances (make_controller(scenario, name)).
  /// @param scenario  the scenario (kept by reference: it must outlive the tracker).
  /// @param name      the controller, one of controller_names().
  /// @param options   threshold and leakage settings.
  /// @throws ScenarioError (key path "controller") if the controller cannot be
  ///         built for this stack or does not accept replaced references.
  /// @setup
  ControllerRunTracker(const Scenario& scenario, const std::string& name,
                       const ComparisonOptions& options = {});
  ControllerRunTracker(const ControllerRunTracker&) = delete;
  ControllerRunTracker& operator=(const ControllerRunTracker&) = delete;

  /// Adds the primary's step at t.
  /// @setup Appends to the series (allocates), otherwise allocation-free.
  void observe(double t, const TrackingController& controller);
  /// A StepObserver calling observe() (the tracker must outlive the run).
  /// @setup
  StepObserver observer();
  /// The run's row, with the outcome's completion, stop and wall time.
  /// @param outcome  what run_scenario() (or run_to_directory()) returned for this run.
  /// @setup
  ControllerRun finish(const RunOutcome& outcome) const;

 private:
  const Scenario& scenario_;
  ComparisonOptions options_;
  ControllerRun run_;
  std::unique_ptr<PriorityLeakageProbe> probe_;
  Eigen::VectorXd tau_previous_;
  bool has_previous_ = false;
  long step_ = 0;
};

/// Checks that every controller can run the comparison, before anything runs.
/// @param scenario  a loaded scenario.
/// @param names     the controllers, each one of controller_names(), none twice.
/// @param options   (the leakage instances are tried too when enabled).
/// @throws ScenarioError naming the first controller that is unknown, given
///         twice or cannot be built for this stack, and why; for an empty list.
/// @setup
void check_comparison(const Scenario& scenario, const std::vector<std::string>& names,
                      const ComparisonOptions& options = {});

/// Runs one controller: `runner` gets the scenario and RunOptions with the
/// controller and the tracker's observer set, and returns the outcome.
using ComparisonRunner = std::function<RunOutcome(const Scenario&, const RunOptions&)>;

/// Runs the scenario once per controller (check_comparison() first).
/// @param scenario  a loaded scenario.
/// @param names     the controllers, in the table's order.
/// @param options   threshold and leakage settings.
/// @param runner    runs one controller (default: run_scenario()); a front
///                  end passes one that also writes the run's folder.
/// @throws ScenarioError as check_comparison(); whatever `runner` throws.
/// @setup
ControllerComparison compare_controllers(const Scenario& scenario,
                                         const std::vector<std::string>& names,
                                         const ComparisonOptions& options = {},
                                         const ComparisonRunner& runner = {});

/// comparison.json's content (docs/compare.md).
/// @setup
std::string comparison_json(const ControllerComparison& comparison);
/// comparison.csv: one row per controller and task, the controller's columns repeated.
/// @setup
std::string comparison_csv(const ControllerComparison& comparison);
/// comparison.md: the controllers' table and the tasks' table (Markdown).
/// @setup
std::string comparison_markdown(const ControllerComparison& comparison);
/// A controller's leakage per step: t, then per measured level
/// "TASK.leakage" and "TASK.full_rank" (1/0) columns.
/// @setup
std::string leakage_csv(const ControllerRun& run);

/// Writes comparison.json, comparison.csv, comparison.md into `directory`
/// and, where recorded, `directory/CONTROLLER/leakage.csv`.
/// @param directory   an existing folder.
/// @param comparison  the result.
/// @throws std::runtime_error if a file cannot be written.
/// @setup
void write_comparison(const std::string& directory, const ControllerComparison& comparison);

}  // namespace hitrack
