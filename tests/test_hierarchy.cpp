// Propositions 1–6 of the paper as property tests over random planar arms and
// random stacks (m > n, repeated tasks, exactly singular configurations), and
// every derivative of the hierarchy against central differences at fixed rank.
#include <gtest/gtest.h>

#include "hitrack/baselines/inverse_extended_jacobian.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "svd_reference_hierarchy.hpp"
#include "test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

struct RandomStack {
  std::shared_ptr<PlanarArm> arm;
  std::vector<std::shared_ptr<Task>> tasks;
  StackLayout layout{{1}};
};

// Tasks drawn from: tip/link positions (1 or 2 components), joint subsets,
// repeats of earlier tasks; always at least n rows in total (Assumption 1).
RandomStack random_stack(std::mt19937& rng, int n) {
  RandomStack s;
  s.arm = random_planar_arm(rng, n);
  std::uniform_int_distribution<int> kind(0, 3), count(2, 5);
  std::vector<int> dims;
  const int r = count(rng);
  for (int i = 0; i < r || std::accumulate(dims.begin(), dims.end(), 0) < n; ++i) {
    std::shared_ptr<Task> t;
    switch (kind(rng)) {
      case 0:
        t = std::make_shared<PositionTask>("tip", *s.arm, "ee", std::vector<int>{0, 1});
        break;
      case 1: {
        const std::string link = "link" + std::to_string(1 + rng() % n);
        t = std::make_shared<PositionTask>("p", *s.arm, link, std::vector<int>{int(rng() % 2)},
                                           Eigen::Vector3d(0.1, 0.0, 0.0));
        break;
      }
      case 2: {
        std::vector<int> j;
        for (int a = 0; a < n; ++a)
          if (rng() % 2) j.push_back(a);
        if (j.empty()) j.push_back(0);
        t = std::make_shared<JointTask>("qs", *s.arm, j);
        break;
      }
      default:
        t = s.tasks.empty() ? std::make_shared<JointTask>("q", *s.arm)
                            : s.tasks[rng() % s.tasks.size()];
    }
    s.tasks.push_back(t);
    dims.push_back(t->dim());
  }
  s.layout = StackLayout(dims);
  return s;
}

struct Evaluated {
  Eigen::MatrixXd M, Mdot, J, Jdot;
};

Evaluated evaluate(RandomStack& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  s.arm->update(q, qd);
  Evaluated e;
  e.M = s.arm->inertia();
  e.Mdot = s.arm->coriolis() + s.arm->coriolis().transpose();
  e.J.resize(s.layout.total, q.size());
  e.Jdot.resize(s.layout.total, q.size());
  for (int i = 0; i < s.layout.count(); ++i) {
    s.tasks[i]->update(*s.arm, 0.0);
    e.J.middleRows(s.layout.offsets[i], s.layout.dims[i]) = s.tasks[i]->jacobian();
    e.Jdot.middleRows(s.layout.offsets[i], s.layout.dims[i]) = s.tasks[i]->jacobian_dot();
  }
  return e;
}

// Configurations: random; with the joints past the first exactly at 0 (a
// stretched arm, exactly singular for the tip task); or close to 0 (nearly
// singular: singular values inside (0, ε], the cases the truncation exists for).
enum class Kind { generic, singular, near_singular };
Eigen::VectorXd random_configuration(std::mt19937& rng, int n, Kind kind) {
  Eigen::VectorXd q = random_vector(rng, n, -2.5, 2.5);
  for (int j = 1; j < n; ++j) {
    if (kind == Kind::singular) q(j) = 0.0;
    if (kind == Kind::near_singular) q(j) = random_vector(rng, 1, -0.04, 0.04)(0);
  }
  return q;
}
Kind kind_of(int trial) { return static_cast<Kind>(trial % 3); }

}  // namespace

