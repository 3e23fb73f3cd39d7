// set_product / add_product / subtract_product against Eigen's own product on
// every path they choose: the lazy product below kLazyProductLimit, the
// compiled large product (thin columns, thin rows, GEMM) on column-major views
// of plain operands, transposed operands, strided blocks and row-major or
// transposed destinations, and the inline paths for operands and
// destinations without unit inner stride.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "hitrack/math/small_products.hpp"
#include "test_support.hpp"

using hitrack::add_product;
using hitrack::set_product;
using hitrack::subtract_product;
using hitrack::test::max_abs;
using hitrack::test::random_matrix;

namespace {

struct Shape {
  int rows, depth, cols;
};

// rows + depth + cols below and above the lazy limit (48), with thin results
// (1 to 3 columns or rows) and wide ones on both sides of it
const Shape kShapes[] = {{7, 7, 7},   {3, 20, 20}, {20, 20, 1},  {20, 20, 3},
                         {3, 42, 42}, {42, 42, 2}, {42, 42, 42}, {1, 50, 30},
                         {4, 42, 4},  {30, 10, 9}, {42, 3, 42},  {42, 42, 4}};

// dst op a b checked against the plain product of evaluated copies, for each
// of set, add and subtract, starting from the same random dst
template <typename Dst, typename A, typename B>
void expect_products(Dst&& dst, const A& a, const B& b, const std::string& what) {
  const Eigen::MatrixXd start = dst;
  const Eigen::MatrixXd product = Eigen::MatrixXd(a) * Eigen::MatrixXd(b);
  const double tol = 1e-13 * a.cols() * std::max(1.0, max_abs(product));
  set_product(dst, a, b);
  EXPECT_LT(max_abs(Eigen::MatrixXd(dst) - product), tol) << "set " << what;
  dst = start;
  add_product(dst, a, b);
  EXPECT_LT(max_abs(Eigen::MatrixXd(dst) - (start + product)), tol) << "add " << what;
  dst = start;
  subtract_product(dst, a, b);
  EXPECT_LT(max_abs(Eigen::MatrixXd(dst) - (start - product)), tol) << "subtract " << what;
}

std::string name(const Shape& s) {
  return std::to_string(s.rows) + "x" + std::to_string(s.depth) + "x" + std::to_string(s.cols);
}

}  // namespace

TEST(SmallProducts, EveryPathAndOperandLayoutEqualsEigensProduct) {
  std::mt19937 rng(11);
  for (const Shape& s : kShapes) {
    const Eigen::MatrixXd A = random_matrix(rng, s.rows, s.depth);
    const Eigen::MatrixXd B = random_matrix(rng, s.depth, s.cols);
    const Eigen::MatrixXd At = A.transpose();
    const Eigen::MatrixXd Bt = B.transpose();
    Eigen::MatrixXd D = random_matrix(rng, s.rows, s.cols);
    expect_products(D, A, B, name(s) + " plain");
    expect_products(D, At.transpose(), B, name(s) + " a transposed");
    expect_products(D, A, Bt.transpose(), name(s) + " b transposed");
    expect_products(D, At.transpose(), Bt.transpose(), name(s) + " both transposed");

    // blocks of larger matrices: outer strides above their rows
    Eigen::MatrixXd Abig = random_matrix(rng, s.rows + 5, s.depth + 2);
    Eigen::MatrixXd Bbig = random_matrix(rng, s.depth + 3, s.cols + 1);
    Eigen::MatrixXd Dbig = random_matrix(rng, s.rows + 4, s.cols + 6);
    const Eigen::MatrixXd Dbig_start = Dbig;
    expect_products(Dbig.block(2, 3, s.rows, s.cols), Abig.block(1, 2, s.rows, s.depth),
                    Bbig.block(3, 1, s.depth, s.cols), name(s) + " blocks");
    // only the block is written
    Eigen::MatrixXd outside = Dbig - Dbig_start;
    outside.block(2, 3, s.rows, s.cols).setZero();
    EXPECT_EQ(max_abs(outside), 0.0) << name(s) << " blocks";

    // a row-major destination (written as its transpose) and a transposed
    // one, whole and as blocks with outer strides above their inner sizes;
    // a block of a transpose as the left operand
    using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMajorMatrix Drow = random_matrix(rng, s.rows, s.cols);
    expect_products(Drow, A, B, name(s) + " row-major dst");
    Eigen::MatrixXd Dt = random_matrix(rng, s.cols, s.rows);
    expect_products(Dt.transpose(), A, Bt.transpose(), name(s) + " transposed dst");
    RowMajorMatrix Drow_big = random_matrix(rng, s.rows + 2, s.cols + 3);
    expect_products(Drow_big.block(1, 2, s.rows, s.cols), A, B, name(s) + " row-major dst block");
    Eigen::MatrixXd Dt_big = random_matrix(rng, s.cols + 3, s.rows + 2);
    expect_products(Dt_big.block(2, 1, s.cols, s.rows).transpose(), A, B,
                    name(s) + " transposed dst block");
    const Eigen::MatrixXd At_big = random_matrix(rng, s.depth + 2, s.rows + 5);
    expect_products(D, At_big.transpose().block(3, 1, s.rows, s.depth), B,
                    name(s) + " block of a transpose");
  }
}

