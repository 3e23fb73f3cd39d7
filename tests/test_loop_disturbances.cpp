// The loop disturbances of simulate() (loop_disturbances.hpp) and the plant's
// model errors (MujocoOptions): the delay shifts the applied torque by exactly
// d periods, the drive clips at the limits and counts it, the noise reaches the
// controller only and is reproducible from its seed, pushes and joint losses
// change MuJoCo's motion, the inertial errors stay inside their bounds, and
// scenario files name every bad key.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hitrack/io/scenario.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/mujoco_model.hpp"
#include "hitrack/sim/mujoco_plant.hpp"
#include "hitrack/sim/simulator.hpp"
#include "robot_test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

// A plant that records the torques it is given and integrates q̈ = τ (a unit
// double integrator per joint), so every applied torque is visible.
class RecordingPlant final : public Plant {
 public:
  explicit RecordingPlant(int n) : q_(Eigen::VectorXd::Zero(n)), qd_(Eigen::VectorXd::Zero(n)) {}
  int dof() const override { return static_cast<int>(q_.size()); }
  std::string name() const override { return "recording"; }
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) override {
    q_ = q;
    qd_ = qd;
  }
  bool step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) override {
    applied.push_back(tau);
    q_ += dt * qd_;
    qd_ += dt * tau;
    return true;
  }
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qd() const override { return qd_; }
  std::vector<Eigen::VectorXd> applied;

 private:
  Eigen::VectorXd q_, qd_;
};

std::unique_ptr<TrackingController> joint_controller(const Eigen::VectorXd& target) {
  auto arm = fig4_arm();
  std::vector<StackEntry> stack{{std::make_shared<JointTask>("q", *arm),
                                 std::make_shared<ConstantReference>(target),
                                 TaskGains::defaults(2)}};
  return make_hierarchical_tracker(arm, std::move(stack));
}

struct Recorded {
  SimulationResult result;
  std::vector<Eigen::VectorXd> commanded, measured_q, true_q;
  std::vector<Eigen::VectorXd> applied;
};

Recorded run(const LoopDisturbances& d, double duration = 0.05) {
  auto controller = joint_controller(Eigen::Vector2d(0.4, -0.3));
  RecordingPlant plant(2);
  plant.reset(Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d::Zero());
  SimulationSettings st;
  st.duration = duration;
  st.disturbances = d;
  Recorded r;
  r.result = simulate(
      *controller, plant, st,
      [&](double, const Eigen::VectorXd& q, const Eigen::VectorXd&, const TrackingController& c) {
        r.commanded.push_back(c.diagnostics().tau);
        r.measured_q.push_back(c.model().q());
        r.true_q.push_back(q);
      });
  r.applied = plant.applied;
  return r;
}

TEST(LoopDisturbances, NoneAppliesTheCommandOfTheSameStep) {
  const Recorded r = run({});
  ASSERT_TRUE(r.result.completed);
  ASSERT_EQ(r.applied.size() + 1, r.commanded.size());  // the last command is not applied
  for (std::size_t k = 0; k < r.applied.size(); ++k)
    EXPECT_EQ(r.applied[k], r.commanded[k]) << "step " << k;
  EXPECT_EQ(r.result.saturated_steps, 0);
  EXPECT_TRUE(std::isnan(r.result.last_saturated_time));
}

TEST(LoopDisturbances, DelayAppliesTheCommandOfDPeriodsBefore) {
  for (int d : {1, 2, 5}) {
    LoopDisturbances dist;
    dist.actuation_delay = d;
    const Recorded r = run(dist);
    ASSERT_TRUE(r.result.completed) << d;
    for (std::size_t k = 0; k < r.applied.size(); ++k) {
      // before the first command has travelled, the drive holds the first one
      const std::size_t source = k >= static_cast<std::size_t>(d) ? k - d : 0;
      EXPECT_EQ(r.applied[k], r.commanded[source]) << "delay " << d << ", step " << k;
    }
  }
}

