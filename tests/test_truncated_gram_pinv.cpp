// The truncated pseudo-inverse of a Gram matrix K = A Aᵀ, its projector and
// their derivatives: against the SVD-based TruncatedPinv of A and against
// central differences, on both eigensolver paths (k ≤ 8 and k > 8).
#include <gtest/gtest.h>

#include "hitrack/math/truncated_gram_pinv.hpp"
#include "hitrack/math/truncated_pinv.hpp"
#include "test_support.hpp"

using hitrack::TruncatedGramPinv;
using hitrack::TruncatedPinv;
using hitrack::test::max_abs;
using hitrack::test::random_matrix;

namespace {

// A(t) = A0 + t A1 with prescribed singular values of A0 (some below ε).
struct Path {
  Eigen::MatrixXd A0, A1;
  Eigen::MatrixXd at(double t) const { return A0 + t * A1; }
};

Path with_singular_values(std::mt19937& rng, int m, int n, const Eigen::VectorXd& s) {
  Eigen::JacobiSVD<Eigen::MatrixXd> a(random_matrix(rng, m, m), Eigen::ComputeFullU);
  Eigen::JacobiSVD<Eigen::MatrixXd> b(random_matrix(rng, n, n), Eigen::ComputeFullU);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < s.size(); ++i) S(i, i) = s(i);
  return {a.matrixU() * S * b.matrixU().transpose(), 0.1 * random_matrix(rng, m, n)};
}

Eigen::VectorXd spectrum(std::mt19937& rng, int count) {
  // well inside the retained (> 0.3) or discarded (< 0.03) side of ε = 0.05
  Eigen::VectorXd s(count);
  std::uniform_real_distribution<double> big(0.3, 3.0), small(0.0, 0.03);
  for (int i = 0; i < count; ++i) s(i) = (i % 3 == 2) ? small(rng) : big(rng);
  return s;
}

}  // namespace

TEST(TruncatedGramPinv, GivesTheTruncatedInverseOfTheFactor) {
  std::mt19937 rng(5);
  const double eps = 0.05;
  for (auto [m, n] :
       {std::pair{1, 7}, {2, 7}, {3, 7}, {3, 3}, {6, 7}, {7, 7}, {7, 4}, {10, 12}, {12, 9}}) {
    const Path p = with_singular_values(rng, m, n, spectrum(rng, std::min(m, n)));
    const Eigen::MatrixXd A = p.A0;
    TruncatedPinv svd(m, n);
    Eigen::MatrixXd expected(n, m);
    const int rank = svd.compute(A, eps, expected);
    TruncatedGramPinv g(m);
    g.decompose(A * A.transpose());
    EXPECT_EQ(g.truncate(eps * eps), rank) << m << "x" << n;
    Eigen::MatrixXd Kp(m, m), Pi(m, m);
    g.pinv(Kp);
    g.projector(Pi);
    EXPECT_LT(max_abs(A.transpose() * Kp - expected), 1e-10) << m << "x" << n;
    EXPECT_LT(max_abs(Pi - A * expected), 1e-10) << m << "x" << n;
    EXPECT_LT(max_abs(Pi * Pi - Pi), 1e-12);
    // eigenvalues descending and equal to the squared singular values
    for (int a = 0; a < std::min(m, n); ++a)
      EXPECT_NEAR(g.eigenvalues()(a), svd.singular_values()(a) * svd.singular_values()(a), 1e-12);
  }
}

