#pragma once
// The computation behind Hierarchy (see hierarchy.hpp for the mathematics),
// written once over the number of joints N: N = Eigen::Dynamic for any n, or a
// compile-time n. At n ≈ 7 a step is some two hundred products of n×n, n×m_i
// and m_i×m_i matrices; with n fixed at compile time Eigen unrolls their inner
// loops (BM_ControlStep/fig6/hierarchy against …/hierarchy_dynamic measures the
// gain; docs/performance.md has the figures). Each task's products are compiled
// for its m_i too where it is a common one (decompose_task<Mi>: 1, 2, 3, 6, n),
// in both kernels.

#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/StdVector>

#include "hitrack/common/assert.hpp"
#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/math/small_products.hpp"
#include "hitrack/math/truncated_gram_pinv.hpp"

namespace hitrack::detail {

class HierarchyKernelBase {
 public:
  virtual ~HierarchyKernelBase() = default;
  virtual bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                       const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                       const Eigen::Ref<const Eigen::MatrixXd>& J,
                       const Eigen::Ref<const Eigen::MatrixXd>& Jdot, StackDecomposition& out) = 0;
  // not const: the first call after a compute() forms the last Q_r
  virtual Eigen::MatrixXd projector(int i) = 0;
  virtual Eigen::MatrixXd projector_dot(int i) = 0;
  virtual void jbar_dot(const StackDecomposition& out, Eigen::Ref<Eigen::MatrixXd> dst) const = 0;
  /// The compile-time n of this kernel, or Eigen::Dynamic.
  virtual int compiled_dof() const = 0;
  int decomposed = 0, factored = 0, spent = 0;
};

/// A kernel for `dof` joints: compiled for that n where one is built in
/// (fixed_size_dofs), else the run-time-size one; `allow_fixed = false` forces
/// the latter.
std::unique_ptr<HierarchyKernelBase> make_hierarchy_kernel(int dof, const StackLayout& layout,
                                                           double threshold, bool allow_fixed);

template <int N>
class HierarchyKernel final : public HierarchyKernelBase {
 public:
  using MatNN = Eigen::Matrix<double, N, N>;
  using MatNX = Eigen::Matrix<double, N, Eigen::Dynamic>;  // n × m_i
  using MatXN = Eigen::Matrix<double, Eigen::Dynamic, N>;  // m_i × n
  using VecN = Eigen::Matrix<double, N, 1>;
  template <typename T>
  using Vector = std::vector<T, Eigen::aligned_allocator<T>>;

  HierarchyKernel(int dof, const StackLayout& layout, double threshold);
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot, StackDecomposition& out) override;
  Eigen::MatrixXd projector(int i) override;
  Eigen::MatrixXd projector_dot(int i) override;
  void jbar_dot(const StackDecomposition& out, Eigen::Ref<Eigen::MatrixXd> dst) const override;
  int compiled_dof() const override { return N; }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  void clear_task(int i, StackDecomposition& out);
  /// J̄_i, J̄_i⁺, Π_i, their derivatives and Q_i of task i (m_i = Mi, or Dynamic);
  /// `free` is the freedom left, updated.
  template <int Mi>
  void decompose_task(int i, int& free, StackDecomposition& out);
  /// The same for a task on the factor path with one DoF left (d = 1) and a
  /// compile-time m_i, in closed form (Fig. 6's and a pose + posture stack's
  /// joint task in the kernel compiled for n = 7).
  template <int Mi>
  void decompose_one_dof(int i, int& free, StackDecomposition& out);
  /// Q_{i+1} from Q_i and task i's retained directions (6).
  void update_projector(int i, int rank);
  /// Forms the last task's Q_r if the last compute() left it out.
  void complete_projectors();
  /// Forms Q̇_1 … Q̇_k where this step has not yet: each is formed only when a
  /// task reads it (a task with one DoF left needs only Q̇_{i−1} z, see
  /// decompose_one_dof()), or projector_dot() asks for it.
  void form_qdot(int k);
  /// Q̇_{j+1} = Q̇_j − Ẇ_j Y_jᵀ − W_j Ẏ_jᵀ, the derivative of (6), m_j = Mi.
  template <int Mi>
  void update_projector_dot(int j);
  /// ż += (Q̇_{j+1} − Q̇_j) z = −(Ẇ_j Y_jᵀ + W_j Ẏ_jᵀ) z, without forming Q̇_{j+1}.
  template <int Mi>
  void subtract_rate_along(int j, const Eigen::Ref<const VecN>& z, Eigen::Ref<VecN> zdot);
  /// Calls f(std::integral_constant<int, Mi>()) with Mi = m_i where it is a
  /// dimension compiled for (1, 2, 3, 6 or n), else Eigen::Dynamic.
  template <typename F>
  void with_task_dim(int mi, F&& f) const;
  template <typename Retained>
  void remove_from_basis(const Retained& S, int free);
  /// Takes the retained directions of the tasks above task i out of the basis
  /// Z_ (only a task on the factor path reads Z_, one with d = 1 and a compiled
  /// m_i not even then, so this is done when one comes, not after every task).
  void update_basis(int i);

  int dof_;
  const StackLayout layout_;
  int last_rank_ = 0;  // rank of the last task while Q_r is not formed
  double threshold_;
  Eigen::LLT<MatNN> llt_;
  MatNN R_, Rinv_, Rinv_dot_, X_, nn_;  // n×n
  MatNN Z_, C_;                         // basis of range(Q) (right columns), scratch
  int basis_done_ = 0;  // Z_ has the directions of the tasks above this one taken out
  // how Q̇_k follows from Q̇_{k−1} (k = 1…r): task k−1's update, a copy (a task
  // skipped) or zero (the ranks add up to n)
  enum class RateStep : unsigned char { kUpdate, kCopy, kZero };
  std::vector<RateStep> qdot_step_;
  int qdot_formed_ = 0;     // Q̇_0 … Q̇_{qdot_formed_} are this step's
  MatXN A_, scratch_rows_;  // max m_i × n: B_i Z, scratch
  MatNX one_dof_;           // n×7: the n-vectors of decompose_one_dof()
  MatXN JR_, JRdot_;        // m×n: B = J R⁻¹ and Ḃ for the whole stack
  Vector<MatNN> Q_, Qdot_;  // r+1 weighted projectors
  std::vector<TruncatedGramPinv> gram_;
  mutable MatXN jbar_dot_rows_;  // max m_i × n: scratch of jbar_dot()
  // per task: m_i×n (Π_i Y_iᵀ), n×m_i (Y, Ẏ, Y K⁺, its derivative), m_i×m_i (K, K̇, K⁺, d(K⁺))
  std::vector<MatXN> PiYt_;
  std::vector<MatNX> Y_, Ydot_, W_, Wdot_;
  // per task, n×m_i: S, S Sᵀ = Y_i K_i⁺ Y_iᵀ and range(S) = Y_i's retained
  // directions (first rank columns), for Q_i (6) and the basis
  std::vector<MatNX> S_;
  // per task: the rank to take out of the basis (0: nothing) and the d before it
  std::vector<int> basis_rank_, basis_free_;
  std::vector<Eigen::MatrixXd> K_, Kdot_, Kp_, Kpdot_;
};

