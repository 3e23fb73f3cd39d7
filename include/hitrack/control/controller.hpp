#pragma once
// The hierarchical tracking controller: control laws (20) and (22).
//
// One step, in one direction (model → tasks → decomposition → law):
//   model.update(q, q̇);  each task: x_i, J_i, J̇_i;  each reference: x_d,i, ẋ_d,i, ẍ_d,i
//   decomposition: J̄, J̄⁺, Π = J̄J̄⁺ and their time derivatives (T of (15) from J, J̄⁺)
//   v = J̄ q̇,   x̃ = x ⊖ x_d,   Λ = J̄⁺ᵀ M J̄⁺,   Γ = J̄⁺ᵀ(C J̄⁺ + M d(J̄⁺))
//   Γ_d = blockdiag(Γ), Γ_s = Γ − Γ_d                                      (16)–(18)
//   K = Π K′ Π,  D = Π D′ Π,  v_d = Π T⁻¹ ẋ_d,  v_r = v_d − K x̃,  s = v − v_r
//   (20)  τ = g + J̄ᵀ(Λ v̇_r + Γ_d v_r + Γ_s v − D s)        ControlLaw::Decoupled
//   (22)  τ = g + J̄ᵀ(Λ v̇_r + Γ v_r − D s)                  ControlLaw::Feedforward
// with v̇_r from the exact derivatives: with w = T⁻¹ẋ_d, ẇ = T⁻¹(ẍ_d − Ṫ w),
//   v̇_d = Π̇ w + Π ẇ,  v̇_r = v̇_d − K̇ x̃ − K (J q̇ − ẋ_d),  K̇ = Π̇K′Π + ΠK′Π̇.
// Closed loop (21): Λ ṡ = −(Γ_d + D) s, ṽ = −K x̃ + s.
//
// The law itself is TrackingLaw (tracking_law.hpp). The proposed controller
// uses the truncated hierarchy (Hierarchy); the baseline of [13] uses
// InverseExtendedJacobian. The other baselines (include/hitrack/baselines/)
// bring their own decomposition and StackLaw behind the same step():
// make_controller() lists them. Everything is sized at construction;
// step() allocates nothing and never throws: it returns a status and leaves τ
// finite (zero torque beyond gravity is never silently substituted: on a
// non-ok status τ holds the last finite command and the caller decides).

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/control/torque_limiter.hpp"
#include "hitrack/control/tracking_law.hpp"
#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

class BoundTask;

enum class StepStatus {
  ok,                 // every step quantity finite, rank(J̄) = n
  degraded,           // finite, but rank(J̄) < n: some DoF are not controlled (Assumption 2)
  singular,           // no decomposition here: [13] at a singularity, or M not positive definite
  non_finite_input,   // q, q̇ or a reference is not finite
  non_finite_output,  // τ would not be finite
  invalid_input,      // q, q̇ or τ not of size n: nothing computed, τ not written
};
/// The status's name, e.g. "ok", "non_finite_input" (a static string).
/// @realtime
const char* to_string(StepStatus status);
/// True for ok and degraded (τ is a valid command).
/// @realtime
inline bool usable(StepStatus s) { return s == StepStatus::ok || s == StepStatus::degraded; }

/// Per-task gains. K′_i = stiffness (m_i×m_i, ≻ 0). D′_i = damping if it is
/// non-empty (m_i×m_i, ≻ 0), otherwise damping_factor·Λ_i (footnote 7: 5Λ).
struct TaskGains {
  Eigen::MatrixXd stiffness;
  Eigen::MatrixXd damping;
  double damping_factor = 5.0;
  /// A bound ρ_i (> 0) on ‖K′_i Π_i x̃_i‖, the feedback part of the reference
  /// velocity v_r,i = Π_i (w_i − K′_i Π_i x̃_i), in the task's velocity units:
  /// beyond it the feedback keeps its direction at length ρ_i, as production
  /// controllers bound the velocity they ask for far from the target. +inf
  /// (the default) is the paper's law; a finite bound is not part of the
  /// paper and Theorems 1–2 do not cover it (docs/robustness.md measures it).
  double max_feedback_velocity = std::numeric_limits<double>::infinity();
  /// Footnote 7's defaults: K′ = 100·E, D′ = 5Λ.
  /// @param dim  m_i, the rows of the task the gains are for.
  /// @pre dim ≥ 1.
  /// @setup
  static TaskGains defaults(int dim);
};

