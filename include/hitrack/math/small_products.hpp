#pragma once
// Matrix products at the sizes of one control step (n, m_i ≲ 20).
//
// Eigen evaluates a dynamic-size product whose rows + cols + depth reach 20
// with its cache-blocked GEMM kernel; at 7×7×17 the blocking set-up costs more
// than the arithmetic, and a step runs about a hundred such products. Below
// `kLazyProductLimit` these helpers use Eigen's coefficient-based lazy
// product instead (no temporaries, no blocking); larger products with a thin
// result (kThinProductSide) go column or row-wise to matrix–vector products,
// the others to GEMM. All three paths are allocation-free (GEMM keeps its
// blocks, and the matrix–vector products their copies of strided operands, on
// the stack below EIGEN_STACK_ALLOCATION_LIMIT, 128 KB: far above the sizes of
// a step); `dst` must not alias the operands, since every path writes with
// noalias(). For operands and destinations with unit inner stride (every
// block and transpose of the hierarchy kernels but single rows of
// column-major matrices) the two large paths are compiled once in the library,
// on column-major views (detail::large_product), rather than at each call
// site.

#include <Eigen/Core>
#include <type_traits>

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

/// How a product is written into its destination.
enum class ProductUpdate { kSet, kAdd, kSubtract };

/// Writes a product expression into a destination block: =, += or −=.
template <ProductUpdate kUpdate>
struct WriteProduct {
  template <typename Dst, typename Product>
  void operator()(Dst&& dst, const Product& p) const {
    if constexpr (kUpdate == ProductUpdate::kSet) {
      dst.noalias() = p;
    } else if constexpr (kUpdate == ProductUpdate::kAdd) {
      dst.noalias() += p;
    } else {
      dst.noalias() -= p;
    }
  }
};

/// A column-major view of double storage with unit inner stride: what the
/// compiled large-product paths take, so that GEMM and the matrix–vector
/// loops are instantiated once in the library instead of once per operand
/// expression type at every call site (which made the hierarchy kernels' build
/// several times slower).
using ProductView = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using ConstProductView = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

/// dst op= op_a(a) op_b(b), op_x(x) = xᵀ if transpose_x: the large products
/// (rows + cols + depth ≥ kLazyProductLimit), by matrix–vector products for a
/// thin result (kThinProductSide) and by GEMM otherwise.
/// @realtime
void large_product(ProductView dst, const ConstProductView& a, bool transpose_a,
                   const ConstProductView& b, bool transpose_b, ProductUpdate update);

// dst op= a b for a product too large for the lazy product: column by column
// (row by row) as matrix–vector products for a thin result, since GEMM's
// packing would cost more than the arithmetic there, and by GEMM otherwise.
template <typename D, typename A, typename B, typename Op>
inline void large_product_into(D& dst, const A& a, const B& b, Op op) {
  if (b.cols() <= kThinProductSide) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) op(dst.col(j), a * b.col(j));
  } else if (a.rows() <= kThinProductSide) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) op(dst.row(i), a.row(i) * b);
  } else {
    op(dst, a * b);
  }
}

// True if X's storage can be viewed as a ProductView of X or of Xᵀ, without a
// copy: double coefficients in memory with unit inner stride.
template <typename X>
inline constexpr bool kViewable =
    bool(Eigen::internal::has_direct_access<X>::ret) &&
    int(X::InnerStrideAtCompileTime) == 1 && std::is_same_v<typename X::Scalar, double>;

template <typename X>
inline constexpr bool kRowMajor = (int(X::Flags) & Eigen::RowMajorBit) != 0;

// The column-major view of x (x row-major: of xᵀ, and `transposed` is set).
template <typename View, typename X>
inline View view_of(X& x, bool& transposed) {
  transposed = kRowMajor<std::remove_const_t<X>>;
  const Eigen::Index rows = transposed ? x.cols() : x.rows();
  const Eigen::Index cols = transposed ? x.rows() : x.cols();
  // a single column's outer stride is arbitrary in Eigen (vectors report their
  // size); the view needs at least its rows
  const Eigen::Index stride = cols == 1 ? rows : x.outerStride();
  return View(x.data(), rows, cols, Eigen::OuterStride<>(stride));
}

// dst op= a b, by the cheapest evaluation for the sizes (see above). A
// fixed-size product below the lazy limit instantiates only the lazy product.
// A larger one goes to the compiled large_product when its operands and
// destination are plain storage, and is otherwise evaluated here by
// large_product_into.
template <ProductUpdate kUpdate, typename D, typename A, typename B>
inline void product_into(D& dst, const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  constexpr WriteProduct<kUpdate> op{};
  constexpr Eigen::Index rows = A::RowsAtCompileTime;
  constexpr Eigen::Index depth = A::ColsAtCompileTime;
  constexpr Eigen::Index cols = B::ColsAtCompileTime;
  constexpr bool all_fixed =
      rows != Eigen::Dynamic && depth != Eigen::Dynamic && cols != Eigen::Dynamic;
  using Dst = std::remove_reference_t<D>;
  if constexpr (all_fixed && rows + depth + cols < kLazyProductLimit) {
    op(dst, a.lazyProduct(b));
  } else if (use_lazy_product(a, b)) {
    op(dst, a.lazyProduct(b));
  } else if constexpr (kViewable<A> && kViewable<B> && kViewable<Dst> &&
                       Eigen::internal::is_lvalue<Dst>::value) {
    bool ta = false, tb = false, td = false;
    const auto av = view_of<ConstProductView>(a.derived(), ta);
    const auto bv = view_of<ConstProductView>(b.derived(), tb);
    auto dv = view_of<ProductView>(dst, td);
    // a row-major destination is written as its transpose: dstᵀ = bᵀ aᵀ
    if (td) {
      large_product(dv, bv, !tb, av, !ta, kUpdate);
    } else {
      large_product(dv, av, ta, bv, tb, kUpdate);
    }
  } else {
    large_product_into(dst, a, b, op);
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
  detail::product_into<detail::ProductUpdate::kSet>(dst, a, b);
}

/// dst += a b
/// @param dst  accumulated, a.rows() × b.cols(), not aliasing a or b.
/// @param a    left factor.
/// @param b    right factor.
/// @realtime
template <typename D, typename A, typename B>
inline void add_product(D&& dst, const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  detail::product_into<detail::ProductUpdate::kAdd>(dst, a, b);
}

/// dst −= a b
/// @param dst  accumulated, a.rows() × b.cols(), not aliasing a or b.
/// @param a    left factor.
/// @param b    right factor.
/// @realtime
template <typename D, typename A, typename B>
inline void subtract_product(D&& dst, const Eigen::MatrixBase<A>& a,
                             const Eigen::MatrixBase<B>& b) {
  detail::product_into<detail::ProductUpdate::kSubtract>(dst, a, b);
}

}  // namespace hitrack
