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
// uses the truncated hierarchy (Hierarchy); the baseline
// of [13] uses InverseExtendedJacobian. Everything is sized at construction;
// step() allocates nothing and never throws: it returns a status and leaves τ
// finite (zero torque beyond gravity is never silently substituted: on a
// non-ok status τ holds the last finite command and the caller decides).

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/control/tracking_law.hpp"
#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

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

/// One level of the stack: a task, its reference and its gains.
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
};

struct ControllerSettings {
  ControlLaw law = ControlLaw::Decoupled;
  /// ε of the truncated SVD (footnote 7: 0.05). Proposed controller only.
  double svd_threshold = 0.05;
  /// Baseline only: reciprocal condition number of J̄ below which it is singular.
  double singular_tolerance = 1e-6;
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

  const std::string& name() const { return name_; }
  ControlLaw law() const { return law_; }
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

  // workspace (sizes: m = total task dimension, n = dof)
  Eigen::MatrixXd J_, Jdot_;                   // m×n
  Eigen::MatrixXd nn_;                         // n×n (Ṁ)
  std::unique_ptr<TrackingLaw> tracking_law_;  // (20) or (22)
  LawInputs law_inputs_;                       // pointers into model_, J_, diag_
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
/// @throws std::invalid_argument for a null model, a null task, m ≠ n, a
///         negative tolerance and everything the TrackingController constructor
///         rejects.
/// @setup
std::unique_ptr<TrackingController> make_inverse_tracker(std::shared_ptr<RobotModel> model,
                                                         std::vector<StackEntry> stack,
                                                         const ControllerSettings& settings = {});
/// By name: "hierarchical" (the proposed law) or "dietrich_ott" (the [13] baseline).
/// @param name      "hierarchical" or "dietrich_ott".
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
