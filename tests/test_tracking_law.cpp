// TrackingLaw (one pass over the tasks, T⁻¹ by forward substitution, block
// products) against a dense transcription of (16)–(22): T and Ṫ formed, K, D,
// Λ, Γ, Γ_d as full m×m matrices, T⁻¹ by a triangular solve.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "hitrack/baselines/inverse_extended_jacobian.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/control/tracking_law.hpp"
#include "test_support.hpp"

namespace hitrack {
namespace {

using test::max_abs;
using test::random_matrix;
using test::random_vector;

struct LawCase {
  Eigen::MatrixXd M, C, Mdot, J, Jdot;
  Eigen::VectorXd g, qd, xd, xdd, err;
};

LawCase random_case(std::mt19937& rng, int n, int m) {
  LawCase c;
  const Eigen::MatrixXd A = random_matrix(rng, n, n);
  c.M = A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  c.C = random_matrix(rng, n, n);
  c.Mdot = c.C + c.C.transpose();
  c.J = random_matrix(rng, m, n);
  c.Jdot = random_matrix(rng, m, n);
  c.g = random_vector(rng, n, -1, 1);
  c.qd = random_vector(rng, n, -1, 1);
  c.xd = random_vector(rng, m, -1, 1);
  c.xdd = random_vector(rng, m, -1, 1);
  c.err = random_vector(rng, m, -0.1, 0.1);
  return c;
}

Eigen::MatrixXd block_diagonal_part(const Eigen::MatrixXd& A, const StackLayout& layout) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(A.rows(), A.cols());
  for (int i = 0; i < layout.count(); ++i) {
    const int o = layout.offsets[i], mi = layout.dims[i];
    B.block(o, o, mi, mi) = A.block(o, o, mi, mi);
  }
  return B;
}

struct DenseLaw {
  Eigen::VectorXd v, v_r, s, tau;
};

// (16)–(22) as written, with T and Ṫ as given (the hierarchy's lower
// block-triangular form, or the baseline's full J J̄⁻¹)
DenseLaw dense_law(const LawCase& c, const StackLayout& layout, const StackDecomposition& d,
                   const Eigen::MatrixXd& T, const Eigen::MatrixXd& T_dot,
                   const std::vector<LawGains>& gains, ControlLaw law) {
  const int m = layout.total;
  const Eigen::MatrixXd& Jp = d.jbar_pinv;
  const Eigen::MatrixXd Lambda = Jp.transpose() * c.M * Jp;
  const Eigen::MatrixXd Gamma = Jp.transpose() * (c.C * Jp + c.M * d.jbar_pinv_dot);
  const Eigen::MatrixXd Gamma_d = block_diagonal_part(Gamma, layout);
  Eigen::MatrixXd Kp = Eigen::MatrixXd::Zero(m, m), Dp = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i < layout.count(); ++i) {
    const int o = layout.offsets[i], mi = layout.dims[i];
    Kp.block(o, o, mi, mi) = gains[i].stiffness;
    Dp.block(o, o, mi, mi) =
        gains[i].damping.size()
            ? gains[i].damping
            : Eigen::MatrixXd(gains[i].damping_factor * Lambda.block(o, o, mi, mi));
  }
  const Eigen::MatrixXd& Pi = d.Pi;
  const Eigen::MatrixXd K = Pi * Kp * Pi, D = Pi * Dp * Pi;
  const Eigen::MatrixXd K_dot = d.Pi_dot * Kp * Pi + Pi * Kp * d.Pi_dot;
  DenseLaw r;
  r.v = d.jbar * c.qd;
  const Eigen::VectorXd w = T.triangularView<Eigen::UnitLower>().solve(c.xd);
  // the feedback K x̃ = Π k, k = K′Π x̃, and its derivative Π̇ k + Π k̇; where a
  // task's ‖k_i‖ exceeds its bound ρ_i, k_i → σ k_i and k̇_i → σ (E − k̂ k̂ᵀ) k̇_i
  Eigen::VectorXd k = Kp * Pi * c.err;
  Eigen::VectorXd k_dot = Kp * (d.Pi_dot * c.err + Pi * (c.J * c.qd - c.xd));
  for (int i = 0; i < layout.count(); ++i) {
    const int o = layout.offsets[i], mi = layout.dims[i];
    const double norm = k.segment(o, mi).norm(), bound = gains[i].max_feedback_velocity;
    if (!(norm > bound)) continue;
    const Eigen::VectorXd unit = k.segment(o, mi) / norm;
    const Eigen::MatrixXd projector = Eigen::MatrixXd::Identity(mi, mi) - unit * unit.transpose();
    k_dot.segment(o, mi) = bound / norm * projector * k_dot.segment(o, mi);
    k.segment(o, mi) *= bound / norm;
  }
  r.v_r = Pi * w - Pi * k;
  r.s = r.v - r.v_r;
  const Eigen::VectorXd w_dot = T.triangularView<Eigen::UnitLower>().solve(c.xdd - T_dot * w);
  const Eigen::VectorXd vr_dot = d.Pi_dot * w + Pi * w_dot - d.Pi_dot * k - Pi * k_dot;
  // without bounds this is the paper's K = Π K′ Π, K̇ = Π̇ K′ Π + Π K′ Π̇ form
  EXPECT_TRUE(
      std::any_of(gains.begin(), gains.end(),
                  [](const LawGains& g) { return std::isfinite(g.max_feedback_velocity); }) ||
      max_abs(vr_dot - (d.Pi_dot * w + Pi * w_dot - K_dot * c.err - K * (c.J * c.qd - c.xd))) <=
          1e-9 * std::max(1.0, max_abs(vr_dot)));
  const Eigen::VectorXd f =
      law == ControlLaw::Decoupled
          ? Eigen::VectorXd(Lambda * vr_dot + Gamma_d * r.v_r + (Gamma - Gamma_d) * r.v - D * r.s)
          : Eigen::VectorXd(Lambda * vr_dot + Gamma * r.v_r - D * r.s);
  r.tau = c.g + d.jbar.transpose() * f;
  return r;
}

