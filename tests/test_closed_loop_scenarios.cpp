// The closed loop (21) in the paper's experiments: Fig. 4 (d) and Fig. 6 from
// their scenario files, both laws, the plant equal to the model.
//
// With D′_i = c Λ_i (footnote 7: c = 5) and Λ̇ = Γ + Γᵀ, (24) gives for
// V_i = ½ s_iᵀ Λ_i s_i:
//   law (20): Λ_i ṡ_i = −(Γ_d,i + D_i) s_i, so V̇_i = −2c V_i for every task;
//   law (22): Λ ṡ = −(Γ + D) s couples the tasks; the sum V = Σ V_i has V̇ = −2c V.
// The runs start off the reference at rest (s(0) ≠ 0) and are checked while
// the ranks do not change (before Fig. 4's singular instant at t = 2 s and
// Fig. 6's first gate switch at t ≈ 1 s). The scenario's own integration
// (Euler, 1 ms) is replaced by RK4 at 2e-4 s and 1e-4 s: the sampled loop holds
// τ over each period, so V departs from V(0) e^{−2ct} by O(dt), and halving dt
// must halve the departure (ratio 1/2; the assertion allows up to 0.6). A wrong
// term of the law leaves a departure that does not shrink with dt.
#include <gtest/gtest.h>

#include <cmath>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

using namespace hitrack;

namespace {

struct Decay {
  double max_departure = 0.0;
  double smallest_v0 = INFINITY;
  int tasks_checked = 0;
  bool completed = false;
};

Decay run(const std::string& name, ControlLaw law, double dt, double duration,
          double damping_factor) {
  Scenario s = load_scenario(std::string(HITRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  s.integrator = Integrator::RK4;
  s.simulation.dt = dt;
  s.simulation.duration = duration;
  s.controller_settings.law = law;
  Decay out;
  std::vector<double> V0;
  std::vector<int> ranks0;
  RunOptions options;
  options.observer = [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&,
                         const TrackingController& c) {
    const StackDecomposition& d = c.decomposition().result();
    const StackLayout& L = c.layout();
    const Eigen::MatrixXd& M = c.model().inertia();
    std::vector<double> V;
    double total = 0.0;
    for (int i = 0; i < L.count(); ++i) {
      const Eigen::MatrixXd Jp = d.jbar_pinv.middleCols(L.offsets[i], L.dims[i]);
      const Eigen::VectorXd s_i = c.diagnostics().s.segment(L.offsets[i], L.dims[i]);
      V.push_back(0.5 * s_i.dot(Jp.transpose() * M * Jp * s_i));
      total += V.back();
    }
    if (law == ControlLaw::Feedforward) V = {total};
    if (t == 0.0) {
      V0 = V;
      ranks0 = d.ranks;
      return;
    }
    EXPECT_EQ(d.ranks, ranks0) << "t = " << t << ": the check assumes constant ranks";
    for (std::size_t i = 0; i < V.size(); ++i) {
      if (V0[i] == 0.0) continue;  // a task of rank 0 (gated off, no DoF left): s_i = 0
      const double predicted = V0[i] * std::exp(-2.0 * damping_factor * t);
      out.max_departure = std::max(out.max_departure, std::abs(V[i] / predicted - 1.0));
    }
  };
  const RunOutcome o = run_scenario(s, options);
  out.completed = o.simulation.completed;
  for (double v : V0)
    if (v > 0.0) {
      ++out.tasks_checked;
      out.smallest_v0 = std::min(out.smallest_v0, v);
    }
  return out;
}

struct Case {
  std::string scenario;
  ControlLaw law;
  double duration;    // V falls by e^{−2c·duration}, before any rank change
  int tasks_checked;  // tasks with s_i(0) ≠ 0 (law (22): the sum, 1)
};

}  // namespace

class ScenarioClosedLoop : public ::testing::TestWithParam<Case> {};

TEST_P(ScenarioClosedLoop, SlidingEnergyDecaysAtTwiceTheDampingFactor) {
  const Case& k = GetParam();
  const double c = 5.0;  // footnote 7, the scenarios' damping_factor
  const Decay coarse = run(k.scenario, k.law, 2e-4, k.duration, c);
  const Decay fine = run(k.scenario, k.law, 1e-4, k.duration, c);
  ASSERT_TRUE(coarse.completed && fine.completed);
  EXPECT_EQ(fine.tasks_checked, k.tasks_checked);
  ASSERT_GT(fine.smallest_v0, 1e-8) << "s_i(0) must be clear of round-off";
  // the sampling departure of the planar-arm check (test_closed_loop.cpp: 5e-3
  // at dt = 1e-4 for 4 e-folds) doubled: a gross-error guard; the dt ratio is the check
  EXPECT_LT(fine.max_departure, 1e-2);
  EXPECT_LT(fine.max_departure, 0.6 * coarse.max_departure)
      << "coarse " << coarse.max_departure << ", fine " << fine.max_departure;
}

// Fig. 4 (d): both tasks full rank at the start (rank 2 and 0: the joint task
// has no DoF left) — only the Cartesian task carries s. Fig. 6 at the start:
// φ_XYZ (3), the radius (1), p_y (1), p_z (1), q (1) hold a DoF each; β φ_ZYZ
// and b p_x are gated off.
INSTANTIATE_TEST_SUITE_P(Scenarios, ScenarioClosedLoop,
                         ::testing::Values(Case{"fig4d", ControlLaw::Decoupled, 0.4, 1},
                                           Case{"fig4d", ControlLaw::Feedforward, 0.4, 1},
                                           Case{"fig6", ControlLaw::Decoupled, 0.4, 5},
                                           Case{"fig6", ControlLaw::Feedforward, 0.4, 1}),
                         [](const auto& info) {
                           return info.param.scenario + "_" + to_string(info.param.law);
                         });
