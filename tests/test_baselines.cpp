// The baselines' defining equations, each checked against an independent
// computation:
//  - DampedGramInverse: the spectral filter from the eigenvalues written out
//    here, derivatives against central differences;
//  - DampedHierarchy: equal to the truncated hierarchy away from
//    singularities, the damped inverse from a full SVD near one, derivatives
//    against central differences, strict priority (J_j J̄_i^# = 0, j < i) at
//    full rank;
//  - NullSpaceProjectionLaw: every task gets the acceleration it asks for
//    where the stack has room, and a lower task's reference does not change
//    a higher task's acceleration;
//  - WeightedTasksLaw: q̈ is the stationary point of the weighted cost, and a
//    lower task's reference does change a higher task's acceleration;
//  - the controllers by name, their setup errors and Fig. 4 (d) closed loops.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "hitrack/baselines/damped_hierarchy.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/math/damped_gram_inverse.hpp"
#include "test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

constexpr double kBand = 0.05, kDamping = 0.03;

// f(μ) written out from the definition (damped_gram_inverse.hpp)
double damped_filter(double mu) {
  const double e2 = kBand * kBand, l2 = kDamping * kDamping;
  mu = std::max(mu, 0.0);
  if (mu >= e2) return 1.0 / mu;
  return 1.0 / (mu + l2 * (1.0 - mu / e2));
}

Eigen::MatrixXd random_orthogonal(std::mt19937& rng, int k) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(random_matrix(rng, k, k));
  return qr.householderQ();
}

// K(t) = A(t) A(t)ᵀ with A(t) = A0 + t A1: its derivative is known exactly
struct GramPath {
  Eigen::MatrixXd A0, A1;
  Eigen::MatrixXd K(double t) const {
    const Eigen::MatrixXd A = A0 + t * A1;
    return A * A.transpose();
  }
  Eigen::MatrixXd Kdot(double t) const {
    const Eigen::MatrixXd A = A0 + t * A1;
    return A1 * A.transpose() + A * A1.transpose();
  }
};

}  // namespace

TEST(DampedGramInverse, FilterIsTheInverseAboveTheBandAndBoundedBelowIt) {
  DampedGramInverse inv(2, kBand, kDamping);
  const double e2 = kBand * kBand;
  EXPECT_DOUBLE_EQ(inv.filter(4.0), 0.25);
  EXPECT_DOUBLE_EQ(inv.filter(e2), 1.0 / e2);
  EXPECT_NEAR(inv.filter(e2 * (1 - 1e-9)), 1.0 / e2, 1e-6 / e2);  // continuous at ε²
  // its slope is not: −(1 − λ_max²/ε²)/ε⁴ below the edge, −1/ε⁴ above
  EXPECT_NEAR(inv.filter_derivative(e2 * (1 - 1e-9)), -(1 - kDamping * kDamping / e2) / (e2 * e2),
              1e-5 / (e2 * e2));
  EXPECT_DOUBLE_EQ(inv.filter_derivative(e2), -1.0 / (e2 * e2));
  // σ f(σ²) = σ/(σ² + λ²) → 0 at σ → 0 instead of 1/σ
  EXPECT_NEAR(inv.filter(1e-10), 1.0 / (kDamping * kDamping), 1e-3);
  EXPECT_LT(1e-5 * inv.filter(1e-10), 1.0);
  // f′ against a central difference inside the band and above it
  for (double mu : {0.3 * e2, 0.8 * e2, 2 * e2, 1.5}) {
    const double h = 1e-7 * mu;
    EXPECT_NEAR(inv.filter_derivative(mu), (inv.filter(mu + h) - inv.filter(mu - h)) / (2 * h),
                1e-5 * std::abs(inv.filter_derivative(mu)))
        << mu;
  }
}

