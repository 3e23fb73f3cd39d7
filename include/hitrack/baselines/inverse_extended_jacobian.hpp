#pragma once
// The task-space decomposition of the controller of [13] (Dietrich and Ott,
// "Hierarchical impedance-based tracking control of kinematically redundant
// robots", IEEE T-RO 36(1), 2020), as the paper describes it in Section IV-B:
// the extended Jacobian J̄ is square (m = n) and inverted, T = J J̄⁻¹, with no
// thresholding. It is the baseline the paper's Fig. 4 (b) compares against.
//
// J̄ is built by the same recursion (5)–(6) without truncation (ε = 0), which is
// exact wherever J̄ is invertible; then J̄⁺ := J̄⁻¹ (LU), Π = E, and
// d(J̄⁻¹) = −J̄⁻¹ d(J̄) J̄⁻¹. At a singular configuration the inverse does not
// exist: compute() returns false once the reciprocal condition number of J̄
// falls below `singular_tolerance`.

#include <Eigen/LU>

#include "hitrack/control/hierarchy.hpp"

namespace hitrack {

/// The decomposition of [13]: J̄⁺ := J̄⁻¹, Π = E (see the header comment).
class InverseExtendedJacobian final : public TaskSpaceDecomposition {
 public:
  /// @param dof                 n (≥ 1).
  /// @param layout              the stack's task dimensions; m = Σ m_i must be n.
  /// @param singular_tolerance  reciprocal condition number (1-norm) of J̄ below
  ///                            which compute() reports it singular, ≥ 0.
  /// @throws std::invalid_argument unless the total task dimension equals dof,
  ///         for dof < 1 or a negative (or NaN) tolerance.
  /// @setup
  InverseExtendedJacobian(int dof, StackLayout layout, double singular_tolerance = 1e-6);

  /// Decomposes the stack with J̄ inverted.
  /// @param M     joint-space inertia, n×n, symmetric positive definite.
  /// @param Mdot  Ṁ = C + Cᵀ, n×n.
  /// @param J     stacked task Jacobians, n×n (m = n).
  /// @param Jdot  their time derivatives, n×n.
  /// @return false (J̄⁺ zero) where the reciprocal condition number of J̄ is
  ///         below the tolerance, or the Cholesky factorisation of M fails.
  /// @pre The sizes are n×n.
  /// @realtime
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

  /// Reciprocal condition number of J̄ in the 1-norm at the last compute().
  /// @realtime
  double rcond() const { return rcond_; }
  /// The tolerance given to the constructor.
  double singular_tolerance() const { return singular_tolerance_; }

 private:
  Hierarchy exact_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  double singular_tolerance_;
  double rcond_ = 0.0;
  Eigen::MatrixXd nn_;
  Eigen::MatrixXd jbar_dot_;  // d(J̄), for d(J̄⁻¹)
};

}  // namespace hitrack