/// One level of the stack: a task, its reference and its gains. A BoundTask
/// carries its own reference (BoundTask::hold_reference()): its entry has none.
struct StackEntry {
  std::shared_ptr<Task> task;
  std::shared_ptr<Reference> reference;
  TaskGains gains;
};

/// Everything one step computed, for logs and summaries (stacked, size m).
struct ControllerDiagnostics {
  StepStatus status = StepStatus::ok;
  Eigen::VectorXd x, x_desired, xd_desired, xdd_desired;  // m
  Eigen::VectorXd error;                                  // x̃ = x ⊖ x_d, m
  Eigen::VectorXd v, v_r, s;                              // m
  Eigen::VectorXd tau;                                    // n
  std::vector<int> ranks;                                 // rank of each J̄_i
  std::vector<double> smallest_retained, largest_discarded;
  int total_rank = 0;
  /// Bound rows switched on or off in this step (all BoundTasks of the stack).
  int bound_switches = 0;
  /// Whether this step also evaluated the stack without its bound rows (for
  /// the active-set rule of BoundTask; twice the cost of a step).
  bool free_motion_evaluated = false;
  /// τ of the law before the torque limits, n.
  Eigen::VectorXd tau_unlimited;
  /// What the torque limits did in this step.
  TorqueLimitReport torque_limit;
};

/// What a between-steps change of the controller did.
enum class UpdateStatus {
  ok,
  invalid_level,          // no stack level of that index
  wrong_size,             // a gain matrix of another size than m_i×m_i
  not_positive_definite,  // K′ or D′ not symmetric positive definite (or not finite)
  invalid_value,          // a damping factor or feedback bound out of range
};
/// The status's name (a static string).
/// @realtime
const char* to_string(UpdateStatus status);

struct ControllerSettings {
  ControlLaw law = ControlLaw::Decoupled;
  /// ε of the truncated SVD (footnote 7: 0.05). Proposed controller only.
  double svd_threshold = 0.05;
  /// Baseline only: reciprocal condition number of J̄ below which it is singular.
  double singular_tolerance = 1e-6;
  /// Damped baselines (hierarchical_damped, nullspace_dls): λ_max, the damping
  /// at a zero singular value, > 0; singular values below `svd_threshold`
  /// are damped (DampedHierarchy).
  double damping = 0.05;
  /// soft_weighted: one weight w_i > 0 per stack level; empty: 10^−(i−1).
  std::vector<double> task_weights;
  /// soft_weighted: ρ ≥ 0 on ‖q̈‖² (directions no task covers).
  double regularization = 1e-9;
  /// Torque limits on the command (TorqueLimiter): off (the paper's law),
  /// clip or scale (priority-preserving).
  TorqueLimitMode torque_limit_mode = TorqueLimitMode::off;
  /// τ_max, size n; empty: the model's effort limits (URDF).
  Eigen::VectorXd torque_limits;
  /// How long a task enabled between steps blends from its current value
  /// into its reference (set_enabled()), s, > 0.
  double enable_blend_time = 0.5;
};