std::vector<LawGains> random_gains(std::mt19937& rng, const StackLayout& layout) {
  std::vector<LawGains> gains;
  for (int i = 0; i < layout.count(); ++i) {
    const int mi = layout.dims[i];
    const Eigen::MatrixXd A = random_matrix(rng, mi, mi), B = random_matrix(rng, mi, mi);
    LawGains g;
    g.stiffness = 50.0 * (A * A.transpose() + Eigen::MatrixXd::Identity(mi, mi));
    if (i % 2) g.damping = 5.0 * (B * B.transpose() + Eigen::MatrixXd::Identity(mi, mi));
    g.damping_factor = 1.0 + i;
    gains.push_back(g);
  }
  return gains;
}

struct Evaluated {
  Eigen::VectorXd v, v_r, s, tau;
};

Evaluated evaluate(TrackingLaw& law, const StackDecomposition& d, const LawCase& c) {
  const int m = static_cast<int>(c.J.rows()), n = static_cast<int>(c.M.rows());
  Evaluated e{Eigen::VectorXd(m), Eigen::VectorXd(m), Eigen::VectorXd(m), Eigen::VectorXd(n)};
  LawInputs in;
  in.M = &c.M;
  in.C = &c.C;
  in.g = &c.g;
  in.qd = &c.qd;
  in.J = &c.J;
  in.Jdot = &c.Jdot;
  in.xd_d = &c.xd;
  in.xdd_d = &c.xdd;
  in.error = &c.err;
  law.evaluate(d, in, {&e.v, &e.v_r, &e.s, &e.tau});
  return e;
}

void expect_agree(const Evaluated& a, const DenseLaw& b, const std::string& where) {
  auto close = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    return max_abs(x - y) <= 1e-9 * std::max(1.0, max_abs(y));
  };
  EXPECT_TRUE(close(a.v, b.v)) << "v, " << where;
  EXPECT_TRUE(close(a.v_r, b.v_r)) << "v_r, " << where;
  EXPECT_TRUE(close(a.s, b.s)) << "s, " << where;
  EXPECT_TRUE(close(a.tau, b.tau)) << "τ, " << where << "\n"
                                   << a.tau.transpose() << "\n"
                                   << b.tau.transpose();
}

// Both laws on decomposition d of case c agree with the dense transcription.
void expect_both_laws_agree(int n, const StackLayout& layout, const std::vector<LawGains>& gains,
                            const StackDecomposition& d, const LawCase& c,
                            const std::string& where) {
  Eigen::MatrixXd T, T_dot;
  form_transformation(layout, c.J, c.Jdot, d, T, T_dot);
  for (ControlLaw kind : {ControlLaw::Decoupled, ControlLaw::Feedforward}) {
    TrackingLaw law(n, layout, gains, kind);
    expect_agree(evaluate(law, d, c), dense_law(c, layout, d, T, T_dot, gains, kind),
                 std::string(to_string(kind)) + ", " + where);
  }
}

