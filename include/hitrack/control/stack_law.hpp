#pragma once
// What every control law of a task stack has in common: it reads the stack's
// decomposition and the instant's model and task quantities (LawInputs) and
// writes τ with per-task diagnostics (LawOutputs). The proposed laws (20) and
// (22) are TrackingLaw; the baselines (include/hitrack/baselines/) are other
// StackLaws behind the same TrackingController::step().

#include <limits>

#include <Eigen/Core>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/control/torque_limiter.hpp"

namespace hitrack {

/// Gains of one task, already checked: K′_i (m_i×m_i, ≻ 0) and either a fixed
/// D′_i (m_i×m_i, ≻ 0) or D′_i = damping_factor·Λ_i (empty `damping`).
struct LawGains {
  Eigen::MatrixXd stiffness, damping;
  double damping_factor = 5.0;
  /// ρ_i on ‖K′_i Π_i x̃_i‖ (TaskGains::max_feedback_velocity); +inf: none.
  double max_feedback_velocity = std::numeric_limits<double>::infinity();
};

/// What the law reads besides the decomposition, at the current instant.
struct LawInputs {
  const Eigen::MatrixXd* M = nullptr;      // n×n
  const Eigen::MatrixXd* C = nullptr;      // n×n, Ṁ = C + Cᵀ
  const Eigen::VectorXd* g = nullptr;      // n
  const Eigen::VectorXd* qd = nullptr;     // n
  const Eigen::MatrixXd* J = nullptr;      // m×n, stacked task Jacobians
  const Eigen::MatrixXd* Jdot = nullptr;   // m×n, their J̇
  const Eigen::VectorXd* xd_d = nullptr;   // m, ẋ_d
  const Eigen::VectorXd* xdd_d = nullptr;  // m, ẍ_d
  const Eigen::VectorXd* error = nullptr;  // m, x̃ = x ⊖ x_d
};

/// What the law writes: v, v_r, s (m) and τ (n).
struct LawOutputs {
  Eigen::VectorXd* v = nullptr;
  Eigen::VectorXd* v_r = nullptr;
  Eigen::VectorXd* s = nullptr;
  Eigen::VectorXd* tau = nullptr;
};

/// A control law on a task stack, sized once; evaluate(), limit() and
/// set_gains() allocate nothing and never throw.
class StackLaw {
 public:
  virtual ~StackLaw();
  /// The law's name in logs and summaries (a static string).
  virtual const char* name() const = 0;
  /// Evaluates the law at this instant: v, v_r, s and τ.
  /// @param d    the decomposition at this instant (sizes m, n of the constructor).
  /// @param in   M, C (n×n), g, q̇ (n), J, J̇ (m×n), ẋ_d, ẍ_d, x̃ (m).
  /// @param out  v, v_r, s (m) and τ (n), written.
  /// @pre Every pointer of `in` and `out` is non-null and points to an object
  ///      of the size given; the outputs do not alias the inputs.
  /// @realtime
  virtual void evaluate(const StackDecomposition& d, const LawInputs& in,
                        const LawOutputs& out) = 0;
  /// Applies `limiter` to the τ of the last evaluate() (in place), with the
  /// per-task torque shares the law has (TorqueLimitMode::scale needs them).
  /// @realtime
  virtual const TorqueLimitReport& limit(TorqueLimiter& limiter, const StackDecomposition& d,
                                         const LawInputs& in, Eigen::Ref<Eigen::VectorXd> tau) = 0;
  /// Whether limit() can scale per-task shares (false: clip only).
  virtual bool has_task_shares() const { return true; }
  /// Why this law cannot take a task's gains, or null if it can (for example
  /// a fixed D′_i, which has no meaning for an acceleration-level law).
  /// @param fixed_damping          D′_i given (not c·Λ_i).
  /// @param max_feedback_velocity  ρ_i (+inf: none).
  /// @realtime
  virtual const char* unsupported(bool fixed_damping, double max_feedback_velocity) const {
    (void)fixed_damping;
    (void)max_feedback_velocity;
    return nullptr;
  }
  /// Replaces task i's gains for the next evaluate(). Checked by the caller
  /// (TrackingController::set_gains(), and unsupported() above).
  /// @param i  the task, 0 … r − 1.
  /// @param stiffness  K′_i, m_i×m_i.
  /// @param damping    D′_i, m_i×m_i, or empty for D′_i = damping_factor·Λ_i.
  /// @param damping_factor, max_feedback_velocity  as in LawGains.
  /// @pre 0 ≤ i < r and the sizes as stated.
  /// @realtime
  virtual void set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                         const Eigen::Ref<const Eigen::MatrixXd>& damping, double damping_factor,
                         double max_feedback_velocity) = 0;
};

}  // namespace hitrack
