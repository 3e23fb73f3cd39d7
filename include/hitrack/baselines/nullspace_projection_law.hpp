#pragma once
// Baseline: the classical prioritised operational-space controller, resolved
// at the acceleration level with dynamically consistent null-space
// projections (Khatib, "A unified approach for motion and force control of
// robot manipulators: the operational space formulation", IEEE J. Robot.
// Autom. 3(1), 1987; the priority recursion of Sentis and Khatib, "Synthesis
// of whole-body behaviors through hierarchical control of behavioral
// primitives", IJHR 2(4), 2005; written as in Nakanishi et al., IJRR 27(6),
// 2008, Sec. 3):
//
//   q̈_0 = 0,  q̈_i = q̈_{i−1} + J̄_i^# (a_i − J_i q̈_{i−1}),   τ = M q̈_r + C q̇ + g
//
// with J̄_i = J_i P_{i−1} and J̄_i^# = M⁻¹ J̄_iᵀ(J̄_i M⁻¹ J̄_iᵀ)^# from the
// DampedHierarchy (damped least squares near singularities, exact elsewhere)
// and a_i the task acceleration of TaskAccelerationTargets. At full rank,
// J_j J̄_i^# = 0 for j < i (J_j P_{i−1} = 0 and P M⁻¹ = M⁻¹ Pᵀ), so the lower
// tasks do not change the higher ones' accelerations: J_i q̈ = a_i for every
// task the stack can serve. Unlike (20) it needs no derivative of the
// decomposition and has no velocity-level reference: the time variation of
// the hierarchy is left to the feedback.
// The torque shares for TorqueLimitMode::scale are M Δq̈_i over the base
// g + C q̇.

#include <vector>

#include <Eigen/Core>

#include "hitrack/baselines/task_acceleration_targets.hpp"
#include "hitrack/control/stack_law.hpp"

namespace hitrack {

/// The null-space projection law (see the header comment).
class NullSpaceProjectionLaw final : public StackLaw {
 public:
  /// @param dof     n.
  /// @param layout  the stack's task dimensions.
  /// @param gains   one entry per task: K′_i and D′_i = c_i Λ_i.
  /// @setup
  NullSpaceProjectionLaw(int dof, StackLayout layout, const std::vector<LawGains>& gains);
  const char* name() const override { return "nullspace_projection"; }
  /// @realtime
  void evaluate(const StackDecomposition& d, const LawInputs& in, const LawOutputs& out) override;
  /// @realtime
  const TorqueLimitReport& limit(TorqueLimiter& limiter, const StackDecomposition& d,
                                 const LawInputs& in, Eigen::Ref<Eigen::VectorXd> tau) override;
  const char* unsupported(bool fixed_damping, double max_feedback_velocity) const override {
    return TaskAccelerationTargets::unsupported(fixed_damping, max_feedback_velocity);
  }
  /// @realtime
  void set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                 const Eigen::Ref<const Eigen::MatrixXd>& damping, double damping_factor,
                 double max_feedback_velocity) override;
  /// q̈ the law commands at the last evaluate(), n.
  const Eigen::VectorXd& acceleration() const { return qdd_; }

 private:
  TaskAccelerationTargets targets_;
  Eigen::VectorXd qdd_, base_, r_;  // n, n, m
  Eigen::MatrixXd dq_, shares_;     // n×r: Δq̈_i per level, and M Δq̈_i for scaling
};

}  // namespace hitrack