/// The control law (20) or (22) on a task stack, one step() per sampling period.
///
/// Ownership: the model, tasks and references are shared (std::shared_ptr) and
/// are updated in place by step(), so a model or task shared with another
/// controller is overwritten by each of their steps; the decomposition is owned.
/// The accessors are real-time safe (no allocation, never throw).
class TrackingController {
 public:
  /// Checks the stack and sizes every buffer (m = Σ m_i rows, n joints) once.
  /// @param name           the controller's name, as in logs and summaries.
  /// @param model          the robot model (n joints), shared; not null.
  /// @param stack          the r tasks in priority order, each with its reference
  ///                       and gains; task i has m_i rows, m = Σ m_i.
  /// @param decomposition  computes J̄, J̄⁺, Π from (M, Ṁ, J, J̇); owned, sized for
  ///                       n and the stack's layout; not null.
  /// @param law            (20) (ControlLaw::Decoupled) or (22) (Feedforward).
  /// @throws std::invalid_argument for a null model or decomposition, an empty
  ///         stack, a null task or reference, a decomposition sized for another
  ///         n or stack, a task whose dimension differs from the layout's or that
  ///         was built for another number of joints, a reference whose dimension
  ///         differs from its task's, a stiffness K′_i that is not m_i×m_i
  ///         symmetric positive definite, a damping D′_i that is given but not
  ///         m_i×m_i symmetric positive definite, or (D′_i = c·Λ_i) a damping
  ///         factor c that is not finite and > 0.
  /// @setup
  TrackingController(std::string name, std::shared_ptr<RobotModel> model,
                     std::vector<StackEntry> stack,
                     std::unique_ptr<TaskSpaceDecomposition> decomposition, ControlLaw law);
  /// The same with another control law (a baseline's), built by `make_law`
  /// from the checked gains.
  /// @param make_law  n, the layout and the gains of every level → the law.
  /// @throws std::invalid_argument as above, and for gains the law does not
  ///         take (StackLaw::unsupported()).
  /// @setup
  using LawFactory = std::unique_ptr<StackLaw> (*)(int dof, const StackLayout& layout,
                                                   const std::vector<LawGains>& gains,
                                                   const ControllerSettings& settings);
  TrackingController(std::string name, std::shared_ptr<RobotModel> model,
                     std::vector<StackEntry> stack,
                     std::unique_ptr<TaskSpaceDecomposition> decomposition, LawFactory make_law,
                     const ControllerSettings& settings);

  /// Not copyable or movable: the law's inputs point into this object.
  TrackingController(const TrackingController&) = delete;
  TrackingController& operator=(const TrackingController&) = delete;

  /// One control step at time t and state (q, q̇); writes τ (Nm, or N for a
  /// prismatic joint).
  ///
  /// Updates the model at (q, q̇), each task and reference at t, the
  /// decomposition and the law, in that order; diagnostics() then holds the
  /// step's quantities.
  /// @param t      time, s; not finite gives non_finite_input.
  /// @param q, qd  joint positions and velocities, size n each; not finite gives
  ///               non_finite_input.
  /// @param tau    output, size n: the command on a usable() status, the last
  ///               usable command otherwise (zeros before the first one).
  /// @return ok or degraded (τ is a valid command); singular, non_finite_input
  ///         or non_finite_output (τ holds the last valid command);
  ///         invalid_input if q, q̇ or τ is not of size n: then nothing is
  ///         computed, τ is not written and the diagnostics keep the last step.
  /// @pre No other thread uses the model, tasks or references meanwhile.
  /// @realtime Bad input gives a status, never an exception. (As long as the
  ///           stack's tasks and references are: those of this library are.)
  StepStatus step(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& qd, Eigen::Ref<Eigen::VectorXd> tau);

  // ------------------------------------------------------------ between steps
  // Called from the control thread between two step()s (never concurrently
  // with one); each allocates nothing and never throws (docs/realtime.md).