TEST(Hierarchy, Propositions1to3And5OnRandomStacks) {
  std::mt19937 rng(20);
  int stacks_with_truncation = 0, stacks_with_zero_tasks = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 5;
    RandomStack s = random_stack(rng, n);
    const Eigen::VectorXd q = random_configuration(rng, n, kind_of(trial)),
                          qd = random_vector(rng, n, -1, 1);
    Evaluated e = evaluate(s, q, qd);
    Hierarchy h(n, s.layout, 0.05);
    ASSERT_TRUE(h.compute(e.M, e.Mdot, e.J, e.Jdot));
    const StackDecomposition& d = h.result();
    const Eigen::MatrixXd Minv = e.M.inverse();
    const double tol = 1e-9;
    const int r = s.layout.count();
    bool truncated = false;
    for (int i = 1; i <= r; ++i) {
      const Eigen::MatrixXd& P = h.projector(i);
      EXPECT_LT(max_abs(P * P - P), tol) << "(7) idempotent, task " << i;
      EXPECT_LT(max_abs(P.transpose() * e.M - e.M * P), tol) << "(8) M-symmetric";
      for (int j = 0; j < i; ++j) {
        EXPECT_LT(max_abs(P * h.projector(j) - P), tol) << "(9) P_i P_j = P_i";
        EXPECT_LT(max_abs(h.projector(j) * P - P), tol) << "(9) P_j P_i = P_i";
      }
    }
    for (int i = 0; i < r; ++i) {
      const auto Ji = d.jbar.middleRows(s.layout.offsets[i], s.layout.dims[i]);
      const auto Jpi = d.jbar_pinv.middleCols(s.layout.offsets[i], s.layout.dims[i]);
      truncated |= d.largest_discarded[i] > 1e-12;
      for (int j = 0; j < r; ++j) {
        if (i == j) continue;
        const auto Jj = d.jbar.middleRows(s.layout.offsets[j], s.layout.dims[j]);
        const auto Jpj = d.jbar_pinv.middleCols(s.layout.offsets[j], s.layout.dims[j]);
        EXPECT_LT(max_abs(Jj * Jpi), tol) << "(10)";
        EXPECT_LT(max_abs(Jpj.transpose() * e.M * Jpi), tol) << "(11)";
        EXPECT_LT(max_abs(Jj * Minv * Ji.transpose()), tol) << "(12)";
      }
    }
    // Proposition 5 (19a): Π Λ = Λ, with Λ block-diagonal by (11)
    const Eigen::MatrixXd Lambda = d.jbar_pinv.transpose() * e.M * d.jbar_pinv;
    EXPECT_LT(max_abs(d.Pi * Lambda - Lambda), tol);
    EXPECT_LT(max_abs(d.Pi - d.jbar * d.jbar_pinv), tol);
    // Proposition 3: after the tasks use up all n DoF, J̄ = J̄⁺ = 0
    int acc = 0;
    bool zero_seen = false;
    for (int i = 0; i < r; ++i) {
      if (acc == n) {
        zero_seen = true;
        EXPECT_EQ(d.ranks[i], 0);
        EXPECT_LT(max_abs(d.jbar.middleRows(s.layout.offsets[i], s.layout.dims[i])), tol);
        EXPECT_LT(max_abs(d.jbar_pinv.middleCols(s.layout.offsets[i], s.layout.dims[i])), tol);
      }
      acc += d.ranks[i];
    }
    EXPECT_EQ(acc, d.total_rank);
    // J̄⁺ J̄ = E when rank(J̄) = n
    if (d.total_rank == n) {
      EXPECT_LT(max_abs(d.jbar_pinv * d.jbar - Eigen::MatrixXd::Identity(n, n)), 1e-8);
      EXPECT_LT(max_abs(h.projector(r)), 1e-8);
    }
    stacks_with_truncation += truncated;
    stacks_with_zero_tasks += zero_seen;
  }
  // the sample must actually contain the cases the properties are about
  EXPECT_GT(stacks_with_truncation, 20);
  EXPECT_GT(stacks_with_zero_tasks, 50);
}

