#pragma once
// Baseline: soft priorities. One weighted least-squares problem over all tasks
// at the acceleration level, as weighted-task inverse dynamics solves it when
// every task is a cost (the formulation of TSID, Del Prete et al.,
// "Prioritized motion-force control of constrained fully-actuated robots:
// Task Space Inverse Dynamics", RAS 63, 2015, with all tasks in the cost and
// no contact; also Salini, Padois and Bidaud, ICRA 2011):
//
//   q̈ = argmin Σ_i w_i ‖J_i q̈ − a_i‖² + ρ ‖q̈‖²
//     = (Σ w_i J_iᵀ J_i + ρ E)⁻¹ Σ w_i J_iᵀ a_i,        τ = M q̈ + C q̇ + g
//
// with a_i the task acceleration of TaskAccelerationTargets (the same poles
// as the proposed law's nominal closed loop). The weights w_i express the
// priorities only softly: every task moves every other one in proportion to
// the weight ratios (no J_j q̈ is independent of a lower task's a_i), which
// is what the comparison measures. ρ ≥ 0 regularises directions no task
// covers. With all tasks in one cost there are no per-task torque shares:
// the torque limits can clip only.

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "hitrack/baselines/task_acceleration_targets.hpp"
#include "hitrack/control/stack_law.hpp"

namespace hitrack {

/// The weighted least-squares law (see the header comment).
class WeightedTasksLaw final : public StackLaw {
 public:
  /// @param dof             n.
  /// @param layout          the stack's task dimensions.
  /// @param gains           one entry per task: K′_i and D′_i = c_i Λ_i.
  /// @param weights         w_i (> 0), one per task.
  /// @param regularization  ρ (≥ 0).
  /// @throws std::invalid_argument for a weight count other than the task
  ///         count, a weight not finite and > 0, or ρ not finite and ≥ 0.
  /// @setup
  WeightedTasksLaw(int dof, StackLayout layout, const std::vector<LawGains>& gains,
                   std::vector<double> weights, double regularization);
  const char* name() const override { return "weighted_tasks"; }
  /// τ is NaN (the controller's non_finite_output) when the Cholesky
  /// factorisation of the normal matrix fails (ρ = 0 and a joint direction no
  /// task covers, exactly). A nearly singular one (ρ tiny, a task at a
  /// singularity) is solved as it is: large accelerations, as weighted least
  /// squares without damping gives them (Fig. 4 (c): docs/baselines.md).
  /// @realtime
  void evaluate(const StackDecomposition& d, const LawInputs& in, const LawOutputs& out) override;
  /// Off or clip (no task shares).
  /// @realtime
  const TorqueLimitReport& limit(TorqueLimiter& limiter, const StackDecomposition& d,
                                 const LawInputs& in, Eigen::Ref<Eigen::VectorXd> tau) override {
    (void)d;
    (void)in;
    return limiter.apply_clip(tau);
  }
  bool has_task_shares() const override { return false; }
  const char* unsupported(bool fixed_damping, double max_feedback_velocity) const override {
    return TaskAccelerationTargets::unsupported(fixed_damping, max_feedback_velocity);
  }
  /// @realtime
  void set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                 const Eigen::Ref<const Eigen::MatrixXd>& damping, double damping_factor,
                 double max_feedback_velocity) override;
  const std::vector<double>& weights() const { return weights_; }
  double regularization() const { return regularization_; }
  /// q̈ the law commands at the last evaluate(), n.
  const Eigen::VectorXd& acceleration() const { return qdd_; }

 private:
  TaskAccelerationTargets targets_;
  std::vector<double> weights_;
  double regularization_;
  Eigen::MatrixXd H_;  // n×n normal matrix
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd qdd_, b_;  // n
};

/// Default weights: w_i = 10^−(i−1), a decade per level (TSID's examples put
/// a posture task a few decades below the end effector).
/// @param tasks  r.
/// @setup
std::vector<double> default_task_weights(int tasks);

}  // namespace hitrack
