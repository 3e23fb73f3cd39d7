// The large products of math/small_products.hpp, compiled once for plain
// column-major views: GEMM and the matrix–vector loops are heavy to
// instantiate, and the hierarchy kernels call them with a few hundred
// different block and transpose types.
#include "hitrack/math/small_products.hpp"

namespace hitrack::detail {
namespace {

template <typename X, typename Y>
void update_with(ProductView& dst, const X& a, const Y& b, ProductUpdate update) {
  switch (update) {
    case ProductUpdate::kSet:
      large_product_into(dst, a, b, WriteProduct<ProductUpdate::kSet>{});
      break;
    case ProductUpdate::kAdd:
      large_product_into(dst, a, b, WriteProduct<ProductUpdate::kAdd>{});
      break;
    case ProductUpdate::kSubtract:
      large_product_into(dst, a, b, WriteProduct<ProductUpdate::kSubtract>{});
      break;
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
