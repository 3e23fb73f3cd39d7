#pragma once
// The recursive dynamically consistent hierarchy of Section IV-A, with the
// truncated weighted Moore–Penrose inverse A⁺ = A†_{E,M} of eq. (2):
//
//   P_0 = E,   J̄_i = J_i P_{i−1}   (5),   P_i = P_{i−1}(E − J̄_i⁺ J̄_i)   (6)
//   J̄_i⁺ = R⁻¹ (J̄_i R⁻¹)⁺_ε  with M = RᵀR (Cholesky), ε the SVD threshold.
//
// The discarded singular values count as zero: the J̄_i this class returns is
// the truncated Π_i J̄_i (Π_i = J̄_i J̄_i⁺), for which Propositions 2 and 5 hold
// exactly; P_i, J̄_i⁺ and Π_i do not depend on that choice.
//
// Singular directions of J̄_i simply give singular values ≤ ε, dropped by the
// truncation; P_i then keeps them for the tasks below (no reordering). Once P_i
// is zero (the tasks above use up all n DoF, Proposition 3) the remaining tasks
// have J̄ = J̄⁺ = 0 and are skipped without an SVD.
//
// How it is computed. In the coordinates weighted by R (M = RᵀR, Cholesky),
// P_{i−1} becomes the orthogonal projector Q_{i−1} = R P_{i−1} R⁻¹ and
//   B_i = J_i R⁻¹,  Y_i = Q_{i−1} B_iᵀ (= (J̄_i R⁻¹)ᵀ),  K_i = Y_iᵀ Y_i (m_i×m_i),
//   (J̄_i R⁻¹)⁺_ε = Y_i K_i⁺   with K_i⁺ truncated at ε² (TruncatedGramPinv),
//   J̄_i⁺ = R⁻¹ Y_i K_i⁺,  Q_i = Q_{i−1} − Y_i K_i⁺ Y_iᵀ   (6),  Π_i = K_i K_i⁺.
// Every per-task eigenproblem is m_i×m_i and every product O(n² m_i), so a
// step costs O(n² m) plus the small eigenproblems, instead of an n×n SVD and
// n×n×n projector products per task. (Squaring singular values into K keeps
// ε-level truncation exact to round-off; it only raises the round-off floor of
// the rank to about √(n·u)·‖J_i R⁻¹‖, see compute().)
//
// Time derivatives are exact at the current instant (no differencing):
//   Ṁ = C + Cᵀ;  X = Ṙ R⁻¹ = Φ(R⁻ᵀ Ṁ R⁻¹), Φ = upper triangle with halved diagonal;
//   d(R⁻¹) = −R⁻¹ X;  Ḃ_i = J̇_i R⁻¹ + J_i d(R⁻¹);  Ẏ_i = Q̇_{i−1} B_iᵀ + Q_{i−1} Ḃ_iᵀ;
//   K̇_i = Ẏ_iᵀ Y_i + Y_iᵀ Ẏ_i, d(K_i⁺) and Π̇_i from TruncatedGramPinv;
//   d(J̄_i⁺) = d(R⁻¹) Y_i K_i⁺ + R⁻¹ (Ẏ_i K_i⁺ + Y_i d(K_i⁺));
//   Q̇_i = Q̇_{i−1} − d(Y_i K_i⁺ Y_iᵀ);  J̄_i = Π_i Y_iᵀ R, d(J̄_i) by the product rule
//   (on request: jbar_dot()).
// A task whose Jacobian is exactly zero (a gated-off chart) is skipped like a
// Proposition-3 task. A task with more rows than the freedom left, d = n − Σ
// ranks (typically the final joint task, m_i = n, d ≪ n), gets its spectrum
// from the d×d matrix (B_i Z)ᵀ(B_i Z) instead of the m_i×m_i K_i, Z (n×d) an
// orthonormal basis of range(Q_{i−1}), and, as Q_{i−1} = Z Zᵀ, forms its
// products with Y_i = Z (B_i Z)ᵀ at rank d. Z is formed only for such a task
// (Householder reflections remove the retained directions of the tasks above);
// with d = 1 and an m_i the kernel is compiled for (1, 2, 3, 6, n) its one
// column z comes from Q_{i−1} = z zᵀ instead, and Q̇_{i−1} B_iᵀ from
// ż = Q̇_{i−1} z, since Q̇_{i−1} = ż zᵀ + z żᵀ. Each Q̇_i is formed only when a
// task below or projector_dot() reads it. A task with ‖Y_i‖_F < ε has rank 0
// from its eigenvalues alone. T of (15) is not formed: the laws apply T⁻¹ by
// forward substitution (form_transformation()).

