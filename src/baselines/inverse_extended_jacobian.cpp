#include "hitrack/baselines/inverse_extended_jacobian.hpp"

#include <cmath>
#include <stdexcept>

namespace hitrack {

namespace {
StackLayout square_layout(int dof, StackLayout layout) {
  if (layout.total != dof)
    throw std::invalid_argument(
        "the controller of Dietrich and Ott (2020) needs a square extended Jacobian: total task "
        "dimension m = " +
        std::to_string(layout.total) +
        " must equal the number of joints n = " + std::to_string(dof));
  return layout;
}
}  // namespace

InverseExtendedJacobian::InverseExtendedJacobian(int dof, StackLayout layout,
                                                 double singular_tolerance)
    : TaskSpaceDecomposition(dof, square_layout(dof, layout)),
      exact_(dof, layout, 0.0),
      lu_(dof),
      singular_tolerance_(singular_tolerance),
      nn_(Eigen::MatrixXd::Zero(dof, dof)),
      jbar_dot_(Eigen::MatrixXd::Zero(dof, dof)) {
  if (!(singular_tolerance >= 0.0)) throw std::invalid_argument("singular_tolerance must be >= 0");
}

bool InverseExtendedJacobian::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                      const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                                      const Eigen::Ref<const Eigen::MatrixXd>& J,
                                      const Eigen::Ref<const Eigen::MatrixXd>& Jdot) {
  if (!exact_.compute(M, Mdot, J, Jdot)) return false;
  StackDecomposition& out = result_;
  const StackDecomposition& ex = exact_.result();
  out.jbar = ex.jbar;
  out.ranks = ex.ranks;
  out.smallest_retained = ex.smallest_retained;
  out.largest_discarded = ex.largest_discarded;
  // J̄⁻¹, and the reciprocal condition number 1/(‖J̄‖₁‖J̄⁻¹‖₁) from it (exact in
  // the 1-norm; Eigen's rcond() estimate allocates, this does not)
  lu_.compute(out.jbar);
  nn_.setIdentity();
  out.jbar_pinv.noalias() = lu_.solve(nn_);
  const double norm = out.jbar.cwiseAbs().colwise().sum().maxCoeff();
  const double inverse_norm = out.jbar_pinv.cwiseAbs().colwise().sum().maxCoeff();
  rcond_ = (std::isfinite(inverse_norm) && norm > 0.0) ? 1.0 / (norm * inverse_norm) : 0.0;
  if (!(rcond_ >= singular_tolerance_)) {
    out.jbar_pinv.setZero();  // keep the result finite
    return false;
  }
  out.total_rank = dof_;
  // d(J̄⁻¹) = −J̄⁻¹ d(J̄) J̄⁻¹
  exact_.jbar_dot(jbar_dot_);
  nn_.noalias() = jbar_dot_ * out.jbar_pinv;
  out.jbar_pinv_dot.noalias() = -out.jbar_pinv * nn_;
  // Π = E (T = J J̄⁻¹ is applied by the law, see form_transformation)
  out.Pi.setIdentity();
  out.Pi_dot.setZero();
  return true;
}

}  // namespace hitrack
