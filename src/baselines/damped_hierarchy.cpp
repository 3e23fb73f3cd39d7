#include "hitrack/baselines/damped_hierarchy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hitrack {

namespace {
StackLayout small_tasks(StackLayout layout) {
  for (int d : layout.dims)
    if (d > 8)
      throw std::invalid_argument("the damped hierarchy takes tasks of up to 8 rows, got one of " +
                                  std::to_string(d));
  return layout;
}
}  // namespace

DampedHierarchy::DampedHierarchy(int dof, StackLayout layout, double band, double max_damping,
                                 bool derivatives)
    : TaskSpaceDecomposition(dof, small_tasks(std::move(layout))),
      band_(band),
      max_damping_(max_damping),
      derivatives_(derivatives),
      llt_(dof) {
  for (int d : layout_.dims) inverse_.emplace_back(d, band, max_damping, !derivatives);
  for (Eigen::MatrixXd* A : {&W_, &W_dot_, &P_, &P_dot_, &N_, &N_dot_, &nn_}) A->setZero(dof, dof);
  for (Eigen::MatrixXd* A : {&jbar_, &jbar_dot_, &jw_, &jw_dot_}) A->setZero(8, dof);
  for (Eigen::MatrixXd* A : {&K_, &K_dot_, &G_, &G_dot_}) A->setZero(8, 8);
}

bool DampedHierarchy::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                              const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                              const Eigen::Ref<const Eigen::MatrixXd>& J,
                              const Eigen::Ref<const Eigen::MatrixXd>& Jdot) {
  StackDecomposition& out = result_;
  out.jbar_pinv.setZero();
  out.jbar_pinv_dot.setZero();
  out.Pi.setZero();
  out.Pi_dot.setZero();
  out.total_rank = 0;
  damped_ = 0;
  llt_.compute(M);
  if (llt_.info() != Eigen::Success || !M.allFinite()) {
    out.jbar.setZero();
    std::fill(out.ranks.begin(), out.ranks.end(), 0);
    return false;
  }
  // W = M⁻¹, Ẇ = −W Ṁ W
  W_.setIdentity();
  llt_.solveInPlace(W_);
  nn_.noalias() = Mdot * W_;
  W_dot_.noalias() = -W_ * nn_;
  P_.setIdentity();
  P_dot_.setZero();
  const double e2 = band_ * band_;
  int total = 0;
  for (int i = 0; i < layout_.count(); ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    auto Jb = jbar_.topRows(mi), Jb_dot = jbar_dot_.topRows(mi);
    auto JW = jw_.topRows(mi), JW_dot = jw_dot_.topRows(mi);
    auto K = K_.topLeftCorner(mi, mi), K_dot = K_dot_.topLeftCorner(mi, mi);
    auto G = G_.topLeftCorner(mi, mi), G_dot = G_dot_.topLeftCorner(mi, mi);
    Jb.noalias() = J.middleRows(o, mi) * P_;  // (5)
    if (derivatives_) {
      Jb_dot.noalias() = Jdot.middleRows(o, mi) * P_;
      Jb_dot.noalias() += J.middleRows(o, mi) * P_dot_;
    }
    out.jbar.middleRows(o, mi) = Jb;
    // the floor of "no direction" relative to the task before projection
    // (directions a higher task took leave only round-off behind)
    JW.noalias() = J.middleRows(o, mi) * W_;
    const double unprojected_trace = JW.cwiseProduct(J.middleRows(o, mi)).sum();
    JW.noalias() = Jb * W_;
    K.noalias() = JW * Jb.transpose();
    DampedGramInverse& inv = inverse_[i];
    inv.decompose(K, unprojected_trace);
    out.ranks[i] = inv.rank();
    damped_ += inv.damped();
    double retained = std::numeric_limits<double>::infinity(), discarded = 0.0;
    // over the directions above round-off (the first rank() eigenvalues), as
    // the truncated hierarchy reports them
    for (int a = 0; a < inv.rank(); ++a) {
      const double mu = inv.eigenvalues()(a), sigma = std::sqrt(std::max(mu, 0.0));
      if (mu >= e2)
        retained = std::min(retained, sigma);
      else
        discarded = std::max(discarded, sigma);
    }
    out.smallest_retained[i] = retained;
    out.largest_discarded[i] = discarded;
    if (inv.rank() == 0) continue;  // nothing to invert, nothing taken from P
    total += inv.rank();
    auto Jp = out.jbar_pinv.middleCols(o, mi), Jp_dot = out.jbar_pinv_dot.middleCols(o, mi);
    inv.inverse(G);
    inv.projector(out.Pi.block(o, o, mi, mi));
    Jp.noalias() = JW.transpose() * G;  // J̄^# = W J̄ᵀ K^#
    if (!derivatives_) {                // (6) alone: P ← P − P J̄^# J̄
      N_.noalias() = Jp * Jb;
      nn_.noalias() = P_ * N_;
      P_ -= nn_;
      continue;
    }
    // K̇ = (d(J̄) W + J̄ Ẇ) J̄ᵀ + J̄ W d(J̄)ᵀ
    JW_dot.noalias() = Jb_dot * W_;
    JW_dot.noalias() += Jb * W_dot_;
    K_dot.noalias() = JW_dot * Jb.transpose();
    K_dot.noalias() += JW * Jb_dot.transpose();
    inv.derivatives(K_dot, G_dot, out.Pi_dot.block(o, o, mi, mi));
    // d(J̄^#) = (d(J̄) W + J̄ Ẇ)ᵀ K^# + W J̄ᵀ d(K^#)
    Jp_dot.noalias() = JW_dot.transpose() * G;
    Jp_dot.noalias() += JW.transpose() * G_dot;
    // (6) and its derivative: N = J̄^# J̄, P ← P − P N, Ṗ ← Ṗ − Ṗ N − P Ṅ
    N_.noalias() = Jp * Jb;
    N_dot_.noalias() = Jp_dot * Jb;
    N_dot_.noalias() += Jp * Jb_dot;
    nn_.noalias() = P_dot_ * N_;
    nn_.noalias() += P_ * N_dot_;
    P_dot_ -= nn_;
    nn_.noalias() = P_ * N_;
    P_ -= nn_;
  }
  out.total_rank = std::min(total, dof_);
  return true;
}

}  // namespace hitrack
