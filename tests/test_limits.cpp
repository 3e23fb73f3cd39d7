// Joint limits inside the hierarchy (BoundTask), torque limits on the command
// (TorqueLimiter) and the between-steps changes of the controller, on the
// paper's Fig. 6 stack (scenarios/fig6_joint_limits*.yaml) and on small cases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hitrack/control/controller.hpp"
#include "hitrack/control/torque_limiter.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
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

// ---------------------------------------------------------------- BoundTask

std::shared_ptr<PlanarArm> one_link(int n = 1) {
  PlanarArmParameters p;
  p.links.assign(n, PlanarLink{});
  return std::make_shared<PlanarArm>(p);
}

// A one-joint model and a BoundTask on it, updated at (q, q̇).
struct OneJoint {
  std::shared_ptr<PlanarArm> model = one_link();
  BoundTask task{"limit", std::make_unique<JointTask>("q", *model),
                 Eigen::VectorXd::Constant(1, -1.0), Eigen::VectorXd::Constant(1, 1.0)};
  void at(double q, double qd, double t = 0.0) {
    model->update(Eigen::VectorXd::Constant(1, q), Eigen::VectorXd::Constant(1, qd));
    task.update(*model, t);
  }
};

TEST(BoundTask, RejectsBadBoundsAndSettings) {
  auto model = one_link(2);
  auto make = [&](Eigen::VectorXd lo, Eigen::VectorXd hi, BoundSettings s = {}) {
    return BoundTask("b", std::make_unique<JointTask>("q", *model), lo, hi, s);
  };
  EXPECT_THROW(make(Eigen::Vector2d(-1, -1), Eigen::Vector3d(1, 1, 1)), std::invalid_argument);
  EXPECT_THROW(make(Eigen::Vector2d(-kInf, -1), Eigen::Vector2d(kInf, 1)), std::invalid_argument);
  EXPECT_THROW(make(Eigen::Vector2d(0.5, -1), Eigen::Vector2d(0.52, 1)), std::invalid_argument);
  EXPECT_THROW(make(Eigen::Vector2d(NAN, -1), Eigen::Vector2d(1, 1)), std::invalid_argument);
  BoundSettings bad;
  bad.braking_acceleration = 0.0;
  EXPECT_THROW(make(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), bad), std::invalid_argument);
  EXPECT_NO_THROW(make(Eigen::Vector2d(-kInf, -1), Eigen::Vector2d(1, kInf)));
}

TEST(BoundTask, ActivatesOnlyWhenBrakingWouldPassTheStopPoint) {
  OneJoint j;  // bounds ±1, stop margin 0.02, a_b = 5: stop point 0.98
  // at 0.7 rad moving up at 1.5 rad/s: braking distance 0.225, 0.925 < 0.98
  j.at(0.7, 1.5);
  EXPECT_FALSE(j.task.needs_free_motion());
  EXPECT_EQ(j.task.jacobian().norm(), 0.0);
  // at 0.8 rad: 0.8 + 0.225 = 1.025 ≥ 0.98, due
  j.at(0.8, 1.5);
  EXPECT_TRUE(j.task.needs_free_motion());
  // the same place moving away: not due
  j.at(0.8, -1.5);
  EXPECT_FALSE(j.task.needs_free_motion());
  // and the mirror image at the lower bound
  j.at(-0.8, -1.5);
  EXPECT_TRUE(j.task.needs_free_motion());
  EXPECT_DOUBLE_EQ(j.task.margin()(0), 0.2);
}

TEST(BoundTask, TheBrakingProfileStartsOnTheMotionAndComesToRestAtTheStopPoint) {
  OneJoint j;
  const double q0 = 0.8, v0 = 1.5, a0 = 0.7, t0 = 2.0;
  j.at(q0, v0, t0);
  ASSERT_EQ(j.task.update_active_set(t0, Eigen::VectorXd::Constant(1, a0)), 1);
  EXPECT_TRUE(j.task.active(0));
  EXPECT_EQ(j.task.jacobian()(0, 0), 1.0);
  Eigen::VectorXd x(1), xd(1), xdd(1);
  j.task.hold_reference(t0, x, xd, xdd);
  EXPECT_NEAR(x(0), q0, 1e-12);
  EXPECT_NEAR(xd(0), v0, 1e-12);
  EXPECT_NEAR(xdd(0), a0, 1e-12);
  // monotone up to the stop point, never past it, then at rest there
  double previous = q0;
  for (double t = t0; t < t0 + 3.0; t += 0.001) {
    j.task.hold_reference(t, x, xd, xdd);
    EXPECT_LE(x(0), 0.98 + 1e-9) << t;
    EXPECT_GE(x(0), previous - 1e-12) << t;
    previous = x(0);
  }
  EXPECT_NEAR(x(0), 0.98, 1e-12);
  EXPECT_EQ(xd(0), 0.0);
  EXPECT_EQ(xdd(0), 0.0);
}