TEST(TruncatedGramPinv, DerivativesMatchCentralDifferences) {
  std::mt19937 rng(6);
  const double eps = 0.05, h = 1e-6;
  for (auto [m, n] : {std::pair{1, 7}, {2, 5}, {3, 7}, {5, 7}, {7, 7}, {7, 3}, {10, 12}}) {
    const Path p = with_singular_values(rng, m, n, spectrum(rng, std::min(m, n)));
    auto K = [&](double t) -> Eigen::MatrixXd { return p.at(t) * p.at(t).transpose(); };
    const Eigen::MatrixXd Kdot = p.A1 * p.A0.transpose() + p.A0 * p.A1.transpose();
    TruncatedGramPinv c(m), plus(m), minus(m);
    c.decompose(K(0));
    plus.decompose(K(h));
    minus.decompose(K(-h));
    const int rank = c.truncate(eps * eps);
    ASSERT_EQ(plus.truncate(eps * eps), rank);
    ASSERT_EQ(minus.truncate(eps * eps), rank);
    Eigen::MatrixXd Kpd(m, m), Pid(m, m), a(m, m), b(m, m);
    c.derivatives(Kdot, Kpd, Pid);
    plus.pinv(a);
    minus.pinv(b);
    EXPECT_LT(max_abs(Kpd - (a - b) / (2 * h)), 1e-5 * std::max(1.0, max_abs(Kpd)))
        << m << "x" << n;
    plus.projector(a);
    minus.projector(b);
    EXPECT_LT(max_abs(Pid - (a - b) / (2 * h)), 1e-5 * std::max(1.0, max_abs(Pid)))
        << m << "x" << n;
  }
}

// decompose_factor (d×d problem) against decompose (k×k): same spectrum,
// inverse, projector and derivatives, with discarded nonzero values present;
// d ≤ 8 (fixed-capacity solver) and d > 8 (Jacobi rotations).
TEST(TruncatedGramPinv, FactorPathEqualsTheFullProblem) {
  std::mt19937 rng(7);
  const double cut = 0.0025;
  int with_discarded = 0;
  for (auto [k, d] : {std::pair{7, 1},
                      {7, 2},
                      {7, 3},
                      {12, 5},
                      {3, 2},
                      {9, 8},
                      {6, 4},
                      {20, 12},
                      {14, 13},
                      {30, 9}}) {
    const Path p = with_singular_values(rng, k, d, spectrum(rng, d));
    const Eigen::MatrixXd A = p.A0, K = A * A.transpose();
    const Eigen::MatrixXd Kdot = p.A1 * A.transpose() + A * p.A1.transpose();
    TruncatedGramPinv full(k), factor(k);
    full.decompose(K);
    factor.decompose_factor(A);
    const int rank = full.truncate(cut);
    ASSERT_EQ(factor.truncate(cut), rank);
    with_discarded += rank < d;
    for (int a = 0; a < d; ++a) EXPECT_NEAR(factor.eigenvalues()(a), full.eigenvalues()(a), 1e-12);
    Eigen::MatrixXd a1(k, k), a2(k, k), b1(k, k), b2(k, k);
    full.pinv(a1);
    factor.pinv(a2);
    EXPECT_LT(max_abs(a1 - a2), 1e-10) << k << "x" << d;
    full.projector(a1);
    factor.projector(a2);
    EXPECT_LT(max_abs(a1 - a2), 1e-10) << k << "x" << d;
    full.derivatives(Kdot, a1, b1);
    factor.derivatives(Kdot, a2, b2);
    EXPECT_LT(max_abs(a1 - a2), 1e-9 * std::max(1.0, max_abs(a1))) << "d(K⁺) " << k << "x" << d;
    EXPECT_LT(max_abs(b1 - b2), 1e-9 * std::max(1.0, max_abs(b1))) << "Π̇ " << k << "x" << d;
  }
  EXPECT_GE(with_discarded, 3);
}