TEST(DampedGramInverse, InverseAndProjectorAreTheFilterOfTheSpectrum) {
  std::mt19937 rng(3);
  const Eigen::MatrixXd U = random_orthogonal(rng, 4);
  // one eigenvalue well above ε², one in the band, one just above, one zero
  const Eigen::Vector4d mu(2.0, 0.3 * kBand * kBand, 1.2 * kBand * kBand, 0.0);
  const Eigen::MatrixXd K = U * mu.asDiagonal() * U.transpose();
  DampedGramInverse inv(4, kBand, kDamping);
  inv.decompose(K);
  EXPECT_EQ(inv.rank(), 3);
  EXPECT_EQ(inv.damped(), 1);
  Eigen::Vector4d f, g;
  for (int a = 0; a < 4; ++a) {
    f(a) = damped_filter(mu(a));
    g(a) = mu(a) * f(a);
  }
  Eigen::MatrixXd out(4, 4);
  inv.inverse(out);
  EXPECT_LT(max_abs(out - U * f.asDiagonal() * U.transpose()), 1e-9 * f.maxCoeff());
  inv.projector(out);
  EXPECT_LT(max_abs(out - U * g.asDiagonal() * U.transpose()), 1e-12);
}

TEST(DampedGramInverse, DerivativesMatchCentralDifferences) {
  std::mt19937 rng(5);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int k = 1 + trial % 6, d = 1 + trial % 3;
    GramPath path{random_matrix(rng, k, d), random_matrix(rng, k, d)};
    // shrink one direction of A into the damping band on some trials
    if (trial % 2) path.A0.col(0) *= 0.03 / std::max(path.A0.col(0).norm(), 1e-9);
    const double h = 1e-6;
    DampedGramInverse c(k, kBand, kDamping), p(k, kBand, kDamping), m(k, kBand, kDamping);
    c.decompose(path.K(0));
    p.decompose(path.K(h));
    m.decompose(path.K(-h));
    if (p.rank() != c.rank() || m.rank() != c.rank() || p.damped() != c.damped() ||
        m.damped() != c.damped())
      continue;
    Eigen::MatrixXd Gp(k, k), Gm(k, k), Pp(k, k), Pm(k, k), G_dot(k, k), P_dot(k, k);
    c.derivatives(path.Kdot(0), G_dot, P_dot);
    p.inverse(Gp);
    m.inverse(Gm);
    p.projector(Pp);
    m.projector(Pm);
    const Eigen::MatrixXd G_fd = (Gp - Gm) / (2 * h), P_fd = (Pp - Pm) / (2 * h);
    EXPECT_LT(max_abs(G_dot - G_fd), 1e-5 * std::max(1.0, max_abs(G_dot))) << trial;
    EXPECT_LT(max_abs(P_dot - P_fd), 1e-5 * std::max(1.0, max_abs(P_dot))) << trial;
    checked += c.damped() > 0 ? 1 : 0;
  }
  EXPECT_GT(checked, 10) << "trials with a damped direction";
}

namespace {

// A planar n-link arm with the stack [tip (2), link 3 x (1), joints (n)].
struct PlanarStack {
  std::shared_ptr<PlanarArm> arm;
  std::vector<std::shared_ptr<Task>> tasks;
  StackLayout layout{{1}};
  Eigen::MatrixXd M, Mdot, J, Jdot;

  explicit PlanarStack(std::mt19937& rng, int n = 5) {
    arm = random_planar_arm(rng, n);
    tasks.push_back(std::make_shared<PositionTask>("tip", *arm, "ee", std::vector<int>{0, 1}));
    tasks.push_back(std::make_shared<PositionTask>("l3", *arm, "link3", std::vector<int>{0}));
    tasks.push_back(std::make_shared<JointTask>("q", *arm));
    layout = StackLayout({2, 1, n});
  }
  void evaluate(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    arm->update(q, qd);
    M = arm->inertia();
    Mdot = arm->coriolis() + arm->coriolis().transpose();
    J.resize(layout.total, q.size());
    Jdot.resize(layout.total, q.size());
    for (int i = 0; i < layout.count(); ++i) {
      tasks[i]->update(*arm, 0.0);
      J.middleRows(layout.offsets[i], layout.dims[i]) = tasks[i]->jacobian();
      Jdot.middleRows(layout.offsets[i], layout.dims[i]) = tasks[i]->jacobian_dot();
    }
  }
};

}  // namespace