template <int N>
HierarchyKernel<N>::HierarchyKernel(int dof, const StackLayout& layout, double threshold)
    : dof_(dof), layout_(layout), threshold_(threshold), llt_(dof) {
  const int n = dof, r = layout_.count();
  HITRACK_DEMAND(N == Eigen::Dynamic || N == dof);
  for (MatNN* A : {&R_, &Rinv_, &Rinv_dot_, &X_, &nn_, &Z_, &C_}) A->setZero(n, n);
  int largest = 1;
  for (int mi : layout_.dims) largest = std::max(largest, mi);
  A_.setZero(largest, n);
  one_dof_.setZero(n, 7);
  scratch_rows_.setZero(largest, n);
  jbar_dot_rows_.setZero(largest, n);
  JR_.setZero(layout_.total, n);
  JRdot_.setZero(layout_.total, n);
  R_.setIdentity();
  Rinv_.setIdentity();
  Q_.assign(r + 1, MatNN::Zero(n, n));
  Qdot_.assign(r + 1, MatNN::Zero(n, n));
  Q_[0].setIdentity();
  basis_rank_.assign(r, 0);
  qdot_step_.assign(r + 1, RateStep::kCopy);
  basis_free_.assign(r, n);
  for (int i = 0; i < r; ++i) {
    const int mi = layout_.dims[i];
    gram_.emplace_back(mi);
    PiYt_.emplace_back(MatXN::Zero(mi, n));
    for (auto* v : {&Y_, &Ydot_, &W_, &Wdot_, &S_}) v->emplace_back(MatNX::Zero(n, mi));
    for (auto* v : {&K_, &Kdot_, &Kp_, &Kpdot_}) v->emplace_back(Eigen::MatrixXd::Zero(mi, mi));
  }
}

template <int N>
void HierarchyKernel<N>::clear_task(int i, StackDecomposition& out) {
  const int o = layout_.offsets[i], mi = layout_.dims[i];
  out.jbar.middleRows(o, mi).setZero();
  out.jbar_pinv.middleCols(o, mi).setZero();
  out.jbar_pinv_dot.middleCols(o, mi).setZero();
  out.Pi.block(o, o, mi, mi).setZero();
  out.Pi_dot.block(o, o, mi, mi).setZero();
  out.ranks[i] = 0;
  out.smallest_retained[i] = std::numeric_limits<double>::infinity();
  out.largest_discarded[i] = 0.0;
  Q_[i + 1] = Q_[i];
  qdot_step_[i + 1] = RateStep::kCopy;
}

