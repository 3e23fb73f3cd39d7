#include "hitrack/math/truncated_pinv.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace hitrack {

TruncatedPinv::TruncatedPinv(int rows, int cols)
    : rows_(rows),
      cols_(cols),
      svd_(rows, cols, Eigen::ComputeFullU | Eigen::ComputeFullV),
      input_(Eigen::MatrixXd::Zero(rows, cols)),
      sigma_(Eigen::VectorXd::Zero(std::min(rows, cols))),
      G_(Eigen::MatrixXd::Zero(rows, cols)),
      W_(Eigen::MatrixXd::Zero(cols, rows)) {
  if (rows < 1 || cols < 1)
    throw std::invalid_argument("TruncatedPinv: the matrix must have at least one row and column");
}

int TruncatedPinv::compute(const Eigen::Ref<const Eigen::MatrixXd>& B, double epsilon,
                           Eigen::Ref<Eigen::MatrixXd> pinv, double scale) {
  // JacobiSVD::compute takes a plain matrix: passing the Ref directly would
  // build a temporary copy on the heap, so copy into the preallocated input.
  input_ = B;
  svd_.compute(input_);
  sigma_ = svd_.singularValues();
  // The threshold never goes below the numerical rank tolerance, so that ε = 0
  // ("no truncation") still ignores round-off singular values.
  const double largest = std::max(scale, sigma_.size() ? sigma_(0) : 0.0);
  const double numerical =
      std::max(rows_, cols_) * std::numeric_limits<double>::epsilon() * largest;
  const double cut = std::max(epsilon, numerical);
  rank_ = 0;
  while (rank_ < sigma_.size() && sigma_(rank_) > cut) ++rank_;

  // B⁺_ε = V_𝓡 Σ_𝓡⁻¹ U_𝓡ᵀ, through the scratch W = Σ_𝓡⁻¹ U_𝓡ᵀ (rank×rows).
  if (rank_ == 0) {
    pinv.setZero();
    return 0;
  }
  auto W = W_.topRows(rank_);
  W = sigma_.head(rank_).cwiseInverse().asDiagonal() * svd_.matrixU().leftCols(rank_).transpose();
  pinv.noalias() = svd_.matrixV().leftCols(rank_) * W;
  return rank_;
}

void TruncatedPinv::derivative(const Eigen::Ref<const Eigen::MatrixXd>& Bdot,
                               Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::MatrixXd& U = svd_.matrixU();
  const Eigen::MatrixXd& V = svd_.matrixV();
  if (rank_ == 0) {
    out.setZero();
    return;
  }
  // G = Uᵀ Ḃ V (rows×cols); through W_ to avoid a temporary.
  W_.noalias() = V.transpose() * Bdot.transpose();  // (Ḃ V)ᵀ, cols×rows
  G_.noalias() = U.transpose() * W_.transpose();
  const int r = rank_;
  const int k = static_cast<int>(sigma_.size());
  auto sig = [&](int j) { return j < k ? sigma_(j) : 0.0; };
  auto g = [&](int a, int b) { return (a < rows_ && b < cols_) ? G_(a, b) : 0.0; };

  // d(B⁺_ε) = V X Uᵀ with X (cols×rows) holding the coefficient of v_a u_bᵀ.
  W_.setZero();
  for (int a = 0; a < r; ++a)
    for (int b = 0; b < r; ++b) W_(a, b) = -G_(a, b) / (sigma_(a) * sigma_(b));
  for (int i = 0; i < r; ++i) {
    const double si = sigma_(i);
    for (int j = r; j < rows_; ++j) {  // v_i u_jᵀ
      const double sj = sig(j);
      W_(i, j) += (si * g(j, i) + sj * g(i, j)) / ((si * si - sj * sj) * si);
    }
    for (int j = r; j < cols_; ++j) {  // v_j u_iᵀ
      const double sj = sig(j);
      W_(j, i) += (sj * g(j, i) + si * g(i, j)) / ((si * si - sj * sj) * si);
    }
  }
  // out = V (X Uᵀ), with `out` holding the intermediate X Uᵀ (cols×rows).
  out.noalias() = W_ * U.transpose();
  W_.noalias() = V * out;
  out = W_;
}

double TruncatedPinv::smallest_retained() const {
  return rank_ > 0 ? sigma_(rank_ - 1) : std::numeric_limits<double>::infinity();
}

double TruncatedPinv::largest_discarded() const {
  return rank_ < sigma_.size() ? sigma_(rank_) : 0.0;
}

}  // namespace hitrack
