#pragma once
// Matrix products at the sizes of one control step (n, m_i ≲ 20).
//
// Eigen evaluates a dynamic-size product whose rows + cols + depth reach 20
// with its cache-blocked GEMM kernel; at 7×7×17 the blocking set-up costs more
// than the arithmetic, and a step runs about a hundred such products. Below
// `kLazyProductLimit` these helpers use Eigen's coefficient-based lazy
// product instead (no temporaries, no blocking); larger products with a thin
// result (kThinProductSide) go column or row-wise to matrix–vector products,
// the others to GEMM. All three paths are allocation-free when `dst` does not
// alias the operands (GEMM keeps its blocks, and the matrix–vector products
// their copies of strided operands, on the stack below
// EIGEN_STACK_ALLOCATION_LIMIT, 128 KB: far above the sizes of a step).

#include <Eigen/Core>

namespace hitrack {

inline constexpr Eigen::Index kLazyProductLimit = 48;

/// True if a b is small enough for the lazy product (rows + cols + depth below
/// kLazyProductLimit).
/// @realtime
template <typename A, typename B>
inline bool use_lazy_product(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.rows() + a.cols() + b.cols() < kLazyProductLimit;
}

/// A product with at most this many columns (or rows) in its result is formed
/// column by column (row by row) as matrix–vector products when too large for
/// the lazy product: GEMM's packing of its operands costs more than the
/// arithmetic when one side is that thin (a 3-row task at n = 42).
inline constexpr Eigen::Index kThinProductSide = 3;

namespace detail {

// dst op= a b, by the cheapest evaluation for the sizes (see above); `op`
// applies a product expression to a destination block.
template <typename D, typename A, typename B, typename Op>
inline void product_into(D& dst, const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                         Op op) {
  if (use_lazy_product(a, b)) {
    op(dst, a.lazyProduct(b));
  } else if (b.cols() <= kThinProductSide) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) op(dst.col(j), a * b.col(j));
  } else if (a.rows() <= kThinProductSide) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) op(dst.row(i), a.row(i) * b);
  } else {
    op(dst, a * b);
  }
}

}  // namespace detail

/// dst = a b
/// @param dst  output, a.rows() × b.cols(), not aliasing a or b.
/// @param a    left factor.
/// @param b    right factor.
/// @realtime
template <typename D, typename A, typename B>
inline void set_product(D&& dst, const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  detail::product_into(dst, a, b, [](auto&& d, const auto& p) { d.noalias() = p; });
}

/// dst += a b
/// @param dst  accumulated, a.rows() × b.cols(), not aliasing a or b.
/// @param a    left factor.
/// @param b    right factor.
/// @realtime
template <typename D, typename A, typename B>
inline void add_product(D&& dst, const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  detail::product_into(dst, a, b, [](auto&& d, const auto& p) { d.noalias() += p; });
}

/// dst −= a b
/// @param dst  accumulated, a.rows() × b.cols(), not aliasing a or b.
/// @param a    left factor.
/// @param b    right factor.
/// @realtime
template <typename D, typename A, typename B>
inline void subtract_product(D&& dst, const Eigen::MatrixBase<A>& a,
                             const Eigen::MatrixBase<B>& b) {
  detail::product_into(dst, a, b, [](auto&& d, const auto& p) { d.noalias() -= p; });
}

}  // namespace hitrack
