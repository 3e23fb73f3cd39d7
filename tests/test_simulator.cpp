// simulate(): its argument checks, every stop of the divergence guard (torque,
// velocity, non-finite state, wall clock) and the controller's statuses that end
// a run (a non-finite reference, a non-finite command), each with the time and
// the reason it reports.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/simulator.hpp"
#include "robot_test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// x_d = value until t_bad, then `bad` (NaN or a huge finite number).
class SwitchingReference final : public Reference {
 public:
  SwitchingReference(Eigen::VectorXd value, double t_bad, double bad)
      : Reference(static_cast<int>(value.size())),
        value_(std::move(value)),
        t_bad_(t_bad),
        bad_(bad) {}
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override {
    x = value_;
    if (t >= t_bad_) x.setConstant(bad_);
    xd.setZero();
    xdd.setZero();
  }

 private:
  Eigen::VectorXd value_;
  double t_bad_, bad_;
};

// A plant whose state turns NaN after `good_steps` steps (a blown-up integrator).
class BlowingUpPlant final : public Plant {
 public:
  explicit BlowingUpPlant(int good_steps) : good_(good_steps) {}
  int dof() const override { return 2; }
  std::string name() const override { return "blowing_up"; }
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) override {
    q_ = q;
    qd_ = qd;
  }
  bool step(const Eigen::Ref<const Eigen::VectorXd>&, double) override {
    if (++steps_ > good_) q_(1) = kNaN;
    return true;
  }
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qd() const override { return qd_; }

 private:
  int good_, steps_ = 0;
  Eigen::VectorXd q_, qd_;
};

const Eigen::Vector2d kQ0(0.3, 0.9);

// The Fig. 4 arm with gravity in its plane (so τ = g ≠ 0 at rest), one joint
// task holding q = (0.3, 0.9) or following `reference`.
std::unique_ptr<TrackingController> joint_controller(std::shared_ptr<Reference> reference = {}) {
  PlanarArmParameters p = fig4_arm()->parameters();
  p.gravity = 9.81;
  auto arm = std::make_shared<PlanarArm>(p);
  if (!reference) reference = std::make_shared<ConstantReference>(Eigen::VectorXd(kQ0));
  std::vector<StackEntry> stack{
      {std::make_shared<JointTask>("q", *arm), reference, TaskGains::defaults(2)}};
  return make_hierarchical_tracker(arm, std::move(stack));
}

struct RunRecord {
  SimulationResult result;
  long observed = 0;
};

RunRecord run(TrackingController& c, Plant& plant, const SimulationSettings& st) {
  RunRecord r;
  r.result =
      simulate(c, plant, st, [&](double, const auto&, const auto&, const auto&) { ++r.observed; });
  return r;
}

void expect_stop(const RunRecord& r, const std::string& reason, double at, bool diverged) {
  EXPECT_FALSE(r.result.completed);
  EXPECT_EQ(r.result.stop_reason, reason);
  ASSERT_TRUE(r.result.stopped_at.has_value()) << reason;
  EXPECT_NEAR(*r.result.stopped_at, at, 1e-12) << reason;
  EXPECT_EQ(r.result.diverged, diverged) << reason;
  EXPECT_EQ(r.result.steps, r.observed) << "every step computed is observed";
}

}  // namespace