TEST(BoundTask, ReleasesWhenTheFreeStackPullsAwayAndNotBefore) {
  OneJoint j;
  j.at(0.8, 1.5, 0.0);
  j.task.update_active_set(0.0, Eigen::VectorXd::Constant(1, 0.0));
  ASSERT_TRUE(j.task.active(0));
  // at rest at the stop point, the rest of the stack still pushes up: held
  j.at(0.98, 0.0, 1.0);
  EXPECT_EQ(j.task.update_active_set(1.0, Eigen::VectorXd::Constant(1, 0.3)), 0);
  EXPECT_TRUE(j.task.active(0));
  // still moving up, pulled down: held (would come back at once)
  j.at(0.97, 0.2, 1.1);
  EXPECT_EQ(j.task.update_active_set(1.1, Eigen::VectorXd::Constant(1, -0.3)), 0);
  // at rest and pulled down: released, and not due again while moving away
  j.at(0.98, 0.0, 1.2);
  EXPECT_EQ(j.task.update_active_set(1.2, Eigen::VectorXd::Constant(1, -0.3)), 1);
  EXPECT_FALSE(j.task.active(0));
  EXPECT_EQ(j.task.jacobian().norm(), 0.0);
  j.at(0.975, -0.05, 1.25);
  EXPECT_FALSE(j.task.needs_free_motion());
  // near the stop point after a release the row switches on only halfway to
  // the bound (0.99), until it has been 2δ = 0.04 away from it
  j.at(0.98, 0.01, 1.3);
  EXPECT_FALSE(j.task.needs_free_motion());
  j.at(0.991, 0.01, 1.31);
  EXPECT_TRUE(j.task.needs_free_motion());
  j.at(0.95, -0.1, 1.4);  // re-armed
  j.at(0.98, 0.01, 1.5);
  EXPECT_TRUE(j.task.needs_free_motion());
  EXPECT_EQ(j.task.activations(), 1);
  EXPECT_EQ(j.task.releases(), 1);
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
  // τ changes by at most 2 N m at activation and release
  EXPECT_LE(run.metrics.max_tau_jump_at_bound_switch, 2.0);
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

// ---------------------------------------------------------------- torque limits

TEST(TorqueLimiter, ScalesLowerSharesFirstAndClipsWhatIsLeft) {
  // n = 2, two tasks of one row each, J̄ = E: τ = g + (f1, f2)
  const StackLayout layout({1, 1});
  TorqueLimiter scale(Eigen::Vector2d(10, 10), TorqueLimitMode::scale, layout);
  const Eigen::MatrixXd jbar = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd mixed(2, 2);
  mixed << 1, 0, 1, 1;  // task 2's share also loads joint 1
  const Eigen::VectorXd g = Eigen::Vector2d(2, 0);
  Eigen::VectorXd f = Eigen::Vector2d(6, 8), tau(2);
  tau = g + mixed.transpose() * f;  // (2 + 6 + 8, 8) = (16, 8): joint 1 beyond 10
  const TorqueLimitReport& r = scale.apply(g, mixed, f, tau);
  EXPECT_TRUE(r.exceeded);
  EXPECT_DOUBLE_EQ(r.excess, 6.0);
  EXPECT_EQ(r.first_scaled_level, 1);     // task 1 kept whole
  EXPECT_DOUBLE_EQ(r.first_scale, 0.25);  // 2 + 6 + s·8 = 10
  EXPECT_EQ(r.clipped_joints, 0);
  EXPECT_NEAR(tau(0), 10.0, 1e-12);
  EXPECT_NEAR(tau(1), 2.0, 1e-12);
  // within limits: untouched
  tau = Eigen::Vector2d(3, -4);
  scale.apply(g, jbar, Eigen::Vector2d(1, -4), tau);
  EXPECT_EQ(tau, Eigen::Vector2d(3, -4));
  EXPECT_FALSE(scale.report().exceeded);
  // g alone beyond a limit: the shares may only bring it back, the rest is clipped
  tau = Eigen::Vector2d(14, 1);
  scale.apply(Eigen::Vector2d(12, 0), jbar, Eigen::Vector2d(2, 1), tau);
  EXPECT_EQ(scale.scales()(0), 0.0);
  EXPECT_EQ(scale.report().clipped_joints, 1);
  EXPECT_DOUBLE_EQ(tau(0), 10.0);
  EXPECT_DOUBLE_EQ(tau(1), 1.0);
  // clip: every joint on its own
  TorqueLimiter clip(Eigen::Vector2d(10, 10), TorqueLimitMode::clip, layout);
  tau = Eigen::Vector2d(16, -12);
  clip.apply(g, jbar, f, tau);
  EXPECT_EQ(tau, Eigen::Vector2d(10, -10));
  EXPECT_EQ(clip.report().clipped_joints, 2);
  EXPECT_THROW(TorqueLimiter(Eigen::Vector2d(10, 0), TorqueLimitMode::clip, layout),
               std::invalid_argument);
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
        run.metrics.torque_limits.scaled_steps, run.metrics.torque_limits.lowest_scaled_level,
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
  EXPECT_GE(scale.lowest_scaled_level, 1);  // the top task's share is never scaled
  // keeping the higher priorities whole keeps the orientation (x1, x2) closer
  EXPECT_LT(scale_e_O, clip_e_O);
}

// ---------------------------------------------------------------- between steps

TEST(BetweenSteps, GainsAreCheckedAndTakeEffect) {
  const Scenario s = load_scenario(kScenarios + "/fig6.yaml");
  auto c = make_controller(s);
  TaskGains bad = TaskGains::defaults(7);
  bad.stiffness(0, 1) = 1.0;  // not symmetric
  EXPECT_EQ(c->set_gains(6, bad), UpdateStatus::not_positive_definite);
  EXPECT_EQ(c->set_gains(6, TaskGains::defaults(3)), UpdateStatus::wrong_size);
  EXPECT_EQ(c->set_gains(7, TaskGains::defaults(7)), UpdateStatus::invalid_level);
  TaskGains zero_factor = TaskGains::defaults(7);
  zero_factor.damping_factor = 0.0;
  EXPECT_EQ(c->set_gains(6, zero_factor), UpdateStatus::invalid_value);
  TaskGains soft = TaskGains::defaults(7);
  soft.stiffness *= 0.25;
  EXPECT_EQ(c->set_gains(6, soft), UpdateStatus::ok);
  EXPECT_EQ(c->stack()[6].gains.stiffness(0, 0), 25.0);
}

TEST(BetweenSteps, ATaskEnabledInMidRunStartsFromWhereTheRobotIs) {
  // fig6 with the posture task off for the first 2 s, then on: its reference
  // blends in from the current q, so the torque does not jump
  const Scenario s = load_scenario(kScenarios + "/fig6.yaml");
  auto c = make_controller(s);
  auto plant = make_plant(s);
  const int n = s.dof();
  Eigen::VectorXd q(n), qd(n), tau(n), previous(n);
  c->set_enabled(6, false);
  EXPECT_FALSE(c->enabled(6));
  double jump_at_enable = 0, largest_other = 0, error_at_enable = -1;
  const double dt = s.simulation.dt;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * dt;
    if (k == 2000) {
      ASSERT_EQ(c->set_enabled(6, true), UpdateStatus::ok);
    }
    q = plant->q();
    qd = plant->qd();
    ASSERT_TRUE(usable(c->step(t, q, qd, tau))) << t;
    if (k == 2000) error_at_enable = c->diagnostics().error.tail(7).norm();
    if (k > 500) {
      const double jump = (tau - previous).cwiseAbs().maxCoeff();
      (k == 2000 ? jump_at_enable : largest_other) =
          std::max(k == 2000 ? jump_at_enable : largest_other, jump);
    }
    previous = tau;
    plant->step(tau, dt);
  }
  EXPECT_LT(error_at_enable, 1e-12);
  EXPECT_LT(jump_at_enable, 1.0);
  std::printf(
      "posture task enabled at 2 s: τ jump %.4f N m (largest other per-step change "
      "after 0.5 s %.4f N m)\n",
      jump_at_enable, largest_other);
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