template <int N>
bool HierarchyKernel<N>::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                 const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                                 const Eigen::Ref<const Eigen::MatrixXd>& J_in,
                                 const Eigen::Ref<const Eigen::MatrixXd>& Jdot_in,
                                 StackDecomposition& out) {
  const int n = dof_, r = layout_.count(), m = layout_.total;
  // n-column views, so that every product over n has a compile-time inner size
  using Stride = Eigen::OuterStride<>;
  const Eigen::Map<const MatXN, 0, Stride> J(J_in.data(), m, n, Stride(J_in.outerStride())),
      Jdot(Jdot_in.data(), m, n, Stride(Jdot_in.outerStride()));

  // M = RᵀR; R⁻¹; X = Ṙ R⁻¹ = Φ(R⁻ᵀ Ṁ R⁻¹); d(R⁻¹) = −R⁻¹ X
  llt_.compute(M);
  if (llt_.info() != Eigen::Success) return false;
  R_ = llt_.matrixU();
  // R⁻¹ of the upper-triangular R by back substitution, column by column
  // (n³/6 multiply-adds; Eigen's blocked triangular solve costs more at n ≈ 7)
  Rinv_.setZero();
  for (int j = 0; j < n; ++j) {
    Rinv_(j, j) = 1.0 / R_(j, j);
    for (int i = j - 1; i >= 0; --i) {
      double sum = 0.0;
      for (int k = i + 1; k <= j; ++k) sum += R_(i, k) * Rinv_(k, j);
      Rinv_(i, j) = -sum / R_(i, i);
    }
  }
  // with the triangles: Ṁ R⁻¹ column j from the first j + 1 columns of Ṁ; of
  // R⁻ᵀ(Ṁ R⁻¹) only the upper triangle (Φ), row i of R⁻ᵀ having i + 1 entries;
  // d(R⁻¹) = −R⁻¹ X, upper triangular, column j from the first j + 1 of R⁻¹
  const Eigen::Map<const MatNN, 0, Stride> Md(Mdot.data(), n, n, Stride(Mdot.outerStride()));
  X_.setZero();
  for (int j = 0; j < n; ++j) {
    nn_.col(j) = Md.col(0) * Rinv_(0, j);
    for (int k = 1; k <= j; ++k) nn_.col(j) += Md.col(k) * Rinv_(k, j);
    for (int i = 0; i <= j; ++i) X_(i, j) = Rinv_.col(i).head(i + 1).dot(nn_.col(j).head(i + 1));
    X_(j, j) *= 0.5;
    Rinv_dot_.col(j) = Rinv_.col(0) * -X_(0, j);
    for (int k = 1; k <= j; ++k) Rinv_dot_.col(j) -= Rinv_.col(k) * X_(k, j);
  }

  // B_i = J_i R⁻¹ and Ḃ_i = J̇_i R⁻¹ + J_i d(R⁻¹) of every task, by runs of
  // consecutive tasks (one product each instead of one per task). A joint task
  // over all joints (J_i = E, J̇_i = 0) has B_i = R⁻¹, Ḃ_i = d(R⁻¹).
  int run = 0;  // first row of the current run
  auto finish_run = [&](int end) {
    if (end == run) return;
    auto rows = [&](auto& A) { return A.middleRows(run, end - run); };
    auto B = rows(JR_), Bd = rows(JRdot_);
    const auto Jr = rows(J), Jdr = rows(Jdot);
    // R⁻¹ and d(R⁻¹) = −R⁻¹X are upper triangular: column j of B is a
    // combination of the first j + 1 columns of J (half the products of a full one)
    for (int j = 0; j < n; ++j) {
      auto b = B.col(j), bd = Bd.col(j);
      b = Jr.col(0) * Rinv_(0, j);
      bd = Jdr.col(0) * Rinv_(0, j) + Jr.col(0) * Rinv_dot_(0, j);
      for (int k = 1; k <= j; ++k) {
        b += Jr.col(k) * Rinv_(k, j);
        bd += Jdr.col(k) * Rinv_(k, j) + Jr.col(k) * Rinv_dot_(k, j);
      }
    }
  };
  for (int i = 0; i < r; ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    out.joint_space[i] =
        mi == n && J.middleRows(o, mi).isIdentity(0.0) && Jdot.middleRows(o, mi).isZero(0.0);
    if (out.joint_space[i]) {
      finish_run(o);
      JR_.middleRows(o, mi) = Rinv_;
      JRdot_.middleRows(o, mi) = Rinv_dot_;
      run = o + mi;
    }
  }
  finish_run(m);

  out.total_rank = 0;
  last_rank_ = 0;
  decomposed = 0;
  factored = 0;
  spent = 0;
  // d: once update_basis(i) has run, the columns Z_.rightCols(free) span range(Q_{i−1})
  int free = n;
  Z_.setIdentity();
  basis_done_ = 0;
  qdot_formed_ = 0;
  for (int i = 0; i < r; ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    const auto Ji = J.middleRows(o, mi);
    basis_rank_[i] = 0;
    out.rank_one[i] = 0;  // set by decompose_one_dof() alone
    // Proposition 3 (the tasks above use up every DoF: Q_{i−1} = 0) and an
    // exactly zero Jacobian (a gated-off chart) both give J̄_i = J̄_i⁺ = 0.
    if (out.total_rank >= n || Ji.isZero(0.0)) {
      clear_task(i, out);
      continue;
    }
    ++decomposed;
    // the task's products with its dimension fixed at compile time where it
    // is a common one
    with_task_dim(mi, [&](auto dim) { decompose_task<decltype(dim)::value>(i, free, out); });
  }
  return true;
}

template <int N>
template <typename F>
void HierarchyKernel<N>::with_task_dim(int mi, F&& f) const {
  switch (mi) {
    case 1:
      return f(std::integral_constant<int, 1>());
    case 2:
      return f(std::integral_constant<int, 2>());
    case 3:
      return f(std::integral_constant<int, 3>());
    case 6:
      return f(std::integral_constant<int, 6>());
    default:
      if (mi == N) return f(std::integral_constant<int, N>());
      return f(std::integral_constant<int, Eigen::Dynamic>());
  }
}