  /// Replaces the gains of stack level `level` from the next step on, after
  /// checking them as the constructor does (K′_i and D′_i symmetric to 1e-12
  /// and positive definite by a Cholesky factorisation, here a preallocated
  /// one, so that nothing is allocated; a damping factor finite and > 0; a
  /// feedback bound > 0).
  /// stack()[level].gains shows the new gains; switching between a fixed D′_i
  /// and D′_i = c·Λ_i resizes that copy (the one case that allocates).
  /// @param level  0 … r − 1.
  /// @param gains  the new gains, sized for the level's task.
  /// @return ok, or why nothing was changed.
  /// @realtime
  UpdateStatus set_gains(int level, const TaskGains& gains);
  /// Switches stack level `level` off (from the next step it takes no degrees
  /// of freedom: J_i = 0, like a gated-off chart, Proposition 3) or on. A
  /// level switched on starts from where the robot is: its reference is
  /// offset by δ(t) = w(τ)(δ₀ + δ̇₀ (t − t_e)), δ₀ = x ⊖ x_d and δ̇₀ = ẋ − ẋ_d at
  /// the first step t_e after the call, w a quintic from 1 (w′ = w″ = 0) to 0
  /// over τ = (t − t_e)/enable_blend_time ∈ [0, 1]: x̃ = 0 and s = 0 at t_e,
  /// the reference itself from t_e + enable_blend_time on. (x̃ = 0 and
  /// d/dt x̃ = 0 at t_e; s = 0 as well where the tasks above track exactly.) A
  /// BoundTask has its own reference and no blend: switched off, its rows are
  /// reset (BoundTask::reset_active_set()), and it starts afresh when on.
  /// With the [13] baseline a level switched off makes J̄ singular (every
  /// step returns singular until it is on again).
  /// @param level    0 … r − 1.
  /// @param enabled  true: on.
  /// @return ok or invalid_level.
  /// @realtime
  UpdateStatus set_enabled(int level, bool enabled);
  /// Replaces the reference of stack level `level` from the next step on (a
  /// new trajectory; no blend: the error jumps to that of the new reference).
  /// @param level      0 … r − 1, not a BoundTask's level (it has its own).
  /// @param reference  not null, of the task's dimension.
  /// @return ok; invalid_level for a bad index or a bound task's level;
  ///         wrong_size for a null reference or one of another dimension.
  /// @realtime (moves a shared pointer; the old reference is released here
  ///           unless someone else holds it)
  UpdateStatus set_reference(int level, std::shared_ptr<Reference> reference);
  /// Whether stack level `level` is on (false for an invalid level).
  /// @realtime
  bool enabled(int level) const;
  /// The torque limiter (mode off unless ControllerSettings asked for one).
  const TorqueLimiter& torque_limiter() const { return *torque_limiter_; }
  /// Sets the torque limits (setup; the factories call it with
  /// ControllerSettings).
  /// @param mode    off, clip or scale.
  /// @param limits  τ_max, size n; empty: the model's effort limits.
  /// @param enable_blend_time  see set_enabled(), > 0.
  /// @throws std::invalid_argument for limits of another size, ≤ 0 or NaN,
  ///         or a blend time that is not finite and > 0.
  /// @setup
  void configure(TorqueLimitMode mode, const Eigen::VectorXd& limits, double enable_blend_time);

  const std::string& name() const { return name_; }
  /// (20) or (22) for the proposed law and [13]; for the other baselines the
  /// setting they were given (unused by them): law_name() says what runs.
  ControlLaw law() const { return law_; }
  /// The running law's name: "decoupled", "feedforward", or a baseline's.
  const char* law_name() const { return tracking_law_->name(); }
  const RobotModel& model() const { return *model_; }
  const std::vector<StackEntry>& stack() const { return stack_; }
  const StackLayout& layout() const { return decomposition_->layout(); }
  const TaskSpaceDecomposition& decomposition() const { return *decomposition_; }
  const ControllerDiagnostics& diagnostics() const { return diag_; }
  /// Setup-time remarks (e.g. m < n: some DoF will not be controlled).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::string name_;
  std::shared_ptr<RobotModel> model_;
  std::vector<StackEntry> stack_;
  std::unique_ptr<TaskSpaceDecomposition> decomposition_;
  ControlLaw law_;
  std::vector<std::string> warnings_;
  ControllerDiagnostics diag_;

  // One stack level's switch state (set_enabled()) and enabling blend.
  struct LevelState {
    bool enabled = true;
    bool start_pending = false;  // switched on: the blend starts at the next step
    bool blending = false;
    double blend_start = 0.0;
  };
  void setup(const ControllerSettings* settings);
  void write_level(int level, double t);
  void apply_enable_blend(int level, double t);
  void evaluate_free_motion(double t);

