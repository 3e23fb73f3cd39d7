// Setup errors of the controller (each message checked) and the step's
// status contract: never throws, τ stays finite.
#include <gtest/gtest.h>

#include "hitrack/reference/waypoint_trajectory.hpp"
#include "test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

std::string setup_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

StackEntry joint_entry(const std::shared_ptr<PlanarArm>& arm, Eigen::VectorXd target) {
  return {std::make_shared<JointTask>("q", *arm), std::make_shared<ConstantReference>(target),
          TaskGains::defaults(arm->dof())};
}

}  // namespace

TEST(ControllerSetup, RejectsGainsOfTheWrongSize) {
  auto arm = fig4_arm();
  StackEntry e = joint_entry(arm, Eigen::Vector2d(0, 0));
  e.gains.stiffness = Eigen::Matrix3d::Identity();
  EXPECT_EQ(setup_error([&] { make_hierarchical_tracker(arm, {e}); }),
            "task 'q' (stack level 1): stiffness K' must be 2x2, got 3x3");
}

TEST(ControllerSetup, RejectsGainsThatAreNotPositiveDefinite) {
  auto arm = fig4_arm();
  StackEntry e = joint_entry(arm, Eigen::Vector2d(0, 0));
  e.gains.stiffness = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  EXPECT_EQ(setup_error([&] { make_hierarchical_tracker(arm, {e}); }),
            "task 'q' (stack level 1): stiffness K' must be symmetric positive definite");
  e = joint_entry(arm, Eigen::Vector2d(0, 0));
  e.gains.damping = Eigen::Matrix2d::Zero();
  EXPECT_EQ(setup_error([&] { make_hierarchical_tracker(arm, {e}); }),
            "task 'q' (stack level 1): damping D' must be symmetric positive definite");
}