TEST(LoopDisturbances, TheDriveClipsAtTheLimitsAndCountsTheSteps) {
  const Recorded free = run({});
  const double largest = [&] {
    double m = 0;
    for (const auto& t : free.commanded) m = std::max(m, t.cwiseAbs().maxCoeff());
    return m;
  }();
  ASSERT_GT(largest, 1.0);
  LoopDisturbances d;
  d.torque_limit = Eigen::Vector2d(0.5 * largest, std::numeric_limits<double>::infinity());
  const Recorded r = run(d);
  long clipped = 0;
  double last = -1;
  for (std::size_t k = 0; k < r.applied.size(); ++k) {
    EXPECT_LE(std::abs(r.applied[k](0)), 0.5 * largest) << k;
    EXPECT_EQ(r.applied[k](1), r.commanded[k](1)) << "an infinite limit never clips";
    if (std::abs(r.commanded[k](0)) > 0.5 * largest) {
      ++clipped;
      last = 1e-3 * static_cast<double>(k);
      EXPECT_EQ(r.applied[k](0), std::copysign(0.5 * largest, r.commanded[k](0)));
    } else {
      EXPECT_EQ(r.applied[k](0), r.commanded[k](0));
    }
  }
  EXPECT_GT(clipped, 0);
  EXPECT_EQ(r.result.saturated_steps, clipped);
  EXPECT_NEAR(r.result.last_saturated_time, last, 1e-12);
  double commanded_max = 0;
  for (const auto& t : r.commanded)
    commanded_max = std::max(commanded_max, t.cwiseAbs().maxCoeff());
  EXPECT_EQ(r.result.max_abs_tau, commanded_max)
      << "max |τ| is the commanded one, before the drive";
  EXPECT_GT(r.result.max_abs_tau, 0.5 * largest);
}

TEST(LoopDisturbances, NoiseReachesTheControllerOnlyAndFollowsItsSeed) {
  LoopDisturbances d;
  d.q_noise = 1e-3;
  d.qd_noise = 1e-2;
  d.noise_seed = 7;
  const Recorded a = run(d, 1.0), b = run(d, 1.0);
  d.noise_seed = 8;
  const Recorded c = run(d, 1.0);
  ASSERT_EQ(a.measured_q.size(), 1001u);
  double sum = 0, sum_sq = 0;
  for (std::size_t k = 0; k < a.measured_q.size(); ++k) {
    EXPECT_EQ(a.measured_q[k], b.measured_q[k]) << "same seed, same noise";
    const Eigen::VectorXd n = a.measured_q[k] - a.true_q[k];
    sum += n.sum();
    sum_sq += n.squaredNorm();
  }
  EXPECT_NE(a.measured_q[10], c.measured_q[10]) << "another seed, other noise";
  const double count = 2.0 * static_cast<double>(a.measured_q.size());
  EXPECT_NEAR(sum / count, 0.0, 1e-4);                 // 2002 samples: σ/√N ≈ 2.2e-5
  EXPECT_NEAR(std::sqrt(sum_sq / count), 1e-3, 1e-4);  // the standard deviation
}

TEST(LoopDisturbances, BadSettingsAreRejectedNamingThem) {
  auto controller = joint_controller(Eigen::Vector2d(0.4, -0.3));
  ModelPlant plant(*fig4_arm(), Integrator::Euler);
  SimulationSettings st;
  st.disturbances.actuation_delay = -1;
  expect_message<std::invalid_argument>([&] { simulate(*controller, plant, st); },
                                        {"actuation delay"});
  st.disturbances = {};
  st.disturbances.q_noise = -1;
  expect_message<std::invalid_argument>([&] { simulate(*controller, plant, st); }, {"noise"});
  st.disturbances = {};
  st.disturbances.torque_limit = Eigen::Vector3d::Ones();
  expect_message<std::invalid_argument>([&] { simulate(*controller, plant, st); },
                                        {"3 entries", "2 joints"});
  st.disturbances.torque_limit = Eigen::Vector2d(1.0, 0.0);
  expect_message<std::invalid_argument>([&] { simulate(*controller, plant, st); }, {"> 0"});
  st.disturbances = {};
  st.disturbances.pushes.push_back(ExternalPush{"ee", Eigen::Vector3d(1, 0, 0), 0.0, 0.1});
  expect_message<std::invalid_argument>([&] { simulate(*controller, plant, st); },
                                        {"model plant cannot push body 'ee'"});
}