  std::vector<LevelState> levels_;
  std::vector<BoundTask*> bound_tasks_;  // per level; null for other tasks
  bool has_bounds_ = false;
  double enable_blend_time_ = 0.5;
  std::unique_ptr<TorqueLimiter> torque_limiter_;
  std::vector<Eigen::LLT<Eigen::MatrixXd>> gain_check_;  // per level, m_i×m_i

  // workspace (sizes: m = total task dimension, n = dof)
  Eigen::VectorXd blend_offset_, blend_rate_;  // m: δ₀, δ̇₀ of levels blending in
  Eigen::LLT<Eigen::MatrixXd> inertia_llt_;    // n×n, q̈ of the free stack
  Eigen::VectorXd qdd_free_, no_motion_;       // n, and empty
  Eigen::MatrixXd J_, Jdot_;                   // m×n
  Eigen::MatrixXd nn_;                         // n×n (Ṁ)
  std::unique_ptr<StackLaw> tracking_law_;     // (20), (22) or a baseline's
  LawFactory make_law_ = nullptr;
  LawInputs law_inputs_;  // pointers into model_, J_, diag_
  LawOutputs law_outputs_;
  Eigen::VectorXd tau_last_;  // n
};

/// The proposed controller: truncated hierarchy (Hierarchy) with threshold ε.
/// @param model     the robot model (n joints), shared; not null.
/// @param stack     the r tasks in priority order with references and gains.
/// @param settings  the law and ε (`svd_threshold`, ≥ 0).
/// @return a controller named "hierarchical".
/// @throws std::invalid_argument for a null model, a null task, a negative ε
///         and everything the TrackingController constructor rejects.
/// @setup
std::unique_ptr<TrackingController> make_hierarchical_tracker(
    std::shared_ptr<RobotModel> model, std::vector<StackEntry> stack,
    const ControllerSettings& settings = {});
/// The baseline of [13]: extended Jacobian inverted (InverseExtendedJacobian).
/// @param model     the robot model (n joints), shared; not null.
/// @param stack     the r tasks in priority order; m = Σ m_i must equal n.
/// @param settings  the law and `singular_tolerance` (≥ 0).
/// @return a controller named "dietrich_ott".
/// @throws std::invalid_argument for a null model, a null task, a BoundTask
///         (its inactive rows would make J̄ singular), m ≠ n, a negative
///         tolerance and everything the TrackingController constructor rejects.
/// @setup
std::unique_ptr<TrackingController> make_inverse_tracker(std::shared_ptr<RobotModel> model,
                                                         std::vector<StackEntry> stack,
                                                         const ControllerSettings& settings = {});
/// The names make_controller() takes, in this order.
/// @setup
const std::vector<std::string>& controller_kinds();
/// By name:
///  - "hierarchical": the proposed law (20)/(22) on the truncated hierarchy;
///  - "dietrich_ott": the [13] baseline (m = n);
///  - "hierarchical_damped": (20)/(22) on the damped hierarchy
///    (DampedHierarchy: ε = svd_threshold, λ_max = damping);
///  - "nullspace_dls": prioritised null-space projection at the acceleration
///    level with damped least squares (NullSpaceProjectionLaw, same
///    DampedHierarchy);
///  - "soft_weighted": one weighted least squares over all tasks
///    (WeightedTasksLaw: task_weights, regularization).
/// @param name      one of controller_kinds().
/// @param model     the robot model (n joints), shared; not null.
/// @param stack     the r tasks in priority order with references and gains.
/// @param settings  the law and the parameters of the decomposition.
/// @throws std::invalid_argument for an unknown name and everything
///         make_hierarchical_tracker() or make_inverse_tracker() rejects.
/// @setup
std::unique_ptr<TrackingController> make_controller(const std::string& name,
                                                    std::shared_ptr<RobotModel> model,
                                                    std::vector<StackEntry> stack,
                                                    const ControllerSettings& settings = {});

}  // namespace hitrack
