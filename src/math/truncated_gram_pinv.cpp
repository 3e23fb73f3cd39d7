#include "hitrack/math/truncated_gram_pinv.hpp"

#include "hitrack/common/assert.hpp"
#include "hitrack/math/small_products.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hitrack {

namespace {

// The eigenproblem of a symmetric k×k matrix (lower triangle read) compiled for
// that k: k = 2, 3 (the orientation and planar tasks) without the overhead of
// run-time sizes. Eigenvalues descending; the eigenvectors into V's columns
// unless `options` is EigenvaluesOnly. The eigenvalues alone (the full-rank
// test of every step) by cyclic Jacobi sweeps (jacobi_eigenvalues), which take
// about half the instructions of Eigen's tridiagonal QL solver at these
// sizes; with the eigenvectors (only where a direction is discarded), by that
// solver.
template <int k, typename Matrix, typename Vectors>
void fixed_size_eigen(const Matrix& G, Eigen::VectorXd& lambda, Vectors& V, int options) {
  using Fixed = Eigen::Matrix<double, k, k>;
  if (options == Eigen::EigenvaluesOnly) {
    const Fixed symmetric =
        G.template topLeftCorner<k, k>().template selfadjointView<Eigen::Lower>();
    lambda.template head<k>() = jacobi_eigenvalues<k>(symmetric);
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Fixed> es(G.template topLeftCorner<k, k>(), options);
  for (int a = 0; a < k; ++a) lambda(a) = es.eigenvalues()(k - 1 - a);
  if (options == Eigen::ComputeEigenvectors)
    for (int a = 0; a < k; ++a) V.col(a) = es.eigenvectors().col(k - 1 - a);
}

// P ← P + Pᵀ for a square P, in place (an expression with Pᵀ would need a
// temporary, on the heap at run-time size)
void add_transpose(Eigen::Ref<Eigen::MatrixXd> P) {
  const Eigen::Index k = P.rows();
  for (Eigen::Index j = 0; j < k; ++j) {
    P(j, j) *= 2.0;
    for (Eigen::Index i = j + 1; i < k; ++i) P(i, j) = P(j, i) = P(i, j) + P(j, i);
  }
}

}  // namespace

TruncatedGramPinv::TruncatedGramPinv(int dim)
    : dim_(dim),
      small_(dim >= 1 && dim <= kSmallCapacity ? dim : 1),
      large_factor_(dim > kSmallCapacity ? dim : 1),
      lambda_(Eigen::VectorXd::Zero(dim > 0 ? dim : 1)),
      U_(Eigen::MatrixXd::Identity(dim > 0 ? dim : 1, dim > 0 ? dim : 1)) {
  if (dim < 1) throw std::invalid_argument("TruncatedGramPinv: the dimension must be >= 1");
  if (dim <= kSmallCapacity) {
    small_input_.setZero(dim, dim);
  } else {
    large_input_.setZero(dim, dim);
    large_ =
        Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::NoQRPreconditioner>(dim, dim, Eigen::ComputeFullU);
  }
  for (Eigen::MatrixXd* A : {&H_, &X_, &Y_, &W_}) A->setZero(dim, dim);
  AV_.setZero(dim, dim);
  t_.setZero(dim);
}

template <typename Vectors>
void TruncatedGramPinv::small_eigen(const SmallMatrix& G, Vectors&& V, int options) {
  const int k = static_cast<int>(G.rows());
  if (k == 2) return fixed_size_eigen<2>(G, lambda_, V, options);
  if (k == 3) return fixed_size_eigen<3>(G, lambda_, V, options);
  small_.compute(G, options);
  for (int a = 0; a < k; ++a)
    lambda_(a) = small_.eigenvalues()(k - 1 - a);  // ascending → descending
  if (options == Eigen::ComputeEigenvectors)
    for (int a = 0; a < k; ++a) V.col(a) = small_.eigenvectors().col(k - 1 - a);
}

void TruncatedGramPinv::decompose(const Eigen::Ref<const Eigen::MatrixXd>& K) {
  rank_ = 0;
  factor_cols_ = 0;
  if (!K.allFinite()) {  // nothing is retained (JacobiSVD would keep its last result)
    lambda_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (dim_ == 1) {  // a one-row task: K is its own eigenvalue
    lambda_(0) = K(0, 0);
    U_(0, 0) = 1.0;
  } else if (dim_ <= kSmallCapacity) {
    small_input_ = K;
    small_eigen(small_input_, U_);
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

void TruncatedGramPinv::decompose_eigenvalues(const Eigen::Ref<const Eigen::MatrixXd>& K) {
  if (dim_ == 1 || dim_ > kSmallCapacity || !K.allFinite()) return decompose(K);
  rank_ = 0;
  factor_cols_ = 0;
  // the sizes compiled for, straight from K (lower triangle)
  if (dim_ == 2) return fixed_size_eigen<2>(K, lambda_, U_, Eigen::EigenvaluesOnly);
  if (dim_ == 3) return fixed_size_eigen<3>(K, lambda_, U_, Eigen::EigenvaluesOnly);
  small_input_ = K;
  small_eigen(small_input_, U_, Eigen::EigenvaluesOnly);
}

void TruncatedGramPinv::decompose_factor(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  const int d = static_cast<int>(A.cols());
  HITRACK_ASSERT(d >= 1 && d <= dim_ && A.rows() == dim_);
  rank_ = 0;
  factor_cols_ = d;
  if (!A.allFinite()) {
    lambda_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  lambda_.setZero();
  if (d == 1) {  // one DoF left: AᵀA = ‖a‖², v = 1
    lambda_(0) = A.col(0).squaredNorm();
    AV_.col(0) = A.col(0);
    return;
  }
  if (d > kSmallCapacity) {  // k > 8: large_input_ (k×k) holds AᵀA
    auto G = large_input_.topLeftCorner(d, d);
    set_product(G, A.transpose(), A);
    const int sweeps = large_factor_.compute(G);
    HITRACK_ASSERT(sweeps < JacobiEigen::kMaxSweeps);
    lambda_.head(d) = large_factor_.eigenvalues();
    set_product(AV_.leftCols(d), A, large_factor_.eigenvectors());
    return;
  }
  auto G = small_input_;  // fixed capacity: no heap
  G.resize(d, d);
  set_product(G, A.transpose(), A);
  auto V = G;  // eigenvectors of AᵀA, descending; w_a = A v_a
  small_eigen(G, V);
  set_product(AV_.leftCols(d), A, V);
}

int TruncatedGramPinv::truncate(double cut) {
  rank_ = 0;
  const int limit = factor_cols_ > 0 ? factor_cols_ : dim_;
  while (rank_ < limit && lambda_(rank_) > cut) ++rank_;
  if (factor_cols_ > 0)  // u_a = A v_a / √λ_a for the retained ones
    for (int a = 0; a < rank_; ++a) U_.col(a) = AV_.col(a) / std::sqrt(lambda_(a));
  return rank_;
}

void TruncatedGramPinv::pinv(Eigen::Ref<Eigen::MatrixXd> out) {
  if (rank_ == 0) {
    out.setZero();
    return;
  }
  if (dim_ == 1) {
    out(0, 0) = 1.0 / lambda_(0);
    return;
  }
  // Σ_a u_a u_aᵀ / λ_a: rank outer products (the rank is small, and a product
  // with it as the inner run-time size costs more)
  out.setZero();
  for (int a = 0; a < rank_; ++a) {
    t_ = U_.col(a) / lambda_(a);
    out.noalias() += t_ * U_.col(a).transpose();
  }
}

void TruncatedGramPinv::projector(Eigen::Ref<Eigen::MatrixXd> out) const {
  if (rank_ == 0) {
    out.setZero();
    return;
  }
  if (dim_ == 1) {
    out(0, 0) = 1.0;
    return;
  }
  out.noalias() = U_.col(0) * U_.col(0).transpose();
  for (int a = 1; a < rank_; ++a) out.noalias() += U_.col(a) * U_.col(a).transpose();
}

void TruncatedGramPinv::derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                                    Eigen::Ref<Eigen::MatrixXd> pinv_dot,
                                    Eigen::Ref<Eigen::MatrixXd> projector_dot) {
  if (rank_ == 0) {
    pinv_dot.setZero();
    projector_dot.setZero();
    return;
  }
  if (factor_cols_ > 0) {
    factor_derivatives(Kdot, pinv_dot, projector_dot);
    return;
  }
  if (dim_ == 1) {  // K⁺ = 1/λ, Π = 1
    pinv_dot(0, 0) = -Kdot(0, 0) / (lambda_(0) * lambda_(0));
    projector_dot(0, 0) = 0.0;
    return;
  }
  if (rank_ == dim_) {  // nothing discarded: K⁺ = K⁻¹, d(K⁻¹) = −K⁻¹ K̇ K⁻¹, Π = E
    pinv(X_);
    set_product(W_, Kdot, X_);
    set_product(pinv_dot, X_, W_);
    pinv_dot = -pinv_dot;
    projector_dot.setZero();
    return;
  }
  set_product(W_, Kdot, U_);
  set_product(H_, U_.transpose(), W_);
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
  set_product(W_, X_, U_.transpose());
  set_product(pinv_dot, U_, W_);
  set_product(W_, Y_, U_.transpose());
  set_product(projector_dot, U_, W_);
}

void TruncatedGramPinv::factor_derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                                           Eigen::Ref<Eigen::MatrixXd> pinv_dot,
                                           Eigen::Ref<Eigen::MatrixXd> projector_dot) {
  const int r = rank_, d = factor_cols_;
  const auto UR = U_.leftCols(r);
  auto KU = W_.leftCols(r);  // K̇ u_a
  set_product(KU, Kdot, UR);
  auto HRR = H_.topLeftCorner(r, r);  // u_aᵀ K̇ u_b
  set_product(HRR, UR.transpose(), KU);
  // retained–retained block of d(K⁺): U_𝓡 X U_𝓡ᵀ, X_ab = −H_ab / (λ_a λ_b); Π̇ has none
  auto XRR = X_.topLeftCorner(r, r);
  for (int b = 0; b < r; ++b)
    for (int a = 0; a < r; ++a) XRR(a, b) = -HRR(a, b) / (lambda_(a) * lambda_(b));
  // retained–discarded: column a of T is t_a = Σ_{j∈𝓓} u_j u_jᵀ K̇ u_a / (λ_a − λ_j)
  //   = (N K̇ u_a) / λ_a + Σ_{j<d, j∈𝓓} w_j (w_jᵀ K̇ u_a) / ((λ_a − λ_j) λ_a),
  // N K̇ u_a = K̇ u_a − U_𝓡 (U_𝓡ᵀ K̇ u_a); then Π̇ = T U_𝓡ᵀ + U_𝓡 Tᵀ and
  // d(K⁺) += T Λ_𝓡⁻¹ U_𝓡ᵀ + U_𝓡 Λ_𝓡⁻¹ Tᵀ.
  auto T = Y_.leftCols(r);
  T = KU;
  subtract_product(T, UR, HRR);
  if (d > r) {
    const auto WD = AV_.middleCols(r, d - r);  // w_j, j ∈ 𝓓 with j < d
    auto WK = X_.block(r, 0, d - r, r);        // w_jᵀ K̇ u_a ((d−r)×r, below XRR)
    set_product(WK, WD.transpose(), KU);
    for (int a = 0; a < r; ++a)
      for (int j = 0; j < d - r; ++j) WK(j, a) /= lambda_(a) - lambda_(r + j);
    add_product(T, WD, WK);
  }
  for (int a = 0; a < r; ++a) T.col(a) /= lambda_(a);
  set_product(projector_dot, T, UR.transpose());
  add_transpose(projector_dot);
  auto TL = W_.leftCols(r);  // T Λ_𝓡⁻¹ (K̇ U_𝓡 is no longer needed)
  for (int a = 0; a < r; ++a) TL.col(a) = T.col(a) / lambda_(a);
  set_product(pinv_dot, TL, UR.transpose());
  add_transpose(pinv_dot);
  auto UX = T;  // U_𝓡 X (T is no longer needed)
  set_product(UX, UR, XRR);
  add_product(pinv_dot, UX, UR.transpose());
}

}  // namespace hitrack