// J = T J̄ (Proposition 4) and Proposition 6 (P_i is the null-space projector of
// the augmented Jacobian) hold exactly when nothing is truncated: ε = 0, at
// generic and at exactly singular configurations (whose zero singular values
// are round-off, below the numerical rank). Configurations with a retained
// singular value under 1e-3 are left out: without truncation the inverse there
// amplifies round-off by 1/σ², which is what the truncation is for.
TEST(Hierarchy, Propositions4And6WithoutTruncation) {
  std::mt19937 rng(21);
  int checked = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 2 + trial % 5;
    RandomStack s = random_stack(rng, n);
    const Kind kind = trial % 2 ? Kind::generic : Kind::singular;
    const Eigen::VectorXd q = random_configuration(rng, n, kind), qd = random_vector(rng, n, -1, 1);
    Evaluated e = evaluate(s, q, qd);
    Hierarchy h(n, s.layout, 0.0);
    ASSERT_TRUE(h.compute(e.M, e.Mdot, e.J, e.Jdot));
    const StackDecomposition& d = h.result();
    if (*std::min_element(d.smallest_retained.begin(), d.smallest_retained.end()) < 1e-3) continue;
    ++checked;
    for (int i = 0; i < s.layout.count(); ++i) {
      const int rows = s.layout.offsets[i] + s.layout.dims[i];
      EXPECT_LT(max_abs(e.J.topRows(rows) * h.projector(i + 1)), 1e-8) << "Prop. 6, J^A";
      EXPECT_LT(max_abs(d.jbar.topRows(rows) * h.projector(i + 1)), 1e-8) << "Prop. 6, J̄^A";
    }
    Eigen::MatrixXd T, T_dot;
    form_transformation(s.layout, e.J, e.Jdot, d, T, T_dot);
    if (d.total_rank == n) {
      EXPECT_LT(max_abs(e.J - T * d.jbar), 1e-8) << "J = T J̄";
    }
  }
  EXPECT_GT(checked, 75);
}

TEST(Hierarchy, DerivativesMatchCentralDifferencesAtFixedRank) {
  std::mt19937 rng(22);
  int checked = 0, skipped = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 2 + trial % 5;
    RandomStack s = random_stack(rng, n);
    const Eigen::VectorXd q = random_configuration(rng, n, Kind::generic),
                          qd = random_vector(rng, n, -1, 1);
    const double eps = 0.05, h = 1e-6;
    Hierarchy hc(n, s.layout, eps), hp(n, s.layout, eps), hm(n, s.layout, eps);
    Evaluated e = evaluate(s, q, qd);
    hc.compute(e.M, e.Mdot, e.J, e.Jdot);
    // skip configurations with a singular value within a margin of ε
    bool near = false;
    for (int i = 0; i < s.layout.count(); ++i)
      near |= std::abs(hc.result().smallest_retained[i] - eps) < 2e-3 ||
              std::abs(hc.result().largest_discarded[i] - eps) < 2e-3;
    Evaluated ep = evaluate(s, q + h * qd, qd), em = evaluate(s, q - h * qd, qd);
    hp.compute(ep.M, ep.Mdot, ep.J, ep.Jdot);
    hm.compute(em.M, em.Mdot, em.J, em.Jdot);
    if (near || hp.result().ranks != hc.result().ranks || hm.result().ranks != hc.result().ranks) {
      ++skipped;
      continue;
    }
    ++checked;
    const StackDecomposition &c = hc.result(), &p = hp.result(), &m = hm.result();
    auto fd = [&](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b) / (2 * h); };
    auto scale = [](const Eigen::MatrixXd& a) { return std::max(1.0, max_abs(a)); };
    Eigen::MatrixXd jbar_dot(s.layout.total, n);
    hc.jbar_dot(jbar_dot);
    EXPECT_LT(max_abs(jbar_dot - fd(p.jbar, m.jbar)), 2e-6 * scale(jbar_dot));
    EXPECT_LT(max_abs(c.jbar_pinv_dot - fd(p.jbar_pinv, m.jbar_pinv)),
              2e-6 * scale(c.jbar_pinv_dot));
    Eigen::MatrixXd Tc, Tc_dot, Tp, Tp_dot, Tm, Tm_dot;
    form_transformation(s.layout, e.J, e.Jdot, c, Tc, Tc_dot);
    form_transformation(s.layout, ep.J, ep.Jdot, p, Tp, Tp_dot);
    form_transformation(s.layout, em.J, em.Jdot, m, Tm, Tm_dot);
    EXPECT_LT(max_abs(Tc_dot - fd(Tp, Tm)), 2e-6 * scale(Tc_dot));
    EXPECT_LT(max_abs(c.Pi_dot - fd(p.Pi, m.Pi)), 2e-6 * scale(c.Pi_dot));
    for (int i = 0; i <= s.layout.count(); ++i)
      EXPECT_LT(max_abs(hc.projector_dot(i) - fd(hp.projector(i), hm.projector(i))),
                2e-6 * scale(hc.projector_dot(i)));
  }
  EXPECT_GT(checked, 80) << "skipped " << skipped;
}

