#pragma once
// The "decomposition" of a stack without a hierarchy (WeightedTasksLaw): the
// tasks' own Jacobians, J̄ := J, with no inverse and no projector (J̄⁺ = 0,
// Π = E). It reports what the controller's diagnostics show for every
// decomposition: the rank of each J_i and of the stacked J (singular values
// above a round-off floor, 1e-12 of the largest squared), and the singular
// value of each J_i closest to ε from either side, as Hierarchy reports them
// for J̄_i R⁻¹ (here unweighted, as the weighted least squares sees them).

#include <Eigen/Eigenvalues>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/math/truncated_gram_pinv.hpp"

namespace hitrack {

/// J̄ = J with ranks (see the header comment).
class TaskJacobians final : public TaskSpaceDecomposition {
 public:
  /// @param dof     n (≥ 1).
  /// @param layout  the task dimensions.
  /// @param band    ε for smallest_retained / largest_discarded (≥ 0).
  /// @setup
  TaskJacobians(int dof, StackLayout layout, double band);
  /// @return true (false only for a non-finite M).
  /// @realtime
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

 private:
  double band_;
  std::vector<TruncatedGramPinv> gram_;  // per task
  Eigen::MatrixXd K_, H_;                // 8×8 scratch ... m_i×m_i, n×n
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> stacked_;
};

}  // namespace hitrack
