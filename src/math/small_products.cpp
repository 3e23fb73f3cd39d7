// The large products of math/small_products.hpp, compiled once for plain
// column-major views: GEMM and the matrix–vector loops are heavy to
// instantiate, and the hierarchy kernels call them with a few hundred
// different block and transpose types.
#include "hitrack/math/small_products.hpp"

namespace hitrack::detail {
namespace {

template <typename X, typename Y>
void update_with(ProductView& dst, const X& a, const Y& b, ProductUpdate update) {
  const auto apply = [update](auto&& d, const auto& p) {
    switch (update) {
      case ProductUpdate::kSet:
        d.noalias() = p;
        break;
      case ProductUpdate::kAdd:
        d.noalias() += p;
        break;
      case ProductUpdate::kSubtract:
        d.noalias() -= p;
        break;
    }
  };
  // a thin result: GEMM's packing would cost more than the arithmetic
  if (b.cols() <= kThinProductSide) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) apply(dst.col(j), a * b.col(j));
  } else if (a.rows() <= kThinProductSide) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) apply(dst.row(i), a.row(i) * b);
  } else {
    apply(dst, a * b);
  }
}

template <typename X>
void update_with_b(ProductView& dst, const X& a, const ConstProductView& b, bool transpose_b,
                   ProductUpdate update) {
  if (transpose_b) {
    update_with(dst, a, b.transpose(), update);
  } else {
    update_with(dst, a, b, update);
  }
}

}  // namespace

void large_product(ProductView dst, const ConstProductView& a, bool transpose_a,
                   const ConstProductView& b, bool transpose_b, ProductUpdate update) {
  if (transpose_a) {
    update_with_b(dst, a.transpose(), b, transpose_b, update);
  } else {
    update_with_b(dst, a, b, transpose_b, update);
  }
}

}  // namespace hitrack::detail