// Stacks with every block size the law compiles (1, 2, 3, 6) and others (4, 5,
// n), for n = 6 and 7 (compiled) and 3, 9 (run-time n); a repeated task and a
// stack longer than n give rank-deficient and rank-0 tasks, a zero Jacobian
// a gated-off one.
TEST(TrackingLaw, AgreesWithTheDenseTranscription) {
  std::mt19937 rng(31);
  const std::vector<std::pair<int, std::vector<int>>> stacks = {
      {7, {3, 3, 1, 1, 1, 1, 7}}, {7, {6, 2, 4, 7}}, {6, {3, 2, 1, 5, 6}},
      {6, {1, 1, 1, 1, 1, 1, 6}}, {3, {2, 1, 3}},    {9, {6, 3, 4, 9}}};
  int deficient = 0, zero = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const auto& [n, dims] = stacks[trial % stacks.size()];
    const StackLayout layout(dims);
    LawCase c = random_case(rng, n, layout.total);
    if (trial % 3 == 1) c.J.row(layout.offsets[1]) = c.J.row(0);               // a repeated row
    if (trial % 3 == 2) c.J.middleRows(layout.offsets[1], dims[1]).setZero();  // gated off
    const std::vector<LawGains> gains = random_gains(rng, layout);
    Hierarchy h(n, layout, 0.05);
    ASSERT_TRUE(h.compute(c.M, c.Mdot, c.J, c.Jdot));
    const StackDecomposition& d = h.result();
    for (int i = 0; i < layout.count(); ++i) {
      deficient += d.ranks[i] > 0 && d.ranks[i] < dims[i];
      zero += d.ranks[i] == 0;
    }
    expect_both_laws_agree(n, layout, gains, d, c, "trial " + std::to_string(trial));
  }
  EXPECT_GT(deficient, 10);
  EXPECT_GT(zero, 20);
}

// A bound ρ_i on ‖K′_i Π_i x̃_i‖ (TaskGains::max_feedback_velocity): half the
// tasks get one below their feedback's length (they saturate), the others one
// above it (they do not); the law agrees with the dense transcription of the
// saturated feedback and its exact derivative.
TEST(TrackingLaw, AgreesWithTheDenseTranscriptionWithFeedbackBounds) {
  std::mt19937 rng(33);
  const std::vector<std::pair<int, std::vector<int>>> stacks = {
      {7, {3, 3, 1, 7}}, {6, {2, 1, 3, 6}}, {3, {2, 1, 3}}, {9, {6, 3, 9}}};
  int saturated = 0, free = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const auto& [n, dims] = stacks[trial % stacks.size()];
    const StackLayout layout(dims);
    LawCase c = random_case(rng, n, layout.total);
    c.err *= 10.0;  // errors of ~1, as far from the target as the bound is for
    std::vector<LawGains> gains = random_gains(rng, layout);
    Hierarchy h(n, layout, 0.05);
    ASSERT_TRUE(h.compute(c.M, c.Mdot, c.J, c.Jdot));
    const StackDecomposition& d = h.result();
    for (int i = 0; i < layout.count(); ++i) {
      const int o = layout.offsets[i], mi = layout.dims[i];
      const double norm =
          (gains[i].stiffness * d.Pi.block(o, o, mi, mi) * c.err.segment(o, mi)).norm();
      if (norm == 0.0) continue;  // a rank-0 task: no feedback to bound
      const bool bind = (i + trial) % 2 == 0;
      gains[i].max_feedback_velocity = bind ? 0.3 * norm : 3.0 * norm;
      (bind ? saturated : free) += 1;
    }
    Eigen::MatrixXd T, T_dot;
    form_transformation(layout, c.J, c.Jdot, d, T, T_dot);
    for (ControlLaw kind : {ControlLaw::Decoupled, ControlLaw::Feedforward}) {
      TrackingLaw law(n, layout, gains, kind);
      const Evaluated e = evaluate(law, d, c);
      expect_agree(e, dense_law(c, layout, d, T, T_dot, gains, kind),
                   std::string(to_string(kind)) + ", trial " + std::to_string(trial));
      // and it is a different law from the unbounded one
      std::vector<LawGains> unbounded = gains;
      for (LawGains& g : unbounded) g.max_feedback_velocity = INFINITY;
      TrackingLaw paper(n, layout, unbounded, kind);
      EXPECT_GT(max_abs(evaluate(paper, d, c).v_r - e.v_r), 1e-3) << "trial " << trial;
    }
  }
  EXPECT_GT(saturated, 20);
  EXPECT_GT(free, 20);
}

