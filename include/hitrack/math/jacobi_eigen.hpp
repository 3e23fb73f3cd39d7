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

#include <Eigen/Core>

namespace hitrack {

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

}  // namespace hitrack