// The weighted-coordinate computation (m_i×m_i eigenproblems) against the
// direct transcription of (5)–(15) with n×n projectors and full SVDs, on the
// random stacks above: every output, derivatives included. Configurations
// with a singular value within 1e-6 of ε are left out (the rank may
// legitimately differ there), so are ε = 0 runs at exactly singular
// configurations (the two round-off floors differ).
TEST(Hierarchy, AgreesWithTheSvdTranscription) {
  std::mt19937 rng(23);
  int compared = 0, truncated = 0, skipped_tasks = 0, factored_tasks = 0, spent_tasks = 0,
      compiled = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 6;
    RandomStack s = random_stack(rng, n);
    const Kind kind = kind_of(trial);
    const double eps = (trial / 3) % 4 == 3 ? 0.0 : 0.05;
    if (eps == 0.0 && kind == Kind::singular) continue;
    const Eigen::VectorXd q = random_configuration(rng, n, kind), qd = random_vector(rng, n, -1, 1);
    Evaluated e = evaluate(s, q, qd);
    SvdHierarchy ref(n, s.layout, eps);
    ASSERT_TRUE(ref.compute(e.M, e.Mdot, e.J, e.Jdot));
    const StackDecomposition& b = ref.result();
    bool near = false;
    for (int i = 0; i < s.layout.count(); ++i)
      near |= std::abs(b.smallest_retained[i] - eps) < 1e-6 ||
              std::abs(b.largest_discarded[i] - eps) < 1e-6;
    if (near) continue;
    ++compared;
    // both compiled forms: for n = 6, 7 `automatic` runs the kernel compiled for that n
    for (const Hierarchy::Kernel kernel :
         {Hierarchy::Kernel::automatic, Hierarchy::Kernel::dynamic}) {
      Hierarchy fast(n, s.layout, eps, kernel);
      ASSERT_TRUE(fast.compute(e.M, e.Mdot, e.J, e.Jdot));
      const bool fixed = kernel == Hierarchy::Kernel::automatic && (n == 6 || n == 7);
      ASSERT_EQ(fast.compiled_dof(), fixed ? n : -1);
      compiled += fixed;
      const StackDecomposition& a = fast.result();
      const std::string where =
          std::string(fixed ? "compiled n" : "run-time n") + ", trial " + std::to_string(trial);
      ASSERT_EQ(a.ranks, b.ranks) << where;
      EXPECT_EQ(a.total_rank, b.total_rank);
      auto close = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
        return max_abs(x - y) <= 1e-9 * std::max(1.0, max_abs(y));
      };
      EXPECT_TRUE(close(a.jbar, b.jbar)) << "J̄, " << where;
      Eigen::MatrixXd jbar_dot(s.layout.total, n);
      fast.jbar_dot(jbar_dot);
      EXPECT_TRUE(close(jbar_dot, ref.jbar_dot())) << "d(J̄), " << where;
      EXPECT_TRUE(close(a.jbar_pinv, b.jbar_pinv)) << "J̄⁺, " << where;
      EXPECT_TRUE(close(a.jbar_pinv_dot, b.jbar_pinv_dot)) << "d(J̄⁺), " << where;
      EXPECT_TRUE(close(a.Pi, b.Pi)) << "Π, " << where;
      EXPECT_TRUE(close(a.Pi_dot, b.Pi_dot)) << "Π̇, " << where;
      for (int i = 0; i <= s.layout.count(); ++i) {
        EXPECT_TRUE(close(fast.projector(i), ref.projector(i))) << "P_" << i << ", " << where;
        EXPECT_TRUE(close(fast.projector_dot(i), ref.projector_dot(i)))
            << "Ṗ_" << i << ", " << where;
      }
      for (int i = 0; i < s.layout.count(); ++i) {
        if (b.ranks[i] > 0) {
          EXPECT_NEAR(a.smallest_retained[i], b.smallest_retained[i],
                      1e-9 * std::max(1.0, b.smallest_retained[i]));
        }
        if (b.largest_discarded[i] > 1e-6) {
          truncated += kernel == Hierarchy::Kernel::dynamic;
          EXPECT_NEAR(a.largest_discarded[i], b.largest_discarded[i], 1e-9);
        }
      }
      if (kernel == Hierarchy::Kernel::dynamic) {
        skipped_tasks += s.layout.count() - fast.decomposed_tasks();
        factored_tasks += fast.factored_tasks();
        spent_tasks += fast.spent_tasks();
      }
    }
  }
  EXPECT_GT(compared, 200);
  EXPECT_GT(compiled, 40) << "the kernels compiled for n = 6, 7 must be compared";
  EXPECT_GT(truncated, 20) << "discarded singular values in (1e-6, ε] must occur";
  EXPECT_GT(skipped_tasks, 50) << "Proposition-3 skips must occur";
  EXPECT_GT(factored_tasks, 35) << "tasks with more rows than freedom left must occur";
  EXPECT_GT(spent_tasks, 100) << "tasks with nothing left above ε must occur";
}