TEST(DampedHierarchy, EqualsTheTruncatedHierarchyAwayFromSingularities) {
  std::mt19937 rng(11);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    PlanarStack s(rng);
    const int n = s.arm->dof();
    s.evaluate(random_vector(rng, n, -2.5, 2.5), random_vector(rng, n, -1, 1));
    Hierarchy truncated(n, s.layout, kBand);
    DampedHierarchy damped(n, s.layout, kBand, kDamping);
    ASSERT_TRUE(truncated.compute(s.M, s.Mdot, s.J, s.Jdot));
    ASSERT_TRUE(damped.compute(s.M, s.Mdot, s.J, s.Jdot));
    if (damped.damped_directions() > 0) continue;  // a singular value in the band
    ++checked;
    const StackDecomposition &t = truncated.result(), &d = damped.result();
    EXPECT_EQ(d.ranks, t.ranks);
    auto rel = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
      return max_abs(a - b) / std::max(1.0, max_abs(b));
    };
    EXPECT_LT(rel(d.jbar_pinv, t.jbar_pinv), 1e-9);
    EXPECT_LT(rel(d.jbar_pinv_dot, t.jbar_pinv_dot), 1e-9);
    EXPECT_LT(rel(d.Pi, t.Pi), 1e-9);
    EXPECT_LT(rel(d.Pi_dot, t.Pi_dot), 1e-9);
    // strict priority: the higher tasks' Jacobians annihilate the lower inverses
    const Eigen::MatrixXd coupling = s.J.topRows(2) * d.jbar_pinv.rightCols(1 + n);
    EXPECT_LT(max_abs(coupling), 1e-9 * std::max(1.0, max_abs(d.jbar_pinv)));
  }
  EXPECT_GT(checked, 30);
}

TEST(DampedHierarchy, DampsTheSmallSingularValuesOfTheWeightedJacobian) {
  // the tip task alone on an almost stretched arm: J̄ R⁻¹ = U Σ Vᵀ has one σ in
  // the band, and J̄^# = R⁻¹ V diag(σ f(σ²)) Uᵀ
  std::mt19937 rng(13);
  for (int trial = 0; trial < 10; ++trial) {
    auto arm = random_planar_arm(rng, 3);
    PositionTask tip("tip", *arm, "ee", {0, 1});
    Eigen::VectorXd q = random_vector(rng, 3, -0.01, 0.01);
    q(0) = random_vector(rng, 1, -2, 2)(0);
    arm->update(q, Eigen::VectorXd::Zero(3));
    tip.update(*arm, 0.0);
    const Eigen::MatrixXd M = arm->inertia(), J = tip.jacobian();
    DampedHierarchy damped(3, StackLayout({2}), kBand, kDamping);
    ASSERT_TRUE(damped.compute(M, Eigen::MatrixXd::Zero(3, 3), J, Eigen::MatrixXd::Zero(2, 3)));
    const Eigen::MatrixXd R = M.llt().matrixU();  // M = RᵀR
    const Eigen::MatrixXd Rinv = R.inverse();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J * Rinv, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd sigma = svd.singularValues();
    ASSERT_LT(sigma(1), kBand) << "the configuration is meant to be nearly singular";
    ASSERT_GT(sigma(0), kBand);
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(3, 2);
    for (int a = 0; a < 2; ++a)
      expected += sigma(a) * damped_filter(sigma(a) * sigma(a)) * svd.matrixV().col(a) *
                  svd.matrixU().col(a).transpose();
    expected = Rinv * expected;
    EXPECT_LT(max_abs(damped.result().jbar_pinv - expected), 1e-9 * max_abs(expected)) << trial;
    EXPECT_EQ(damped.damped_directions(), 1);
    EXPECT_NEAR(damped.result().largest_discarded[0], sigma(1), 1e-9 * sigma(0));
  }
}

