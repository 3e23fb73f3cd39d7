#pragma once
// The recursive dynamically consistent hierarchy of Section IV-A, with the
// truncated weighted Moore–Penrose inverse A⁺ = A†_{E,M} of eq. (2):
//
//   P_0 = E,   J̄_i = J_i P_{i−1}   (5),   P_i = P_{i−1}(E − J̄_i⁺ J̄_i)   (6)
//   J̄_i⁺ = R⁻¹ (J̄_i R⁻¹)⁺_ε  with M = RᵀR (Cholesky), ε the SVD threshold.
//
// The discarded singular values count as zero: the J̄_i this class returns is
// the truncated Π_i J̄_i (Π_i = J̄_i J̄_i⁺), for which Propositions 2 and 5 hold
// exactly; P_i, J̄_i⁺ and Π_i do not depend on that choice.
//
// Singular directions of J̄_i simply give singular values ≤ ε, dropped by the
// truncation; P_i then keeps them for the tasks below (no reordering). Once P_i
// is zero (the tasks above use up all n DoF, Proposition 3) the remaining tasks
// have J̄ = J̄⁺ = 0 and are skipped without an SVD.
//
// Time derivatives are exact at the current instant (no differencing):
//   Ṁ = C + Cᵀ;  Ṙ R⁻¹ = Φ(R⁻ᵀ Ṁ R⁻¹), Φ = upper triangle with halved diagonal;
//   d(R⁻¹) = −R⁻¹ Ṙ R⁻¹;  B = J̄_i R⁻¹, Ḃ = d(J̄_i) R⁻¹ + J̄_i d(R⁻¹);
//   d(J̄_i⁺) = d(R⁻¹) B⁺_ε + R⁻¹ d(B⁺_ε)  (TruncatedPinv::derivative);
//   d(J̄_i) = J̇_i P_{i−1} + J_i Ṗ_{i−1},
//   Ṗ_i = Ṗ_{i−1}(E − J̄_i⁺J̄_i) − P_{i−1}(d(J̄_i⁺) J̄_i + J̄_i⁺ d(J̄_i)).

#include <vector>

#include <Eigen/Cholesky>

#include "hitrack/math/truncated_pinv.hpp"
#include "hitrack/stack_decomposition.hpp"

namespace hitrack {

class Hierarchy final : public TaskSpaceDecomposition {
 public:
  /// `threshold` is ε (≥ 0). Throws std::invalid_argument for dof < 1, an empty
  /// stack, a task of dimension < 1 or a negative threshold.
  Hierarchy(int dof, StackLayout layout, double threshold = 0.05);

  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

  double threshold() const { return threshold_; }
  /// P_i for i = 0 … r (P_0 = E), n×n, and its derivative.
  const Eigen::MatrixXd& projector(int i) const { return P_[i]; }
  const Eigen::MatrixXd& projector_dot(int i) const { return Pdot_[i]; }

 private:
  double threshold_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd Rinv_, Rinv_dot_, S_, X_;           // n×n
  std::vector<Eigen::MatrixXd> P_, Pdot_;             // r+1 of n×n
  std::vector<TruncatedPinv> pinv_;                   // one per task, m_i×n
  std::vector<Eigen::MatrixXd> B_, Bdot_, Bp_, Bpd_;  // per task: m_i×n, m_i×n, n×m_i, n×m_i
  Eigen::MatrixXd nn_;                                // n×n scratch
};

}  // namespace hitrack