// A task left with one DoF comes from the hierarchy in outer-product form too
// (StackDecomposition::rank_one), and the law reads that form instead of the
// task's blocks. The stacks leave one DoF to a task of 7, 6, 3 or 2 rows; both
// laws, fixed D′ and D′ = cΛ, feedback bounds that bind, ones that do not, and
// none. The law agrees with the dense transcription, which reads the blocks,
// and with itself on the same decomposition with the flags cleared. Half the
// stacks that end on a task over all joints end on the joint task (J_i = E,
// J̇_i = 0), which the hierarchy flags (StackDecomposition::joint_space).
TEST(TrackingLaw, ARankOneTaskInOuterProductFormAgreesWithTheDenseTranscription) {
  std::mt19937 rng(34);
  const std::vector<std::pair<int, std::vector<int>>> stacks = {
      {7, {3, 3, 7}}, {7, {6, 7}}, {7, {6, 2, 4}}, {6, {3, 2, 6}}, {6, {2, 3, 3}}};
  int rank_one = 0, saturated = 0, joint_tasks = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const auto& [n, dims] = stacks[trial % stacks.size()];
    const StackLayout layout(dims);
    LawCase c = random_case(rng, n, layout.total);
    c.err *= 10.0;
    // every other trial a last task over all joints is the joint task x = q
    const int last = layout.count() - 1, o_last = layout.offsets[last];
    const bool joint_task = dims[last] == n && trial % 2 == 0;
    if (joint_task) {
      c.J.middleRows(o_last, n).setIdentity();
      c.Jdot.middleRows(o_last, n).setZero();
    }
    std::vector<LawGains> gains = random_gains(rng, layout);
    Hierarchy h(n, layout, 0.05);
    ASSERT_TRUE(h.compute(c.M, c.Mdot, c.J, c.Jdot));
    StackDecomposition d = h.result();
    for (int i = 0; i < layout.count(); ++i)
      EXPECT_EQ(d.joint_space[i] != 0, joint_task && i == last) << "trial " << trial;
    joint_tasks += joint_task;
    // the task the ranks above leave one DoF to, unless truncation took more
    // of them (a random task of rank below m_i at ε = 0.05)
    int above = 0;
    for (int i = 0; i < layout.count(); ++i) {
      const bool one_dof_left = above == n - 1 && dims[i] > 1 && d.ranks[i] == 1;
      above += d.ranks[i];
      EXPECT_EQ(d.rank_one[i] != 0, one_dof_left) << "trial " << trial << ", task " << i;
      if (!d.rank_one[i]) continue;
      ++rank_one;
      if (trial % 3 == 0) continue;  // no bound
      const int o = layout.offsets[i], mi = layout.dims[i];
      const double norm =
          (gains[i].stiffness * d.Pi.block(o, o, mi, mi) * c.err.segment(o, mi)).norm();
      const bool bind = trial % 3 == 1;
      gains[i].max_feedback_velocity = bind ? 0.3 * norm : 3.0 * norm;
      saturated += bind;
    }
    Eigen::MatrixXd T, T_dot;
    form_transformation(layout, c.J, c.Jdot, d, T, T_dot);
    // the same decomposition without the outer-product form, and without
    // the joint-task flags as well: the law reads the blocks and J, J̇
    StackDecomposition blocks_only = d;
    std::fill(blocks_only.rank_one.begin(), blocks_only.rank_one.end(), 0);
    StackDecomposition no_flags = blocks_only;
    std::fill(no_flags.joint_space.begin(), no_flags.joint_space.end(), 0);
    for (ControlLaw kind : {ControlLaw::Decoupled, ControlLaw::Feedforward}) {
      const std::string where = std::string(to_string(kind)) + ", trial " + std::to_string(trial);
      TrackingLaw law(n, layout, gains, kind);
      const Evaluated e = evaluate(law, d, c);
      expect_agree(e, dense_law(c, layout, d, T, T_dot, gains, kind), where);
      for (const StackDecomposition* other : {&blocks_only, &no_flags}) {
        const Evaluated dense = evaluate(law, *other, c);
        EXPECT_LE(max_abs(e.tau - dense.tau), 1e-11 * std::max(1.0, max_abs(dense.tau))) << where;
        EXPECT_LE(max_abs(e.v_r - dense.v_r), 1e-11 * std::max(1.0, max_abs(dense.v_r))) << where;
      }
    }
  }
  EXPECT_GE(rank_one, 25);
  EXPECT_GE(saturated, 8);
  EXPECT_GE(joint_tasks, 6);
}

