#include "hitrack/math/truncated_gram_pinv.hpp"

#include <stdexcept>

namespace hitrack {

TruncatedGramPinv::TruncatedGramPinv(int dim)
    : dim_(dim),
      lambda_(Eigen::VectorXd::Zero(dim > 0 ? dim : 1)),
      U_(Eigen::MatrixXd::Identity(dim > 0 ? dim : 1, dim > 0 ? dim : 1)) {
  if (dim < 1) throw std::invalid_argument("TruncatedGramPinv: the dimension must be >= 1");
  if (dim <= kSmallCapacity) {
    small_input_.setZero(dim, dim);
    small_ = Eigen::SelfAdjointEigenSolver<SmallMatrix>(dim);
  } else {
    large_input_.setZero(dim, dim);
    large_ = Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner>(dim, dim,
                                                                           Eigen::ComputeFullU);
  }
  for (Eigen::MatrixXd* A : {&H_, &X_, &Y_, &W_}) A->setZero(dim, dim);
}

void TruncatedGramPinv::decompose(const Eigen::Ref<const Eigen::MatrixXd>& K) {
  rank_ = 0;
  if (dim_ <= kSmallCapacity) {
    small_input_ = K;
    small_.compute(small_input_);
    // ascending → descending
    for (int a = 0; a < dim_; ++a) {
      lambda_(a) = small_.eigenvalues()(dim_ - 1 - a);
      U_.col(a) = small_.eigenvectors().col(dim_ - 1 - a);
    }
  } else {
    // For a symmetric positive semi-definite K the SVD is the eigendecomposition
    // (round-off negative eigenvalues come out as tiny positive singular values,
    // below any cut). A square input needs no QR preconditioner.
    large_input_ = K;
    large_.compute(large_input_);
    lambda_ = large_.singularValues();
    U_ = large_.matrixU();
  }
}

int TruncatedGramPinv::truncate(double cut) {
  rank_ = 0;
  while (rank_ < dim_ && lambda_(rank_) > cut) ++rank_;
  return rank_;
}

void TruncatedGramPinv::pinv(Eigen::Ref<Eigen::MatrixXd> out) {
  if (rank_ == 0) {
    out.setZero();
    return;
  }
  const auto UR = U_.leftCols(rank_);
  auto scaled = W_.topRows(rank_);  // Λ_𝓡⁻¹ U_𝓡ᵀ
  scaled = lambda_.head(rank_).cwiseInverse().asDiagonal() * UR.transpose();
  out.noalias() = UR * scaled;
}

void TruncatedGramPinv::projector(Eigen::Ref<Eigen::MatrixXd> out) const {
  if (rank_ == 0) {
    out.setZero();
    return;
  }
  const auto UR = U_.leftCols(rank_);
  out.noalias() = UR * UR.transpose();
}

void TruncatedGramPinv::derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                                    Eigen::Ref<Eigen::MatrixXd> pinv_dot,
                                    Eigen::Ref<Eigen::MatrixXd> projector_dot) {
  if (rank_ == 0) {
    pinv_dot.setZero();
    projector_dot.setZero();
    return;
  }
  W_.noalias() = Kdot * U_;
  H_.noalias() = U_.transpose() * W_;
  X_.setZero();
  Y_.setZero();
  for (int a = 0; a < rank_; ++a) {
    const double la = lambda_(a);
    for (int b = 0; b < rank_; ++b) X_(a, b) = -H_(a, b) / (la * lambda_(b));
    for (int j = rank_; j < dim_; ++j) {
      const double h = 0.5 * (H_(a, j) + H_(j, a)) / (la - lambda_(j));
      X_(a, j) = X_(j, a) = h / la;
      Y_(a, j) = Y_(j, a) = h;
    }
  }
  W_.noalias() = X_ * U_.transpose();
  pinv_dot.noalias() = U_ * W_;
  W_.noalias() = Y_ * U_.transpose();
  projector_dot.noalias() = U_ * W_;
}

}  // namespace hitrack
