#include "hitrack/control/tracking_law.hpp"

#include <limits>

namespace hitrack {

const char* to_string(ControlLaw law) {
  return law == ControlLaw::Decoupled ? "decoupled" : "feedforward";
}

TrackingLaw::TrackingLaw(int dof, StackLayout layout, const std::vector<LawGains>& gains,
                         ControlLaw law)
    : law_(law), layout_(std::move(layout)) {
  const int m = layout_.total, n = dof;
  Kp_.setZero(m, m);
  Dp_fixed_.setZero(m, m);
  damping_factor_.assign(layout_.count(), 0.0);
  feedback_bound_.assign(layout_.count(), std::numeric_limits<double>::infinity());
  for (int i = 0; i < layout_.count(); ++i) {
    const LawGains& g = gains.at(i);
    set_gains(i, g.stiffness, g.damping, g.damping_factor, g.max_feedback_velocity);
  }
  for (Eigen::VectorXd* v : {&w_, &wdot_, &xtilde_dot_, &vr_dot_, &f_, &a_, &b_, &k_, &k_dot_})
    v->setZero(m);
  nv_.setZero(n, kPassVectors);
}

void TrackingLaw::set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                            const Eigen::Ref<const Eigen::MatrixXd>& damping, double damping_factor,
                            double max_feedback_velocity) {
  const int o = layout_.offsets[i], mi = layout_.dims[i];
  Kp_.block(o, o, mi, mi) = stiffness;
  feedback_bound_[i] = max_feedback_velocity;
  if (damping.size() == 0) {
    damping_factor_[i] = damping_factor;
    Dp_fixed_.block(o, o, mi, mi).setZero();
  } else {
    damping_factor_[i] = 0.0;
    Dp_fixed_.block(o, o, mi, mi) = damping;
  }
}

// One evaluation of the law, with the joint count N fixed at compile time
// where the hierarchy has a kernel for it (n = 6, 7: Eigen unrolls the n-long
// inner loops): n-sized views of the inputs and of the law's buffers.
template <int N>
struct TrackingLaw::Pass {
  using MatNN = Eigen::Matrix<double, N, N>;
  using MatXN = Eigen::Matrix<double, Eigen::Dynamic, N>;
  using MatNX = Eigen::Matrix<double, N, Eigen::Dynamic>;
  using VecN = Eigen::Matrix<double, N, 1>;

  Pass(int dof, const StackDecomposition& dec, const LawInputs& in, Eigen::MatrixXd& nv)
      : n(dof),
        m(static_cast<int>(in.J->rows())),
        d(dec),
        M(in.M->data(), n, n),
        C(in.C->data(), n, n),
        J(in.J->data(), m, n),
        Jdot(in.Jdot->data(), m, n),
        jbar(dec.jbar.data(), m, n),
        Jp(dec.jbar_pinv.data(), n, m),
        Jp_dot(dec.jbar_pinv_dot.data(), n, m),
        u(nv.col(0).data(), n),
        u2(nv.col(1).data(), n),
        y(nv.col(2).data(), n),
        p(nv.col(3).data(), n),
        p_dot(nv.col(4).data(), n),
        h(nv.col(5).data(), n),
        k(nv.col(6).data(), n) {}

  const int n, m;
  const StackDecomposition& d;
  const Eigen::Map<const MatNN> M, C;
  const Eigen::Map<const MatXN> J, Jdot, jbar;
  const Eigen::Map<const MatNX> Jp, Jp_dot;
  /// Task i is in rank-one form (a decomposition that never sets the flags may
  /// leave them unsized).
  bool rank_one(int i) const {
    return static_cast<int>(d.rank_one.size()) > i && d.rank_one[i] != 0;
  }
  /// J_i = E and J̇_i = 0 this step (StackDecomposition::joint_space), likewise.
  bool joint_space(int i) const {
    return static_cast<int>(d.joint_space.size()) > i && d.joint_space[i] != 0;
  }

  // Accumulated over the tasks done so far: u = Σ J̄_j⁺ w_j,
  // u2 = Σ (d(J̄_j⁺) w_j + J̄_j⁺ ẇ_j), y = J̄⁺ v̇_r, p = J̄⁺ x, p_dot = d(J̄⁺) x
  // (x = v for (20), v_r for (22)); h, k scratch.
  Eigen::Map<VecN> u, u2, y, p, p_dot, h, k;
};

