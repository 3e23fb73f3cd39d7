// The cyclic Jacobi eigensolver against Eigen's SelfAdjointEigenSolver: the
// same spectrum, GV = VΛ to round-off, V orthogonal, eigenvalues descending;
// on random symmetric, rank-deficient PSD, repeated-eigenvalue, diagonal and
// zero matrices, and for every size up to the capacity on one object.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "hitrack/math/jacobi_eigen.hpp"
#include "test_support.hpp"

using hitrack::JacobiEigen;
using hitrack::test::max_abs;
using hitrack::test::random_matrix;

namespace {

void expect_decomposes(const JacobiEigen& e, const Eigen::MatrixXd& G, const std::string& what) {
  const int k = static_cast<int>(G.rows());
  const Eigen::MatrixXd V = e.eigenvectors();
  const Eigen::VectorXd lambda = e.eigenvalues();
  ASSERT_EQ(V.rows(), k);
  ASSERT_EQ(lambda.size(), k);
  const double scale = std::max(1.0, max_abs(G));
  EXPECT_LT(max_abs(G * V - V * lambda.asDiagonal()), 1e-13 * k * scale) << what;
  EXPECT_LT(max_abs(V.transpose() * V - Eigen::MatrixXd::Identity(k, k)), 1e-13 * k) << what;
  for (int a = 1; a < k; ++a) EXPECT_GE(lambda(a - 1), lambda(a)) << what;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ref(G, Eigen::EigenvaluesOnly);
  for (int a = 0; a < k; ++a)
    EXPECT_NEAR(lambda(a), ref.eigenvalues()(k - 1 - a), 1e-13 * k * scale) << what;
}

}  // namespace

TEST(JacobiEigen, AgreesWithEigensSolverOnEveryKindOfSymmetricMatrix) {
  std::mt19937 rng(5);
  const int capacity = 30;
  JacobiEigen e(capacity);
  for (int k = 1; k <= capacity; ++k) {
    const Eigen::MatrixXd R = random_matrix(rng, k, k);
    const Eigen::MatrixXd symmetric = R + R.transpose();
    e.compute(symmetric);
    expect_decomposes(e, symmetric, "symmetric k = " + std::to_string(k));
    // a Gram matrix AᵀA of rank k/2: the factor path's problem with discarded
    // (zero) eigenvalues
    const Eigen::MatrixXd A = random_matrix(rng, std::max(1, k / 2), k);
    const Eigen::MatrixXd gram = A.transpose() * A;
    e.compute(gram);
    expect_decomposes(e, gram, "rank-deficient k = " + std::to_string(k));
  }
  // repeated eigenvalues (a joint task's K ∝ E under a rotation), a diagonal
  // and the zero matrix: exact where no rotation is needed
  Eigen::MatrixXd Q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(random_matrix(rng, 12, 12)).householderQ();
  Eigen::VectorXd d(12);
  d << 3, 3, 3, 2, 2, 1, 1, 1, 1, 0, 0, 0;
  const Eigen::MatrixXd repeated = Q * d.asDiagonal() * Q.transpose();
  e.compute(repeated);
  expect_decomposes(e, repeated, "repeated");
  const Eigen::MatrixXd diagonal = Eigen::Vector4d(0.5, 4.0, 0.25, 1.0).asDiagonal();
  EXPECT_EQ(e.compute(diagonal), 1) << "one sweep that rotates nothing";
  EXPECT_EQ(e.eigenvalues(), Eigen::Vector4d(4.0, 1.0, 0.5, 0.25));
  e.compute(Eigen::MatrixXd::Zero(5, 5));
  EXPECT_EQ(max_abs(e.eigenvalues()), 0.0);
  EXPECT_EQ(max_abs(e.eigenvectors() - Eigen::MatrixXd::Identity(5, 5)), 0.0);
  EXPECT_THROW(JacobiEigen(0), std::invalid_argument);
}

