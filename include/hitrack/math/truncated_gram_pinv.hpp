#pragma once
// Truncated pseudo-inverse of a symmetric positive semi-definite k×k matrix K
// (a Gram matrix K = A Aᵀ), its projector Π = K K⁺ and their exact time
// derivatives at fixed rank.
//
// K = U Λ Uᵀ (eigenvalues descending, U orthogonal k×k). The eigenvalues
// λ_a > cut are retained (set 𝓡), the others (𝓓) count as zero:
//   K⁺ = U_𝓡 Λ_𝓡⁻¹ U_𝓡ᵀ,   Π = U_𝓡 U_𝓡ᵀ.
// With A's truncated inverse A⁺_ε = Aᵀ K⁺ (cut = ε²), this gives the truncated
// Moore–Penrose inverse of a wide or tall A from a k×k eigenproblem, k the
// number of rows of A — the hierarchy's way of keeping every per-task problem
// as small as the task (m_i × m_i), whatever the number of joints.
//
// Derivatives, with H = Uᵀ K̇ U (first-order perturbation of the eigenvectors,
// u̇_a = Σ_{b≠a} u_b H_ba / (λ_a − λ_b)):
//   d(K⁺) = U X Uᵀ,  X_ab = −H_ab / (λ_a λ_b)               a, b ∈ 𝓡
//                    X_aj = X_ja = H_aj / ((λ_a − λ_j) λ_a)   a ∈ 𝓡, j ∈ 𝓓
//   Π̇     = U Y Uᵀ,  Y_aj = Y_ja = H_aj / (λ_a − λ_j)         a ∈ 𝓡, j ∈ 𝓓
// Only differences between a retained and a discarded eigenvalue appear, never
// between two retained ones, so repeated retained eigenvalues (a joint task,
// K ∝ E) are harmless; the only ill-conditioning is at λ ≈ cut, where the
// truncated inverse itself jumps.
//
// The eigenproblem is solved by Eigen's SelfAdjointEigenSolver on a matrix of
// fixed capacity (k ≤ 8: no heap allocation at any size; the eigenvalues
// alone of k = 2, 3 by jacobi_eigenvalues) and by a Jacobi SVD of K for
// larger k. When a factor K = A Aᵀ with d < k columns is at hand
// (decompose_factor; d ≤ 8 by the same fixed-capacity solver, larger d by
// cyclic Jacobi rotations on storage sized for k, JacobiEigen), the d×d
// problem AᵀA = V Λ Vᵀ gives the same nonzero
// spectrum, u_a = A v_a / √λ_a; the derivatives then do without the null
// space of K: with N = E − Π (every discarded direction, the d − r discarded
// eigenvectors of AᵀA included) and w_j = A v_j = √λ_j u_j for those d − r,
//   Σ_{j∈𝓓} u_j u_jᵀ / (λ_a − λ_j) = N / λ_a + Σ_{j<d, j∈𝓓} w_j w_jᵀ / ((λ_a − λ_j) λ_a),
// since 1/(λ_a − λ_j) = 1/λ_a + λ_j/((λ_a − λ_j) λ_a) and λ_j = 0 on the null space.
// One-row problems are solved in closed form (k = 1: λ = K, d(K⁺) = −K̇/λ²,
// Π̇ = 0), and so is the eigenvalue of a factor with d = 1 (λ = ‖A‖²; its
// derivatives are the factor formulas above); with nothing discarded (rank k)
// the derivatives are those of the inverse, d(K⁻¹) = −K⁻¹ K̇ K⁻¹, Π̇ = 0 (the
// formulas above with 𝓓 empty).
// A non-finite K (or A) gives no retained eigenvalue (rank 0), on both paths.
// Construct once per size; decompose(), decompose_factor(), truncate() and
// the evaluations after them allocate nothing.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "hitrack/math/jacobi_eigen.hpp"

namespace hitrack {

/// K⁺, Π = K K⁺ and their derivatives for a k×k Gram matrix (see the header
/// comment). The accessors are real-time safe.
class TruncatedGramPinv {
 public:
  /// Largest k solved by the fixed-capacity eigensolver.
  static constexpr int kSmallCapacity = 8;

