// The truncated Moore–Penrose inverse and its derivative at fixed rank.
#include <gtest/gtest.h>

#include "hitrack/math/truncated_pinv.hpp"
#include "test_support.hpp"

using hitrack::TruncatedPinv;
using hitrack::test::random_matrix;

namespace {

// A matrix function B(t) = U(t) diag(σ(t)) V(t)ᵀ with prescribed singular values,
// so that the retained set is known and stays fixed around t = 0.
struct SmoothMatrix {
  Eigen::MatrixXd A0, A1, A2;  // B(t) = A0 + t A1 + t² A2
  Eigen::MatrixXd at(double t) const { return A0 + t * A1 + t * t * A2; }
  Eigen::MatrixXd rate(double t) const { return A1 + 2.0 * t * A2; }
};

SmoothMatrix with_singular_values(std::mt19937& rng, int m, int n, const Eigen::VectorXd& s) {
  Eigen::JacobiSVD<Eigen::MatrixXd> a(random_matrix(rng, m, m), Eigen::ComputeFullU);
  Eigen::JacobiSVD<Eigen::MatrixXd> b(random_matrix(rng, n, n), Eigen::ComputeFullU);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < s.size(); ++i) S(i, i) = s(i);
  SmoothMatrix f;
  f.A0 = a.matrixU() * S * b.matrixU().transpose();
  f.A1 = 0.1 * random_matrix(rng, m, n);
  f.A2 = 0.1 * random_matrix(rng, m, n);
  return f;
}

}  // namespace

TEST(TruncatedPinv, EqualsMoorePenroseWhenNothingIsTruncated) {
  std::mt19937 rng(1);
  for (auto [m, n] : {std::pair{3, 7}, {7, 3}, {5, 5}, {1, 7}}) {
    const Eigen::MatrixXd B = random_matrix(rng, m, n);
    TruncatedPinv tp(m, n);
    Eigen::MatrixXd X(n, m);
    EXPECT_EQ(tp.compute(B, 0.0, X), std::min(m, n));
    // the four Penrose conditions (1a)–(1d) with identity weights
    EXPECT_LT((B * X * B - B).norm(), 1e-12);
    EXPECT_LT((X * B * X - X).norm(), 1e-12);
    EXPECT_LT(((B * X).transpose() - B * X).norm(), 1e-12);
    EXPECT_LT(((X * B).transpose() - X * B).norm(), 1e-12);
  }
}

TEST(TruncatedPinv, DropsSingularValuesAtOrBelowThreshold) {
  std::mt19937 rng(2);
  Eigen::VectorXd s(3);
  s << 2.0, 0.5, 0.01;
  const SmoothMatrix f = with_singular_values(rng, 3, 5, s);
  TruncatedPinv tp(3, 5);
  Eigen::MatrixXd X(5, 3);
  EXPECT_EQ(tp.compute(f.at(0), 0.05, X), 2);
  EXPECT_NEAR(tp.smallest_retained(), 0.5, 1e-12);
  EXPECT_NEAR(tp.largest_discarded(), 0.01, 1e-12);
  // X is the pseudoinverse of the rank-2 truncation: X B X = X still holds
  EXPECT_LT((X * f.at(0) * X - X).norm(), 1e-12);
  EXPECT_NEAR(X.norm(), std::sqrt(1.0 / 4.0 + 1.0 / 0.25), 1e-12);
}

