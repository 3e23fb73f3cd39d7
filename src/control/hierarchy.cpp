#include "hitrack/hierarchy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hitrack {

Hierarchy::Hierarchy(int dof, StackLayout layout, double threshold)
    : TaskSpaceDecomposition(dof, std::move(layout)), threshold_(threshold), llt_(dof) {
  if (!(threshold >= 0.0))
    throw std::invalid_argument("the SVD threshold must be >= 0, got " + std::to_string(threshold));
  const int n = dof, r = layout_.count();
  for (Eigen::MatrixXd* A : {&R_, &Rinv_, &Rinv_dot_, &X_, &nn_}) A->setZero(n, n);
  R_.setIdentity();
  Rinv_.setIdentity();
  Q_.assign(r + 1, Eigen::MatrixXd::Zero(n, n));
  Qdot_.assign(r + 1, Eigen::MatrixXd::Zero(n, n));
  Q_[0].setIdentity();
  for (int i = 0; i < r; ++i) {
    const int mi = layout_.dims[i];
    gram_.emplace_back(mi);
    for (auto* v : {&B_, &Bdot_}) v->emplace_back(Eigen::MatrixXd::Zero(mi, n));
    for (auto* v : {&Y_, &Ydot_, &W_, &Wdot_}) v->emplace_back(Eigen::MatrixXd::Zero(n, mi));
    for (auto* v : {&K_, &Kdot_, &Kp_, &Kpdot_}) v->emplace_back(Eigen::MatrixXd::Zero(mi, mi));
  }
}

void Hierarchy::clear_task(int i) {
  StackDecomposition& out = result_;
  const int o = layout_.offsets[i], mi = layout_.dims[i];
  out.jbar.middleRows(o, mi).setZero();
  out.jbar_dot.middleRows(o, mi).setZero();
  out.jbar_pinv.middleCols(o, mi).setZero();
  out.jbar_pinv_dot.middleCols(o, mi).setZero();
  out.Pi.block(o, o, mi, mi).setZero();
  out.Pi_dot.block(o, o, mi, mi).setZero();
  out.ranks[i] = 0;
  out.smallest_retained[i] = std::numeric_limits<double>::infinity();
  out.largest_discarded[i] = 0.0;
  Q_[i + 1] = Q_[i];
  Qdot_[i + 1] = Qdot_[i];
}