template <int N>
template <int Mi>
void HierarchyKernel<N>::decompose_task(int i, int& free, StackDecomposition& out) {
  using MatNM = Eigen::Matrix<double, N, Mi>;
  using MatMM = Eigen::Matrix<double, Mi, Mi>;
  const int n = dof_, r = layout_.count(), o = layout_.offsets[i], mi = layout_.dims[i];
  const MatNN& Q = Q_[i];
  const MatNN& Qd = Qdot_[i];
  Eigen::Map<MatNM> Y(Y_[i].data(), n, mi), Yd(Ydot_[i].data(), n, mi), W(W_[i].data(), n, mi),
      Wd(Wdot_[i].data(), n, mi);
  Eigen::Map<MatMM> K(K_[i].data(), mi, mi), Kd(Kdot_[i].data(), mi, mi), Kp(Kp_[i].data(), mi, mi),
      Kpd(Kpdot_[i].data(), mi, mi);
  Eigen::Map<MatNX> jbar_pinv(out.jbar_pinv.data(), n, layout_.total),
      jbar_pinv_dot(out.jbar_pinv_dot.data(), n, layout_.total);

  // Y_i = Q_{i−1} B_iᵀ = (J̄_i R⁻¹)ᵀ (5); while no task above has taken a DoF,
  // Q_{i−1} = E and Q̇_{i−1} = 0 exactly
  const auto B = JR_.template block<Mi, N>(o, 0, mi, n);
  const auto Bd = JRdot_.template block<Mi, N>(o, 0, mi, n);
  const bool unconstrained = out.total_rank == 0;
  // A task with more rows than the d DoF left takes its spectrum from the d×d
  // problem of A = B_i Z (K_i = A Aᵀ), Z the orthonormal basis of range(Q_{i−1}):
  // with Q_{i−1} = Z Zᵀ, Y_i = Z Aᵀ, and every product below with Y_i or K_i⁺
  // in it has rank d (Fig. 6: the joint task, 7 rows, d = 1). They are formed
  // as products with Z_d = [z_1 … z_d] (n×d) and A = B_i Z_d (m_i×d): at n = 42
  // (bench_scaling) the joint task has d ≈ 14, a third of the n×n×m_i work.
  const int d = free;
  const bool factor = d >= 1 && d < mi;
  const auto Zd = Z_.rightCols(d);
  auto scratch = scratch_rows_.topLeftCorner(mi, d);  // m_i×d
  auto nd = nn_.leftCols(d);                          // n×d
  if constexpr (Mi != Eigen::Dynamic) {
    if (factor && d == 1) return decompose_one_dof<Mi>(i, free, out);
  }
  if (factor) update_basis(i);
  auto A = A_.topLeftCorner(mi, d);
  if (factor) set_product(A, B, Zd);
  if (unconstrained) {
    Y = B.transpose();
  } else if (factor) {
    set_product(Y, Zd, A.transpose());
  } else {
    set_product(Y, Q, B.transpose());
  }

  // K_i = Y_iᵀ Y_i; the truncation at ε² of K_i is that of J̄_i R⁻¹ at ε.
  // Round-off floor: eigenvalues of K_i below max(m_i, n)·u·‖J_i R⁻¹‖² are
  // indistinguishable from zero (J̄_i is pure round-off once Q_{i−1} ≈ 0).
  TruncatedGramPinv& g = gram_[i];
  constexpr bool kFullRankPath =
      Mi != Eigen::Dynamic && Mi >= 2 && Mi <= TruncatedGramPinv::kSmallCapacity;
  const bool spent_now = Y.squaredNorm() < threshold_ * threshold_;
  if (spent_now) {
    // tr K_i = ‖Y_i‖² < ε² bounds every eigenvalue: the rank is 0, and only the
    // eigenvalues are needed, for the diagnostics (Fig. 6: φ_XYZ while β φ_ZYZ
    // holds the orientation)
    set_product(K, Y.transpose(), Y);
    g.decompose_eigenvalues(K);
    ++spent;
  } else {
    // Ẏ_i and K̇_i = Ẏ_iᵀ Y_i + Y_iᵀ Ẏ_i
    if (!unconstrained) form_qdot(i);
    if (unconstrained) {
      Yd = Bd.transpose();
    } else if (factor) {  // Q_{i−1} Ḃ_iᵀ = Z_d (Ḃ_i Z_d)ᵀ
      set_product(Yd, Qd, B.transpose());
      set_product(scratch, Bd, Zd);
      add_product(Yd, Zd, scratch.transpose());
    } else {
      set_product(Yd, Qd, B.transpose());
      add_product(Yd, Q, Bd.transpose());
    }
    if (factor) {  // Ẏ_iᵀ Y_i = (Ẏ_iᵀ Z_d) Aᵀ
      set_product(scratch, Yd.transpose(), Zd);
      set_product(Kpd, scratch, A.transpose());
    } else {
      set_product(Kpd, Yd.transpose(), Y);
    }
    Kd = Kpd + Kpd.transpose();
    if (factor) {
      g.decompose_factor(A);
      ++factored;
    } else {
      set_product(K, Y.transpose(), Y);
      // A task compiled for its m_i (2, 3, 6, and n in the kernels for n = 6, 7)
      // asks for the eigenvalues first: if none is discarded, K_i⁺ = K_i⁻¹ comes
      // from a Cholesky factor below, and the eigenvectors are never needed
      if (kFullRankPath)
        g.decompose_eigenvalues(K);
      else
        g.decompose(K);
    }
  }
  const double largest = std::max(B.squaredNorm(), g.eigenvalues()(0));
  const double floor = std::max(mi, n) * std::numeric_limits<double>::epsilon() * largest;
  const double cut = std::max(threshold_ * threshold_, floor);
  int rank = g.truncate(cut);
  // tr K_i < ε² bounds the eigenvalues exactly; one computed a few ulps above
  // the cut is round-off, and the spent path formed neither U nor K̇_i
  if (spent_now) rank = 0;
  bool full_rank = kFullRankPath && !factor && rank == mi && !spent_now;
  // Nothing discarded: K_i = L Lᵀ. A K_i that is not positive definite to
  // working precision all the same (possible only with a cut near round-off,
  // ε = 0) takes the eigen-basis formulas instead.
  Eigen::LLT<MatMM> llt;
  if constexpr (kFullRankPath) {
    if (full_rank && llt.compute(K).info() != Eigen::Success) full_rank = false;
  }
  if (kFullRankPath && !factor && !spent_now && !full_rank) {
    // the eigen-basis formulas need U; the rank is that of these eigenvalues
    // (the eigenvalues-only solver may differ from them by round-off)
    g.decompose(K);
    rank = g.truncate(cut);
  }
  out.ranks[i] = rank;
  out.smallest_retained[i] =
      rank > 0 ? std::sqrt(g.eigenvalues()(rank - 1)) : std::numeric_limits<double>::infinity();
  out.largest_discarded[i] =
      rank < mi && g.eigenvalues()(rank) > floor ? std::sqrt(g.eigenvalues()(rank)) : 0.0;
  if (rank == 0) {  // everything truncated: as a skipped task, diagnostics kept
    const double retained = out.smallest_retained[i], discarded = out.largest_discarded[i];
    clear_task(i, out);
    out.smallest_retained[i] = retained;
    out.largest_discarded[i] = discarded;
    return;
  }
  out.total_rank += rank;
  // K_i⁺, d(K_i⁺), Π_i = K_i K_i⁺ and Π̇_i; the off-diagonal blocks of Π vanish by (10)
  auto Pi = out.Pi.template block<Mi, Mi>(o, o, mi, mi);
  auto Pi_dot = out.Pi_dot.template block<Mi, Mi>(o, o, mi, mi);
  // S: n×rank with S Sᵀ = Y_i K_i⁺ Y_iᵀ and range(S) = the retained directions,
  // for Q_i (6) and the basis update
  auto S = S_[i].leftCols(rank);
  if constexpr (kFullRankPath) {
    // Nothing discarded (every eigenvalue of K_i above the cut, the common case
    // away from singularities): K_i = L Lᵀ, K_i⁺ = K_i⁻¹ = L⁻ᵀ L⁻¹,
    // d(K_i⁻¹) = −K_i⁻¹ K̇_i K_i⁻¹, Π_i = E, Π̇_i = 0 — the eigen-basis formulas
    // with 𝓓 empty — and S = Y_i L⁻ᵀ, all at the compile-time m_i.
    if (full_rank) {
      // L⁻¹ by forward substitution (m_i³/6 multiply-adds, less than Eigen's
      // solve of an identity right-hand side), then K_i⁻¹ and S from it
      const MatMM L = llt.matrixL();
      MatMM Linv = MatMM::Zero(mi, mi);
      for (int j = 0; j < mi; ++j) {
        Linv(j, j) = 1.0 / L(j, j);
        for (int k = j + 1; k < mi; ++k) {
          double sum = 0.0;
          for (int l = j; l < k; ++l) sum += L(k, l) * Linv(l, j);
          Linv(k, j) = -sum / L(k, k);
        }
      }
      Kp.noalias() = Linv.transpose() * Linv;
      const MatMM KdKp = Kd * Kp;
      Kpd.noalias() = -Kp * KdKp;
      Pi.setIdentity();
      Pi_dot.setZero();
      // S = Y_i L⁻ᵀ: column j from the first j + 1 columns of Y_i
      for (int j = 0; j < mi; ++j) {
        S.col(j) = Y.col(0) * Linv(j, 0);
        for (int k = 1; k <= j; ++k) S.col(j) += Y.col(k) * Linv(j, k);
      }
    }
  }
  if (!full_rank) {
    // Y_i U_𝓡 Λ_𝓡^(−1/2): the retained directions, normalised (column by
    // column: rank ≤ m_i)
    for (int k = 0; k < rank; ++k) {
      S.col(k).noalias() = Y * g.retained_eigenvectors().col(k).template head<Mi>(mi);
      S.col(k) /= std::sqrt(g.eigenvalues()(k));
    }
    g.pinv(Kp);
    g.projector(Pi);
    g.derivatives(Kd, Kpd, Pi_dot);
  }

  // (J̄_i R⁻¹)⁺ = Y_i K_i⁺ and its derivative; J̄_i⁺ = R⁻¹ Y_i K_i⁺ (2)
  auto pinv = jbar_pinv.template block<N, Mi>(0, o, n, mi);
  auto pinv_dot = jbar_pinv_dot.template block<N, Mi>(0, o, n, mi);
  if (factor) {
    // Y_i K_i⁺ = Z_d (K_i⁺ A)ᵀ, R⁻¹ Y_i K_i⁺ = (R⁻¹ Z_d)(K_i⁺ A)ᵀ, d(R⁻¹) alike,
    // Y_i d(K_i⁺) = Z_d (d(K_i⁺) A)ᵀ (K_i⁺ and d(K_i⁺) are symmetric)
    set_product(scratch, Kp, A);
    set_product(W, Zd, scratch.transpose());
    set_product(nd, Rinv_, Zd);
    set_product(pinv, nd, scratch.transpose());
    set_product(nd, Rinv_dot_, Zd);
    set_product(pinv_dot, nd, scratch.transpose());
    set_product(Wd, Yd, Kp);
    set_product(scratch, Kpd, A);
    add_product(Wd, Zd, scratch.transpose());
  } else {
    set_product(W, Y, Kp);
    set_product(Wd, Yd, Kp);
    add_product(Wd, Y, Kpd);
    set_product(pinv, Rinv_, W);
    set_product(pinv_dot, Rinv_dot_, W);
  }
  add_product(pinv_dot, Rinv_, Wd);

  // (6) in weighted coordinates: Q_i = Q_{i−1} − Y_i K_i⁺ Y_iᵀ = Q_{i−1} − S Sᵀ
  // with S = Y_i U_𝓡 Λ_𝓡^(−1/2) (n×rank: exactly symmetric, and cheaper than
  // Y_i K_i⁺ Y_iᵀ when the rank is below m_i); Q̇_i = Q̇_{i−1} − d(Y_i K_i⁺) Y_iᵀ − Y_i K_i⁺ Ẏ_iᵀ
  // No task reads Q_r after the last one: it is formed only if asked for
  // (projector(r)). Once the ranks add up to n, Q_i = 0 and Q̇_i = 0 exactly
  // (Proposition 3), which the subtraction would give only up to round-off.
  if (out.total_rank >= n) {
    Q_[i + 1].setZero();
    qdot_step_[i + 1] = RateStep::kZero;
  } else {
    qdot_step_[i + 1] = RateStep::kUpdate;
    if (i + 1 < r)
      update_projector(i, rank);
    else
      last_rank_ = rank;
  }

  // The discarded singular values are treated as zero (Section IV-A), so the
  // J̄_i handed on is the truncated one, Π_i J̄_i = Π_i Y_iᵀ R. With it
  // Propositions 2 and 5 hold exactly (e.g. J̄_j J̄_i⁺ = 0, s = Π s), not only
  // up to the discarded values; P_i, J̄_i⁺ and Π_i are the same for both.
  // Π_i Y_iᵀ is kept for jbar_dot().
  Eigen::Map<Eigen::Matrix<double, Mi, N>> PiYt(PiYt_[i].data(), mi, n);
  auto jbar = out.jbar.template block<Mi, N>(o, 0, mi, n);
  if (full_rank) {  // Π_i = E
    PiYt = Y.transpose();
    set_product(jbar, PiYt, R_);
  } else if (factor) {  // Π_i Y_iᵀ = (Π_i A) Z_dᵀ, Π_i Y_iᵀ R = (Π_i A)(Rᵀ Z_d)ᵀ
    set_product(scratch, Pi, A);
    set_product(PiYt, scratch, Zd.transpose());
    set_product(nd, R_.transpose(), Zd);
    set_product(jbar, scratch, nd.transpose());
  } else {
    set_product(PiYt, Pi, Y.transpose());
    set_product(jbar, PiYt, R_);
  }

  // the basis of what is left, when a task below needs it (update_basis())
  if (i + 1 < r && rank < free) {
    basis_rank_[i] = rank;
    basis_free_[i] = free;
  }
  free = std::max(free - rank, 0);  // rank ≤ free up to round-off; never negative
}

