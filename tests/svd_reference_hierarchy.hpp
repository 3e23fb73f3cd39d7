#pragma once
// An independent implementation of the hierarchy (5)–(15) for tests: the
// direct transcription of the recursion with n×n projectors and one full SVD of
// the m_i×n matrix J̄_i R⁻¹ per task (TruncatedPinv), as the paper states it.
// hitrack::Hierarchy computes the same quantities in weighted coordinates with
// m_i×m_i eigenproblems; the two must agree to round-off.

#include <limits>
#include <vector>

#include <Eigen/Cholesky>

#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/math/truncated_pinv.hpp"

namespace hitrack::test {

class SvdHierarchy final : public TaskSpaceDecomposition {
 public:
  SvdHierarchy(int dof, StackLayout layout, double threshold)
      : TaskSpaceDecomposition(dof, std::move(layout)), threshold_(threshold), llt_(dof) {
    const int n = dof, r = layout_.count();
    Rinv_.setZero(n, n);
    Rinv_dot_.setZero(n, n);
    S_.setZero(n, n);
    X_.setZero(n, n);
    nn_.setZero(n, n);
    jbar_dot_.setZero(layout_.total, n);
    P_.assign(r + 1, Eigen::MatrixXd::Zero(n, n));
    Pdot_.assign(r + 1, Eigen::MatrixXd::Zero(n, n));
    P_[0].setIdentity();
    for (int i = 0; i < r; ++i) {
      const int mi = layout_.dims[i];
      pinv_.emplace_back(mi, n);
      B_.emplace_back(Eigen::MatrixXd::Zero(mi, n));
      Bdot_.emplace_back(Eigen::MatrixXd::Zero(mi, n));
      Bp_.emplace_back(Eigen::MatrixXd::Zero(n, mi));
      Bpd_.emplace_back(Eigen::MatrixXd::Zero(n, mi));
    }
  }

  bool compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
               const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
               const Eigen::Ref<const Eigen::MatrixXd>& J,
               const Eigen::Ref<const Eigen::MatrixXd>& Jdot) override;

  const Eigen::MatrixXd& projector(int i) const { return P_[i]; }
  const Eigen::MatrixXd& projector_dot(int i) const { return Pdot_[i]; }
  /// d(J̄) of the truncated J̄ (not part of StackDecomposition)
  const Eigen::MatrixXd& jbar_dot() const { return jbar_dot_; }

 private:
  double threshold_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd Rinv_, Rinv_dot_, S_, X_;
  std::vector<Eigen::MatrixXd> P_, Pdot_;
  std::vector<TruncatedPinv> pinv_;
  std::vector<Eigen::MatrixXd> B_, Bdot_, Bp_, Bpd_;
  Eigen::MatrixXd nn_;
  Eigen::MatrixXd jbar_dot_;  // m×n
};

