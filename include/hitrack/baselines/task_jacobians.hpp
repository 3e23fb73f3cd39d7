#pragma once
// The "decomposition" of a stack without a hierarchy (WeightedTasksLaw): the
// tasks' own Jacobians, J̄ := J, with no inverse and no projector (J̄⁺ = 0,
// Π = E). It reports what the controller's diagnostics show for every
// decomposition: the rank of each J_i and of the stacked J (singular values
// above a round-off floor, 1e-12 of the largest squared), and the singular
// value of each J_i R⁻¹ (M = RᵀR) closest to ε from either side, as Hierarchy
// reports them for J̄_i R⁻¹ (here without a projection: the same numbers for a
// first task, so that a comparison's "full rank" means the same for both).

#include <Eigen/Cholesky>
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
  /// @return true; false if the Cholesky factorisation of M fails.
  /// @realtime
  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

 private:
  double band_;
  std::vector<TruncatedGramPinv> gram_;  // per task
  Eigen::LLT<Eigen::MatrixXd> llt_;      // of M
  Eigen::MatrixXd W_, JW_;               // M⁻¹ (n×n), J_i M⁻¹ (largest m_i × n)
  Eigen::MatrixXd K_, H_;                // largest m_i squared, n×n
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> stacked_;
};

}  // namespace hitrack