TEST(ControllerSetup, RejectsAReferenceOfAnotherDimension) {
  auto arm = fig4_arm();
  StackEntry e = joint_entry(arm, Eigen::Vector2d(0, 0));
  e.reference = std::make_shared<ConstantReference>(Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(setup_error([&] { make_hierarchical_tracker(arm, {e}); }),
            "task 'q' (stack level 1): reference has dimension 3, the task 2");
}

TEST(ControllerSetup, RejectsATaskBuiltForAnotherRobot) {
  auto arm = fig4_arm();
  std::mt19937 rng(40);
  auto other = random_planar_arm(rng, 3);
  StackEntry e = joint_entry(other, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(setup_error([&] { make_hierarchical_tracker(arm, {e}); }),
            "task 'q' (stack level 1): built for 3 joints, the model has 2");
}

TEST(ControllerSetup, BaselineNeedsASquareStack) {
  auto arm = fig4_arm();
  auto tip = std::make_shared<PositionTask>("tip", *arm, "ee", std::vector<int>{0});
  StackEntry e{tip, std::make_shared<ConstantReference>(Eigen::VectorXd::Constant(1, 0.5)),
               TaskGains::defaults(1)};
  EXPECT_EQ(setup_error([&] { make_inverse_tracker(arm, {e}); }),
            "the controller of Dietrich and Ott (2020) needs a square extended Jacobian: total "
            "task dimension m = 1 must equal the number of joints n = 2");
  EXPECT_EQ(setup_error([&] { make_controller("pseudo", arm, {e}); }),
            "unknown controller 'pseudo' (expected 'hierarchical', 'dietrich_ott', "
            "'hierarchical_damped', "
            "'nullspace_dls' or 'soft_weighted')");
}

TEST(ControllerSetup, FewerTaskRowsThanJointsIsAWarningAndDegradedSteps) {
  auto arm = fig4_arm();
  auto tip = std::make_shared<PositionTask>("tip_x", *arm, "ee", std::vector<int>{0});
  StackEntry e{tip, std::make_shared<ConstantReference>(Eigen::VectorXd::Constant(1, 0.5)),
               TaskGains::defaults(1)};
  auto c = make_hierarchical_tracker(arm, {e});
  ASSERT_EQ(c->warnings().size(), 1u);
  EXPECT_EQ(c->warnings()[0],
            "total task dimension m = 1 is less than the number of joints n = 2 (Assumption 1): 1 "
            "DoF are left uncontrolled; consider a joint task x_r = q last");
  Eigen::VectorXd tau(2);
  EXPECT_EQ(c->step(0.0, Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d::Zero(), tau),
            StepStatus::degraded);
  EXPECT_TRUE(tau.allFinite());
}

TEST(ControllerStep, NonFiniteInputKeepsTheLastCommand) {
  auto arm = fig4_arm();
  auto c = make_hierarchical_tracker(arm, {joint_entry(arm, Eigen::Vector2d(0.1, 0.2))});
  Eigen::VectorXd tau(2);
  ASSERT_EQ(c->step(0.0, Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d::Zero(), tau), StepStatus::ok);
  const Eigen::VectorXd good = tau;
  EXPECT_GT(good.norm(), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c->step(0.001, Eigen::Vector2d(nan, 0.6), Eigen::Vector2d::Zero(), tau),
            StepStatus::non_finite_input);
  EXPECT_EQ(tau, good);
  EXPECT_EQ(c->step(0.002, Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d(0, INFINITY), tau),
            StepStatus::non_finite_input);
  EXPECT_EQ(tau, good);
}

TEST(ControllerStep, BaselineAtTheStretchedArmIsSingularWithAFiniteCommand) {
  auto arm = fig4_arm();
  auto tip = std::make_shared<PositionTask>("tip", *arm, "ee", std::vector<int>{0, 1});
  StackEntry e{tip, std::make_shared<ConstantReference>(Eigen::Vector2d(0.9, 0.1)),
               TaskGains::defaults(2)};
  auto c = make_inverse_tracker(arm, {e});
  Eigen::VectorXd tau(2);
  ASSERT_EQ(c->step(0.0, Eigen::Vector2d(0.1, 0.5), Eigen::Vector2d::Zero(), tau), StepStatus::ok);
  EXPECT_EQ(c->step(0.0, Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d::Zero(), tau),
            StepStatus::singular);
  EXPECT_TRUE(tau.allFinite());
  // the proposed controller passes the same configuration
  auto p = make_hierarchical_tracker(arm, {e});
  EXPECT_EQ(p->step(0.0, Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d::Zero(), tau),
            StepStatus::degraded);
  EXPECT_TRUE(tau.allFinite());
  EXPECT_EQ(p->diagnostics().ranks[0], 1);
}

// q, q̇ or τ of another size: before the check, q reached RobotModel::update,
// which resized its copy (an allocation) and the backend then read past the
// end of it. Now nothing is computed, τ is not written, the diagnostics keep
// the last step.
TEST(ControllerStep, InputsOfTheWrongSizeAreRefusedBeforeAnythingIsTouched) {
  auto arm = fig4_arm();
  for (const char* name : {"hierarchical", "dietrich_ott"}) {
    SCOPED_TRACE(name);
    auto c = make_controller(name, arm, {joint_entry(arm, Eigen::Vector2d(0.3, 0.2))});
    Eigen::VectorXd tau(2);
    ASSERT_EQ(c->step(0.0, Eigen::Vector2d(0.1, 0.5), Eigen::Vector2d::Zero(), tau),
              StepStatus::ok);
    const Eigen::VectorXd tau_ok = tau;
    const Eigen::VectorXd x_ok = c->diagnostics().x;
    const Eigen::VectorXd q_model = c->model().q();
    const Eigen::VectorXd q3 = Eigen::Vector3d(1, 2, 3), q1 = Eigen::VectorXd::Constant(1, 1.0);
    const Eigen::VectorXd q2 = Eigen::Vector2d(0.7, -0.4), qd2 = Eigen::Vector2d(0.1, 0.1);
    EXPECT_EQ(c->step(0.1, q3, qd2, tau), StepStatus::invalid_input);
    EXPECT_EQ(c->step(0.1, q1, qd2, tau), StepStatus::invalid_input);
    EXPECT_EQ(c->step(0.1, q2, q3, tau), StepStatus::invalid_input);
    EXPECT_EQ(c->step(0.1, q2, Eigen::VectorXd(), tau), StepStatus::invalid_input);
    Eigen::VectorXd tau3 = Eigen::Vector3d(7, 8, 9);
    EXPECT_EQ(c->step(0.1, q2, qd2, tau3), StepStatus::invalid_input);
    EXPECT_EQ(tau3, Eigen::Vector3d(7, 8, 9));
    EXPECT_EQ(tau, tau_ok);
    EXPECT_EQ(c->diagnostics().status, StepStatus::ok);
    EXPECT_EQ(c->diagnostics().x, x_ok);
    EXPECT_EQ(c->model().q(), q_model);
    EXPECT_STREQ(to_string(StepStatus::invalid_input), "invalid_input");
    // and the next well-formed step goes on as before
    EXPECT_EQ(c->step(0.1, q2, qd2, tau), StepStatus::ok);
    EXPECT_NE(tau, tau_ok);
  }
}

TEST(RobotModelUpdate, RefusesStatesOfTheWrongSize) {
  auto arm = fig4_arm();
  ASSERT_TRUE(arm->update(Eigen::Vector2d(0.1, 0.5), Eigen::Vector2d(0.2, 0.0)));
  const Eigen::MatrixXd M = arm->inertia();
  EXPECT_FALSE(arm->update(Eigen::Vector3d(1, 2, 3), Eigen::Vector2d(0, 0)));
  EXPECT_FALSE(arm->update(Eigen::Vector2d(1, 2), Eigen::VectorXd::Zero(1)));
  EXPECT_FALSE(arm->update_kinematics(Eigen::VectorXd::Zero(4), Eigen::Vector2d(0, 0)));
  EXPECT_EQ(arm->q(), Eigen::Vector2d(0.1, 0.5));
  EXPECT_EQ(arm->qd(), Eigen::Vector2d(0.2, 0.0));
  EXPECT_EQ(arm->inertia(), M);
}