// MuJoCo with and without a push on the tool of the planar arm (in the
// horizontal plane, at rest, τ = 0): the push moves it, and only while it acts.
TEST(MujocoPlant, APushOnABodyMovesThePlantWhileItActs) {
  KdlModel model(robot_path("planar2r"), "base", "ee");
  MujocoPlant plant(robot_path("planar2r"), model.joint_names(), Integrator::RK4, 1e-3,
                    Eigen::Vector3d::Zero());
  const int ee = plant.external_force_body("ee");
  ASSERT_GT(ee, 0);
  EXPECT_EQ(plant.external_force_body("no_such_link"), -1);
  EXPECT_FALSE(plant.set_external_force(-1, Eigen::Vector3d::Ones()));
  EXPECT_FALSE(plant.set_external_force(ee, Eigen::Vector3d(NAN, 0, 0)));
  plant.reset(Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d::Zero());
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  for (int k = 0; k < 10; ++k) plant.step(zero, 1e-3);
  EXPECT_EQ(plant.qd().norm(), 0.0) << "no force, no motion";
  // a force along the tool's motion direction: J_v(q)ᵀ f ≠ 0
  model.update_kinematics(plant.q(), plant.qd());
  ASSERT_TRUE(plant.set_external_force(ee, Eigen::Vector3d(0, 5, 0)));
  for (int k = 0; k < 10; ++k) plant.step(zero, 1e-3);
  const Eigen::VectorXd moving = plant.qd();
  EXPECT_GT(moving.norm(), 1e-3);
  ASSERT_TRUE(plant.set_external_force(ee, Eigen::Vector3d::Zero()));
  plant.step(zero, 1e-3);
  const Eigen::VectorXd coasting = plant.qd();
  plant.reset(Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d::Zero());
  for (int k = 0; k < 10; ++k) plant.step(zero, 1e-3);
  EXPECT_EQ(plant.qd().norm(), 0.0) << "reset() clears the force";
  EXPECT_GT(coasting.norm(), 0.5 * moving.norm());
}

// Viscous damping d in the plant only: with τ = 0 and no gravity, kinetic
// energy decays; without it, it is conserved (RK4, to its accuracy).
TEST(MujocoPlant, JointDampingAndFrictionTakeEffectInTheModelsJointOrder) {
  KdlModel model(robot_path("planar2r"), "base", "ee");
  auto energy_after = [&](const MujocoOptions& o) {
    MujocoPlant plant(robot_path("planar2r"), model.joint_names(), Integrator::RK4, 1e-3,
                      Eigen::Vector3d::Zero(), o);
    plant.reset(Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d(1.0, -1.0));
    for (int k = 0; k < 500; ++k) plant.step(Eigen::Vector2d::Zero(), 1e-3);
    model.update(plant.q(), plant.qd());
    return 0.5 * plant.qd().dot(model.inertia() * plant.qd());
  };
  model.update(Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d(1.0, -1.0));
  const double e0 = 0.5 * Eigen::Vector2d(1.0, -1.0).dot(model.inertia() * Eigen::Vector2d(1, -1));
  EXPECT_NEAR(energy_after({}), e0, 1e-6 * e0);
  MujocoOptions damped;
  damped.joint_damping = Eigen::Vector2d(0.5, 0.5);
  EXPECT_LT(energy_after(damped), 0.9 * e0);
  MujocoOptions rubbing;
  rubbing.joint_friction = Eigen::Vector2d(0.5, 0.5);
  EXPECT_LT(energy_after(rubbing), 0.9 * e0);
  MujocoOptions wrong;
  wrong.joint_damping = Eigen::Vector3d::Ones();
  expect_message<std::invalid_argument>(
      [&] {
        MujocoPlant(robot_path("planar2r"), model.joint_names(), Integrator::RK4, 1e-3,
                    Eigen::Vector3d::Zero(), wrong);
      },
      {"expected 2", "damping"});
}