bool Hierarchy::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                        const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                        const Eigen::Ref<const Eigen::MatrixXd>& J,
                        const Eigen::Ref<const Eigen::MatrixXd>& Jdot) {
  const int n = dof_, r = layout_.count();
  StackDecomposition& out = result_;

  // M = RᵀR; R⁻¹; X = Ṙ R⁻¹ = Φ(R⁻ᵀ Ṁ R⁻¹); d(R⁻¹) = −R⁻¹ X
  llt_.compute(M);
  if (llt_.info() != Eigen::Success) return false;
  R_ = llt_.matrixU();
  Rinv_.setIdentity();
  llt_.matrixU().solveInPlace(Rinv_);
  nn_.noalias() = Mdot * Rinv_;
  X_.noalias() = Rinv_.transpose() * nn_;
  X_.triangularView<Eigen::StrictlyLower>().setZero();
  X_.diagonal() *= 0.5;
  Rinv_dot_.noalias() = -Rinv_ * X_;

  out.total_rank = 0;
  decomposed_ = 0;
  for (int i = 0; i < r; ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    const auto Ji = J.middleRows(o, mi);
    // Proposition 3 (the tasks above use up every DoF: Q_{i−1} = 0) and an
    // exactly zero Jacobian (a gated-off chart) both give J̄_i = J̄_i⁺ = 0.
    if (out.total_rank >= n || Ji.isZero(0.0)) {
      clear_task(i);
      continue;
    }
    ++decomposed_;
    const Eigen::MatrixXd& Q = Q_[i];
    const Eigen::MatrixXd& Qd = Qdot_[i];
    Eigen::MatrixXd &B = B_[i], &Bd = Bdot_[i], &Y = Y_[i], &Yd = Ydot_[i];
    Eigen::MatrixXd &K = K_[i], &Kd = Kdot_[i], &Kp = Kp_[i], &Kpd = Kpdot_[i];
    Eigen::MatrixXd &W = W_[i], &Wd = Wdot_[i];

    // B_i = J_i R⁻¹, Ḃ_i; Y_i = Q_{i−1} B_iᵀ = (J̄_i R⁻¹)ᵀ (5), Ẏ_i
    B.noalias() = Ji * Rinv_;
    Bd.noalias() = Jdot.middleRows(o, mi) * Rinv_;
    Bd.noalias() += Ji * Rinv_dot_;
    Y.noalias() = Q * B.transpose();
    Yd.noalias() = Qd * B.transpose();
    Yd.noalias() += Q * Bd.transpose();

    // K_i = Y_iᵀ Y_i, K̇_i; the truncation at ε² of K_i is that of J̄_i R⁻¹ at ε.
    // Round-off floor: eigenvalues of K_i below max(m_i, n)·u·‖J_i R⁻¹‖² are
    // indistinguishable from zero (J̄_i is pure round-off once Q_{i−1} ≈ 0).
    K.noalias() = Y.transpose() * Y;
    Kpd.noalias() = Yd.transpose() * Y;
    Kd = Kpd + Kpd.transpose();
    TruncatedGramPinv& g = gram_[i];
    g.decompose(K);
    const double largest = std::max(B.squaredNorm(), g.eigenvalues()(0));
    const double floor = std::max(mi, n) * std::numeric_limits<double>::epsilon() * largest;
    const int rank = g.truncate(std::max(threshold_ * threshold_, floor));
    out.ranks[i] = rank;
    out.smallest_retained[i] = rank > 0 ? std::sqrt(g.eigenvalues()(rank - 1))
                                        : std::numeric_limits<double>::infinity();
    out.largest_discarded[i] =
        rank < mi && g.eigenvalues()(rank) > floor ? std::sqrt(g.eigenvalues()(rank)) : 0.0;
    if (rank == 0) {  // everything truncated: as a skipped task, diagnostics kept
      const double retained = out.smallest_retained[i], discarded = out.largest_discarded[i];
      clear_task(i);
      out.smallest_retained[i] = retained;
      out.largest_discarded[i] = discarded;
      continue;
    }
    out.total_rank += rank;

    // K_i⁺, d(K_i⁺), Π_i = K_i K_i⁺ and Π̇_i; the off-diagonal blocks of Π vanish by (10)
    auto Pi = out.Pi.block(o, o, mi, mi);
    auto Pi_dot = out.Pi_dot.block(o, o, mi, mi);
    g.pinv(Kp);
    g.projector(Pi);
    g.derivatives(Kd, Kpd, Pi_dot);

    // (J̄_i R⁻¹)⁺ = Y_i K_i⁺ and its derivative; J̄_i⁺ = R⁻¹ Y_i K_i⁺ (2)
    W.noalias() = Y * Kp;
    Wd.noalias() = Yd * Kp;
    Wd.noalias() += Y * Kpd;
    auto pinv = out.jbar_pinv.middleCols(o, mi);
    auto pinv_dot = out.jbar_pinv_dot.middleCols(o, mi);
    pinv.noalias() = Rinv_ * W;
    pinv_dot.noalias() = Rinv_dot_ * W;
    pinv_dot.noalias() += Rinv_ * Wd;

    // (6) in weighted coordinates: Q_i = Q_{i−1} − Y_i K_i⁺ Y_iᵀ, Q̇_i; both kept
    // exactly symmetric
    nn_.noalias() = W * Y.transpose();
    Q_[i + 1] = Q;
    Q_[i + 1].noalias() -= 0.5 * (nn_ + nn_.transpose());
    nn_.noalias() = Wd * Y.transpose();
    nn_.noalias() += W * Yd.transpose();
    Qdot_[i + 1] = Qd;
    Qdot_[i + 1].noalias() -= 0.5 * (nn_ + nn_.transpose());

    // The discarded singular values are treated as zero (Section IV-A), so the
    // J̄_i handed on is the truncated one, Π_i J̄_i = Π_i Y_iᵀ R. With it
    // Propositions 2 and 5 hold exactly (e.g. J̄_j J̄_i⁺ = 0, s = Π s), not only
    // up to the discarded values; P_i, J̄_i⁺ and Π_i are the same for both.
    // d(Π_i Y_iᵀ R) = (Π̇_i Y_iᵀ + Π_i Ẏ_iᵀ + Π_i Y_iᵀ X) R, as Ṙ = X R.
    B.noalias() = Pi * Y.transpose();
    Bd.noalias() = Pi_dot * Y.transpose();
    Bd.noalias() += Pi * Yd.transpose();
    Bd.noalias() += B * X_;
    out.jbar.middleRows(o, mi).noalias() = B * R_;
    out.jbar_dot.middleRows(o, mi).noalias() = Bd * R_;
  }

  // (15): T_ij = J_i J̄_j⁺ below the diagonal blocks, E on them, 0 above.
  out.T.noalias() = J * out.jbar_pinv;
  out.T_dot.noalias() = Jdot * out.jbar_pinv;
  out.T_dot.noalias() += J * out.jbar_pinv_dot;
  for (int i = 0; i < r; ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    const int rest = layout_.total - o;
    out.T.block(o, o, mi, rest).setZero();
    out.T.block(o, o, mi, mi).setIdentity();
    out.T_dot.block(o, o, mi, rest).setZero();
  }
  return true;
}

Eigen::MatrixXd Hierarchy::projector(int i) const {
  // P_i = R⁻¹ Q_i R
  return Rinv_ * Q_.at(i) * R_;
}

Eigen::MatrixXd Hierarchy::projector_dot(int i) const {
  // d(R⁻¹ Q R) = d(R⁻¹) Q R + R⁻¹ Q̇ R + R⁻¹ Q X R
  const Eigen::MatrixXd& Q = Q_.at(i);
  return Rinv_dot_ * Q * R_ + Rinv_ * Qdot_.at(i) * R_ + Rinv_ * Q * X_ * R_;
}

}  // namespace hitrack
