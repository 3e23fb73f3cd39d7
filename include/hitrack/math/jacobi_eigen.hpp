#pragma once
// Eigenvalues and eigenvectors of a real symmetric k×k matrix by cyclic Jacobi
// rotations (Golub & Van Loan, "Matrix Computations", 4th ed., Section 8.5),
// on storage sized once for the largest k: solving any k up to that capacity
// allocates nothing. Eigen's run-time-size solvers cannot be used so: their
// compute() resizes their work arrays to each k (and SelfAdjointEigenSolver's
// forming of the Householder product allocates a workspace), so a problem
// whose size changes from step to step, the d×d problem of a task on the
// hierarchy's factor path with d DoF left, would reach the heap.
//
// Each sweep visits every pair (p, q), p < q, and annihilates G_pq by the
// rotation that diagonalises the 2×2 block [G_pp G_pq; G_pq G_qq] (Eigen's
// JacobiRotation::makeJacobi), applied on both sides of G and on the right of
// V. A pair is skipped once |G_pq| ≤ 2ε·max(|G_pp|, |G_qq|) (ε the machine
// epsilon; a pairwise test, stricter than one against the largest diagonal
// entry, so small eigenvalues come out to their own precision), and the
// iteration ends after a sweep that rotates nothing; the off-diagonal mass falls quadratically once
// small, so a handful of sweeps suffice at the sizes here (k ≤ n).
// Eigenvalues come out descending with their eigenvectors in the same order.
//
// jacobi_eigenvalues<K>() is the eigenvalues-only form for a size fixed at
// compile time (the 2×2 and 3×3 K_i of the orientation and planar tasks, whose
// eigenvalues the hierarchy's truncation test needs every step): the same
// cyclic order and skip rule, the 2×2 symmetric Schur rotation of the same
// section written out on the symmetric entries, no rotations kept. Eigen's
// tridiagonal QL solver compiled for K = 3 takes about twice as many
// instructions.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace hitrack {

/// The skip rule of both solvers: the pair (p, q) is left alone once
/// |A_pq| ≤ jacobi_skip_threshold(A_pp, A_qq) = max(tiny, 2ε·max(|A_pp|, |A_qq|)).
/// @realtime
inline double jacobi_skip_threshold(double app, double aqq) {
  return std::max(std::numeric_limits<double>::min(), 2.0 * std::numeric_limits<double>::epsilon() *
                                                          std::max(std::abs(app), std::abs(aqq)));
}

class JacobiEigen {
 public:
  /// @param capacity  the largest k to be solved (≥ 1).
  /// @throws std::invalid_argument for capacity < 1.
  /// @setup
  explicit JacobiEigen(int capacity);
  int capacity() const { return static_cast<int>(lambda_.size()); }

  /// Decomposes G = V diag(λ) Vᵀ.
  /// @param G  k×k, symmetric (both triangles read), finite, 1 ≤ k ≤ capacity().
  /// @pre the sizes above (checked by HITRACK_ASSERT only).
  /// @return the sweeps it took (at most kMaxSweeps; more would mean no
  ///         convergence, which finite input does not reach in practice).
  /// @realtime
  int compute(const Eigen::Ref<const Eigen::MatrixXd>& G);

  /// λ of the last compute(), descending (k entries).
  Eigen::VectorBlock<const Eigen::VectorXd> eigenvalues() const { return lambda_.head(k_); }
  /// V of the last compute() (k×k, orthogonal), column a belonging to λ_a.
  Eigen::Block<const Eigen::MatrixXd> eigenvectors() const { return V_.topLeftCorner(k_, k_); }

  static constexpr int kMaxSweeps = 64;

 private:
  int k_ = 0;
  Eigen::MatrixXd A_, V_;  // capacity × capacity: the matrix rotated to diagonal, the rotations
  Eigen::VectorXd lambda_;
};

/// The eigenvalues of the symmetric K×K G (both triangles read, finite),
/// descending (see the header comment).
/// @realtime
template <int K>
Eigen::Matrix<double, K, 1> jacobi_eigenvalues(const Eigen::Matrix<double, K, K>& G) {
  static_assert(K >= 1, "a size fixed at compile time");
  Eigen::Matrix<double, K, K> A = G;
  bool rotated = K > 1;
  for (int sweep = 0; rotated && sweep < JacobiEigen::kMaxSweeps; ++sweep) {
    rotated = false;
    for (int p = 0; p < K - 1; ++p) {
      for (int q = p + 1; q < K; ++q) {
        const double apq = A(p, q);
        if (!(std::abs(apq) > jacobi_skip_threshold(A(p, p), A(q, q)))) continue;
        rotated = true;
        // t = tan θ of the rotation that annihilates A_pq, |θ| ≤ π/4; the skip
        // rule bounds |τ| by 1/(2ε), so τ² cannot overflow
        const double tau = (A(q, q) - A(p, p)) / (2.0 * apq);
        const double t = std::copysign(1.0, tau) / (std::abs(tau) + std::sqrt(1.0 + tau * tau));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = t * c;
        A(p, p) -= t * apq;
        A(q, q) += t * apq;
        A(p, q) = A(q, p) = 0.0;
        for (int k = 0; k < K; ++k) {
          if (k == p || k == q) continue;
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = A(p, k) = c * akp - s * akq;
          A(k, q) = A(q, k) = s * akp + c * akq;
        }
      }
    }
  }
  Eigen::Matrix<double, K, 1> lambda = A.diagonal();
  std::sort(lambda.data(), lambda.data() + K, [](double a, double b) { return a > b; });
  return lambda;
}

}  // namespace hitrack
