// Joint limits inside the hierarchy (BoundTask), torque limits on the command
// (TorqueLimiter) and the between-steps changes of the controller: the rule
// on small cases, and short closed-loop runs (tests/test_limits_fig6.cpp has the
// full Fig. 6 runs: Release only, too long for the sanitizer build).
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

// The largest |ẍ_d| and the extreme x_d of a row's profile from t0 on.
struct ProfileExtent {
  double peak_acceleration = 0.0, highest = -kInf, lowest = kInf, duration = 0.0;
};
ProfileExtent profile_extent(const BoundTask& task, double t0) {
  ProfileExtent e;
  Eigen::VectorXd x(1), xd(1), xdd(1);
  for (double t = t0; t < t0 + 3.0; t += 1e-4) {
    task.hold_reference(t, x, xd, xdd);
    e.peak_acceleration = std::max(e.peak_acceleration, std::abs(xdd(0)));
    e.highest = std::max(e.highest, x(0));
    e.lowest = std::min(e.lowest, x(0));
    if (xd(0) != 0.0 || xdd(0) != 0.0) e.duration = t - t0;
  }
  return e;
}

TEST(BoundTask, ALowerBoundIsTheMirrorImage) {
  OneJoint j;
  j.at(-0.8, -1.5, 1.0);
  ASSERT_EQ(j.task.update_active_set(1.0, Eigen::VectorXd::Constant(1, -0.4)), 1);
  Eigen::VectorXd x(1), xd(1), xdd(1);
  j.task.hold_reference(1.0, x, xd, xdd);
  EXPECT_NEAR(xd(0), -1.5, 1e-12);
  EXPECT_NEAR(xdd(0), -0.4, 1e-12);
  const ProfileExtent e = profile_extent(j.task, 1.0);
  EXPECT_GE(e.lowest, -0.98 - 1e-9);  // never below the stop point −1 + δ
  j.task.hold_reference(4.0, x, xd, xdd);
  EXPECT_NEAR(x(0), -0.98, 1e-12);
}