#include <memory>

#include "hitrack/control/stack_decomposition.hpp"

namespace hitrack {

namespace detail {
class HierarchyKernelBase;
}

/// The truncated dynamically consistent hierarchy (5), (6) with the WMPI (2):
/// the decomposition of the proposed controller. The accessors are real-time
/// safe except projector() and projector_dot(), which allocate.
class Hierarchy final : public TaskSpaceDecomposition {
 public:
  /// Which compiled form of the computation runs (both compute the same
  /// thing): `automatic` takes one compiled for the robot's n where the
  /// library has it (n = 6, 7; docs/performance.md compares the two), and the
  /// run-time-size one otherwise; `dynamic` always the latter (to compare them).
  enum class Kernel { automatic, dynamic };

  /// Sizes the workspace for n joints and the stack's layout.
  /// @param dof        n, the number of joints (≥ 1).
  /// @param layout     the task dimensions m_i (each ≥ 1) and their offsets.
  /// @param threshold  ε of the truncated SVD (footnote 7: 0.05), ≥ 0; applied to
  ///                   the singular values of J̄_i R⁻¹ (M = RᵀR).
  /// @param kernel     which compiled form runs (both compute the same thing).
  /// @throws std::invalid_argument for dof < 1, an empty stack, a task of
  ///         dimension < 1 or a threshold that is negative or NaN.
  /// @setup
  Hierarchy(int dof, StackLayout layout, double threshold = 0.05,
            Kernel kernel = Kernel::automatic);
  ~Hierarchy() override;

  /// Decomposes the stack at the current instant into result().
  ///
  /// Ṁ must be symmetric (it is C + Cᵀ); the whole matrix is read, while only
  /// the lower triangle of M is (Cholesky).
  /// @param M     joint-space inertia, n×n, symmetric positive definite.
  /// @param Mdot  Ṁ = C + Cᵀ, n×n, symmetric.
  /// @param J     the stacked task Jacobians J_i, m×n.
  /// @param Jdot  their time derivatives J̇_i, m×n.
  /// @return true; false, with result() unspecified, if the Cholesky
  ///         factorisation of M fails (M not positive definite or not finite).
  /// @pre The sizes are n×n and m×n of the constructor.
  /// @realtime
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

  /// ε, as given to the constructor.
  double threshold() const { return threshold_; }
  /// P_i = R⁻¹ Q_i R (i = 0 … r, P_0 = E), n×n, at the last compute(). For
  /// inspection and tests.
  /// @param i  0 … r (r tasks).
  /// @throws std::out_of_range for i outside 0 … r.
  /// @setup Returns a new n×n matrix.
  Eigen::MatrixXd projector(int i) const;
  /// Ṗ_i, n×n, at the last compute(); as projector().
  /// @param i  0 … r (r tasks).
  /// @throws std::out_of_range for i outside 0 … r.
  /// @setup Returns a new n×n matrix.
  Eigen::MatrixXd projector_dot(int i) const;
  /// d(J̄)/dt (m×n, of the truncated J̄ in result()) at the last compute(),
  /// written into `out`. Formed on request: no control law needs it, and it
  /// would be an eighth of a step.
  /// @param out  output, m×n.
  /// @pre compute() has run; `out` is m×n.
  /// @realtime
  void jbar_dot(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// Number of tasks the last compute() decomposed (the others were skipped:
  /// no DoF left (Proposition 3) or an exactly zero Jacobian).
  int decomposed_tasks() const;
  /// How many of those took their spectrum from the d×d factor problem.
  int factored_tasks() const;
  /// How many of those had nothing left above ε (‖J̄_i R⁻¹‖_F < ε: rank 0 from
  /// the eigenvalues alone).
  int spent_tasks() const;
  /// The n the running kernel was compiled for, or -1 (Eigen::Dynamic) for
  /// the run-time-size kernel.
  int compiled_dof() const;

 private:
  double threshold_;
  std::unique_ptr<detail::HierarchyKernelBase> kernel_;
};

}  // namespace hitrack