  /// @param dim  k (≥ 1), e.g. the rows m_i of a task.
  /// @throws std::invalid_argument for dim < 1.
  /// @setup
  explicit TruncatedGramPinv(int dim);
  /// k.
  int dim() const { return dim_; }

  /// Eigen-decomposes K. Retains nothing until truncate().
  /// @param K  k×k, symmetric positive semi-definite; only its lower triangle is
  ///           read for k ≤ 8. Not finite: NaN eigenvalues, rank 0.
  /// @realtime
  void decompose(const Eigen::Ref<const Eigen::MatrixXd>& K);
  /// The same from a factor A (K = A Aᵀ) by the d×d eigenproblem of AᵀA; the
  /// eigenvalues beyond d are exactly zero.
  /// @param A  k×d, 1 ≤ d ≤ k.
  /// @pre 1 ≤ d ≤ k and A has k rows (checked by HITRACK_ASSERT only).
  /// @realtime
  void decompose_factor(const Eigen::Ref<const Eigen::MatrixXd>& A);
  /// Eigenvalues only, for deciding the rank: those of decompose() up to
  /// round-off (for k = 2, 3 by Jacobi sweeps, jacobi_eigenvalues(); for other
  /// k by the same solver as decompose(), bit for bit). A caller that goes on
  /// to decompose() takes the rank from that.
  /// Afterwards only eigenvalues(), truncate() and rank() are valid; the
  /// eigenvectors, pinv(), projector() and derivatives() need decompose().
  /// @param K  k×k, symmetric.
  /// @realtime
  void decompose_eigenvalues(const Eigen::Ref<const Eigen::MatrixXd>& K);
  /// Retains the eigenvalues > cut.
  /// @param cut  the threshold on eigenvalues (ε² for singular values ε).
  /// @return the rank |𝓡|.
  /// @realtime
  int truncate(double cut);

  /// Eigenvalues of the last decompose(), descending.
  const Eigen::VectorXd& eigenvalues() const { return lambda_; }
  int rank() const { return rank_; }
  /// The retained eigenvectors U_𝓡 (dim×rank) after truncate().
  Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true> retained_eigenvectors()
      const {
    return U_.leftCols(rank_);
  }

  /// K⁺ (k×k, symmetric) after truncate().
  /// @param out  output, k×k.
  /// @realtime
  void pinv(Eigen::Ref<Eigen::MatrixXd> out);
  /// Π = K K⁺ (k×k, symmetric) after truncate().
  /// @param out  output, k×k.
  /// @realtime
  void projector(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// d(K⁺) and Π̇ for K̇ at the retained rank, after truncate().
  /// @param Kdot           K̇, k×k, symmetric.
  /// @param pinv_dot       output d(K⁺), k×k.
  /// @param projector_dot  output Π̇, k×k.
  /// @realtime
  void derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                   Eigen::Ref<Eigen::MatrixXd> pinv_dot, Eigen::Ref<Eigen::MatrixXd> projector_dot);

 private:
  using SmallMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSmallCapacity, kSmallCapacity>;
  /// Eigenvalues of the symmetric k×k G (2 ≤ k ≤ 8) descending into lambda_,
  /// their eigenvectors into the columns of V (not with Eigen::EigenvaluesOnly).
  template <typename Vectors>
  void small_eigen(const SmallMatrix& G, Vectors&& V, int options = Eigen::ComputeEigenvectors);
  void factor_derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                          Eigen::Ref<Eigen::MatrixXd> pinv_dot,
                          Eigen::Ref<Eigen::MatrixXd> projector_dot);

  int dim_, rank_ = 0;
  int factor_cols_ = 0;  // d after decompose_factor(), 0 after decompose()
  SmallMatrix small_input_;
  Eigen::SelfAdjointEigenSolver<SmallMatrix> small_;
  Eigen::MatrixXd large_input_;
  Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner> large_;
  JacobiEigen large_factor_;  // AᵀA for d > 8 (capacity k; 1 for k ≤ 8)
  Eigen::VectorXd lambda_;
  Eigen::MatrixXd U_, H_, X_, Y_, W_;  // dim×dim (U_: retained columns only after a factor)
  Eigen::MatrixXd AV_;                 // dim×dim: A v_a after decompose_factor()
  Eigen::VectorXd t_;                  // dim
};

}  // namespace hitrack