TEST(BoundTask, PastTheStopPointOrTheBoundItTurnsBackAtAboutTheBrakingAcceleration) {
  // a_b = 5 rad/s²: inside the margin, slowly moving up (as after a re-arming
  // band switch-on), and 0.1 rad beyond the bound at rest (a start outside,
  // or a bound task switched on late)
  for (const auto& [q, v] : {std::pair<double, double>{0.99, 0.05}, {1.1, 0.0}}) {
    OneJoint j;
    j.at(q, v, 0.0);
    ASSERT_EQ(j.task.update_active_set(0.0, Eigen::VectorXd::Constant(1, 0.0)), 1) << q;
    const ProfileExtent e = profile_extent(j.task, 0.0);
    EXPECT_LE(e.peak_acceleration, 2.0 * 5.0) << q;      // not the 50 ms turn (≈ 700 rad/s²)
    EXPECT_LE(e.highest, std::max(q, 1.0) + 1e-9) << q;  // no further out than it is
    Eigen::VectorXd x(1), xd(1), xdd(1);
    j.task.hold_reference(3.0, x, xd, xdd);
    EXPECT_NEAR(x(0), 0.98, 1e-12) << q;
    // pulled back by the rest of the stack before the profile has finished:
    // held (a release beyond the bound would switch the row on again at once)
    j.at(q - 0.01, -0.1, 0.5 * e.duration);
    EXPECT_EQ(j.task.update_active_set(0.5 * e.duration, Eigen::VectorXd::Constant(1, -1.0)), 0)
        << q;
    EXPECT_TRUE(j.task.active(0)) << q;
  }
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
  // g beyond the upper limit and a share pulling hard the other way: the share
  // may bring the joint back, but not past the lower limit
  tau = Eigen::Vector2d(-18, 0);
  scale.apply(Eigen::Vector2d(12, 0), jbar, Eigen::Vector2d(-30, 0), tau);
  EXPECT_NEAR(scale.scales()(0), 22.0 / 30.0, 1e-12);
  EXPECT_NEAR(tau(0), -10.0, 1e-12);
  EXPECT_EQ(scale.report().clipped_joints, 0);
  // clip: every joint on its own
  TorqueLimiter clip(Eigen::Vector2d(10, 10), TorqueLimitMode::clip, layout);
  tau = Eigen::Vector2d(16, -12);
  clip.apply(g, jbar, f, tau);
  EXPECT_EQ(tau, Eigen::Vector2d(10, -10));
  EXPECT_EQ(clip.report().clipped_joints, 2);
  EXPECT_THROW(TorqueLimiter(Eigen::Vector2d(10, 0), TorqueLimitMode::clip, layout),
               std::invalid_argument);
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
  // the same state stepped with the footnote-7 gains, softer posture gains,
  // and the footnote-7 gains again: τ changes, and comes back bit for bit
  Eigen::VectorXd q = s.q0, qd = Eigen::VectorXd::Constant(7, 0.1), tau(7), tau_soft(7), tau2(7);
  ASSERT_TRUE(usable(c->step(0.0, q, qd, tau)));
  TaskGains soft = TaskGains::defaults(7);
  soft.stiffness *= 0.25;
  EXPECT_EQ(c->set_gains(6, soft), UpdateStatus::ok);
  EXPECT_EQ(c->stack()[6].gains.stiffness(0, 0), 25.0);
  ASSERT_TRUE(usable(c->step(0.0, q, qd, tau_soft)));
  EXPECT_GT((tau_soft - tau).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_EQ(c->set_gains(6, TaskGains::defaults(7)), UpdateStatus::ok);
  ASSERT_TRUE(usable(c->step(0.0, q, qd, tau2)));
  EXPECT_EQ(tau2, tau);
}

TEST(BetweenSteps, ATaskEnabledInMidRunStartsFromWhereTheRobotIs) {
  // fig6 with the posture task off for the first 2 s, then on: its reference
  // blends in from the current q over 0.5 s, so the torque does not jump
  const Scenario s = load_scenario(kScenarios + "/fig6.yaml");
  auto c = make_controller(s);
  auto plant = make_plant(s);
  const int n = s.dof();
  Eigen::VectorXd q(n), qd(n), tau(n), previous(n);
  c->set_enabled(6, false);
  EXPECT_FALSE(c->enabled(6));
  double jump_at_enable = 0, largest_other = 0, error_at_enable = -1;
  double worst_rate = 0, worst_acceleration = 0;
  std::vector<Eigen::VectorXd> xd, xd_dot, xd_ddot;  // the posture's reference over the blend
  const double dt = s.simulation.dt;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * dt;
    if (k == 2000) {
      ASSERT_EQ(c->set_enabled(6, true), UpdateStatus::ok);
    }
    q = plant->q();
    qd = plant->qd();
    ASSERT_TRUE(usable(c->step(t, q, qd, tau))) << t;
    const ControllerDiagnostics& d = c->diagnostics();
    if (k == 2000) error_at_enable = d.error.tail(7).norm();
    if (k >= 2000 && k <= 2520) {
      xd.push_back(d.x_desired.tail(7));
      xd_dot.push_back(d.xd_desired.tail(7));
      xd_ddot.push_back(d.xdd_desired.tail(7));
    }
    if (k > 500) {
      const double jump = (tau - previous).cwiseAbs().maxCoeff();
      if (k == 2000)
        jump_at_enable = jump;
      else
        largest_other = std::max(largest_other, jump);
    }
    previous = tau;
    plant->step(tau, dt);
  }
  // the blended reference's derivatives are those of its values (central
  // differences over the blend, whose own terms w′u, w″u are of order 1 rad/s
  // and 10 rad/s² here: a wrong one would show at that size)
  for (std::size_t k = 1; k + 1 < xd.size(); ++k) {
    worst_rate = std::max(worst_rate,
                          ((xd[k + 1] - xd[k - 1]) / (2 * dt) - xd_dot[k]).cwiseAbs().maxCoeff());
    if (k == 500) continue;  // the blend's end, where its jerk jumps (s‴(1) = 60)
    worst_acceleration =
        std::max(worst_acceleration,
                 ((xd_dot[k + 1] - xd_dot[k - 1]) / (2 * dt) - xd_ddot[k]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(error_at_enable, 1e-12);
  EXPECT_LT(worst_rate, 1e-3);
  EXPECT_LT(worst_acceleration, 2e-2);
  // past the blend the reference is q_d itself again, and the posture converges
  EXPECT_LT(c->diagnostics().error.tail(7).norm(), 1e-3);
  EXPECT_LT(jump_at_enable, 1.0);
  EXPECT_LT(jump_at_enable, 2.0 * largest_other);
  std::printf(
      "posture task enabled at 2 s: τ jump %.4f N m (largest other per-step change "
      "after 0.5 s %.4f N m); blend derivative checks %.1e, %.1e\n",
      jump_at_enable, largest_other, worst_rate, worst_acceleration);
}

TEST(BetweenSteps, ABoundTaskSwitchedOffForgetsItsActiveRows) {
  const Scenario s = load_scenario(kScenarios + "/fig6_joint_limits.yaml");
  auto c = make_controller(s);
  auto plant = make_plant(s);
  const auto& bound = dynamic_cast<const BoundTask&>(*c->stack()[0].task);
  Eigen::VectorXd tau(7);
  for (int k = 0; k <= 2500; ++k) {  // the A3 row is active from 1.6 s
    ASSERT_TRUE(usable(c->step(k * 1e-3, plant->q(), plant->qd(), tau)));
    plant->step(tau, 1e-3);
  }
  ASSERT_EQ(bound.active_count(), 1);
  ASSERT_EQ(c->set_enabled(0, false), UpdateStatus::ok);
  EXPECT_EQ(bound.active_count(), 0);
  EXPECT_EQ(bound.jacobian().norm(), 0.0);
  // the [13] baseline has no bound tasks (inactive rows would make J̄ singular)
  try {
    make_controller(s, "dietrich_ott");
    ADD_FAILURE() << "the baseline took a bound task";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("is a bound task"), std::string::npos) << e.what();
  }
}

}  // namespace
