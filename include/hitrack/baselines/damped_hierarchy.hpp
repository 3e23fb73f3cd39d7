#pragma once
// The dynamically consistent hierarchy (5)–(6) with damped instead of
// truncated inversion near singularities: the variant the paper's conclusion
// proposes to evaluate ("the effects of the damping in the inversion"), and
// the decomposition of the classical null-space projection baseline
// (NullSpaceProjectionLaw), which uses damped least squares there.
//
//   P_0 = E,  J̄_i = J_i P_{i−1},  P_i = P_{i−1}(E − J̄_i^# J̄_i)
//   J̄_i^# = M⁻¹ J̄_iᵀ K_i^#,  K_i = J̄_i M⁻¹ J̄_iᵀ,  Π_i = J̄_i J̄_i^# = K_i K_i^#
// with K_i^# the damped inverse of DampedGramInverse: exact (K_i⁻¹ on its
// range) where every singular value σ of J̄_i R⁻¹ (M = RᵀR) is ≥ ε, and damped
// by λ² = λ_max²(1 − σ²/ε²) below. Away from singularities this is exactly the
// truncated hierarchy (Hierarchy) at the same ε; close to one the inverse
// stays bounded (σ/(σ² + λ²) instead of 1/σ), but J̄_i^# J̄_i is no longer a
// projector: the null space P_i hands on keeps part of a damped direction, so
// the strict priority of the lower tasks' motion holds only approximately there.
//
// Exact time derivatives (at a fixed partition of each spectrum into exact,
// damped and absent directions):
//   d(M⁻¹) = −M⁻¹ Ṁ M⁻¹,  d(J̄_i) = J̇_i P_{i−1} + J_i Ṗ_{i−1},
//   K̇_i = (d(J̄_i) M⁻¹ + J̄_i d(M⁻¹)) J̄_iᵀ + J̄_i M⁻¹ d(J̄_i)ᵀ,
//   d(J̄_i^#) = (d(J̄_i) M⁻¹ + J̄_i d(M⁻¹))ᵀ K_i^# + M⁻¹ J̄_iᵀ d(K_i^#),
//   Ṗ_i = Ṗ_{i−1}(E − J̄_i^# J̄_i) − P_{i−1}(d(J̄_i^#) J̄_i + J̄_i^# d(J̄_i)).
// Written in joint coordinates with n×n products per task (O(n³ r) a step):
// a baseline, not the fast path. Tasks of up to 8 rows.

#include <vector>

#include <Eigen/Cholesky>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/math/damped_gram_inverse.hpp"

namespace hitrack {

/// The hierarchy with damped least-squares inversion (see the header comment).
class DampedHierarchy final : public TaskSpaceDecomposition {
 public:
  /// @param dof          n (≥ 1).
  /// @param layout       the task dimensions, each 1 … 8.
  /// @param band         ε (> 0): singular values of J̄_i R⁻¹ below it are damped.
  /// @param max_damping  λ_max (> 0), the damping at σ = 0.
  /// @param derivatives  false: J̄, J̄^#, Π only (d(J̄^#), Π̇ stay zero), for a
  ///                     law that does not use them (NullSpaceProjectionLaw);
  ///                     then the directions below round-off are dropped from
  ///                     K^# (DampedGramInverse's values_only), which keeps
  ///                     their round-off out of J̄^# (on Fig. 6 the null-space
  ///                     baseline's priority leakage fell from 1.7e-7 to the
  ///                     round-off of the other strict controllers).
  /// @throws std::invalid_argument for dof < 1, a task of more than 8 rows, or
  ///         ε, λ_max not finite and > 0.
  /// @setup
  DampedHierarchy(int dof, StackLayout layout, double band, double max_damping,
                  bool derivatives = true);

  /// Decomposes the stack. ranks are the directions each J̄_i^# acts on (the
  /// damped ones included); smallest_retained and largest_discarded are the
  /// singular values closest to ε from above (exact) and below (damped).
  /// @return false, with result() unspecified but finite, if the Cholesky
  ///         factorisation of M fails.
  /// @pre The sizes are n×n and m×n of the constructor.
  /// @realtime
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

  double band() const { return band_; }
  double max_damping() const { return max_damping_; }
  /// Directions damped (σ < ε) at the last compute(), over all tasks.
  int damped_directions() const { return damped_; }

 private:
  double band_, max_damping_;
  bool derivatives_;
  int damped_ = 0;
  std::vector<DampedGramInverse> inverse_;  // per task
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd W_, W_dot_, P_, P_dot_, N_, N_dot_, nn_;  // n×n
  Eigen::MatrixXd jbar_, jbar_dot_, jw_, jw_dot_;           // 8×n (first m_i rows used)
  Eigen::MatrixXd K_, K_dot_, G_, G_dot_;                   // 8×8
};

}  // namespace hitrack
