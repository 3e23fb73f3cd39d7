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

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/tasks/task.hpp"
#include "hitrack/control/tracking_law.hpp"

namespace hitrack {

enum class StepStatus {
  ok,                 // every step quantity finite, rank(J̄) = n
  degraded,           // finite, but rank(J̄) < n: some DoF are not controlled (Assumption 2)
  singular,           // the decomposition does not exist here ([13] at a singularity)
  non_finite_input,   // q, q̇ or a reference is not finite
  non_finite_output,  // τ would not be finite
  invalid_input,      // q, q̇ or τ not of size n: nothing computed, τ not written
};
const char* to_string(StepStatus status);
/// True for ok and degraded (τ is a valid command).
inline bool usable(StepStatus s) { return s == StepStatus::ok || s == StepStatus::degraded; }

/// Per-task gains. K′_i = stiffness (m_i×m_i, ≻ 0). D′_i = damping if it is
/// non-empty (m_i×m_i, ≻ 0), otherwise damping_factor·Λ_i (footnote 7: 5Λ).
struct TaskGains {
  Eigen::MatrixXd stiffness;
  Eigen::MatrixXd damping;
  double damping_factor = 5.0;
  /// Footnote 7's defaults: K′ = 100·E, D′ = 5Λ.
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

class TrackingController {
 public:
  /// Throws std::invalid_argument for an empty stack, a null task/reference,
  /// a task built for another number of joints, a reference whose dimension
  /// differs from its task's, gains of the wrong size or not positive definite.
  TrackingController(std::string name, std::shared_ptr<RobotModel> model,
                     std::vector<StackEntry> stack,
                     std::unique_ptr<TaskSpaceDecomposition> decomposition, ControlLaw law);

  /// Not copyable or movable: the law's inputs point into this object.
  TrackingController(const TrackingController&) = delete;
  TrackingController& operator=(const TrackingController&) = delete;

  /// One control step at time t and state (q, q̇); writes τ.
  /// @param t      time, s (finite).
  /// @param q, qd  joint positions and velocities, size n each, finite.
  /// @param tau    output, size n: the command on a usable() status, the last
  ///               usable command otherwise (zeros before the first one).
  /// @return ok or degraded (τ is a valid command); singular, non_finite_input
  ///         or non_finite_output (τ holds the last valid command);
  ///         invalid_input if q, q̇ or τ is not of size n: then nothing is
  ///         computed, τ is not written and the diagnostics keep the last step.
  /// Real-time safe: no allocation, no throw.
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
  Eigen::MatrixXd J_, Jdot_;                  // m×n
  Eigen::MatrixXd nn_;                        // n×n (Ṁ)
  std::unique_ptr<TrackingLaw> tracking_law_;  // (20) or (22)
  LawInputs law_inputs_;                        // pointers into model_, J_, diag_
  LawOutputs law_outputs_;
  Eigen::VectorXd tau_last_;                   // n
};

/// The proposed controller: truncated hierarchy with threshold ε.
std::unique_ptr<TrackingController> make_hierarchical_tracker(
    std::shared_ptr<RobotModel> model, std::vector<StackEntry> stack,
    const ControllerSettings& settings = {});
/// The baseline of [13]: extended Jacobian inverted; requires m = n.
std::unique_ptr<TrackingController> make_inverse_tracker(std::shared_ptr<RobotModel> model,
                                                         std::vector<StackEntry> stack,
                                                         const ControllerSettings& settings = {});
/// By name: "hierarchical" (the proposed law) or "dietrich_ott" (the [13] baseline).
std::unique_ptr<TrackingController> make_controller(const std::string& name,
                                                    std::shared_ptr<RobotModel> model,
                                                    std::vector<StackEntry> stack,
                                                    const ControllerSettings& settings = {});

}  // namespace hitrack
