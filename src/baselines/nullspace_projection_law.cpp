#include "hitrack/baselines/nullspace_projection_law.hpp"

namespace hitrack {

NullSpaceProjectionLaw::NullSpaceProjectionLaw(int dof, StackLayout layout,
                                               const std::vector<LawGains>& gains)
    : targets_(layout, gains) {
  qdd_.setZero(dof);
  dq_.setZero(dof);
  base_.setZero(dof);
  r_.setZero(layout.total);
  shares_.setZero(dof, layout.count());
}

void NullSpaceProjectionLaw::set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                                       const Eigen::Ref<const Eigen::MatrixXd>& /*damping*/,
                                       double damping_factor, double /*max_feedback_velocity*/) {
  targets_.set_gains(i, stiffness, damping_factor);
}

void NullSpaceProjectionLaw::evaluate(const StackDecomposition& d, const LawInputs& in,
                                      const LawOutputs& out) {
  targets_.evaluate(in, out);
  const StackLayout& L = targets_.layout();
  const Eigen::VectorXd& a = targets_.targets();
  qdd_.setZero();
  for (int i = 0; i < L.count(); ++i) {
    const int o = L.offsets[i], mi = L.dims[i];
    if (d.ranks[i] == 0) {
      shares_.col(i).setZero();
      continue;
    }
    // q̈_i = q̈_{i−1} + J̄_i^# (a_i − J_i q̈_{i−1})
    auto r = r_.segment(o, mi);
    r = a.segment(o, mi);
    r.noalias() -= in.J->middleRows(o, mi) * qdd_;
    dq_.noalias() = d.jbar_pinv.middleCols(o, mi) * r;
    qdd_ += dq_;
    shares_.col(i).noalias() = *in.M * dq_;
  }
  // τ = M q̈ + C q̇ + g = base + Σ shares
  base_ = *in.g;
  base_.noalias() += *in.C * *in.qd;
  *out.tau = base_;
  for (int i = 0; i < L.count(); ++i) *out.tau += shares_.col(i);
}

const TorqueLimitReport& NullSpaceProjectionLaw::limit(TorqueLimiter& limiter,
                                                       const StackDecomposition& /*d*/,
                                                       const LawInputs& /*in*/,
                                                       Eigen::Ref<Eigen::VectorXd> tau) {
  return limiter.apply_shares(base_, shares_, tau);
}

}  // namespace hitrack
