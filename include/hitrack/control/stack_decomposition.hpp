#pragma once
// What a control law needs to know about the task stack at one instant, and the
// interface of the algorithms that compute it from (M, Ṁ, J, J̇).
//
// Notation (r tasks, task i of dimension m_i, m = Σ m_i, n joints):
//   J̄     m×n   stacked dynamically consistent Jacobians J̄_i = J_i P_{i−1}   (5)
//   J̄⁺    n×m   [J̄_1⁺ … J̄_r⁺], the WMPI of J̄ with weights (E, M)         (13)
//   Π     m×m   J̄ J̄⁺ = diag(J̄_i J̄_i⁺), the projector of Proposition 5
// and the exact time derivatives of J̄⁺ and Π along the current motion (what
// the control laws need; Hierarchy::jbar_dot() gives d(J̄) on request).
// The transformation of (15), T (m×m, lower block-triangular, T_ij = J_i J̄_j⁺
// for i > j, T_ii = E), is a function of J and J̄⁺: the laws apply T⁻¹ by block
// forward substitution and never form it; form_transformation() does, for
// analysis and tests.
// A task of rank 0 has J̄_i, J̄_i⁺, d(J̄_i⁺), Π_i and Π̇_i all zero.

#include <vector>

#include <Eigen/Core>

namespace hitrack {

struct StackDecomposition {
  Eigen::MatrixXd jbar;                      // m×n
  Eigen::MatrixXd jbar_pinv, jbar_pinv_dot;  // n×m
  Eigen::MatrixXd Pi, Pi_dot;                // m×m
  std::vector<int> ranks;                    // rank of each J̄_i
  /// Per task: the smallest singular value kept and the largest one discarded
  /// by the truncation (of the M-weighted J̄_i R⁻¹), to see how close each task
  /// comes to the threshold. +inf / 0 where there is none.
  std::vector<double> smallest_retained, largest_discarded;
  int total_rank = 0;  // rank of J̄

  void resize(int m, int n, int tasks);
};

/// Sizes of the stack: task dimensions and their row offsets in stacked vectors.
struct StackLayout {
  explicit StackLayout(std::vector<int> dims);
  std::vector<int> dims, offsets;
  int total = 0;
  int count() const { return static_cast<int>(dims.size()); }
};

/// T of (15) and Ṫ = J̇_i J̄_j⁺ + J_i d(J̄_j⁺) below the diagonal blocks (E and 0
/// on them, 0 above), from the stacked J, J̇ (m×n) and a decomposition.
void form_transformation(const StackLayout& layout, const Eigen::Ref<const Eigen::MatrixXd>& J,
                         const Eigen::Ref<const Eigen::MatrixXd>& Jdot,
                         const StackDecomposition& d, Eigen::MatrixXd& T, Eigen::MatrixXd& T_dot);

/// Computes a StackDecomposition. compute() is real-time safe.
class TaskSpaceDecomposition {
 public:
  virtual ~TaskSpaceDecomposition();
  /// M (n×n, SPD), Ṁ = C + Cᵀ, stacked J and J̇ (m×n). Returns false if the
  /// decomposition does not exist at this configuration (for algorithms that
  /// require invertibility); the result is then unspecified but finite.
  virtual bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                       const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                       const Eigen::Ref<const Eigen::MatrixXd>& J,
                       const Eigen::Ref<const Eigen::MatrixXd>& Jdot) = 0;
  const StackDecomposition& result() const { return result_; }
  const StackLayout& layout() const { return layout_; }
  int dof() const { return dof_; }

 protected:
  TaskSpaceDecomposition(int dof, StackLayout layout);
  int dof_;
  StackLayout layout_;
  StackDecomposition result_;
};

}  // namespace hitrack