// The hierarchy flags only a task with one DoF left, after which every task
// below is spent, so its share of the forward substitution (15) is never read
// there. Here a 2-row task of rank 1 (its rows repeated) sits on top of two
// tasks of full rank, in the outer-product form read off its dense blocks
// (Π_i = u uᵀ; h = u/σ; g = J̄_i⁺u σ; ν = Π̇_i h/|h|²; ḣ = d(J̄_i⁺)ᵀ g/|g|²,
// ġ = (d(J̄_i⁺) − g ḣᵀ) h/|h|²): the tasks below read what it hands on.
TEST(TrackingLaw, ARankOneTaskAboveOthersHandsOnWhatItsBlocksDo) {
  std::mt19937 rng(35);
  const int n = 7;
  const StackLayout layout({2, 3, 7});
  int checked = 0;
  for (int trial = 0; trial < 10; ++trial) {
    LawCase c = random_case(rng, n, layout.total);
    c.J.row(1) = c.J.row(0);
    c.Jdot.row(1) = c.Jdot.row(0);
    const std::vector<LawGains> gains = random_gains(rng, layout);
    Hierarchy h(n, layout, 0.05);
    ASSERT_TRUE(h.compute(c.M, c.Mdot, c.J, c.Jdot));
    StackDecomposition d = h.result();
    ASSERT_EQ(d.ranks[0], 1);
    ASSERT_EQ(d.ranks[1], 3);
    ASSERT_EQ(d.rank_one[0], 0);
    const Eigen::MatrixXd Jp = d.jbar_pinv.leftCols(2), Jpd = d.jbar_pinv_dot.leftCols(2);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> pi(d.Pi.topLeftCorner(2, 2));
    const Eigen::VectorXd u = pi.eigenvectors().col(1);  // eigenvalue 1
    const double sigma = d.smallest_retained[0];
    const Eigen::VectorXd hv = u / sigma, g = Jp * u * sigma;
    const Eigen::VectorXd nu = d.Pi_dot.topLeftCorner(2, 2) * hv / hv.squaredNorm();
    const Eigen::VectorXd h_dot = Jpd.transpose() * g / g.squaredNorm();
    const Eigen::VectorXd g_dot = (Jpd - g * h_dot.transpose()) * hv / hv.squaredNorm();
    // the form holds to round-off, so the law's inputs are the same
    ASSERT_LE(max_abs(g * hv.transpose() - Jp), 1e-12 * max_abs(Jp));
    ASSERT_LE(max_abs(g_dot * hv.transpose() + g * h_dot.transpose() - Jpd), 1e-11 * max_abs(Jpd));
    ASSERT_LE(max_abs(nu * hv.transpose() + hv * nu.transpose() - d.Pi_dot.topLeftCorner(2, 2)),
              1e-11 * std::max(1.0, max_abs(d.Pi_dot)));
    d.rank_one[0] = 1;
    d.rank_one_joint.col(0) = g;
    d.rank_one_joint.col(1) = g_dot;
    d.rank_one_task.block(0, 0, 2, 4) << u, hv, h_dot, nu;
    expect_both_laws_agree(n, layout, gains, d, c, "trial " + std::to_string(trial));
    ++checked;
  }
  EXPECT_EQ(checked, 10);
}

// The [13] baseline hands the law J̄⁻¹ with T = J J̄⁻¹ in full: the law's
// forward substitution reads only the blocks below the diagonal, which are all
// there is (J_i J̄⁻¹_j = 0 for j > i, J_i J̄⁻¹_i = E).
TEST(TrackingLaw, AgreesWithTheDenseTranscriptionOnTheBaseline) {
  std::mt19937 rng(32);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 7;
    const StackLayout layout(trial % 2 ? std::vector<int>{3, 3, 1} : std::vector<int>{2, 1, 4});
    const LawCase c = random_case(rng, n, n);
    const std::vector<LawGains> gains = random_gains(rng, layout);
    InverseExtendedJacobian baseline(n, layout, 1e-6);
    ASSERT_TRUE(baseline.compute(c.M, c.Mdot, c.J, c.Jdot));
    const StackDecomposition& d = baseline.result();
    const Eigen::MatrixXd T = c.J * d.jbar_pinv,
                          T_dot = c.Jdot * d.jbar_pinv + c.J * d.jbar_pinv_dot;
    for (ControlLaw kind : {ControlLaw::Decoupled, ControlLaw::Feedforward}) {
      TrackingLaw law(n, layout, gains, kind);
      expect_agree(
          evaluate(law, d, c), dense_law(c, layout, d, T, T_dot, gains, kind),
          std::string("baseline, ") + to_string(kind) + ", trial " + std::to_string(trial));
    }
  }
}

}  // namespace
}  // namespace hitrack