// The same comparison on random matrices for sizes the robot stacks above do
// not reach: n = 12, 16, 20, tasks with m_i > 8 and at least m_i DoF left (the
// Jacobi-SVD path of the m_i×m_i eigenproblem), the factor path with m_i > 8
// and with more than 8 DoF left (Jacobi rotations on the d×d problem), and
// products large enough for Eigen's GEMM.
TEST(Hierarchy, AgreesWithTheSvdTranscriptionOnLargeRandomStacks) {
  std::mt19937 rng(24);
  int factored = 0;
  for (const auto& [n, dims] : std::vector<std::pair<int, std::vector<int>>>{{12, {3, 4, 12}},
                                                                             {20, {6, 6, 20}},
                                                                             {20, {3, 20}},
                                                                             {12, {2, 12, 12}},
                                                                             {16, {8, 3, 16}},
                                                                             {20, {12, 3, 20}}}) {
    const StackLayout layout(dims);
    const Eigen::MatrixXd G = random_matrix(rng, n, n), S = random_matrix(rng, n, n);
    const Eigen::MatrixXd M = G * G.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd Mdot = S + S.transpose();
    Eigen::MatrixXd J = random_matrix(rng, layout.total, n),
                    Jdot = random_matrix(rng, layout.total, n);
    J.bottomRows(n).setIdentity();  // a final joint task
    Jdot.bottomRows(n).setZero();
    Hierarchy fast(n, layout, 0.05);
    SvdHierarchy ref(n, layout, 0.05);
    ASSERT_TRUE(fast.compute(M, Mdot, J, Jdot));
    ASSERT_TRUE(ref.compute(M, Mdot, J, Jdot));
    const StackDecomposition &a = fast.result(), &b = ref.result();
    ASSERT_EQ(a.ranks, b.ranks) << "n = " << n;
    auto close = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
      return max_abs(x - y) <= 1e-9 * std::max(1.0, max_abs(y));
    };
    EXPECT_TRUE(close(a.jbar, b.jbar)) << n;
    Eigen::MatrixXd jbar_dot(layout.total, n);
    fast.jbar_dot(jbar_dot);
    EXPECT_TRUE(close(jbar_dot, ref.jbar_dot())) << n;
    EXPECT_TRUE(close(a.jbar_pinv, b.jbar_pinv)) << n;
    EXPECT_TRUE(close(a.jbar_pinv_dot, b.jbar_pinv_dot)) << n;
    EXPECT_TRUE(close(a.Pi_dot, b.Pi_dot)) << n;
    for (int i = 0; i <= layout.count(); ++i)
      EXPECT_TRUE(close(fast.projector_dot(i), ref.projector_dot(i))) << n << ", P_" << i;
    factored += fast.factored_tasks();
  }
  EXPECT_GT(factored, 0);
}