template <int N>
template <int Mi>
void HierarchyKernel<N>::decompose_one_dof(int i, int& free, StackDecomposition& out) {
  // One DoF left: range(Q_{i−1}) = span(z), Q_{i−1} = z zᵀ, so Y_i = z aᵀ with
  // a = B_i z, K_i = a aᵀ has the single eigenvalue λ = ‖a‖² (u = a/√λ) and the
  // rest of its spectrum is exactly zero. With b = Ẏ_iᵀ z, K̇_i = b aᵀ + a bᵀ,
  // and TruncatedGramPinv's factor formulas with r = d = 1 become
  //   Π_i = a aᵀ/λ,   Π̇_i = (ν aᵀ + a νᵀ)/λ,   ν = (E − Π_i) b,
  //   K_i⁺ = a aᵀ/λ²,  d(K_i⁺) a = ν/λ − 2 (aᵀb) a/λ²,
  // so every product of the task is an outer product of an n- and an m_i-vector.
  using VecM = Eigen::Matrix<double, Mi, 1>;
  using MatNM = Eigen::Matrix<double, N, Mi>;
  const int n = dof_, r = layout_.count(), o = layout_.offsets[i], mi = layout_.dims[i];
  Eigen::Map<MatNM> Y(Y_[i].data(), n, mi), Yd(Ydot_[i].data(), n, mi), W(W_[i].data(), n, mi),
      Wd(Wdot_[i].data(), n, mi);
  Eigen::Map<MatNX> jbar_pinv(out.jbar_pinv.data(), n, layout_.total),
      jbar_pinv_dot(out.jbar_pinv_dot.data(), n, layout_.total);
  const auto B = JR_.template block<Mi, N>(o, 0, mi, n);
  const auto Bd = JRdot_.template block<Mi, N>(o, 0, mi, n);
  // Q_{i−1} = z zᵀ: z is the column Q_{i−1} e_k = z z_k of the largest diagonal
  // entry z_k² (≥ 1/n, tr Q_{i−1} = 1), normalised (to unit length whatever
  // the round-off in Q_{i−1}); Q_{i−1} has it at hand where the basis Z_ would
  // need the Householder updates of the tasks above. A zero or non-finite
  // column gives a non-finite z, so rank 0 below.
  const MatNN& Q = Q_[i];
  Eigen::Index k = 0;
  Q.diagonal().maxCoeff(&k);
  auto z = one_dof_.col(5);
  z = Q.col(k) / Q.col(k).norm();
  const VecM a = B * z;
  const double lambda = a.squaredNorm();  // = ‖Y_i‖², tr K_i
  Y.noalias() = z * a.transpose();
  // counted as decompose_task() counts: spent if tr K_i < ε², else factored
  if (lambda < threshold_ * threshold_)
    ++spent;
  else
    ++factored;
  // the truncation and its round-off floor as in decompose_task(); a non-finite
  // a (an infinite entry of J_i included) has rank 0, as decompose_factor() gives
  const double largest = std::max(B.squaredNorm(), lambda);
  const double floor = std::max(mi, n) * std::numeric_limits<double>::epsilon() * largest;
  if (!a.allFinite() || !(lambda > std::max(threshold_ * threshold_, floor))) {
    clear_task(i, out);
    out.largest_discarded[i] = a.allFinite() && lambda > floor ? std::sqrt(lambda) : 0.0;
    return;
  }
  out.ranks[i] = 1;
  out.smallest_retained[i] = std::sqrt(lambda);
  out.largest_discarded[i] = 0.0;  // the other eigenvalues are exactly zero
  out.total_rank += 1;

  // Ẏ_i = Q̇_{i−1} B_iᵀ + Q_{i−1} Ḃ_iᵀ. Q_{i−1} = z zᵀ is a projector along
  // the motion, so Q̇_{i−1} = Q̇_{i−1} Q_{i−1} + Q_{i−1} Q̇_{i−1} = ż zᵀ + z żᵀ with
  // ż = Q̇_{i−1} z (zᵀż = 0), and Ẏ_i = ż aᵀ + z (B_i ż + Ḃ_i z)ᵀ: ż from the
  // last Q̇ formed and the updates since, Q̇_{i−1} itself not formed.
  auto zdot = one_dof_.col(6);
  zdot.noalias() = Qdot_[qdot_formed_] * z;
  for (int j = qdot_formed_; j < i; ++j) {
    if (qdot_step_[j + 1] == RateStep::kZero)
      zdot.setZero();
    else if (qdot_step_[j + 1] == RateStep::kUpdate)
      with_task_dim(layout_.dims[j],
                    [&](auto dim) { subtract_rate_along<decltype(dim)::value>(j, z, zdot); });
  }
  const VecM c = B * zdot + Bd * z;
  Yd.noalias() = zdot * a.transpose();
  Yd.noalias() += z * c.transpose();
  const VecM b = Yd.transpose() * z;
  const double ab = a.dot(b);
  const VecM nu = b - (ab / lambda) * a;
  const VecM Kpd_a = nu / lambda - (2.0 * ab / (lambda * lambda)) * a;  // d(K_i⁺) a

  auto Pi = out.Pi.template block<Mi, Mi>(o, o, mi, mi);
  auto Pi_dot = out.Pi_dot.template block<Mi, Mi>(o, o, mi, mi);
  const VecM u = a / std::sqrt(lambda);
  Pi.noalias() = u * u.transpose();  // exactly symmetric
  Pi_dot.noalias() = nu * (a / lambda).transpose();
  Pi_dot.noalias() += (a / lambda) * nu.transpose();

  // W = Y_i K_i⁺ = z aᵀ/λ, Ẇ = Ẏ_i K_i⁺ + Y_i d(K_i⁺) = (Ẏ_i a/λ) aᵀ/λ + z (d(K_i⁺) a)ᵀ;
  // J̄_i⁺ = R⁻¹ W = g aᵀ/λ and d(J̄_i⁺) = d(R⁻¹) W + R⁻¹ Ẇ = ġ aᵀ/λ + g (d(K_i⁺) a)ᵀ (2)
  // with g = R⁻¹z, ġ = d(R⁻¹)z + R⁻¹ Ẏ_i a/λ, kept with u, h = a/λ, ḣ = d(K_i⁺) a
  // and ν as the task's outer-product form (StackDecomposition::rank_one)
  const VecM a_l = a / lambda;
  auto Yda_l = one_dof_.col(0);
  Yda_l.noalias() = Yd * a_l;
  W.noalias() = z * a_l.transpose();
  Wd.noalias() = Yda_l * a_l.transpose();
  Wd.noalias() += z * Kpd_a.transpose();
  Eigen::Map<VecN> g(out.rank_one_joint.col(2 * i).data(), n),
      g_dot(out.rank_one_joint.col(2 * i + 1).data(), n);
  g.noalias() = Rinv_ * z;
  g_dot.noalias() = Rinv_dot_ * z;
  g_dot.noalias() += Rinv_ * Yda_l;
  auto pinv = jbar_pinv.template block<N, Mi>(0, o, n, mi);
  auto pinv_dot = jbar_pinv_dot.template block<N, Mi>(0, o, n, mi);
  pinv.noalias() = g * a_l.transpose();
  pinv_dot.noalias() = g_dot * a_l.transpose();
  pinv_dot.noalias() += g * Kpd_a.transpose();
  out.rank_one[i] = 1;
  auto factor = [&](int c) { return out.rank_one_task.col(c).template segment<Mi>(o, mi); };
  factor(0) = u;
  factor(1) = a_l;
  factor(2) = Kpd_a;
  factor(3) = nu;

  // (6): with the ranks adding up to n, Q_i = Q̇_i = 0 (Proposition 3);
  // otherwise (the ranks above fell short of n − 1) S = Y_i u/√λ = z
  S_[i].col(0) = z;
  if (out.total_rank >= n) {
    Q_[i + 1].setZero();
    qdot_step_[i + 1] = RateStep::kZero;
  } else {
    qdot_step_[i + 1] = RateStep::kUpdate;
    if (i + 1 < r)
      update_projector(i, 1);
    else
      last_rank_ = 1;
  }

  // Π_i Y_iᵀ = a zᵀ and the truncated J̄_i = Π_i Y_iᵀ R = a (Rᵀ z)ᵀ
  Eigen::Map<Eigen::Matrix<double, Mi, N>> PiYt(PiYt_[i].data(), mi, n);
  auto jbar = out.jbar.template block<Mi, N>(o, 0, mi, n);
  auto Rtz = one_dof_.col(4);
  Rtz.noalias() = R_.transpose() * z;
  PiYt.noalias() = a * z.transpose();
  jbar.noalias() = a * Rtz.transpose();
  free = std::max(free - 1, 0);  // nothing left to remove from the basis
}

