#include "hitrack/baselines/nullspace_projection_law.hpp"

namespace hitrack {

NullSpaceProjectionLaw::NullSpaceProjectionLaw(int dof, StackLayout layout,
                                               const std::vector<LawGains>& gains)
    : targets_(layout, gains) {
  qdd_.setZero(dof);
  base_.setZero(dof);
  r_.setZero(layout.total);
  dq_.setZero(dof, layout.count());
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
    auto dq = dq_.col(i);
    if (d.ranks[i] == 0) {
      dq.setZero();
      continue;
    }
    // q̈_i = q̈_{i−1} + J̄_i^# (a_i − J_i q̈_{i−1})
    auto r = r_.segment(o, mi);
    r = a.segment(o, mi);
    r.noalias() -= in.J->middleRows(o, mi) * qdd_;
    dq.noalias() = d.jbar_pinv.middleCols(o, mi) * r;
    qdd_ += dq;
  }
  // τ = M q̈ + C q̇ + g (the per-level shares M Δq̈_i only when scaled, limit())
  base_ = *in.g;
  base_.noalias() += *in.C * *in.qd;
  *out.tau = base_;
  out.tau->noalias() += *in.M * qdd_;
}

const TorqueLimitReport& NullSpaceProjectionLaw::limit(TorqueLimiter& limiter,
                                                       const StackDecomposition& /*d*/,
                                                       const LawInputs& in,
                                                       Eigen::Ref<Eigen::VectorXd> tau) {
  if (limiter.mode() != TorqueLimitMode::scale) return limiter.apply_clip(tau);
  shares_.noalias() = *in.M * dq_;  // share_i = M Δq̈_i
  return limiter.apply_shares(base_, shares_, tau);
}

}  // namespace hitrack