TEST(TruncatedGramPinv, RepeatedRetainedEigenvaluesAndRankZero) {
  // K = E (a joint task): the derivative has no retained–retained difference
  TruncatedGramPinv g(4);
  g.decompose(Eigen::MatrixXd::Identity(4, 4));
  EXPECT_EQ(g.truncate(0.0025), 4);
  Eigen::MatrixXd Kdot = Eigen::MatrixXd::Zero(4, 4), Kpd(4, 4), Pid(4, 4);
  Kdot(0, 1) = Kdot(1, 0) = 0.5;
  Kdot(2, 2) = 1.0;
  g.derivatives(Kdot, Kpd, Pid);
  EXPECT_LT(max_abs(Kpd + Kdot), 1e-14);  // d(K⁻¹) = −K⁻¹ K̇ K⁻¹ at K = E
  EXPECT_LT(max_abs(Pid), 1e-14);         // Π = E stays E

  TruncatedGramPinv z(3);
  z.decompose(1e-4 * Eigen::MatrixXd::Identity(3, 3));
  EXPECT_EQ(z.truncate(0.0025), 0);
  Eigen::MatrixXd Kp = Eigen::MatrixXd::Ones(3, 3), Pi = Eigen::MatrixXd::Ones(3, 3);
  z.pinv(Kp);
  z.projector(Pi);
  EXPECT_EQ(max_abs(Kp), 0.0);
  EXPECT_EQ(max_abs(Pi), 0.0);
  EXPECT_THROW(TruncatedGramPinv(0), std::invalid_argument);
}

// A non-finite matrix retains nothing on every path, and nothing of the
// previous decomposition survives (the k > 8 solver would otherwise keep it).
TEST(TruncatedGramPinv, NonFiniteInputRetainsNothing) {
  for (int k : {3, 10}) {
    TruncatedGramPinv g(k);
    g.decompose(Eigen::MatrixXd::Identity(k, k));
    ASSERT_EQ(g.truncate(0.0025), k);
    Eigen::MatrixXd K = Eigen::MatrixXd::Identity(k, k);
    K(1, 1) = std::numeric_limits<double>::quiet_NaN();
    g.decompose(K);
    EXPECT_EQ(g.truncate(0.0025), 0) << k;
    Eigen::MatrixXd A = Eigen::MatrixXd::Ones(k, 2);
    A(0, 1) = std::numeric_limits<double>::infinity();
    g.decompose_factor(A);
    EXPECT_EQ(g.truncate(0.0025), 0) << k;
  }
}

// The convention at the cut itself: an eigenvalue λ = cut (σ = ε of A for
// cut = ε²) is dropped, on every path: k = 1, the fixed-capacity eigensolver
// (k = 2, 3, ≤ 8), the Jacobi SVD (k > 8) and the factor path (d = 1, d > 1
// and d > 8). Diagonal inputs, whose eigenvalues the solvers return exactly.
TEST(TruncatedGramPinv, AnEigenvalueEqualToTheCutIsDropped) {
  const double cut = 0.25;
  for (int k : {1, 2, 3, 5, 9, 12}) {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(k, k);
    K(0, 0) = cut;
    for (int a = 1; a < k; ++a) K(a, a) = a == 1 ? 4.0 : 0.0625;  // one clear value above
    TruncatedGramPinv g(k);
    g.decompose(K);
    EXPECT_EQ(g.truncate(cut), k == 1 ? 0 : 1) << "k = " << k;
    g.decompose(K);
    EXPECT_EQ(g.truncate(std::nextafter(cut, 0.0)), k == 1 ? 1 : 2) << "k = " << k;
  }
  // the factor path: A (k×d) with AᵀA = diag(λ), d ≤ 8 and d > 8
  for (int d : {1, 2, 3, 10}) {
    const int k = d > 3 ? 12 : 4;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(k, d);
    A(0, 0) = 0.5;  // λ = 0.25 = cut
    if (d > 1) A(1, 1) = 2.0;
    if (d > 2) A(2, 2) = 0.125;
    TruncatedGramPinv g(k);
    g.decompose_factor(A);
    EXPECT_EQ(g.truncate(cut), d == 1 ? 0 : 1) << "d = " << d;
    g.decompose_factor(A);
    EXPECT_EQ(g.truncate(std::nextafter(cut, 0.0)), d == 1 ? 1 : 2) << "d = " << d;
  }
}
