#include "hitrack/math/jacobi_eigen.hpp"

#include <Eigen/Jacobi>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hitrack/common/assert.hpp"

namespace hitrack {

JacobiEigen::JacobiEigen(int capacity) {
  if (capacity < 1) throw std::invalid_argument("JacobiEigen: the capacity must be >= 1");
  A_.setZero(capacity, capacity);
  V_.setZero(capacity, capacity);
  lambda_.setZero(capacity);
}

int JacobiEigen::compute(const Eigen::Ref<const Eigen::MatrixXd>& G) {
  const int k = static_cast<int>(G.rows());
  HITRACK_ASSERT(k >= 1 && k <= capacity() && G.cols() == k);
  k_ = k;
  auto A = A_.topLeftCorner(k, k);
  auto V = V_.topLeftCorner(k, k);
  A = G;
  V.setIdentity();
  int sweeps = 0;
  for (bool rotated = k > 1; rotated && sweeps < kMaxSweeps; ++sweeps) {
    rotated = false;
    for (int p = 0; p < k - 1; ++p) {
      for (int q = p + 1; q < k; ++q) {
        if (!(std::abs(A(p, q)) > jacobi_skip_threshold(A(p, p), A(q, q)))) continue;
        rotated = true;
        Eigen::JacobiRotation<double> J;
        J.makeJacobi(A, p, q);  // Jᵀ [A_pp A_pq; A_pq A_qq] J is diagonal
        A.applyOnTheLeft(p, q, J.adjoint());
        A.applyOnTheRight(p, q, J);
        A(p, q) = A(q, p) = 0.0;
        V.applyOnTheRight(p, q, J);
      }
    }
  }
  for (int a = 0; a < k; ++a) lambda_(a) = A(a, a);
  // descending, the eigenvectors along (selection sort: k is small, and the
  // column swaps are the whole cost)
  for (int a = 0; a < k - 1; ++a) {
    int largest = a;
    for (int b = a + 1; b < k; ++b)
      if (lambda_(b) > lambda_(largest)) largest = b;
    if (largest != a) {
      std::swap(lambda_(a), lambda_(largest));
      V.col(a).swap(V.col(largest));
    }
  }
  return sweeps;
}

}  // namespace hitrack