// d(B⁺_ε) against a central difference at fixed retained rank, on the shapes
// and truncation patterns named in the design notes.
TEST(TruncatedPinv, DerivativeMatchesCentralDifference) {
  std::mt19937 rng(3);
  struct Case {
    int m, n;
    std::vector<double> s;
  };
  const std::vector<Case> cases = {
      {3, 7, {2.0, 1.0, 0.5}},
      {3, 7, {2.0, 1.0, 0.02}},
      {3, 7, {2.0, 0.0, 0.0}},
      {7, 3, {1.5, 0.7, 0.01}},
      {7, 3, {1.5, 0.7, 0.3}},
      {5, 5, {3, 2, 1, 0.03, 0.0}},
      {7, 7, {3, 2, 2, 2, 1, 0.04, 0.01}},
      {1, 7, {0.9}},
      {5, 5, {1, 1, 1, 1, 1}},
  };
  for (const Case& c : cases) {
    const Eigen::VectorXd s = Eigen::Map<const Eigen::VectorXd>(c.s.data(), c.s.size());
    const SmoothMatrix f = with_singular_values(rng, c.m, c.n, s);
    TruncatedPinv tp(c.m, c.n), probe(c.m, c.n);
    Eigen::MatrixXd X(c.n, c.m), dX(c.n, c.m), Xp(c.n, c.m), Xm(c.n, c.m);
    const int rank = tp.compute(f.at(0), 0.05, X);
    tp.derivative(f.rate(0), dX);
    const double h = 1e-6;
    ASSERT_EQ(probe.compute(f.at(h), 0.05, Xp), rank);
    ASSERT_EQ(probe.compute(f.at(-h), 0.05, Xm), rank);
    const Eigen::MatrixXd fd = (Xp - Xm) / (2 * h);
    EXPECT_LT((dX - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << c.m << "x" << c.n << " rank " << rank;
  }
}

TEST(TruncatedPinv, ZeroMatrixHasZeroInverseAndDerivative) {
  TruncatedPinv tp(2, 4);
  Eigen::MatrixXd X(4, 2), dX(4, 2);
  EXPECT_EQ(tp.compute(Eigen::MatrixXd::Zero(2, 4), 0.05, X), 0);
  tp.derivative(Eigen::MatrixXd::Ones(2, 4), dX);
  EXPECT_EQ(X.norm(), 0.0);
  EXPECT_EQ(dX.norm(), 0.0);
}

TEST(TruncatedPinv, RejectsEmptyShape) { EXPECT_THROW(TruncatedPinv(0, 3), std::invalid_argument); }

// The convention at the threshold itself (footnote 7; README: "singular values
// σ ≤ ε are treated as zero"): σ = ε is dropped, the next double above ε is
// kept. Diagonal inputs, so that the SVD returns the singular values exactly.
TEST(TruncatedPinv, ASingularValueEqualToEpsilonIsDropped) {
  const double eps = 0.5;
  for (const auto& [rows, cols] : std::vector<std::pair<int, int>>{{3, 4}, {4, 3}, {3, 3}}) {
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(rows, cols);
    B(0, 0) = 2.0;
    B(1, 1) = -eps;  // σ = |−ε| = ε
    B(2, 2) = 0.25;
    TruncatedPinv p(rows, cols);
    Eigen::MatrixXd pinv(cols, rows);
    EXPECT_EQ(p.compute(B, eps, pinv), 1) << rows << "x" << cols;
    EXPECT_EQ(p.largest_discarded(), eps);
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(cols, rows);
    expected(0, 0) = 0.5;
    EXPECT_LT((pinv - expected).cwiseAbs().maxCoeff(), 1e-15);
    // just below the threshold σ is retained, with its inverse
    EXPECT_EQ(p.compute(B, std::nextafter(eps, 0.0), pinv), 2);
    EXPECT_NEAR(pinv(1, 1), -1.0 / eps, 1e-14);
    // and the derivative at the dropped-σ rank has no 1/σ_ε term: at rank 1
    // with Ḃ = e₂e₂ᵀ (only σ₂ moves) d(B⁺_ε) = 0
    p.compute(B, eps, pinv);
    Eigen::MatrixXd Bdot = Eigen::MatrixXd::Zero(rows, cols), dpinv(cols, rows);
    Bdot(1, 1) = 1.0;
    p.derivative(Bdot, dpinv);
    EXPECT_LT(dpinv.cwiseAbs().maxCoeff(), 1e-15);
  }
}
