// The closed loop (21) with the plant equal to the model (RK4, small dt):
//   Λ ṡ = −(Γ_d + D) s,   ṽ = −K x̃ + s.
// With D′ = 5Λ, (24) gives d/dt(½ sᵀΛs) = −sᵀDs = −10·(½ sᵀΛs): V_s decays as
// e^{−10t}. With s(0) = 0, s stays 0 and the top task error, full rank with
// K = 100·E, decays as e^{−100t} along x̃̇ = −T K x̃.
#include <gtest/gtest.h>

#include "hitrack/reference/waypoint_trajectory.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/simulator.hpp"
#include "test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

struct Fixture {
  std::shared_ptr<PlanarArm> arm;
  std::unique_ptr<TrackingController> controller;
};

// 3-link arm: tip position (moving reference) above a full joint task (m = 5 > n = 3).
Fixture make_setup(ControlLaw law) {
  std::mt19937 rng(30);
  Fixture s;
  s.arm = random_planar_arm(rng, 3, 9.81);
  auto tip = std::make_shared<PositionTask>("tip", *s.arm, "ee", std::vector<int>{0, 1});
  auto joints = std::make_shared<JointTask>("q", *s.arm);
  s.arm->update(Eigen::Vector3d(0.3, 0.8, 0.6), Eigen::Vector3d::Zero());
  tip->update(*s.arm, 0);
  const Eigen::Vector2d p0 = tip->value();
  auto tip_ref = std::make_shared<WaypointTrajectory>(
      std::vector<double>{0.0, 1.0},
      std::vector<Eigen::VectorXd>{p0, p0 + Eigen::Vector2d(-0.1, 0.05)});
  auto q_ref = std::make_shared<ConstantReference>(Eigen::Vector3d(0.2, 0.7, 0.5));
  std::vector<StackEntry> stack{{tip, tip_ref, TaskGains::defaults(2)},
                                {joints, q_ref, TaskGains::defaults(3)}};
  ControllerSettings cs;
  cs.law = law;
  s.controller = make_hierarchical_tracker(s.arm, std::move(stack), cs);
  return s;
}

double lyapunov(const TrackingController& c) {
  const StackDecomposition& d = c.decomposition().result();
  const Eigen::MatrixXd Lambda = d.jbar_pinv.transpose() * c.model().inertia() * d.jbar_pinv;
  const Eigen::VectorXd& s = c.diagnostics().s;
  return 0.5 * s.dot(Lambda * s);
}

}  // namespace

class ClosedLoop : public ::testing::TestWithParam<ControlLaw> {};

TEST_P(ClosedLoop, SlidingVariableEnergyDecaysAtTheDampingRate) {
  Fixture s = make_setup(GetParam());
  ModelPlant plant(*s.arm, Integrator::RK4);
  plant.reset(Eigen::Vector3d(0.3, 0.8, 0.6), Eigen::Vector3d(0.4, -0.3, 0.2));  // s(0) ≠ 0
  SimulationSettings st;
  st.dt = 1e-4;
  st.duration = 0.4;
  std::vector<std::pair<double, double>> V;
  auto res = simulate(
      *s.controller, plant, st,
      [&](double t, const auto&, const auto&, const auto& c) { V.emplace_back(t, lyapunov(c)); });
  ASSERT_TRUE(res.completed) << res.stop_reason;
  ASSERT_GT(V.front().second, 1e-3);
  for (const auto& [t, v] : V) {
    const double predicted = V.front().second * std::exp(-10.0 * t);
    EXPECT_NEAR(v / predicted, 1.0, 5e-3) << "t = " << t;
  }
}