TEST(Hierarchy, StretchedArmHandsTheLostDirectionToTheNextTask) {
  // Fig. 4: at the fully stretched arm the tip task keeps one direction
  // (rank 1), the joint task below gets the other.
  auto arm = fig4_arm();
  auto tip = std::make_shared<PositionTask>("tip", *arm, "ee", std::vector<int>{0, 1});
  auto joints = std::make_shared<JointTask>("q", *arm);
  StackLayout layout({2, 2});
  Hierarchy h(2, layout, 0.05);
  const Eigen::Vector2d q(0.3, 0.0), qd(0.1, -0.2);
  arm->update(q, qd);
  tip->update(*arm, 0);
  joints->update(*arm, 0);
  Eigen::MatrixXd J(4, 2), Jd(4, 2);
  J << tip->jacobian(), joints->jacobian();
  Jd << tip->jacobian_dot(), joints->jacobian_dot();
  ASSERT_TRUE(h.compute(arm->inertia(), arm->coriolis() + arm->coriolis().transpose(), J, Jd));
  EXPECT_EQ(h.result().ranks, (std::vector<int>{1, 1}));
  EXPECT_EQ(h.result().total_rank, 2);
  EXPECT_LT(h.result().largest_discarded[0], 1e-12);
}

TEST(Hierarchy, RejectsBadSetup) {
  EXPECT_THROW(Hierarchy(2, StackLayout({2}), -0.1), std::invalid_argument);
  EXPECT_THROW(StackLayout({}), std::invalid_argument);
  try {
    StackLayout({2, 0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "task 2 has dimension 0, expected >= 1");
  }
}

// README, "Truncated J̄": singular values σ ≤ ε of J̄_i R⁻¹ are dropped. With
// M = E (R = E exactly) and J = diag(1, ε) the weighted Gram matrix is
// diag(1, ε·ε), whose second eigenvalue is the cut ε² bit for bit: σ = ε is
// dropped (rank 1), the next double above ε is kept (rank 2).
TEST(Hierarchy, ASingularValueEqualToEpsilonIsDropped) {
  const double eps = 0.05;
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2), Z = Eigen::MatrixXd::Zero(2, 2);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, 2);
  J(0, 0) = 1.0;
  J(1, 1) = eps;
  for (const Hierarchy::Kernel kernel :
       {Hierarchy::Kernel::automatic, Hierarchy::Kernel::dynamic}) {
    Hierarchy h(2, StackLayout({2}), eps, kernel);
    h.compute(M, Z, J, Z);
    EXPECT_EQ(h.result().ranks[0], 1);
    EXPECT_EQ(h.result().largest_discarded[0], eps);
    J(1, 1) = std::nextafter(eps, 1.0);
    h.compute(M, Z, J, Z);
    EXPECT_EQ(h.result().ranks[0], 2);
    J(1, 1) = eps;
  }
}

// A task at the edge of the truncation: the first task (M = E, so J̄_1 R⁻¹ =
// J_1) nearly of rank 1 with ‖J_1‖_F² one to a few ulps under ε², where the
// computed trace of K_1 = J_1 J_1ᵀ and its computed largest eigenvalue can fall
// on either side of ε². The rank is then round-off's choice, 0 or 1, but the
// decomposition must be the one of that rank: with rank 0 the task's columns
// of J̄⁺ vanish, with rank 1 they are v_1 σ_1⁻¹ u_1ᵀ of the SVD of J_1; the
// joint task below takes what is left. Rows 1, 2, 3 (the compile-time kernels)
// and 4, on both kernels.
TEST(Hierarchy, ATaskAtTheTruncationEdgeIsDecomposedAtTheRankItGets) {
  const double eps = 0.05;
  const int n = 7;
  std::mt19937 rng(91);
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n), Z = Eigen::MatrixXd::Zero(n, n);
  int rank_one = 0, rank_zero = 0;
  for (const int m : {1, 2, 3, 4}) {
    for (const Hierarchy::Kernel kernel :
         {Hierarchy::Kernel::automatic, Hierarchy::Kernel::dynamic}) {
      Hierarchy h(n, StackLayout({m, n}), eps, kernel);
      for (int trial = 0; trial < 200; ++trial) {
        Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m + n, n);
        auto J1 = J.topRows(m);
        J1 = random_matrix(rng, m, 1) * random_matrix(rng, 1, n) + 1e-9 * random_matrix(rng, m, n);
        J1 *= eps / J1.norm();
        while (!(J1.squaredNorm() < eps * eps)) J1 *= 1.0 - 0x1p-52;
        J.bottomRows(n).setIdentity();
        ASSERT_TRUE(h.compute(M, Z, J, Eigen::MatrixXd::Zero(m + n, n)));
        const StackDecomposition& d = h.result();
        const int rank = d.ranks[0];
        ASSERT_TRUE(rank == 0 || rank == 1) << "m = " << m << ", trial " << trial;
        EXPECT_EQ(d.ranks[1], n - rank);
        Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(n, m);
        if (rank == 1) {
          const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J1,
                                                      Eigen::ComputeFullU | Eigen::ComputeFullV);
          expected =
              svd.matrixV().col(0) * svd.matrixU().col(0).transpose() / svd.singularValues()(0);
          ++rank_one;
        } else {
          ++rank_zero;
        }
        EXPECT_LT((d.jbar_pinv.leftCols(m) - expected).norm(), 1e-9 / eps)
            << "m = " << m << ", trial " << trial << ", rank " << rank;
        EXPECT_TRUE(d.jbar_pinv.allFinite() && d.jbar_pinv_dot.allFinite());
      }
    }
  }
  // both outcomes occur, so both branches above are exercised
  EXPECT_GT(rank_one, 0);
  EXPECT_GT(rank_zero, 0);
}

