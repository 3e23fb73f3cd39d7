// The full Fig. 6 runs with joint and torque limits (scenarios/fig6_joint_limits*.yaml
// and fig6 from a large initial error), and the scenario keys of the limits.
// ctest label "long": Release only (under the sanitizers each run takes minutes).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hitrack/control/controller.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/tasks/bound_task.hpp"
#include "test_support.hpp"

using namespace hitrack;

namespace {

const std::string kScenarios = std::string(HITRACK_SOURCE_DIR) + "/scenarios";
constexpr double kInf = std::numeric_limits<double>::infinity();

Scenario scenario_with(const std::string& name, const std::string& from = "",
                       const std::string& to = "", const std::string& from2 = "",
                       const std::string& to2 = "") {
  std::string text = test::read_file(kScenarios + "/" + name + ".yaml");
  if (!from.empty()) text = test::replaced(text, from, to);
  if (!from2.empty()) text = test::replaced(text, from2, to2);
  return parse_scenario(text, name + ".yaml", kScenarios);
}

// ---------------------------------------------------------------- Fig. 6 with joint limits

TEST(JointLimits, Fig6HoldsA3AtItsTightenedLimitAndKeepsThePose) {
  // without the bound task: fig6 itself, A3 crosses 0.5 rad (reaches 0.78)
  const Scenario off = scenario_with("fig6_joint_limits", "    upper: [0.5]\n",
                                     "    upper: [0.5]\n    enabled: false\n");
  const RunOutcome free_run = run_scenario(off);
  ASSERT_TRUE(free_run.simulation.completed);
  ASSERT_EQ(free_run.metrics.bounds.size(), 1u);
  EXPECT_LT(free_run.metrics.bounds[0].min_margin, -0.25);
  EXPECT_EQ(free_run.metrics.bounds[0].activations, 0);

  const Scenario on = load_scenario(kScenarios + "/fig6_joint_limits.yaml");
  // the largest per-step change of τ after 0.5 s at steps without a bound
  // switch: the ordinary change to set the switches beside
  Eigen::VectorXd previous;
  RunOptions options;
  double largest_ordinary = 0.0;
  options.observer = [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&,
                         const TrackingController& c) {
    const Eigen::VectorXd& tau = c.diagnostics().tau;
    if (previous.size() == tau.size() && t > 0.5 && c.diagnostics().bound_switches == 0)
      largest_ordinary = std::max(largest_ordinary, (tau - previous).cwiseAbs().maxCoeff());
    previous = tau;
  };
  const RunOutcome run = run_scenario(on, options);
  ASSERT_TRUE(run.simulation.completed);
  const BoundStatistics& b = run.metrics.bounds[0];
  // the limit holds at every step (margin to 0.5 rad ≥ 0; the stop point is 0.48)
  EXPECT_GE(b.min_margin, 0.0);
  EXPECT_GE(b.activations, 1);
  EXPECT_GE(b.releases, 1);
  EXPECT_GT(b.active_time, 1.0);
  // the pose tasks keep their accuracy (redundancy allows): after 3 s ≤ 1e-3
  EXPECT_LE(run.metrics.e_O.max_after_3s, 1e-3);
  EXPECT_LE(run.metrics.e_p.max_after_3s, 1e-3);
  // the posture gives way while A3 is held
  EXPECT_GT(run.metrics.e_q.max_after_3s, 0.2);
  // τ changes by at most 2 N m at activation and release (the required
  // bound; measured 0.012 N m), and by no more than at an ordinary step
  EXPECT_LE(run.metrics.max_tau_jump_at_bound_switch, 2.0);
  EXPECT_LE(run.metrics.max_tau_jump_at_bound_switch, largest_ordinary);
  std::printf(
      "A3 bound: min margin %.4f rad, activations %d, releases %d, active %.2f s, "
      "τ jump at switches %.4f N m, largest ordinary per-step change after 0.5 s %.4f N m\n",
      b.min_margin, b.activations, b.releases, b.active_time,
      run.metrics.max_tau_jump_at_bound_switch, largest_ordinary);
}

TEST(JointLimits, MeasurementNoiseAtTheStopPointDoesNotToggleTheRow) {
  // noise on what the controller reads (5e-4 rad, 5e-3 rad/s): the release
  // happens at the stop point, where a noisy q̇ changes sign; without the
  // re-arming band the row switched on and off 2-5 times per run (seeds 3-5)
  for (int seed : {3, 4, 5}) {
    const Scenario s = scenario_with(
        "fig6_joint_limits", "  plant: model\n",
        "  plant: model\n  disturbances: {measurement_noise: {q: 0.0005, qd: 0.005, seed: " +
            std::to_string(seed) + "}}\n");
    const RunOutcome run = run_scenario(s);
    ASSERT_TRUE(run.simulation.completed);
    const BoundStatistics& b = run.metrics.bounds[0];
    EXPECT_EQ(b.activations, 1) << seed;
    EXPECT_EQ(b.releases, 1) << seed;
    EXPECT_GE(b.min_margin, 0.0) << seed;
  }
}

TEST(JointLimits, WhenTheLimitMakesThePoseInfeasibleTheLimitWinsAndThePoseDegrades) {
  const RunOutcome run =
      run_scenario(load_scenario(kScenarios + "/fig6_joint_limits_infeasible.yaml"));
  ASSERT_TRUE(run.simulation.completed);
  const BoundStatistics& b = run.metrics.bounds[0];
  EXPECT_GE(b.min_margin, 0.0);
  EXPECT_GE(b.activations, 1);
  // strict priority: the position (below the bound) loses centimetres while
  // the orientation, which the held elbow does not affect, stays accurate
  EXPECT_GT(run.metrics.e_p.max_after_3s, 0.05);
  EXPECT_LE(run.metrics.e_O.max_after_3s, 1e-3);
  // and comes back when the path is within reach again
  EXPECT_LE(run.metrics.e_p.final, 1e-3);
  EXPECT_LE(run.metrics.max_tau_jump_at_bound_switch, 2.0);
  std::printf(
      "A4 bound (infeasible pose): min margin %.4f rad, e_p max after 3 s %.3f m, "
      "e_O max after 3 s %.2e rad, τ jump at switches %.3f N m\n",
      b.min_margin, run.metrics.e_p.max_after_3s, run.metrics.e_O.max_after_3s,
      run.metrics.max_tau_jump_at_bound_switch);
}

TEST(TorqueLimits, Fig6FromALargeInitialErrorStaysWithinTheEffortLimits) {
  // 0.2 rad from q_d(0) in every joint: the unlimited law asks for up to
  // thousands of N m in the first steps (URDF effort limits 320 … 40 N m)
  auto run_with = [](const char* mode, double* e_O_at_1s) {
    const Scenario s = scenario_with(
        "fig6", "offset: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05]",
        "offset: [0.2, -0.2, 0.2, -0.2, 0.2, -0.2, 0.2]",
        "controller: {name: hierarchical, law: decoupled, svd_threshold: 0.05}",
        std::string("controller: {name: hierarchical, law: decoupled, svd_threshold: 0.05, "
                    "torque_limits: {mode: ") +
            mode + ", limits: urdf}}");
    const Eigen::VectorXd limits = s.model->effort_limit();
    double worst = -kInf;
    RunOptions options;
    options.observer = [&](double, const Eigen::VectorXd&, const Eigen::VectorXd&,
                           const TrackingController& c) {
      worst = std::max(worst, (c.diagnostics().tau.cwiseAbs() - limits).maxCoeff());
    };
    Scenario shortened = s;
    shortened.simulation.duration = 4.0;
    const RunOutcome run = run_scenario(shortened, options);
    EXPECT_TRUE(run.simulation.completed) << mode;
    EXPECT_LE(worst, 1e-9) << mode;  // |τ_j| ≤ τ_max,j at every step
    EXPECT_GT(run.metrics.torque_limits.exceeded_steps, 10) << mode;
    EXPECT_GT(run.metrics.torque_limits.max_excess, 1000.0) << mode;
    // converged either way by 3 s
    EXPECT_LE(run.metrics.e_O.at_3s, 1e-3) << mode;
    EXPECT_LE(run.metrics.e_p.at_3s, 1e-3) << mode;
    *e_O_at_1s = run.metrics.e_O.at_1s;
    std::printf(
        "torque limits %s: %d steps beyond the limits (largest excess %.0f N m), "
        "%d scaled (highest level %d), %d clipped; e_O(1 s) %.2e, e_p(1 s) %.2e, "
        "e_O(3 s) %.2e, e_p(3 s) %.2e\n",
        mode, run.metrics.torque_limits.exceeded_steps, run.metrics.torque_limits.max_excess,
        run.metrics.torque_limits.scaled_steps, run.metrics.torque_limits.highest_scaled_level,
        run.metrics.torque_limits.clipped_steps, run.metrics.e_O.at_1s, run.metrics.e_p.at_1s,
        run.metrics.e_O.at_3s, run.metrics.e_p.at_3s);
    return run.metrics.torque_limits;
  };
  double clip_e_O = 0, scale_e_O = 0;
  const TorqueLimitStatistics clip = run_with("clip", &clip_e_O);
  const TorqueLimitStatistics scale = run_with("scale", &scale_e_O);
  EXPECT_GT(clip.clipped_steps, 0);
  EXPECT_EQ(scale.clipped_steps, 0);  // g alone is within the limits here
  EXPECT_GT(scale.scaled_steps, 0);
  EXPECT_GE(scale.highest_scaled_level, 1);  // the top task's share is never scaled
  // keeping the higher priorities whole keeps the orientation (x1, x2) closer
  EXPECT_LT(scale_e_O, clip_e_O);
}

}  // namespace

