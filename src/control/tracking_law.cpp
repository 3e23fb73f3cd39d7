#include "hitrack/tracking_law.hpp"

#include "hitrack/math/small_products.hpp"

namespace hitrack {

const char* to_string(ControlLaw law) {
  return law == ControlLaw::Decoupled ? "decoupled" : "feedforward";
}

TrackingLaw::TrackingLaw(int dof, StackLayout layout, const std::vector<LawGains>& gains,
                         ControlLaw law)
    : law_(law), layout_(std::move(layout)) {
  const int m = layout_.total, n = dof;
  for (Eigen::MatrixXd* A : {&Kp_, &Dp_fixed_, &Lambda_d_, &Gamma_d_, &Dp_}) A->setZero(m, m);
  for (int i = 0; i < layout_.count(); ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    const LawGains& g = gains.at(i);
    Kp_.block(o, o, mi, mi) = g.stiffness;
    if (g.damping.size() == 0) {
      damping_factor_.push_back(g.damping_factor);
    } else {
      damping_factor_.push_back(0.0);
      Dp_fixed_.block(o, o, mi, mi) = g.damping;
    }
  }
  MJp_.setZero(n, m);
  G_.setZero(n, m);
  for (Eigen::VectorXd* v : {&w_, &wdot_, &a_, &b_, &vr_dot_, &xtilde_dot_, &f_}) v->setZero(m);
  nv_.setZero(n);
}

void TrackingLaw::evaluate(const StackDecomposition& d, const LawInputs& in,
                           const LawOutputs& out) {
  // The same law with n as a compile-time size where the hierarchy has a
  // kernel for it (n = 6, 7): Eigen unrolls the n-long inner loops.
  switch (static_cast<int>(nv_.size())) {
    case 6: return evaluate_sized<6>(d, in, out);
    case 7: return evaluate_sized<7>(d, in, out);
    default: return evaluate_sized<Eigen::Dynamic>(d, in, out);
  }
}

template <int N>
void TrackingLaw::evaluate_sized(const StackDecomposition& d, const LawInputs& in,
                                 const LawOutputs& out) {
  // n-sized views of the (contiguous, dynamic-size) inputs and buffers
  using MatNN = Eigen::Matrix<double, N, N>;
  using MatNX = Eigen::Matrix<double, N, Eigen::Dynamic>;
  using MatXN = Eigen::Matrix<double, Eigen::Dynamic, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  const int n = static_cast<int>(nv_.size()), m = layout_.total;
  const Eigen::Map<const MatNN> M(in.M->data(), n, n), C(in.C->data(), n, n);
  const Eigen::Map<const MatXN> J(in.J->data(), m, n), jbar(d.jbar.data(), m, n);
  const Eigen::Map<const MatNX> Jp(d.jbar_pinv.data(), n, m), Jp_dot(d.jbar_pinv_dot.data(), n, m);
  const Eigen::Map<const VecN> qd(in.qd->data(), n), g(in.g->data(), n);
  Eigen::Map<MatNX> MJp(MJp_.data(), n, m), G(G_.data(), n, m);
  Eigen::Map<VecN> nv(nv_.data(), n), tau(out.tau->data(), n);
  const Eigen::VectorXd &xd_d = *in.xd_d, &x_err = *in.error;
  Eigen::VectorXd &v = *out.v, &v_r = *out.v_r, &s = *out.s;

  // M J̄⁺ and C J̄⁺ + M d(J̄⁺); the diagonal blocks Λ_i, Γ_i (Γ_d) and D′_i
  set_product(MJp, M, Jp);
  set_product(G, C, Jp);
  add_product(G, M, Jp_dot);
  for (int i = 0; i < layout_.count(); ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    const auto Jpi = Jp.middleCols(o, mi);
    auto Lambda_i = Lambda_d_.block(o, o, mi, mi);
    set_product(Lambda_i, Jpi.transpose(), MJp.middleCols(o, mi));
    set_product(Gamma_d_.block(o, o, mi, mi), Jpi.transpose(), G.middleCols(o, mi));
    if (damping_factor_[i] > 0.0)
      Dp_.block(o, o, mi, mi) = damping_factor_[i] * Lambda_i;
    else
      Dp_.block(o, o, mi, mi) = Dp_fixed_.block(o, o, mi, mi);
  }

  // v = J̄ q̇;  w = T⁻¹ ẋ_d;  v_r = Π w − Π K′ Π x̃ = Π (w − K′ Π x̃);  s = v − v_r
  v.noalias() = jbar * qd;
  w_ = xd_d;
  d.T.triangularView<Eigen::UnitLower>().solveInPlace(w_);
  a_.noalias() = d.Pi * x_err;
  b_.noalias() = Kp_ * a_;  // K′ Π x̃
  b_ = w_ - b_;             // w − K′ Π x̃
  v_r.noalias() = d.Pi * b_;
  s = v - v_r;

  // v̇_r = Π̇ w + Π ẇ − (Π̇ K′ Π + Π K′ Π̇) x̃ − Π K′ Π x̃̇
  //     = Π̇ (w − K′ Π x̃) + Π (ẇ − K′ (Π̇ x̃ + Π x̃̇)),  ẇ = T⁻¹(ẍ_d − Ṫ w),  x̃̇ = J q̇ − ẋ_d
  wdot_ = *in.xdd_d;
  wdot_.noalias() -= d.T_dot * w_;
  d.T.triangularView<Eigen::UnitLower>().solveInPlace(wdot_);
  xtilde_dot_.noalias() = J * qd;
  xtilde_dot_ -= xd_d;
  a_.noalias() = d.Pi_dot * x_err;
  a_.noalias() += d.Pi * xtilde_dot_;
  wdot_.noalias() -= Kp_ * a_;
  vr_dot_.noalias() = d.Pi_dot * b_;
  vr_dot_.noalias() += d.Pi * wdot_;

  // f = Λ v̇_r + Γ_d v_r + (Γ − Γ_d) v − D s = Λ v̇_r + Γ v − Γ_d s − D s   (20)
  //   or Λ v̇_r + Γ v_r − D s                                               (22)
  // with Λ x = J̄⁺ᵀ(M J̄⁺ x), Γ x = J̄⁺ᵀ((C J̄⁺ + M d(J̄⁺)) x), D s = Π D′ Π s.
  nv.noalias() = MJp * vr_dot_;
  f_.noalias() = Jp.transpose() * nv;
  if (law_ == ControlLaw::Decoupled) {
    nv.noalias() = G * v;
    f_.noalias() -= Gamma_d_ * s;
  } else {
    nv.noalias() = G * v_r;
  }
  f_.noalias() += Jp.transpose() * nv;
  a_.noalias() = d.Pi * s;
  b_.noalias() = Dp_ * a_;
  f_.noalias() -= d.Pi * b_;
  tau = g;
  tau.noalias() += jbar.transpose() * f_;
}

}  // namespace hitrack