// Operands and destinations with an inner stride of 2 cannot be viewed as
// column-major storage: every large product with them is evaluated inline,
// by columns, by rows or by GEMM.
TEST(SmallProducts, StridedOperandsAndDestinationsTakeTheInlinePaths) {
  using Strided = Eigen::Map<Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, 2>>;
  using ConstStrided = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, 2>>;
  static_assert(!hitrack::detail::kViewable<Strided>);
  std::mt19937 rng(14);
  for (const Shape& s : {Shape{42, 42, 2}, Shape{2, 42, 42}, Shape{42, 42, 42}, Shape{7, 7, 7}}) {
    const Eigen::MatrixXd a_storage = random_matrix(rng, 2 * s.rows, s.depth);
    const ConstStrided a(a_storage.data(), s.rows, s.depth,
                         Eigen::Stride<Eigen::Dynamic, 2>(2 * s.rows, 2));
    const Eigen::MatrixXd B = random_matrix(rng, s.depth, s.cols);
    Eigen::MatrixXd D = random_matrix(rng, s.rows, s.cols);
    expect_products(D, a, B, name(s) + " strided a");
    Eigen::MatrixXd d_storage = random_matrix(rng, 2 * s.rows, s.cols);
    Strided d(d_storage.data(), s.rows, s.cols, Eigen::Stride<Eigen::Dynamic, 2>(2 * s.rows, 2));
    const Eigen::MatrixXd A = random_matrix(rng, s.rows, s.depth);
    expect_products(d, A, B, name(s) + " strided dst");
  }
}

// Which operand types take the compiled path: the kernels' blocks and their
// transposes do; a row of a column-major matrix (inner stride = its outer
// stride) does not.
static_assert(hitrack::detail::kViewable<Eigen::Block<Eigen::MatrixXd>>);
static_assert(hitrack::detail::kViewable<Eigen::Transpose<Eigen::Block<Eigen::MatrixXd>>>);
static_assert(
    hitrack::detail::kViewable<Eigen::Block<Eigen::Matrix<double, 7, 7>, 7, Eigen::Dynamic, true>>);
static_assert(hitrack::detail::kViewable<Eigen::Block<Eigen::MatrixXd, Eigen::Dynamic, 1, true>>);
static_assert(!hitrack::detail::kViewable<Eigen::Block<Eigen::MatrixXd, 1, Eigen::Dynamic>>);
static_assert(!hitrack::detail::kViewable<
              Eigen::Transpose<Eigen::Block<Eigen::MatrixXd, 1, Eigen::Dynamic>>>);

TEST(SmallProducts, OperandsWithoutUnitInnerStrideTakeTheInlinePaths) {
  std::mt19937 rng(12);
  for (const int n : {7, 30, 42}) {
    // a row of a column-major matrix, times a matrix: a 1×n result
    const Eigen::MatrixXd A = random_matrix(rng, 4, n);
    const Eigen::MatrixXd B = random_matrix(rng, n, n);
    Eigen::MatrixXd D = random_matrix(rng, 1, n);
    expect_products(D, A.row(2), B, "row operand n=" + std::to_string(n));
    // the transpose of a block of rows: viewable, as that block
    Eigen::MatrixXd E = random_matrix(rng, n, 3);
    expect_products(E, B, A.topRows(3).transpose(), "transposed rows n=" + std::to_string(n));
  }
}

TEST(SmallProducts, FixedSizeOperandsOnBothSidesOfTheLazyLimit) {
  std::mt19937 rng(13);
  const Eigen::Matrix<double, 7, 7> A = random_matrix(rng, 7, 7);
  const Eigen::Matrix<double, 7, 3> B = random_matrix(rng, 7, 3);
  Eigen::Matrix<double, 7, 3> D = random_matrix(rng, 7, 3);
  expect_products(D, A, B, "7x7x3 fixed");
  const Eigen::Matrix<double, 20, 20> F = random_matrix(rng, 20, 20);
  const Eigen::Matrix<double, 20, 12> G = random_matrix(rng, 20, 12);
  Eigen::Matrix<double, 20, 12> H = random_matrix(rng, 20, 12);
  expect_products(H, F.transpose(), G, "20x20x12 fixed, a transposed");
  const Eigen::Matrix<double, 1, 30> r = random_matrix(rng, 1, 30);
  const Eigen::Matrix<double, 30, 30> S = random_matrix(rng, 30, 30);
  Eigen::Matrix<double, 1, 30> out = random_matrix(rng, 1, 30);
  expect_products(out, r, S, "1x30x30 fixed row vector");
}