// With s(0) = 0 the continuous closed loop keeps s ≡ 0 and x̃ ≡ 0 (the tip
// reference starts at the tip). The simulated loop holds τ over each sampling
// period, so s and x̃ deviate by O(dt): halving dt must halve them.
TEST_P(ClosedLoop, WithZeroInitialSlidingVariableTheDeviationIsFirstOrderInDt) {
  std::vector<double> max_s, max_e;
  for (double dt : {2e-4, 1e-4, 5e-5}) {
    Fixture s = make_setup(GetParam());
    // q̇(0) = J̄⁺ v_r(0), so that s(0) = v − v_r = (Π − E) v_r = 0
    const Eigen::Vector3d q0(0.3, 0.8, 0.6);
    Eigen::VectorXd tau(3);
    s.controller->step(0.0, q0, Eigen::Vector3d::Zero(), tau);
    const Eigen::VectorXd qd0 =
        s.controller->decomposition().result().jbar_pinv * s.controller->diagnostics().v_r;
    ModelPlant plant(*s.arm, Integrator::RK4);
    plant.reset(q0, qd0);
    SimulationSettings st;
    st.dt = dt;
    st.duration = 0.5;
    double ms = 0.0, me = 0.0;
    auto res =
        simulate(*s.controller, plant, st, [&](double t, const auto&, const auto&, const auto& c) {
          if (t == 0.0) {
            EXPECT_LT(c.diagnostics().s.norm(), 1e-12);
          }
          ms = std::max(ms, c.diagnostics().s.norm());
          me = std::max(me, c.diagnostics().error.head(2).norm());
        });
    ASSERT_TRUE(res.completed);
    max_s.push_back(ms);
    max_e.push_back(me);
  }
  EXPECT_LT(max_s[1], 0.05);
  EXPECT_LT(max_e[1], 1e-5);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(max_s[k] / max_s[k + 1], 2.0, 0.3);
    EXPECT_NEAR(max_e[k] / max_e[k + 1], 2.0, 0.3);
  }
}

TEST_P(ClosedLoop, TopTaskErrorFollowsTheFirstOrderLaw) {
  // x̃₁(0) ≠ 0, s(0) = 0: ẋ̃₁ = −K′₁ x̃₁ = −100 x̃₁ (T₁₁ = E, Π₁ = E).
  std::mt19937 rng(31);
  auto arm = random_planar_arm(rng, 3, 9.81);
  auto tip = std::make_shared<PositionTask>("tip", *arm, "ee", std::vector<int>{0, 1});
  auto joints = std::make_shared<JointTask>("q", *arm);
  const Eigen::Vector3d q0(0.3, 0.8, 0.6);
  arm->update(q0, Eigen::Vector3d::Zero());
  tip->update(*arm, 0);
  const Eigen::Vector2d target = tip->value() + Eigen::Vector2d(0.01, -0.02);
  std::vector<StackEntry> stack{
      {tip, std::make_shared<ConstantReference>(target), TaskGains::defaults(2)},
      {joints, std::make_shared<ConstantReference>(Eigen::Vector3d(0.2, 0.7, 0.5)),
       TaskGains::defaults(3)}};
  ControllerSettings cs;
  cs.law = GetParam();
  auto controller = make_hierarchical_tracker(arm, std::move(stack), cs);
  Eigen::VectorXd tau(3);
  controller->step(0.0, q0, Eigen::Vector3d::Zero(), tau);
  const Eigen::VectorXd qd0 =
      controller->decomposition().result().jbar_pinv * controller->diagnostics().v_r;
  ModelPlant plant(*arm, Integrator::RK4);
  plant.reset(q0, qd0);
  SimulationSettings st;
  st.dt = 1e-5;  // the zero-order hold perturbs s, hence x̃, by O(dt)
  st.duration = 0.05;
  const double e0 = 0.01 * std::sqrt(5.0);
  auto res =
      simulate(*controller, plant, st, [&](double t, const auto&, const auto&, const auto& c) {
        const double e = c.diagnostics().error.head(2).norm();
        EXPECT_NEAR(e, e0 * std::exp(-100.0 * t), 2e-3 * e0) << "t = " << t;
      });
  ASSERT_TRUE(res.completed);
}

INSTANTIATE_TEST_SUITE_P(Laws, ClosedLoop,
                         ::testing::Values(ControlLaw::Decoupled, ControlLaw::Feedforward),
                         [](const auto& info) { return std::string(to_string(info.param)); });