namespace {

// The scenario keys of this file refuse bad values with the key path.
void expect_scenario_error(const std::string& from, const std::string& to,
                           const std::string& expected) {
  std::string text = test::read_file(kScenarios + "/fig6_joint_limits.yaml");
  text = test::replaced(text, from, to);
  try {
    parse_scenario(text, "fig6_joint_limits.yaml", kScenarios);
    ADD_FAILURE() << "no error for " << to;
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(LimitScenarioKeys, BadValuesAreRefusedWithTheirPlace) {
  expect_scenario_error("    upper: [0.5]\n", "    upper: [0.5, 1.0]\n", "a list of 1 bounds");
  expect_scenario_error("    upper: [0.5]\n", "    upper: maybe\n", "expected 'urdf'");
  expect_scenario_error("    upper: [0.5]\n", "    upper: [0.5]\n    reference: {constant: [0]}\n",
                        "carries its own reference");
  expect_scenario_error("    upper: [0.5]\n", "    upper: [0.5]\n    braking_acceleration: -1\n",
                        "braking_acceleration must be finite and > 0");
  expect_scenario_error("    upper: [0.5]\n", "    upper: [0.5]\n    stiffness_of_bound: 1\n",
                        "stiffness_of_bound");
  expect_scenario_error("controller: {name: hierarchical, law: decoupled, svd_threshold: 0.05}",
                        "controller: {name: hierarchical, torque_limits: {mode: saturate}}",
                        "expected 'off', 'clip' or 'scale'");
  expect_scenario_error(
      "controller: {name: hierarchical, law: decoupled, svd_threshold: 0.05}",
      "controller: {name: hierarchical, torque_limits: {mode: clip, limits: [1, 2]}}",
      "a list of 7 torque limits");
  expect_scenario_error("controller: {name: hierarchical, law: decoupled, svd_threshold: 0.05}",
                        "controller: {name: hierarchical, torque_limits: {mode: clip, limits: "
                        "[1, 2, 3, 4, 5, 6, 0]}}",
                        "expected a limit > 0");
  // the URDF limits are the default of joint_limits
  std::string text = test::read_file(kScenarios + "/fig6_joint_limits.yaml");
  text = test::replaced(text, "    joints: [2]\n    upper: [0.5]\n", "");
  const Scenario s = parse_scenario(text, "fig6_joint_limits.yaml", kScenarios);
  const auto& b = dynamic_cast<const BoundTask&>(*s.stack[0].task);
  ASSERT_EQ(b.dim(), 7);
  EXPECT_EQ(b.upper(), s.model->position_upper());
  EXPECT_EQ(b.lower(), s.model->position_lower());
}

}  // namespace