// Every moving body's mass and inertia within a factor 1 ± p and its centre of
// mass within c of the URDF's, reproducibly from the seed.
TEST(MujocoModel, InertialErrorsStayWithinTheirBoundsAndFollowTheSeed) {
  KdlModel model(robot_path("iiwa14"), "base", "ee");
  const auto joints = model.joint_names();
  const std::string urdf = robot_path("iiwa14");
  MujocoModelEvaluator nominal(urdf, joints, "base");
  const InertialPerturbation p{0.2, 0.01, 5};
  MujocoModelEvaluator a(urdf, joints, "base", Eigen::Vector3d(0, 0, -9.81), p);
  MujocoModelEvaluator b(urdf, joints, "base", Eigen::Vector3d(0, 0, -9.81), p);
  MujocoModelEvaluator other(urdf, joints, "base", Eigen::Vector3d(0, 0, -9.81),
                             InertialPerturbation{0.2, 0.01, 6});
  int changed = 0;
  for (int i = 1; i <= 7; ++i) {
    const std::string link = "link" + std::to_string(i);
    const LinkInertia n = nominal.body_inertia(link), x = a.body_inertia(link);
    const double factor = x.mass / n.mass;
    EXPECT_GE(factor, 0.8) << link;
    EXPECT_LE(factor, 1.2) << link;
    EXPECT_LE((x.com - n.com).norm(), 0.01 + 1e-12) << link;
    EXPECT_EQ(x.mass, b.body_inertia(link).mass) << "same seed";
    EXPECT_NE(x.mass, other.body_inertia(link).mass) << "another seed";
    changed += std::abs(factor - 1) > 1e-3;
  }
  EXPECT_GE(changed, 5);
  // the dynamics change with them: g(q) differs from the nominal one
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
  nominal.evaluate(q, Eigen::VectorXd::Zero(7));
  a.evaluate(q, Eigen::VectorXd::Zero(7));
  EXPECT_GT((a.gravity() - nominal.gravity()).norm(), 0.01 * nominal.gravity().norm());
  expect_message<std::invalid_argument>(
      [&] {
        MujocoModelEvaluator(urdf, joints, "base", Eigen::Vector3d(0, 0, -9.81),
                             InertialPerturbation{1.5, 0.0, 1});
      },
      {"mass_inertia"});
}

const std::string kPlanarMujoco = R"(
robot: {urdf: PLANAR, base: base, tip: ee, gravity: [0, 0, 0]}
stack:
  - {name: q, type: joint, reference: {constant: [0.2, 0.4]}}
initial: {q: [0.1, 0.3]}
simulation:
  duration: 0.1
  plant: mujoco
)";

std::string planar_scenario(const std::string& extra) {
  std::string text = kPlanarMujoco;
  text.replace(text.find("PLANAR"), 6, robot_path("planar2r"));
  return text + extra;
}