TEST(DampedHierarchy, DerivativesMatchCentralDifferences) {
  std::mt19937 rng(17);
  int checked = 0, damped_cases = 0;
  for (int trial = 0; trial < 60; ++trial) {
    PlanarStack s(rng, 4);
    const int n = 4;
    // every other trial close to the stretched arm: damped tip directions
    Eigen::VectorXd q = random_vector(rng, n, -2.5, 2.5);
    if (trial % 2)
      for (int j = 1; j < n; ++j) q(j) = random_vector(rng, 1, -0.03, 0.03)(0);
    const Eigen::VectorXd qd = random_vector(rng, n, -1, 1);
    DampedHierarchy c(n, s.layout, kBand, kDamping);
    s.evaluate(q, qd);
    ASSERT_TRUE(c.compute(s.M, s.Mdot, s.J, s.Jdot));
    // as for the truncated hierarchy: a singular value within 2e-3 of ε (the
    // band's edge) leaves too little room for the step
    bool near = false;
    for (int i = 0; i < s.layout.count(); ++i)
      near |= std::abs(c.result().smallest_retained[i] - kBand) < 2e-3 ||
              std::abs(c.result().largest_discarded[i] - kBand) < 2e-3;
    // Central differences at three steps, the best one counting: the damped
    // inverse keeps 1/λ² on the directions a task does not have (K^# is
    // (K + λ²E)⁻¹ there, smooth where one appears), which turns the round-off
    // of J̄ᵀu ≈ 0 into ~1e-10 of noise on J̄^# (a small step divides it by 2h),
    // while near a singularity the truncation error of a large step grows.
    // A wrong derivative fails at every step (by O(1), relative); the bound is
    // 5e-6 relative rather than the truncated hierarchy's 2e-6: a singular
    // value close to zero, which the damped inverse still acts on, makes the
    // best step's error 3e-6 of the derivative's size on one of the draws.
    double pinv_error = INFINITY, pi_error = INFINITY;
    bool same_partition = true;
    for (double h : {1e-4, 1e-5, 1e-6}) {
      DampedHierarchy p(n, s.layout, kBand, kDamping), m(n, s.layout, kBand, kDamping);
      s.evaluate(q + h * qd, qd);
      ASSERT_TRUE(p.compute(s.M, s.Mdot, s.J, s.Jdot));
      s.evaluate(q - h * qd, qd);
      ASSERT_TRUE(m.compute(s.M, s.Mdot, s.J, s.Jdot));
      same_partition = same_partition && p.result().ranks == c.result().ranks &&
                       m.result().ranks == c.result().ranks &&
                       p.damped_directions() == c.damped_directions() &&
                       m.damped_directions() == c.damped_directions();
      const StackDecomposition &rp = p.result(), &rm = m.result();
      pinv_error = std::min(
          pinv_error, max_abs(c.result().jbar_pinv_dot - (rp.jbar_pinv - rm.jbar_pinv) / (2 * h)));
      pi_error = std::min(pi_error, max_abs(c.result().Pi_dot - (rp.Pi - rm.Pi) / (2 * h)));
    }
    if (near || !same_partition) continue;
    ++checked;
    damped_cases += c.damped_directions() > 0;
    EXPECT_LT(pinv_error, 5e-6 * std::max(1.0, max_abs(c.result().jbar_pinv_dot))) << trial;
    EXPECT_LT(pi_error, 5e-6 * std::max(1.0, max_abs(c.result().Pi_dot))) << trial;
  }
  EXPECT_GT(checked, 40);
  EXPECT_GT(damped_cases, 10);
}

namespace {

// x_d(t) = a + b sin(ω t): a moving reference with nonzero ẋ_d and ẍ_d
class SineReference final : public Reference {
 public:
  SineReference(Eigen::VectorXd a, Eigen::VectorXd b, double w)
      : Reference(static_cast<int>(a.size())), a_(std::move(a)), b_(std::move(b)), w_(w) {}
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override {
    x = a_ + b_ * std::sin(w_ * t);
    xd = b_ * (w_ * std::cos(w_ * t));
    xdd = b_ * (-w_ * w_ * std::sin(w_ * t));
  }