// A symmetric matrix converges in few sweeps (quadratic convergence): far
// below the cap that would mean no convergence.
TEST(JacobiEigen, ConvergesInAFewSweeps) {
  std::mt19937 rng(9);
  JacobiEigen e(42);
  for (int k : {8, 20, 42}) {
    const Eigen::MatrixXd R = random_matrix(rng, k, k);
    EXPECT_LE(e.compute(R * R.transpose()), 12) << k;
  }
}

// The fixed-size eigenvalues (the hierarchy's full-rank test of 2- and 3-row
// tasks) against Eigen's solver: random symmetric and PSD matrices of rank
// 0 … k − 1 (whose zero eigenvalues must come out at round-off), graded ones
// (a task near a singularity, λ_min/λ_max = 10⁻¹²: every eigenvalue to a few
// units of round-off of ‖G‖, which is all its entries determine), a repeated
// eigenvalue and the zero matrix (exact).
template <int K>
void expect_fixed_eigenvalues_agree(std::mt19937& rng) {
  using Fixed = Eigen::Matrix<double, K, K>;
  auto check = [](const Fixed& G, double tolerance, const std::string& what) {
    const Eigen::Matrix<double, K, 1> lambda = hitrack::jacobi_eigenvalues<K>(G);
    const Eigen::SelfAdjointEigenSolver<Fixed> ref(G, Eigen::EigenvaluesOnly);
    for (int a = 0; a < K; ++a) {
      EXPECT_NEAR(lambda(a), ref.eigenvalues()(K - 1 - a), tolerance) << what << " λ_" << a;
      if (a > 0) {
        EXPECT_GE(lambda(a - 1), lambda(a)) << what;
      }
    }
    return lambda;
  };
  for (int trial = 0; trial < 200; ++trial) {
    const Fixed R = random_matrix(rng, K, K);
    const Fixed symmetric = R + R.transpose();
    check(symmetric, 1e-13 * std::max(1.0, max_abs(symmetric)), "symmetric");
    for (int rank = 0; rank < K; ++rank) {
      const Eigen::MatrixXd A = random_matrix(rng, K, rank);
      const Fixed gram = A * A.transpose();
      const Eigen::Matrix<double, K, 1> lambda =
          check(gram, 1e-13 * std::max(1.0, max_abs(gram)), "rank " + std::to_string(rank));
      for (int a = rank; a < K; ++a) EXPECT_LT(std::abs(lambda(a)), 1e-14 * (1.0 + lambda(0)));
    }
    // graded: Q diag(1, 10⁻⁶, 10⁻¹²) Qᵀ
    const Fixed Q = Eigen::HouseholderQR<Fixed>(Fixed(random_matrix(rng, K, K))).householderQ();
    Eigen::Matrix<double, K, 1> d;
    for (int a = 0; a < K; ++a) d(a) = std::pow(1e-6, a);
    const Fixed graded = Q * d.asDiagonal() * Q.transpose();
    const Eigen::Matrix<double, K, 1> lambda = hitrack::jacobi_eigenvalues<K>(graded);
    for (int a = 0; a < K; ++a) EXPECT_NEAR(lambda(a), d(a), 1e-15 * K) << "graded λ_" << a;
  }
  Fixed repeated = 2.0 * Fixed::Identity();
  EXPECT_EQ(hitrack::jacobi_eigenvalues<K>(repeated), (Eigen::Matrix<double, K, 1>::Constant(2.0)));
  EXPECT_EQ(hitrack::jacobi_eigenvalues<K>(Fixed::Zero()), (Eigen::Matrix<double, K, 1>::Zero()));
}

TEST(JacobiEigen, FixedSizeEigenvaluesAgreeWithEigensSolver) {
  std::mt19937 rng(21);
  expect_fixed_eigenvalues_agree<2>(rng);
  expect_fixed_eigenvalues_agree<3>(rng);
}
