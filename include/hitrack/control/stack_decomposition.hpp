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

/// J̄, J̄⁺, Π and their derivatives for a stack of r tasks (m rows, n joints).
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
  /// Task i of rank 1 given also as outer products, where rank_one[i] is set
  /// (the hierarchy sets it for a task with one DoF left: the joint task of
  /// Fig. 6 and of a pose + posture stack). With n-vectors g, ġ and
  /// m_i-vectors u (unit), h = u/σ (σ the task's singular value), ḣ and ν:
  ///   J̄_i⁺ = g hᵀ,  d(J̄_i⁺) = ġ hᵀ + g ḣᵀ,  Π_i = u uᵀ,  Π̇_i = ν hᵀ + h νᵀ.
  /// The dense blocks above hold the same products, so a law may read either;
  /// TrackingLaw reads these (dot products where the blocks would cost
  /// n×m_i and m_i×m_i products). A decomposition that leaves rank_one[i] 0
  /// leaves the factors of task i unread; one that edits the blocks of a
  /// task must clear its flag.
  std::vector<char> rank_one;      // per task, 1 where the factors are this step's
  Eigen::MatrixXd rank_one_joint;  // n×2r: g_i and ġ_i in columns 2i and 2i + 1
  Eigen::MatrixXd rank_one_task;   // m×4: task i's rows hold u_i, h_i, ḣ_i, ν_i
  /// Per task, 1 where J_i = E and J̇_i = 0 this step (a task over all joints,
  /// x_i = q), as the hierarchy found them: the law's products with J_i, J̇_i
  /// are then copies. 0 where not, or not looked at.
  std::vector<char> joint_space;

  /// Zero matrices of the sizes below, ranks 0, smallest_retained +inf, no
  /// task in rank-one form.
  /// @param m      stacked task rows.
  /// @param n      joints.
  /// @param tasks  r, the number of tasks.
  /// @pre m, n, tasks ≥ 0.
  /// @setup
  void resize(int m, int n, int tasks);
};

/// Sizes of the stack: task dimensions and their row offsets in stacked vectors.
struct StackLayout {
  /// @param dims  m_1 … m_r, in priority order.
  /// @throws std::invalid_argument for no task or a dimension < 1.
  /// @setup
  explicit StackLayout(std::vector<int> dims);
  std::vector<int> dims, offsets;
  int total = 0;
  /// r, the number of tasks.
  /// @realtime
  int count() const { return static_cast<int>(dims.size()); }
};

/// T of (15) and Ṫ = J̇_i J̄_j⁺ + J_i d(J̄_j⁺) below the diagonal blocks (E and 0
/// on them, 0 above), from the stacked J, J̇ (m×n) and a decomposition. For
/// analysis and tests: the control laws never form T.
/// @param layout  the stack's task dimensions.
/// @param J       stacked task Jacobians, m×n.
/// @param Jdot    their time derivatives, m×n.
/// @param d       a decomposition computed for this J (its J̄⁺ and d(J̄⁺), n×m).
/// @param T       output, m×m (resized if needed).
/// @param T_dot   output Ṫ, m×m (resized if needed).
/// @setup Allocates unless T and T_dot are already m×m.
void form_transformation(const StackLayout& layout, const Eigen::Ref<const Eigen::MatrixXd>& J,
                         const Eigen::Ref<const Eigen::MatrixXd>& Jdot, const StackDecomposition& d,
                         Eigen::MatrixXd& T, Eigen::MatrixXd& T_dot);

/// Computes a StackDecomposition. compute() is real-time safe; the accessors
/// are too.
class TaskSpaceDecomposition {
 public:
  virtual ~TaskSpaceDecomposition();
  /// Decomposes the stack at the current instant into result().
  /// @param M     joint-space inertia, n×n, symmetric positive definite.
  /// @param Mdot  Ṁ = C + Cᵀ, n×n.
  /// @param J     stacked task Jacobians, m×n.
  /// @param Jdot  their time derivatives, m×n.
  /// @return false if the decomposition does not exist at this configuration
  ///         (for algorithms that require invertibility); the result is then
  ///         unspecified but finite.
  /// @pre The sizes are those the object was built for (n, m).
  /// @realtime
  virtual bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                       const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                       const Eigen::Ref<const Eigen::MatrixXd>& J,
                       const Eigen::Ref<const Eigen::MatrixXd>& Jdot) = 0;
  /// The last compute()'s decomposition.
  const StackDecomposition& result() const { return result_; }
  /// The stack's task dimensions and offsets.
  const StackLayout& layout() const { return layout_; }
  /// n, the number of joints.
  int dof() const { return dof_; }

 protected:
  /// @param dof     n (≥ 1).
  /// @param layout  the stack's task dimensions.
  /// @throws std::invalid_argument for dof < 1.
  /// @setup
  TaskSpaceDecomposition(int dof, StackLayout layout);
  int dof_;
  StackLayout layout_;
  StackDecomposition result_;
};

}  // namespace hitrack