// Block i of w = T⁻¹ ẋ_d and ẇ = T⁻¹(ẍ_d − Ṫ w) by forward substitution (15):
// T_ij = J_i J̄_j⁺ and Ṫ_ij = J̇_i J̄_j⁺ + J_i d(J̄_j⁺) for j < i, T_ii = E, so
// w_i = ẋ_d,i − J_i u and ẇ_i = ẍ_d,i − J̇_i u − J_i u2 with the accumulated
// u, u2 (Pass); for a task with J_i = E, J̇_i = 0 (the joint task) without products.
template <int N, int Mi>
void TrackingLaw::substitute(Pass<N>& L, int i, const LawInputs& in) {
  const int o = layout_.offsets[i], mi = layout_.dims[i], n = L.n;
  auto w = w_.template segment<Mi>(o, mi), wd = wdot_.template segment<Mi>(o, mi);
  w = in.xd_d->template segment<Mi>(o, mi);
  wd = in.xdd_d->template segment<Mi>(o, mi);
  if (L.joint_space(i)) {  // m_i = n
    w -= L.u.template head<Mi>(mi);
    wd -= L.u2.template head<Mi>(mi);
    return;
  }
  const auto Ji = L.J.template block<Mi, N>(o, 0, mi, n);
  const auto Jdi = L.Jdot.template block<Mi, N>(o, 0, mi, n);
  w.noalias() -= Ji * L.u;
  wd.noalias() -= Jdi * L.u;
  wd.noalias() -= Ji * L.u2;
}

template <int N, int Mi>
void TrackingLaw::task_terms(Pass<N>& L, int i, const LawInputs& in, const LawOutputs& out) {
  const int o = layout_.offsets[i], mi = layout_.dims[i], n = L.n;
  auto seg = [&](Eigen::VectorXd& x) { return x.template segment<Mi>(o, mi); };
  auto v = seg(*out.v), v_r = seg(*out.v_r), s = seg(*out.s), f = seg(f_);
  if (L.d.ranks[i] == 0) {  // J̄_i = J̄_i⁺ = Π_i = 0: no velocity, no force, nothing handed on
    v_r.setZero();
    s = v;
    f.setZero();
    return;
  }
  if (L.rank_one(i)) return rank_one_terms<N, Mi>(L, i, in, out);
  const auto Jpi = L.Jp.template block<N, Mi>(0, o, n, mi);
  const auto Jpdi = L.Jp_dot.template block<N, Mi>(0, o, n, mi);
  const auto Pi = L.d.Pi.template block<Mi, Mi>(o, o, mi, mi);
  const auto Pid = L.d.Pi_dot.template block<Mi, Mi>(o, o, mi, mi);
  const auto Kp = Kp_.template block<Mi, Mi>(o, o, mi, mi);
  const auto x_err = in.error->template segment<Mi>(o, mi);
  auto w = seg(w_), wd = seg(wdot_), e = seg(xtilde_dot_), vrd = seg(vr_dot_);
  auto a = seg(a_), b = seg(b_);

  substitute<N, Mi>(L, i, in);
  L.u.noalias() += Jpi * w;
  L.u2.noalias() += Jpdi * w;
  L.u2.noalias() += Jpi * wd;

  // v_r,i = Π_i (w_i − K′_i Π_i x̃_i), s_i = v_i − v_r,i
  // v̇_r,i = Π̇_i (w_i − K′_i Π_i x̃_i) + Π_i (ẇ_i − K′_i (Π̇_i x̃_i + Π_i x̃̇_i)),
  // x̃̇_i = J_i q̇ − ẋ_d,i (the blocks of Π, Π̇ and K′ off the diagonal vanish)
  a.noalias() = Pi * x_err;
  // With a feedback bound ρ_i (TaskGains::max_feedback_velocity) and ‖k‖ > ρ_i,
  // k = K′_i Π_i x̃_i becomes σ k with σ = ρ_i/‖k‖, whose derivative is
  // σ (E − k̂ k̂ᵀ) k̇ (k̂ = k/‖k‖, k̇ = K′_i d(Π_i x̃_i)/dt). Without a bound the
  // expressions are the paper's, unchanged.
  const double bound = feedback_bound_[i];
  const bool bounded = bound < std::numeric_limits<double>::infinity();
  double scale = 1.0;
  auto k = seg(k_), k_dot = seg(k_dot_);
  if (bounded) {  // k once, used as it is or scaled
    k.noalias() = Kp * a;
    const double norm = k.norm();
    if (norm > bound) scale = bound / norm;
  }
  b = w;
  if (bounded)
    b -= scale * k;
  else
    b.noalias() -= Kp * a;
  v_r.noalias() = Pi * b;
  s = v - v_r;
  a.noalias() = Pid * x_err;
  a.noalias() += Pi * e;
  if (scale < 1.0) {
    k_dot.noalias() = Kp * a;
    k_dot -= (k.dot(k_dot) / k.squaredNorm()) * k;
    wd -= scale * k_dot;
  } else {
    wd.noalias() -= Kp * a;
  }
  vrd.noalias() = Pid * b;
  vrd.noalias() += Pi * wd;
  L.y.noalias() += Jpi * vrd;
  if (law_ == ControlLaw::Decoupled) {
    L.p.noalias() += Jpi * v;
    L.p_dot.noalias() += Jpdi * v;
  } else {
    L.p.noalias() += Jpi * v_r;
    L.p_dot.noalias() += Jpdi * v_r;
  }

  // The force terms of block i besides Λ v̇_r + Γ x (added for all tasks at once):
  // −Γ_d,i s_i = −J̄_i⁺ᵀ (C J̄_i⁺ s_i + M d(J̄_i⁺) s_i) in (20), and −D_i s_i = −Π_i D′_i Π_i s_i
  // with D′_i fixed or c Λ_i = c J̄_i⁺ᵀ M J̄_i⁺.
  f.setZero();
  if (law_ == ControlLaw::Decoupled) {
    L.h.noalias() = Jpi * s;
    L.k.noalias() = L.C * L.h;
    L.h.noalias() = Jpdi * s;
    L.k.noalias() += L.M * L.h;
    f.noalias() -= Jpi.transpose() * L.k;
  }
  a.noalias() = Pi * s;
  const double c = damping_factor_[i];
  if (c > 0.0) {
    L.h.noalias() = Jpi * a;
    L.k.noalias() = L.M * L.h;
    b.noalias() = Jpi.transpose() * L.k;
    b *= c;
  } else {
    b.noalias() = Dp_fixed_.template block<Mi, Mi>(o, o, mi, mi) * a;
  }
  f.noalias() -= Pi * b;
}