// The factor path (a task with more rows than the d DoF left, K_i = A Aᵀ from
// the d×d problem of AᵀA) when one of the d eigenvalues is discarded but not
// zero (0 < σ ≤ ε): the derivatives then need the correction of the discarded
// w_j = A v_j (truncated_gram_pinv.hpp). Built so that it happens: task 1 takes
// n − d DoF, task 2 (m_2 > d rows) sees, on the d free directions, singular
// values (1, …, 0.03) with 0.03 < ε = 0.05. Against the SVD transcription of
// (5)–(15) with n×n projectors, which has no factor path.
TEST(Hierarchy, FactorPathWithANonzeroDiscardedEigenvalueAgreesWithTheSvdTranscription) {
  std::mt19937 rng(57);
  int checked = 0;
  for (const auto& [n, k1, m2, d] : std::vector<std::tuple<int, int, int, int>>{
           {3, 1, 3, 2}, {5, 2, 4, 3}, {7, 4, 7, 3}, {7, 5, 3, 2}, {6, 3, 6, 3}}) {
    const Eigen::MatrixXd G = random_matrix(rng, n, n);
    const Eigen::MatrixXd M = G * G.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd S = random_matrix(rng, n, n), Mdot = S + S.transpose();
    const Eigen::MatrixXd R = M.llt().matrixU();
    // task 1: k1 rows of full rank; Z spans the null space of B_1 = J_1 R⁻¹
    const Eigen::MatrixXd J1 = random_matrix(rng, k1, n);
    const Eigen::MatrixXd B1 = J1 * R.inverse();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd1(B1, Eigen::ComputeFullV);
    const Eigen::MatrixXd Zn = svd1.matrixV().rightCols(n - k1);
    ASSERT_EQ(n - k1, d);
    // task 2: B_2 Z = U diag(σ) Wᵀ with σ = (1, 0.6, …, 0.03), plus any part along range(B_1ᵀ)
    Eigen::VectorXd sigma = Eigen::VectorXd::LinSpaced(d, 1.0, 0.6);
    sigma(d - 1) = 0.03;
    Eigen::JacobiSVD<Eigen::MatrixXd> u(random_matrix(rng, m2, m2), Eigen::ComputeFullU),
        w(random_matrix(rng, d, d), Eigen::ComputeFullU);
    const Eigen::MatrixXd A =
        u.matrixU().leftCols(d) * sigma.asDiagonal() * w.matrixU().transpose();
    const Eigen::MatrixXd B2 =
        A * Zn.transpose() + random_matrix(rng, m2, k1) * svd1.matrixV().leftCols(k1).transpose();
    Eigen::MatrixXd J(k1 + m2, n), Jdot = random_matrix(rng, k1 + m2, n);
    J << J1, B2 * R;
    const StackLayout layout({k1, m2});
    SvdHierarchy ref(n, layout, 0.05);
    ASSERT_TRUE(ref.compute(M, Mdot, J, Jdot));
    const StackDecomposition& b = ref.result();
    ASSERT_EQ(b.ranks, (std::vector<int>{k1, d - 1}));
    ASSERT_NEAR(b.largest_discarded[1], 0.03, 1e-9);
    for (const Hierarchy::Kernel kernel :
         {Hierarchy::Kernel::automatic, Hierarchy::Kernel::dynamic}) {
      Hierarchy fast(n, layout, 0.05, kernel);
      ASSERT_TRUE(fast.compute(M, Mdot, J, Jdot));
      ASSERT_EQ(fast.factored_tasks(), 1) << "task 2 must take the factor path";
      const StackDecomposition& a = fast.result();
      ASSERT_EQ(a.ranks, b.ranks);
      EXPECT_NEAR(a.largest_discarded[1], 0.03, 1e-9);
      const std::string where = "n = " + std::to_string(n) + ", d = " + std::to_string(d);
      // the same 1e-9 relative agreement as AgreesWithTheSvdTranscription
      auto close = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
        return max_abs(x - y) <= 1e-9 * std::max(1.0, max_abs(y));
      };
      EXPECT_TRUE(close(a.jbar_pinv, b.jbar_pinv)) << "J̄⁺, " << where;
      EXPECT_TRUE(close(a.jbar_pinv_dot, b.jbar_pinv_dot)) << "d(J̄⁺), " << where;
      EXPECT_TRUE(close(a.Pi, b.Pi)) << "Π, " << where;
      EXPECT_TRUE(close(a.Pi_dot, b.Pi_dot)) << "Π̇, " << where;
      for (int i = 0; i <= layout.count(); ++i)
        EXPECT_TRUE(close(fast.projector_dot(i), ref.projector_dot(i)))
            << "Ṗ_" << i << ", " << where;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 10);
}