template <int N>
void HierarchyKernel<N>::update_projector(int i, int rank) {
  // S Sᵀ = Y_i K_i⁺ Y_iᵀ as `rank` outer products s_k s_kᵀ, S_ as decompose_task()
  // left it: Y_i U_𝓡 Λ_𝓡^(−1/2), Y_i L⁻ᵀ (nothing discarded) or z (one DoF left)
  Q_[i + 1] = Q_[i];
  for (int k = 0; k < rank; ++k) Q_[i + 1].noalias() -= S_[i].col(k) * S_[i].col(k).transpose();
}

template <int N>
void HierarchyKernel<N>::form_qdot(int k) {
  for (; qdot_formed_ < k; ++qdot_formed_) {
    const int j = qdot_formed_;
    switch (qdot_step_[j + 1]) {
      case RateStep::kZero:
        Qdot_[j + 1].setZero();
        break;
      case RateStep::kCopy:
        Qdot_[j + 1] = Qdot_[j];
        break;
      case RateStep::kUpdate:
        with_task_dim(layout_.dims[j],
                      [&](auto dim) { update_projector_dot<decltype(dim)::value>(j); });
        break;
    }
  }
}

template <int N>
template <int Mi>
void HierarchyKernel<N>::update_projector_dot(int j) {
  using MatNM = Eigen::Matrix<double, N, Mi>;
  const int n = dof_, mj = layout_.dims[j];
  const Eigen::Map<const MatNM> Y(Y_[j].data(), n, mj), Yd(Ydot_[j].data(), n, mj),
      W(W_[j].data(), n, mj), Wd(Wdot_[j].data(), n, mj);
  Qdot_[j + 1] = Qdot_[j];
  subtract_product(Qdot_[j + 1], Wd, Y.transpose());
  subtract_product(Qdot_[j + 1], W, Yd.transpose());
}