// task_terms() for J̄_i⁺ = g hᵀ, d(J̄_i⁺) = ġ hᵀ + g ḣᵀ, Π_i = u uᵀ and
// Π̇_i = ν hᵀ + h νᵀ: each product with one of them is a dot product and a
// scaled vector. What stays a matrix-vector product: J_i, J̇_i with the
// accumulated n-vectors, K′_i u, and M, C (and D′_i u) in the force terms.
// K′_i is symmetric (TrackingController checks it), so uᵀK′_i y = (K′_i u)·y.
template <int N, int Mi>
void TrackingLaw::rank_one_terms(Pass<N>& L, int i, const LawInputs& in, const LawOutputs& out) {
  using VecN = typename Pass<N>::VecN;
  const int o = layout_.offsets[i], mi = layout_.dims[i], n = L.n;
  auto seg = [&](Eigen::VectorXd& x) { return x.template segment<Mi>(o, mi); };
  auto v = seg(*out.v), v_r = seg(*out.v_r), s = seg(*out.s), f = seg(f_);
  const auto Kp = Kp_.template block<Mi, Mi>(o, o, mi, mi);
  const auto x_err = in.error->template segment<Mi>(o, mi);
  auto w = seg(w_), wd = seg(wdot_), e = seg(xtilde_dot_), vrd = seg(vr_dot_);
  auto Ku = seg(a_), b = seg(b_);
  const Eigen::Map<const VecN> g(L.d.rank_one_joint.col(2 * i).data(), n),
      g_dot(L.d.rank_one_joint.col(2 * i + 1).data(), n);
  auto factor = [&](int c) { return L.d.rank_one_task.col(c).template segment<Mi>(o, mi); };
  const auto u = factor(0), h = factor(1), h_dot = factor(2), nu = factor(3);

  // w_i and ẇ_i (15), then J̄_i⁺ w_i and d(J̄_i⁺) w_i + J̄_i⁺ ẇ_i accumulated
  substitute<N, Mi>(L, i, in);
  const double hw = h.dot(w);
  L.u += hw * g;
  L.u2 += hw * g_dot;
  L.u2 += (h_dot.dot(w) + h.dot(wd)) * g;

  // k = K′_i Π_i x̃_i = (u·x̃_i) K′_i u, bounded as in task_terms();
  // v_r,i = Π_i (w_i − k), s_i = v_i − v_r,i
  const double ux = u.dot(x_err);
  Ku.noalias() = Kp * u;
  const double bound = feedback_bound_[i];
  double scale = 1.0;
  if (bound < std::numeric_limits<double>::infinity()) {
    const double norm = std::abs(ux) * Ku.norm();
    if (norm > bound) scale = bound / norm;
  }
  b = w - (scale * ux) * Ku;
  v_r = u.dot(b) * u;
  s = v - v_r;
  // y = d(Π_i x̃_i)/dt = Π̇_i x̃_i + Π_i x̃̇_i; v̇_r,i = Π̇_i b + Π_i (ẇ_i − k̇), of
  // which Π_i needs only u·(ẇ_i − k̇), k̇ = K′_i y (bounded: σ (E − k̂ k̂ᵀ) K′_i y, k̂ ∥ K′_i u)
  vrd = x_err.dot(h) * nu + x_err.dot(nu) * h + u.dot(e) * u;
  double u_wd = u.dot(wd);
  if (scale < 1.0) {
    auto k_dot = seg(k_dot_);
    k_dot.noalias() = Kp * vrd;
    k_dot -= (Ku.dot(k_dot) / Ku.squaredNorm()) * Ku;
    u_wd -= scale * u.dot(k_dot);
  } else {
    u_wd -= Ku.dot(vrd);
  }
  vrd = h.dot(b) * nu + nu.dot(b) * h + u_wd * u;
  L.y += h.dot(vrd) * g;
  const double hx = law_ == ControlLaw::Decoupled ? h.dot(v) : h.dot(v_r);
  const double hx_dot = law_ == ControlLaw::Decoupled ? h_dot.dot(v) : h_dot.dot(v_r);
  L.p += hx * g;
  L.p_dot += hx * g_dot + hx_dot * g;

  // the force terms of task_terms(): −Γ_d,i s_i in (20), then −Π_i D′_i Π_i s_i =
  // −(uᵀ D′_i u)(u·s_i) u, with uᵀ Λ_i u = (gᵀ M g)(h·u)² where D′_i = c Λ_i
  f.setZero();
  if (law_ == ControlLaw::Decoupled) {
    const double hs = h.dot(s);
    L.h = hs * g;
    L.k.noalias() = L.C * L.h;
    L.h = hs * g_dot + h_dot.dot(s) * g;
    L.k.noalias() += L.M * L.h;
    f = -g.dot(L.k) * h;
  }
  const double c = damping_factor_[i];
  double uDu;
  if (c > 0.0) {
    L.k.noalias() = L.M * g;
    const double hu = h.dot(u);
    uDu = c * g.dot(L.k) * hu * hu;
  } else {
    b.noalias() = Dp_fixed_.template block<Mi, Mi>(o, o, mi, mi) * u;
    uDu = u.dot(b);
  }
  f -= (uDu * u.dot(s)) * u;
}

