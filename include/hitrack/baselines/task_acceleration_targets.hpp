#pragma once
// What the acceleration-level baselines ask of each task: the closed loop of
// the proposed law's nominal case, written as a task acceleration.
//
// The proposed law (20) with D′_i = c_i Λ_i gives, where the tasks above are
// tracked exactly, Λ_i ṡ_i = −(Γ_d,i + c_i Λ_i) s_i with s_i = ẋ̃_i + K′_i x̃_i
// (21): poles −K′_i and about −c_i. The acceleration-level laws get the same
// poles from the task acceleration
//   J_i q̈ = a_i = ẍ_d,i − J̇_i q̇ − K′_i ẋ̃_i − c_i s_i,   ẋ̃_i = J_i q̇ − ẋ_d,i,
// i.e. ë + (K′ + c)ė + c K′ e = 0 (K_P = c K′, K_D = K′ + c E), so that a
// comparison differs in the controller's structure, not in its gains. Their
// diagnostics are the analogous v_i = J_i q̇, v_r,i = ẋ_d,i − K′_i x̃_i and
// s_i = v_i − v_r,i (ṡ_i = −c_i s_i in the nominal closed loop).
// A fixed D′_i and a feedback bound are terms of (20)/(22) without a
// counterpart here: unsupported() says so.

#include <vector>

#include <Eigen/Core>

#include "hitrack/control/stack_law.hpp"

namespace hitrack {

/// a_i, v, v_r and s of every task (see the header comment), sized once.
class TaskAccelerationTargets {
 public:
  /// @param layout  the stack's task dimensions.
  /// @param gains   one entry per task (K′_i, D′_i = c_i Λ_i).
  /// @setup
  TaskAccelerationTargets(StackLayout layout, const std::vector<LawGains>& gains);
  /// Writes v, v_r, s into `out` and a (m) into targets().
  /// @realtime
  void evaluate(const LawInputs& in, const LawOutputs& out);
  /// a = ẍ_d − J̇ q̇ − K′ ẋ̃ − c s, m.
  const Eigen::VectorXd& targets() const { return a_; }
  /// As StackLaw::unsupported().
  static const char* unsupported(bool fixed_damping, double max_feedback_velocity);
  /// As StackLaw::set_gains() (the damping matrix and bound are not used).
  /// @realtime
  void set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness, double damping_factor);
  const StackLayout& layout() const { return layout_; }

 private:
  StackLayout layout_;
  Eigen::MatrixXd Kp_;     // m×m, block-diagonal K′
  Eigen::VectorXd c_;      // m, c_i on the rows of task i
  Eigen::VectorXd a_, e_;  // m: targets and ẋ̃
};

}  // namespace hitrack