 private:
  Eigen::VectorXd a_, b_;
  double w_;
};

// A 4-link planar arm, stack [tip (2), joint 1 (1)]: m = 3 < n, every task
// full rank at a generic configuration, so the stack has room for all of them.
struct RoomyStack {
  std::shared_ptr<PlanarArm> arm;
  std::vector<StackEntry> entries;
};

// With `every_joint`, the lower task is all four joints instead (m = 6 > n):
// the two tasks then compete for the tip's directions.
RoomyStack roomy_stack(std::mt19937& rng, double lower_offset, bool every_joint = false) {
  RoomyStack s;
  s.arm = random_planar_arm(rng, 4);
  auto tip = std::make_shared<PositionTask>("tip", *s.arm, "ee", std::vector<int>{0, 1});
  auto j1 = every_joint ? std::make_shared<JointTask>("q", *s.arm)
                        : std::make_shared<JointTask>("j1", *s.arm, std::vector<int>{1});
  const int lower = j1->dim();
  s.entries.push_back({tip,
                       std::make_shared<SineReference>(Eigen::Vector2d(0.5, 0.4),
                                                       Eigen::Vector2d(0.05, -0.03), 2.0),
                       TaskGains::defaults(2)});
  s.entries.push_back(
      {j1,
       std::make_shared<SineReference>(Eigen::VectorXd::Constant(lower, 0.3 + lower_offset),
                                       Eigen::VectorXd::Constant(lower, 0.2), 3.0),
       TaskGains::defaults(lower)});
  return s;
}

// a_i = ẍ_d − J̇ q̇ − K′ ẋ̃ − c s with s = ẋ̃ + K′ x̃ (task_acceleration_targets.hpp),
// for K′ = 100 E and c = 5 (the defaults), written out from the controller's
// diagnostics and the task.
Eigen::VectorXd asked_acceleration(const TrackingController& c, int level,
                                   const Eigen::VectorXd& qd) {
  const Task& task = *c.stack()[level].task;
  const int o = c.layout().offsets[level], mi = c.layout().dims[level];
  const ControllerDiagnostics& d = c.diagnostics();
  const Eigen::VectorXd e_dot = task.jacobian() * qd - d.xd_desired.segment(o, mi);
  const Eigen::VectorXd s = e_dot + 100.0 * d.error.segment(o, mi);
  return d.xdd_desired.segment(o, mi) - task.jacobian_dot() * qd - 100.0 * e_dot - 5.0 * s;
}

// q̈ of the plant under the controller's τ at (q, q̇)
Eigen::VectorXd realised_acceleration(const TrackingController& c, const Eigen::VectorXd& tau) {
  const RobotModel& m = c.model();
  return m.inertia().llt().solve(tau - m.coriolis() * m.qd() - m.gravity());
}

}  // namespace

TEST(NullSpaceProjectionLaw, EveryTaskGetsTheAccelerationItAsksForWhereTheStackHasRoom) {
  std::mt19937 rng(19);
  for (int trial = 0; trial < 20; ++trial) {
    RoomyStack s = roomy_stack(rng, 0.0);
    auto c = make_controller("nullspace_dls", s.arm, s.entries);
    const Eigen::VectorXd q = random_vector(rng, 4, -2, 2), qd = random_vector(rng, 4, -1, 1);
    Eigen::VectorXd tau(4);
    const double t = 0.1 * trial;
    ASSERT_EQ(c->step(t, q, qd, tau), StepStatus::degraded);  // m = 3 < n = 4
    if (static_cast<const DampedHierarchy&>(c->decomposition()).damped_directions() > 0) continue;
    const Eigen::VectorXd qdd = realised_acceleration(*c, tau);
    for (int level = 0; level < 2; ++level) {
      const Eigen::VectorXd a = asked_acceleration(*c, level, qd);
      const Eigen::VectorXd got = c->stack()[level].task->jacobian() * qdd;
      EXPECT_LT((got - a).norm(), 1e-8 * std::max(1.0, a.norm())) << trial << " level " << level;
    }
  }
}