void TrackingLaw::evaluate(const StackDecomposition& d, const LawInputs& in,
                           const LawOutputs& out) {
  switch (static_cast<int>(nv_.rows())) {
    case 6:
      return evaluate_sized<6>(d, in, out);
    case 7:
      return evaluate_sized<7>(d, in, out);
    default:
      return evaluate_sized<Eigen::Dynamic>(d, in, out);
  }
}

template <int N>
void TrackingLaw::evaluate_sized(const StackDecomposition& d, const LawInputs& in,
                                 const LawOutputs& out) {
  using VecN = typename Pass<N>::VecN;
  Pass<N> L(static_cast<int>(nv_.rows()), d, in, nv_);
  const Eigen::Map<const VecN> qd(in.qd->data(), L.n), g(in.g->data(), L.n);
  Eigen::Map<VecN> tau(out.tau->data(), L.n);

  // v = J̄ q̇, x̃̇ = J q̇ − ẋ_d
  out.v->noalias() = L.jbar * qd;
  xtilde_dot_.noalias() = L.J * qd;
  xtilde_dot_ -= *in.xd_d;
  for (auto* x : {&L.u, &L.u2, &L.y, &L.p, &L.p_dot}) x->setZero();
  // Task by task, in the order of the stack (block i of w needs w_j, j < i),
  // with the block sizes fixed at compile time for the common task dimensions
  for (int i = 0; i < layout_.count(); ++i) {
    switch (layout_.dims[i]) {
      case 1:
        task_terms<N, 1>(L, i, in, out);
        break;
      case 2:
        task_terms<N, 2>(L, i, in, out);
        break;
      case 3:
        task_terms<N, 3>(L, i, in, out);
        break;
      case 6:
        task_terms<N, 6>(L, i, in, out);
        break;
      default:
        if (layout_.dims[i] == N)
          task_terms<N, N>(L, i, in, out);
        else
          task_terms<N, Eigen::Dynamic>(L, i, in, out);
    }
  }

  // f = Λ v̇_r + Γ x + (the per-task terms), Λ v̇_r + Γ x = J̄⁺ᵀ(M(J̄⁺v̇_r + d(J̄⁺)x) + C J̄⁺x):
  //   (20)  f = Λ v̇_r + Γ v − Γ_d s − D s      (22)  f = Λ v̇_r + Γ v_r − D s
  L.y += L.p_dot;
  L.k.noalias() = L.M * L.y;
  L.k.noalias() += L.C * L.p;
  f_.noalias() += L.Jp.transpose() * L.k;
  tau = g;
  tau.noalias() += L.jbar.transpose() * f_;
}

}  // namespace hitrack