template <int N>
template <int Mi>
void HierarchyKernel<N>::subtract_rate_along(int j, const Eigen::Ref<const VecN>& z,
                                             Eigen::Ref<VecN> zdot) {
  using MatNM = Eigen::Matrix<double, N, Mi>;
  const int n = dof_, mj = layout_.dims[j];
  const Eigen::Map<const MatNM> Y(Y_[j].data(), n, mj), Yd(Ydot_[j].data(), n, mj),
      W(W_[j].data(), n, mj), Wd(Wdot_[j].data(), n, mj);
  // (Ẇ_j Y_jᵀ + W_j Ẏ_jᵀ) z as two products through an m_j-vector
  auto t = scratch_rows_.col(0).template head<Mi>(mj);
  t.noalias() = Y.transpose() * z;
  zdot.noalias() -= Wd * t;
  t.noalias() = Yd.transpose() * z;
  zdot.noalias() -= W * t;
}

template <int N>
template <typename Retained>
void HierarchyKernel<N>::remove_from_basis(const Retained& S, int free) {
  // The retained directions of the task, the columns of S (independent, within
  // range(Z)), in the coordinates of Z: C = Zᵀ S (free×rank). Householder
  // reflections H with Hᵀ C = [R; 0] give Z H, whose first `rank` columns span
  // them and whose last free − rank columns span what is left.
  const int rank = static_cast<int>(S.cols());
  auto C = C_.topLeftCorner(free, rank);
  const int first = dof_ - free;  // Z = Z_.rightCols(free) starts at this column
  for (int k = 0; k < rank; ++k)
    for (int j = 0; j < free; ++j) C(j, k) = Z_.col(first + j).dot(S.col(k));
  // H = E − τ v vᵀ, v = (1, essential), applied to the columns of C right of k
  // and to the columns k… of Z, one n-vector at a time (fixed size)
  for (int k = 0; k < rank; ++k) {
    auto column = C.col(k).tail(free - k);
    double tau = 0.0, beta = 0.0;
    column.makeHouseholderInPlace(tau, beta);
    const auto essential = column.tail(free - k - 1);
    for (int c = k + 1; c < rank; ++c) {
      auto target = C.col(c).tail(free - k);
      const double h = tau * (target(0) + essential.dot(target.tail(free - k - 1)));
      target(0) -= h;
      target.tail(free - k - 1) -= h * essential;
    }
    auto w = nn_.col(0);  // τ Z v
    w = Z_.col(first + k);
    for (int j = 0; j < free - k - 1; ++j) w += essential(j) * Z_.col(first + k + 1 + j);
    w *= tau;
    Z_.col(first + k) -= w;
    for (int j = 0; j < free - k - 1; ++j) Z_.col(first + k + 1 + j) -= essential(j) * w;
  }
}