TEST(NullSpaceProjectionLaw, ALowerTaskDoesNotChangeAHigherTasksAcceleration) {
  for (const char* name : {"nullspace_dls", "hierarchical", "hierarchical_damped"}) {
    std::mt19937 rng(23), rng_same(23);
    for (int trial = 0; trial < 10; ++trial) {
      RoomyStack a = roomy_stack(rng, 0.0), b = roomy_stack(rng_same, 0.4);
      auto ca = make_controller(name, a.arm, a.entries);
      auto cb = make_controller(name, b.arm, b.entries);
      const Eigen::VectorXd q = random_vector(rng, 4, -2, 2), qd = random_vector(rng, 4, -1, 1);
      random_vector(rng_same, 4, -2, 2);
      random_vector(rng_same, 4, -1, 1);
      Eigen::VectorXd tau_a(4), tau_b(4);
      ca->step(0.2, q, qd, tau_a);
      cb->step(0.2, q, qd, tau_b);
      ASSERT_GT((tau_a - tau_b).norm(), 1e-3) << "the lower task's change must reach τ";
      if (ca->diagnostics().ranks[0] < 2) continue;
      const Eigen::MatrixXd& J1 = ca->stack()[0].task->jacobian();
      const Eigen::VectorXd leak =
          J1 * (realised_acceleration(*ca, tau_a) - realised_acceleration(*cb, tau_b));
      EXPECT_LT(leak.norm(), 1e-9 * std::max(1.0, (tau_a - tau_b).norm())) << name << ' ' << trial;
    }
  }
}

TEST(WeightedTasksLaw, TheAccelerationIsTheStationaryPointOfTheWeightedCost) {
  std::mt19937 rng(29);
  for (int trial = 0; trial < 20; ++trial) {
    RoomyStack s = roomy_stack(rng, 0.0);
    ControllerSettings settings;
    settings.task_weights = std::vector<double>{1.0, 0.01};
    settings.regularization = 1e-4;
    auto c = make_controller("soft_weighted", s.arm, s.entries, settings);
    const Eigen::VectorXd q = random_vector(rng, 4, -2, 2), qd = random_vector(rng, 4, -1, 1);
    Eigen::VectorXd tau(4);
    c->step(0.1 * trial, q, qd, tau);
    const Eigen::VectorXd qdd = realised_acceleration(*c, tau);
    // ∇ (Σ w_i ‖J_i q̈ − a_i‖² + ρ‖q̈‖²) / 2 = Σ w_i J_iᵀ(J_i q̈ − a_i) + ρ q̈ = 0
    Eigen::VectorXd gradient = settings.regularization * qdd, scale = Eigen::VectorXd::Zero(4);
    for (int level = 0; level < 2; ++level) {
      const Eigen::MatrixXd& Ji = c->stack()[level].task->jacobian();
      const Eigen::VectorXd a = asked_acceleration(*c, level, qd);
      gradient += settings.task_weights[level] * Ji.transpose() * (Ji * qdd - a);
      scale += settings.task_weights[level] * (Ji.transpose() * a).cwiseAbs();
    }
    EXPECT_LT(gradient.norm(), 1e-9 * std::max(1.0, scale.norm())) << trial;
  }
}

TEST(WeightedTasksLaw, ALowerTaskChangesAHigherTasksAcceleration) {
  // soft priorities trade competing tasks off: with all four joints as the
  // lower task (m = 6 > n = 4) its reference moves the tip's acceleration, at
  // a size set by the weight ratio; the strict hierarchy on the same stack
  // does not let it (the check of the test above, here with competing tasks)
  for (const char* name : {"soft_weighted", "hierarchical", "nullspace_dls"}) {
    std::mt19937 rng(31), rng_same(31);
    RoomyStack a = roomy_stack(rng, 0.0, true), b = roomy_stack(rng_same, 0.4, true);
    auto ca = make_controller(name, a.arm, a.entries);
    auto cb = make_controller(name, b.arm, b.entries);
    const Eigen::Vector4d q(0.3, 0.8, -0.6, 0.4), qd(0.1, -0.2, 0.3, 0.0);
    Eigen::VectorXd tau_a(4), tau_b(4);
    ca->step(0.2, q, qd, tau_a);
    cb->step(0.2, q, qd, tau_b);
    ASSERT_GT((tau_a - tau_b).norm(), 1e-3) << name;
    const Eigen::MatrixXd& J1 = ca->stack()[0].task->jacobian();
    const double leak =
        (J1 * (realised_acceleration(*ca, tau_a) - realised_acceleration(*cb, tau_b))).norm();
    // the joint task asks for 0.4 rad more on every joint, so K_P·0.4 = 200 rad/s²
    // of task acceleration; weighted at 1e-1, a visible fraction reaches the tip
    if (std::string(name) == "soft_weighted")
      EXPECT_GT(leak, 1.0) << name;
    else
      EXPECT_LT(leak, 1e-9 * (tau_a - tau_b).norm()) << name;
  }
}