inline bool SvdHierarchy::compute(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
                                  const Eigen::Ref<const Eigen::MatrixXd>& J,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Jdot) {
  const int n = dof_, r = layout_.count();
  StackDecomposition& out = result_;

  // M = RᵀR; R⁻¹ and d(R⁻¹) = −R⁻¹ Φ(R⁻ᵀ Ṁ R⁻¹)
  llt_.compute(M);
  if (llt_.info() != Eigen::Success) return false;
  Rinv_.setIdentity();
  llt_.matrixU().solveInPlace(Rinv_);
  nn_.noalias() = Mdot * Rinv_;
  S_.noalias() = Rinv_.transpose() * nn_;
  X_ = S_.triangularView<Eigen::Upper>();
  X_.diagonal() *= 0.5;
  Rinv_dot_.noalias() = -Rinv_ * X_;

  out.total_rank = 0;
  out.Pi.setZero();
  out.Pi_dot.setZero();
  for (int i = 0; i < r; ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    auto jbar = out.jbar.middleRows(o, mi);
    auto jbar_dot = jbar_dot_.middleRows(o, mi);
    auto pinv = out.jbar_pinv.middleCols(o, mi);
    auto pinv_dot = out.jbar_pinv_dot.middleCols(o, mi);
    const Eigen::MatrixXd& P = P_[i];
    const Eigen::MatrixXd& Pd = Pdot_[i];

    if (out.total_rank >= n) {
      // Proposition 3: the tasks above use up every DoF, P_{i−1} = 0, so
      // J̄_i = J̄_i⁺ = 0 and nothing is left to project.
      jbar.setZero();
      jbar_dot.setZero();
      pinv.setZero();
      pinv_dot.setZero();
      P_[i + 1].setZero();
      Pdot_[i + 1].setZero();
      out.Pi.block(o, o, mi, mi).setZero();
      out.Pi_dot.block(o, o, mi, mi).setZero();
      out.ranks[i] = 0;
      out.smallest_retained[i] = std::numeric_limits<double>::infinity();
      out.largest_discarded[i] = 0.0;
      continue;
    }

    // (5) and its derivative
    jbar.noalias() = J.middleRows(o, mi) * P;
    jbar_dot.noalias() = Jdot.middleRows(o, mi) * P;
    jbar_dot.noalias() += J.middleRows(o, mi) * Pd;

    // (2) with weights (E, M): J̄_i⁺ = R⁻¹ (J̄_i R⁻¹)⁺_ε; the round-off level is
    // that of J_i R⁻¹ (J̄_i itself is pure round-off when P_{i−1} ≈ 0)
    B_[i].noalias() = J.middleRows(o, mi) * Rinv_;
    const double scale = B_[i].norm();
    B_[i].noalias() = jbar * Rinv_;
    Bdot_[i].noalias() = jbar_dot * Rinv_;
    Bdot_[i].noalias() += jbar * Rinv_dot_;
    TruncatedPinv& tp = pinv_[i];
    out.ranks[i] = tp.compute(B_[i], threshold_, Bp_[i], scale);
    tp.derivative(Bdot_[i], Bpd_[i]);
    out.smallest_retained[i] = tp.smallest_retained();
    out.largest_discarded[i] = tp.largest_discarded();
    out.total_rank += out.ranks[i];
    pinv.noalias() = Rinv_ * Bp_[i];
    pinv_dot.noalias() = Rinv_dot_ * Bp_[i];
    pinv_dot.noalias() += Rinv_ * Bpd_[i];

    // (6): P_i = P_{i−1}(E − J̄_i⁺J̄_i) and its derivative
    nn_.noalias() = pinv * jbar;  // J̄_i⁺ J̄_i
    P_[i + 1] = P;
    P_[i + 1].noalias() -= P * nn_;
    Pdot_[i + 1] = Pd;
    Pdot_[i + 1].noalias() -= Pd * nn_;
    nn_.noalias() = pinv_dot * jbar;
    nn_.noalias() += pinv * jbar_dot;
    Pdot_[i + 1].noalias() -= P * nn_;

    // Π_i = J̄_i J̄_i⁺ and Π̇_i; the off-diagonal blocks of Π vanish by (10).
    auto Pi = out.Pi.block(o, o, mi, mi);
    auto Pi_dot = out.Pi_dot.block(o, o, mi, mi);
    Pi.noalias() = jbar * pinv;
    Pi_dot.noalias() = jbar_dot * pinv;
    Pi_dot.noalias() += jbar * pinv_dot;

    // The discarded singular values are treated as zero (Section IV-A), so the
    // J̄_i handed on is the truncated one, Π_i J̄_i. With it Propositions 2 and 5
    // hold exactly (e.g. J̄_j J̄_i⁺ = 0, s = Π s), not only up to the discarded
    // values; P_i, J̄_i⁺ and Π_i are the same for both.
    B_[i].noalias() = Pi * jbar;
    Bdot_[i].noalias() = Pi_dot * jbar;
    Bdot_[i].noalias() += Pi * jbar_dot;
    jbar = B_[i];
    jbar_dot = Bdot_[i];
  }

  return true;
}

}  // namespace hitrack::test