template <int N>
void HierarchyKernel<N>::update_basis(int i) {
  // in the order of the stack, as each task's S is a basis within the Z it came after
  for (; basis_done_ < i; ++basis_done_) {
    const int j = basis_done_;
    if (basis_rank_[j] > 0) remove_from_basis(S_[j].leftCols(basis_rank_[j]), basis_free_[j]);
  }
}

template <int N>
void HierarchyKernel<N>::jbar_dot(const StackDecomposition& out,
                                  Eigen::Ref<Eigen::MatrixXd> dst) const {
  // d(Π_i Y_iᵀ R) = (Π̇_i Y_iᵀ + Π_i Ẏ_iᵀ + Π_i Y_iᵀ X) R, as Ṙ = X R
  for (int i = 0; i < layout_.count(); ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    auto rows = dst.middleRows(o, mi);
    if (out.ranks[i] == 0) {
      rows.setZero();
      continue;
    }
    auto Bd = jbar_dot_rows_.topRows(mi);
    set_product(Bd, out.Pi_dot.block(o, o, mi, mi), Y_[i].transpose());
    add_product(Bd, out.Pi.block(o, o, mi, mi), Ydot_[i].transpose());
    add_product(Bd, PiYt_[i], X_);
    set_product(rows, Bd, R_);
  }
}

template <int N>
void HierarchyKernel<N>::complete_projectors() {
  if (last_rank_ > 0) update_projector(layout_.count() - 1, last_rank_);
  last_rank_ = 0;
}

template <int N>
Eigen::MatrixXd HierarchyKernel<N>::projector(int i) {
  // P_i = R⁻¹ Q_i R
  complete_projectors();
  return Rinv_ * Q_.at(i) * R_;
}

template <int N>
Eigen::MatrixXd HierarchyKernel<N>::projector_dot(int i) {
  // d(R⁻¹ Q R) = d(R⁻¹) Q R + R⁻¹ Q̇ R + R⁻¹ Q X R
  complete_projectors();
  const MatNN& Q = Q_.at(i);  // throws for an i out of range, before form_qdot() reads it
  form_qdot(i);
  return Rinv_dot_ * Q * R_ + Rinv_ * Qdot_[i] * R_ + Rinv_ * Q * X_ * R_;
}

}  // namespace hitrack::detail