TEST(Baselines, SetupErrorsNameTheProblem) {
  std::mt19937 rng(37);
  RoomyStack s = roomy_stack(rng, 0.0);
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  ControllerSettings settings;
  settings.task_weights = std::vector<double>{1.0};
  EXPECT_EQ(message([&] { make_controller("soft_weighted", s.arm, s.entries, settings); }),
            "soft priorities: 1 weights for 2 tasks");
  settings.task_weights = std::vector<double>{1.0, -1.0};
  EXPECT_EQ(message([&] { make_controller("soft_weighted", s.arm, s.entries, settings); }),
            "soft priorities: every task weight must be finite and > 0");
  settings = ControllerSettings{};
  settings.torque_limit_mode = TorqueLimitMode::scale;
  EXPECT_EQ(message([&] { make_controller("soft_weighted", s.arm, s.entries, settings); }),
            "controller 'soft_weighted': law 'weighted_tasks' has no per-task torque shares to "
            "scale; use torque limit mode clip");
  EXPECT_EQ(message([&] { make_controller("nullspace_dls", s.arm, s.entries, settings); }),
            "(no error)");
  std::vector<StackEntry> fixed = s.entries;
  fixed[1].gains.damping = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_EQ(message([&] { make_controller("nullspace_dls", s.arm, fixed); }),
            "controller 'nullspace_dls', task 'j1' (stack level 2): a fixed damping D' is a term "
            "of laws (20)/(22); the acceleration-level baselines take D' = c Lambda "
            "(damping_factor) as the pole c");
  EXPECT_EQ(message([&] { make_controller("hierarchical_damped", s.arm, fixed); }), "(no error)");
  settings = ControllerSettings{};
  settings.svd_threshold = 0.0;
  EXPECT_EQ(message([&] { make_controller("nullspace_dls", s.arm, s.entries, settings); }),
            "the damped controllers damp below svd_threshold: it must be > 0");
  // between steps: the same refusals as a status
  auto c = make_controller("nullspace_dls", s.arm, s.entries);
  TaskGains g = TaskGains::defaults(1);
  g.damping = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_EQ(c->set_gains(1, g), UpdateStatus::invalid_value);
  EXPECT_EQ(c->set_gains(1, TaskGains::defaults(1)), UpdateStatus::ok);
  EXPECT_STREQ(c->law_name(), "nullspace_projection");
}

TEST(Controller, SetReferenceReplacesALevelsTrajectory) {
  std::mt19937 rng(41);
  RoomyStack s = roomy_stack(rng, 0.0);
  auto c = make_controller("hierarchical", s.arm, s.entries);
  const Eigen::Vector4d q(0.3, 0.8, -0.6, 0.4), qd = Eigen::Vector4d::Zero();
  Eigen::VectorXd tau(4);
  c->step(0.0, q, qd, tau);
  EXPECT_EQ(c->set_reference(2, s.entries[1].reference), UpdateStatus::invalid_level);
  EXPECT_EQ(c->set_reference(-1, s.entries[1].reference), UpdateStatus::invalid_level);
  EXPECT_EQ(c->set_reference(1, nullptr), UpdateStatus::wrong_size);
  EXPECT_EQ(c->set_reference(1, s.entries[0].reference), UpdateStatus::wrong_size);
  EXPECT_EQ(
      c->set_reference(1, std::make_shared<ConstantReference>(Eigen::VectorXd::Constant(1, 1.5))),
      UpdateStatus::ok);
  c->step(0.0, q, qd, tau);
  EXPECT_DOUBLE_EQ(c->diagnostics().x_desired(2), 1.5);
  EXPECT_DOUBLE_EQ(c->diagnostics().error(2), 0.8 - 1.5);
}