TEST(Simulator, RejectsBadSettingsAndAPlantOfAnotherSize) {
  auto c = joint_controller();
  ModelPlant plant(c->model(), Integrator::Euler);
  plant.reset(kQ0, Eigen::Vector2d::Zero());
  for (double dt : {0.0, -1e-3, kNaN, std::numeric_limits<double>::infinity()}) {
    SimulationSettings st;
    st.dt = dt;
    expect_message<std::invalid_argument>([&] { simulate(*c, plant, st); },
                                          {"simulate", "dt", "finite", "> 0"});
  }
  for (double duration : {-1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    SimulationSettings st;
    st.duration = duration;
    expect_message<std::invalid_argument>([&] { simulate(*c, plant, st); },
                                          {"simulate", "duration", ">= 0"});
  }
  PlanarArmParameters three_links;
  three_links.links = {fig4_arm()->parameters().links[0], fig4_arm()->parameters().links[0],
                       fig4_arm()->parameters().links[1]};
  auto arm3 = std::make_shared<PlanarArm>(three_links);
  ModelPlant plant3(*arm3, Integrator::Euler);
  plant3.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  expect_message<std::invalid_argument>([&] { simulate(*c, plant3, SimulationSettings{}); },
                                        {"plant has 3 joints", "model 2"});
}

// A zero duration computes (and reports) the command at t = 0 only.
TEST(Simulator, ZeroDurationComputesOneCommand) {
  auto c = joint_controller();
  ModelPlant plant(c->model(), Integrator::Euler);
  plant.reset(kQ0, Eigen::Vector2d::Zero());
  SimulationSettings st;
  st.duration = 0.0;
  const RunRecord r = run(*c, plant, st);
  EXPECT_TRUE(r.result.completed);
  EXPECT_EQ(r.result.steps, 1);
  EXPECT_EQ(r.observed, 1);
  EXPECT_EQ(plant.q(), Eigen::VectorXd(kQ0));  // the command was not applied
}

// |τ| above the bound stops the run at the step that computed it. At rest at
// q = q_d the command is τ = g(q) exactly (no error, no motion), so a bound
// below max|g_j| must stop at t = 0 and one above it must not.
TEST(Simulator, TorqueBoundStopsAtTheStepThatExceedsIt) {
  auto c = joint_controller();
  auto model = c->model().clone();
  model->update(kQ0, Eigen::Vector2d::Zero());
  const double g_max = model->gravity().cwiseAbs().maxCoeff();
  ASSERT_GT(g_max, 1.0);
  for (const double factor : {0.99, 1.01}) {
    auto ctl = joint_controller();
    ModelPlant plant(ctl->model(), Integrator::Euler);
    plant.reset(kQ0, Eigen::Vector2d::Zero());
    SimulationSettings st;
    st.duration = 0.01;
    st.max_abs_tau = factor * g_max;
    const RunRecord r = run(*ctl, plant, st);
    if (factor < 1.0) {
      expect_stop(r, "torque_bound", 0.0, true);
      EXPECT_NEAR(r.result.max_abs_tau, g_max, 1e-9 * g_max);
    } else {
      EXPECT_TRUE(r.result.completed) << r.result.stop_reason;
    }
  }
}

// |q̇| above the bound after a step stops the run at the time of the new state.
// Starting at q̇ = (2, 0) with the bound 1 rad/s: the first state after t = 0
// (t = dt) has |q̇₁| ≈ 2 > 1.
TEST(Simulator, VelocityBoundStopsAtTheStateThatExceedsIt) {
  auto c = joint_controller();
  ModelPlant plant(c->model(), Integrator::Euler);
  plant.reset(kQ0, Eigen::Vector2d(2.0, 0.0));
  SimulationSettings st;
  st.dt = 1e-3;
  st.duration = 0.1;
  st.max_abs_qd = 1.0;
  expect_stop(run(*c, plant, st), "velocity_bound", 1e-3, true);
  // with the default bound (1e3 rad/s) the same run completes
  ModelPlant again(c->model(), Integrator::Euler);
  again.reset(kQ0, Eigen::Vector2d(2.0, 0.0));
  st.max_abs_qd = SimulationSettings{}.max_abs_qd;
  EXPECT_TRUE(run(*c, again, st).result.completed);
}

TEST(Simulator, NonFiniteStateStopsTheRun) {
  auto c = joint_controller();
  BlowingUpPlant plant(3);
  plant.reset(kQ0, Eigen::Vector2d::Zero());
  SimulationSettings st;
  st.dt = 1e-3;
  expect_stop(run(*c, plant, st), "non_finite_state", 4e-3, true);
}

// The wall-clock budget is checked every 256 steps from the first; a zero
// budget is used up by the first step. It is not a divergence.
TEST(Simulator, WallClockBudgetStopsTheRunWithoutCallingItDiverged) {
  auto c = joint_controller();
  ModelPlant plant(c->model(), Integrator::Euler);
  plant.reset(kQ0, Eigen::Vector2d::Zero());
  SimulationSettings st;
  st.max_wall_seconds = 0.0;
  expect_stop(run(*c, plant, st), "wall_clock", 0.0, false);
}

namespace {
// A reference that turns to `value` at `switch_time`, in a closed loop from q0
// at rest (Euler, 1 ms): the run stops with `reason` at `stop_at`, and the
// largest command it reports is finite.
void expect_closed_loop_stops(double value, double switch_time, const char* reason,
                              double stop_at) {
  auto c = joint_controller(std::make_shared<SwitchingReference>(kQ0, switch_time, value));
  ModelPlant plant(c->model(), Integrator::Euler);
  plant.reset(kQ0, Eigen::Vector2d::Zero());
  SimulationSettings st;
  st.dt = 1e-3;
  const RunRecord r = run(*c, plant, st);
  expect_stop(r, reason, stop_at, true);
  EXPECT_TRUE(std::isfinite(r.result.max_abs_tau));
}
}  // namespace

// A reference that turns NaN: the controller reports non_finite_input, keeps
// the last valid command, and the run stops there.
TEST(Simulator, NonFiniteReferenceStopsTheRunAndKeepsTheLastCommand) {
  auto c = joint_controller(std::make_shared<SwitchingReference>(kQ0, 0.0495, kNaN));
  Eigen::VectorXd tau(2), tau_good(2);
  ASSERT_TRUE(usable(c->step(0.04, kQ0, Eigen::Vector2d::Zero(), tau)));
  tau_good = tau;
  EXPECT_EQ(c->step(0.05, kQ0, Eigen::Vector2d::Zero(), tau), StepStatus::non_finite_input);
  EXPECT_EQ(c->diagnostics().status, StepStatus::non_finite_input);
  EXPECT_EQ(tau, tau_good);

  expect_closed_loop_stops(kNaN, 0.0495, "non_finite_input", 0.05);
}

// A finite reference so large that K′ x̃ overflows: every input is finite, the
// command is not. The controller reports non_finite_output and keeps the last
// valid command; the run stops there.
TEST(Simulator, NonFiniteCommandStopsTheRunAndKeepsTheLastCommand) {
  const double huge = 0.5 * std::numeric_limits<double>::max();
  auto c = joint_controller(std::make_shared<SwitchingReference>(kQ0, 0.0195, huge));
  Eigen::VectorXd tau(2), tau_good(2);
  ASSERT_TRUE(usable(c->step(0.01, kQ0, Eigen::Vector2d::Zero(), tau)));
  tau_good = tau;
  EXPECT_EQ(c->step(0.02, kQ0, Eigen::Vector2d::Zero(), tau), StepStatus::non_finite_output);
  EXPECT_FALSE(c->diagnostics().tau.allFinite());
  EXPECT_EQ(tau, tau_good);
  EXPECT_TRUE(c->diagnostics().x_desired.allFinite());

  expect_closed_loop_stops(huge, 0.0195, "non_finite_output", 0.02);
}