// The [13] baseline's d(J̄⁻¹) = −J̄⁻¹ d(J̄) J̄⁻¹ against a central difference of
// J̄⁻¹ along the motion (q + h q̇), on square stacks (tip position, then the
// joints past the second: m = n) at configurations away from the singularity.
// The tolerance is the one of the hierarchy's derivatives above (2e-6 relative:
// the O(h²) truncation error and the O(u/h) round-off of the difference).
TEST(Hierarchy, BaselineInverseDerivativeMatchesCentralDifferences) {
  std::mt19937 rng(58);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + trial % 4;
    RandomStack s;
    s.arm = random_planar_arm(rng, n);
    s.tasks.push_back(std::make_shared<PositionTask>("tip", *s.arm, "ee", std::vector<int>{0, 1}));
    std::vector<int> dims{2}, rest;
    for (int j = 2; j < n; ++j) rest.push_back(j);
    if (!rest.empty()) {
      s.tasks.push_back(std::make_shared<JointTask>("q", *s.arm, rest));
      dims.push_back(n - 2);
    }
    s.layout = StackLayout(dims);
    Eigen::VectorXd q = random_vector(rng, n, -2.5, 2.5);
    q(1) = std::copysign(0.4 + std::abs(q(1)) / 2.5, q(1));  // elbow bent: J̄ invertible
    const Eigen::VectorXd qd = random_vector(rng, n, -1, 1);
    auto inverse_at = [&](const Eigen::VectorXd& x, Eigen::MatrixXd* rate) {
      Evaluated e = evaluate(s, x, qd);
      InverseExtendedJacobian b(n, s.layout);
      EXPECT_TRUE(b.compute(e.M, e.Mdot, e.J, e.Jdot));
      if (rate) *rate = b.result().jbar_pinv_dot;
      return Eigen::MatrixXd(b.result().jbar_pinv);
    };
    Eigen::MatrixXd rate;
    const Eigen::MatrixXd inv = inverse_at(q, &rate);
    const double h = 1e-6;
    const Eigen::MatrixXd fd =
        (inverse_at(q + h * qd, nullptr) - inverse_at(q - h * qd, nullptr)) / (2 * h);
    EXPECT_LT(max_abs(rate - fd), 2e-6 * std::max(1.0, max_abs(rate))) << "trial " << trial;
    // J̄⁻¹ is the inverse of the untruncated J̄
    Evaluated e = evaluate(s, q, qd);
    Hierarchy exact(n, s.layout, 0.0);
    ASSERT_TRUE(exact.compute(e.M, e.Mdot, e.J, e.Jdot));
    EXPECT_LT(max_abs(inv * exact.result().jbar - Eigen::MatrixXd::Identity(n, n)), 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 40);
}