TEST(ScenarioDisturbances, EveryKeyIsReadIntoTheSettings) {
  const Scenario s = parse_scenario(planar_scenario(R"(
  mujoco:
    inertial_error: {mass_inertia: 0.1, com_shift: 0.005, seed: 3}
    joint_damping: 0.5
    joint_friction: [0.1, 0.2]
  disturbances:
    actuation_delay: 2
    measurement_noise: {q: 1.0e-4, qd: 1.0e-3, seed: 9}
    torque_limits: [10, 20]
    pushes: [{body: ee, force: [0, 5, 0], start: 0.02, duration: 0.03}]
)"));
  const LoopDisturbances& d = s.simulation.disturbances;
  EXPECT_EQ(d.actuation_delay, 2);
  EXPECT_EQ(d.q_noise, 1e-4);
  EXPECT_EQ(d.qd_noise, 1e-3);
  EXPECT_EQ(d.noise_seed, 9u);
  EXPECT_EQ(d.torque_limit, Eigen::Vector2d(10, 20));
  ASSERT_EQ(d.pushes.size(), 1u);
  EXPECT_EQ(d.pushes[0].body, "ee");
  EXPECT_EQ(d.pushes[0].force, Eigen::Vector3d(0, 5, 0));
  EXPECT_EQ(d.pushes[0].start, 0.02);
  EXPECT_EQ(d.pushes[0].duration, 0.03);
  EXPECT_EQ(s.mujoco_options.inertial_error.mass_inertia, 0.1);
  EXPECT_EQ(s.mujoco_options.inertial_error.com_shift, 0.005);
  EXPECT_EQ(s.mujoco_options.inertial_error.seed, 3u);
  EXPECT_EQ(s.mujoco_options.joint_damping, Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(s.mujoco_options.joint_friction, Eigen::Vector2d(0.1, 0.2));
}

TEST(ScenarioDisturbances, BadKeysAreNamedWithTheirPath) {
  auto fails = [](const std::string& text, const std::vector<std::string>& parts) {
    expect_message<ScenarioError>([&] { parse_scenario(text); }, parts);
  };
  fails(planar_scenario("  disturbances: {actuation_delay: -1}\n"),
        {"simulation.disturbances.actuation_delay", "0 to 1000"});
  fails(planar_scenario("  disturbances: {actuation_delay: 2000000000}\n"),
        {"simulation.disturbances.actuation_delay", "0 to 1000"});
  fails(planar_scenario("  disturbances: {torque_limits: [1, 0]}\n"),
        {"simulation.disturbances.torque_limits[1]", "> 0"});
  fails(planar_scenario("  disturbances: {torque_limits: max}\n"),
        {"simulation.disturbances.torque_limits", "'urdf'"});
  fails(planar_scenario("  disturbances: {measurement_noise: {q: -1}}\n"),
        {"simulation.disturbances.measurement_noise.q", "standard deviation"});
  fails(planar_scenario("  disturbances: {pushes: [{body: nowhere, force: [1, 0, 0], start: 0, "
                        "duration: 0.1}]}\n"),
        {"simulation.disturbances.pushes[0].body", "no body 'nowhere'"});
  fails(planar_scenario("  disturbances: {delay: 1}\n"), {"simulation.disturbances", "delay"});
  fails(planar_scenario("  mujoco: {inertial_error: {mass_inertia: 1.0}}\n"),
        {"simulation.mujoco.inertial_error.mass_inertia", "[0, 1)"});
  fails(planar_scenario("  mujoco: {joint_damping: [1, 2, 3]}\n"),
        {"simulation.mujoco.joint_damping", "2 numbers"});
  fails(planar_scenario("  mujoco: {joint_dynamics: true, joint_friction: 1}\n"),
        {"simulation.mujoco", "exclude joint_dynamics"});
  std::string model_plant = planar_scenario(
      "  disturbances: {pushes: [{body: ee, force: [1, 0, 0], start: 0, duration: 0.1}]}\n");
  model_plant.replace(model_plant.find("plant: mujoco"), 13, "plant: model");
  fails(model_plant, {"simulation.disturbances.pushes", "plant: mujoco"});
}

TEST(ScenarioDisturbances, TorqueLimitsFromTheUrdf) {
  std::string text = kPlanarMujoco;
  text.replace(text.find("PLANAR"), 6, robot_path("iiwa14"));
  text.replace(text.find("[0.2, 0.4]"), 10, "[0, 0, 0, 0, 0, 0, 0]");
  text.replace(text.find("[0.1, 0.3]"), 10, "[0, 0, 0, 0, 0, 0, 0]");
  const Scenario s = parse_scenario(text + "  disturbances: {torque_limits: urdf}\n");
  EXPECT_EQ(s.simulation.disturbances.torque_limit, s.model->effort_limit());
  EXPECT_EQ(s.simulation.disturbances.torque_limit(0), 320.0);  // iiwa14.urdf, joint 1
}

}  // namespace