// The Fig. 4 (d) scenario (the stack passes the singular configuration, the
// joint task supplies the lost direction; the references are consistent, so
// no task asks for what another one refuses) with every controller that can
// take its m = 4 > n = 2 stack: each completes, the tip error never exceeds
// its initial value (no excursion at the singular pass), and it has decayed
// by the end (the nominal closed loop's slow pole is c = 5 /s over 4.5 s:
// e^−22; what remains is sampling error). The acceleration-level baselines
// share the nominal closed loop, so their torque stays within twice the
// proposed controller's. The damped hierarchy under law (20) is stiff near
// the singular pass (docs/baselines.md: inside the band both tasks act on the
// damped direction, and (20) assumes J_1 J̄_2^# = 0): at the scenario's
// dt = 1 ms it completes with a 3e3 N m spike (λ_max = 0.01 diverges; a
// finer dt does not remove it): its errors are pinned, its torque is not.
TEST(Baselines, Fig4dClosedLoops) {
  const Scenario s = load_scenario(std::string(HITRACK_SOURCE_DIR) + "/scenarios/fig4d.yaml");
  double proposed_max_tau = 0.0;
  for (const char* name :
       {"hierarchical", "hierarchical_damped", "nullspace_dls", "soft_weighted"}) {
    const bool damped = std::string(name) == "hierarchical_damped";
    const Scenario& run = s;
    RunOptions options;
    options.controller = name;
    double initial = -1.0;
    options.observer = [&](double, const Eigen::VectorXd&, const Eigen::VectorXd&,
                           const TrackingController& c) {
      if (initial < 0) initial = c.diagnostics().error.head(2).norm();
    };
    const RunOutcome out = run_scenario(run, options);
    EXPECT_TRUE(out.simulation.completed) << name;
    EXPECT_GT(initial, 0.01) << name;
    EXPECT_LE(out.tasks[0].max_error, initial * (1 + 1e-9)) << name;
    EXPECT_LT(out.tasks[0].final_error, 1e-5) << name;
    EXPECT_LT(out.tasks[1].final_error, 1e-5) << name;
    if (std::string(name) == "hierarchical") proposed_max_tau = out.simulation.max_abs_tau;
    if (!damped) {
      EXPECT_LT(out.simulation.max_abs_tau, 2.0 * proposed_max_tau) << name;
    }
  }
  EXPECT_GT(proposed_max_tau, 1.0);
}

// The null-space law's torque shares (M Δq̈_i over g + C q̇): scaled from the
// top down they sum back to the law's τ where nothing needs scaling, and keep
// every joint within its limit where something does.
TEST(NullSpaceProjectionLaw, TorqueSharesScaleWithinTheLimits) {
  std::mt19937 rng(43);
  RoomyStack s = roomy_stack(rng, 0.0);
  const Eigen::Vector4d q(0.3, 0.8, -0.6, 0.4), qd(0.5, -0.4, 0.3, 0.2);
  Eigen::VectorXd tau_free(4), tau(4);
  auto unlimited = make_controller("nullspace_dls", s.arm, s.entries);
  unlimited->step(0.2, q, qd, tau_free);
  ControllerSettings settings;
  settings.torque_limit_mode = TorqueLimitMode::scale;
  settings.torque_limits = 0.5 * tau_free.cwiseAbs().maxCoeff() * Eigen::VectorXd::Ones(4);
  auto limited = make_controller("nullspace_dls", s.arm, s.entries, settings);
  limited->step(0.2, q, qd, tau);
  EXPECT_TRUE(limited->diagnostics().torque_limit.exceeded);
  EXPECT_GE(limited->diagnostics().torque_limit.first_scaled_level, 0);
  EXPECT_LE(tau.cwiseAbs().maxCoeff(), settings.torque_limits(0) * (1 + 1e-12));
  EXPECT_LT((limited->diagnostics().tau_unlimited - tau_free).norm(),
            1e-12 * std::max(1.0, tau_free.norm()));
}
