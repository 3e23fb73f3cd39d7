// The MuJoCo plant against the model plant on the same URDF (RK4 and Euler),
// the joint-order mapping, what MuJoCo is handed, and the error messages.

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/mujoco_model.hpp"
#include "hitrack/sim/mujoco_plant.hpp"
#include "robot_test_support.hpp"

namespace hitrack {
namespace {

using test::expect_message;
using test::max_abs;
using test::read_file;
using test::robot_path;
using test::write_temp;

// A torque that changes every step, the same for both plants.
Eigen::VectorXd torque(int n, int step) {
  Eigen::VectorXd tau(n);
  for (int i = 0; i < n; ++i) tau(i) = (1.0 + 0.3 * i) * std::sin(0.01 * step + i);
  return tau;
}

// RK4 is the same scheme in both plants, so on the same dynamics the states
// agree to rounding over a whole second.
TEST(MujocoPlant, Rk4MatchesTheModelPlantOnPlanar2r) {
  KdlModel model(robot_path("planar2r"), "base", "ee");
  ModelPlant reference(model, Integrator::RK4);
  MujocoPlant plant(robot_path("planar2r"), model.joint_names(), Integrator::RK4, 1e-3);
  EXPECT_EQ(plant.name(), "mujoco");
  EXPECT_EQ(plant.dof(), 2);
  const Eigen::Vector2d q0(0.3, 1.0), qd0(0.5, -0.2);
  reference.reset(q0, qd0);
  plant.reset(q0, qd0);
  EXPECT_EQ(plant.q(), q0);
  EXPECT_EQ(plant.qd(), qd0);
  for (int k = 0; k < 1000; ++k) {
    reference.step(torque(2, k), 1e-3);
    plant.step(torque(2, k), 1e-3);
  }
  EXPECT_NEAR(plant.time(), 1.0, 1e-12);
  EXPECT_LT(max_abs(plant.q() - reference.q()), 1e-10);
  EXPECT_LT(max_abs(plant.qd() - reference.qd()), 1e-10);
  EXPECT_GT(max_abs(plant.q() - q0), 0.1);  // it did move
}

TEST(MujocoPlant, Rk4MatchesTheModelPlantOnIiwa14UnderGravity) {
  KdlModel model(robot_path("iiwa14"), "base", "ee");
  ModelPlant reference(model, Integrator::RK4);
  MujocoPlant plant(robot_path("iiwa14"), model.joint_names(), Integrator::RK4, 1e-3);
  Eigen::VectorXd q0(7), qd0(7);
  q0 << 0.1, 0.785398, -0.2, -1.5708, 0.3, 0.4, -0.5;
  qd0 << 0.2, -0.1, 0.3, 0.1, -0.2, 0.4, 0.1;
  reference.reset(q0, qd0);
  plant.reset(q0, qd0);
  for (int k = 0; k < 200; ++k) {
    reference.step(20 * torque(7, k), 1e-3);
    plant.step(20 * torque(7, k), 1e-3);
  }
  EXPECT_LT(max_abs(plant.q() - reference.q()), 1e-9);
  EXPECT_LT(max_abs(plant.qd() - reference.qd()), 1e-9);
}

// MuJoCo's Euler is semi-implicit: q̇ₖ₊₁ = q̇ₖ + dt q̈(qₖ, q̇ₖ), qₖ₊₁ = qₖ + dt q̇ₖ₊₁.
TEST(MujocoPlant, EulerIsMujocosSemiImplicitEuler) {
  KdlModel model(robot_path("panda"), "base", "ee");
  ModelPlant dynamics(model, Integrator::Euler);  // for q̈ only
  MujocoPlant plant(robot_path("panda"), model.joint_names(), Integrator::Euler, 1e-3);
  EXPECT_EQ(plant.integrator(), Integrator::Euler);
  Eigen::VectorXd q(7), qd(7), qdd(7);
  q << 0, 0.2, 0, -1.57079, 0, 1.57079, -0.7853;
  qd << 0.1, 0.2, -0.1, 0.3, 0.2, -0.1, 0.4;
  plant.reset(q, qd);
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd tau = 5 * torque(7, k);
    dynamics.acceleration(q, qd, tau, qdd);
    qd += 1e-3 * qdd;
    q += 1e-3 * qd;
    plant.step(tau, 1e-3);
  }
  EXPECT_LT(max_abs(plant.q() - q), 1e-10);
  EXPECT_LT(max_abs(plant.qd() - qd), 1e-10);
}

TEST(MujocoPlant, StateIsInTheModelsJointOrder) {
  MujocoPlant forward(robot_path("iiwa14"),
                      {"joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"},
                      Integrator::RK4, 1e-3);
  MujocoPlant reversed(robot_path("iiwa14"),
                       {"joint7", "joint6", "joint5", "joint4", "joint3", "joint2", "joint1"},
                       Integrator::RK4, 1e-3);
  Eigen::VectorXd q(7), qd(7);
  q << 0.1, 0.5, -0.2, -1.2, 0.3, 0.4, -0.5;
  qd << 0.2, -0.1, 0.3, 0.1, -0.2, 0.4, 0.1;
  forward.reset(q, qd);
  reversed.reset(q.reverse(), qd.reverse());
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd tau = 10 * torque(7, k);
    forward.step(tau, 1e-3);
    reversed.step(tau.reverse(), 1e-3);
  }
  EXPECT_EQ(forward.q(), reversed.q().reverse());
  EXPECT_EQ(forward.qd(), reversed.qd().reverse());
}

TEST(MujocoPlant, JointDampingAndFrictionOnlyWhenAsked) {
  std::string text = read_file(robot_path("planar2r"));
  const std::string axis = "<axis xyz=\"0 0 1\"/>";
  text.replace(text.find(axis), axis.size(), axis + "<dynamics damping=\"2.0\" friction=\"0.5\"/>");
  const std::string path = write_temp("damped_planar2r.urdf", text);
  MujocoPlant plain(robot_path("planar2r"), {"joint1", "joint2"}, Integrator::RK4, 1e-3);
  MujocoPlant undamped(path, {"joint1", "joint2"}, Integrator::RK4, 1e-3);
  MujocoOptions options;
  options.joint_dynamics = true;
  MujocoPlant damped(path, {"joint1", "joint2"}, Integrator::RK4, 1e-3, {0, 0, -9.81}, options);
  for (MujocoPlant* p : {&plain, &undamped, &damped})
    p->reset(Eigen::Vector2d(0.2, 0.4), Eigen::Vector2d(1.0, -1.0));
  for (int k = 0; k < 100; ++k)
    for (MujocoPlant* p : {&plain, &undamped, &damped}) p->step(Eigen::Vector2d::Zero(), 1e-3);
  EXPECT_EQ(plain.qd(), undamped.qd());
  EXPECT_GT(max_abs(damped.qd() - plain.qd()), 1e-3);
}

TEST(MujocoPlant, AnUnstableStepGivesANonFiniteStateNotAReset) {
  MujocoPlant plant(robot_path("planar2r"), {"joint1", "joint2"}, Integrator::Euler, 1e-3);
  plant.reset(Eigen::Vector2d(0.2, 0.4), Eigen::Vector2d::Zero());
  plant.step(Eigen::Vector2d(NAN, 0.0), 1e-3);
  EXPECT_FALSE(plant.q().allFinite());
  plant.step(Eigen::Vector2d::Zero(), 1e-3);
  EXPECT_FALSE(plant.qd().allFinite());  // stays failed
  plant.reset(Eigen::Vector2d(0.2, 0.4), Eigen::Vector2d::Zero());
  plant.step(Eigen::Vector2d::Zero(), 1e-3);
  EXPECT_TRUE(plant.q().allFinite());
}

// A τ of another size is refused, the state untouched: before the check the
// model plant read past the end of it and MuJoCo's plant indexed it out of
// bounds in a Release build.
TEST(MujocoPlant, BothPlantsRefuseATorqueOfTheWrongSize) {
  KdlModel model(robot_path("planar2r"), "base", "ee");
  ModelPlant model_plant(model, Integrator::RK4);
  MujocoPlant mujoco_plant(robot_path("planar2r"), model.joint_names(), Integrator::RK4, 1e-3);
  for (Plant* plant : std::initializer_list<Plant*>{&model_plant, &mujoco_plant}) {
    SCOPED_TRACE(plant->name());
    plant->reset(Eigen::Vector2d(0.2, 0.4), Eigen::Vector2d(0.1, 0.0));
    EXPECT_FALSE(plant->step(Eigen::Vector3d(1, 2, 3), 1e-3));
    EXPECT_FALSE(plant->step(Eigen::VectorXd::Ones(1), 1e-3));
    EXPECT_EQ(plant->q(), Eigen::Vector2d(0.2, 0.4));
    EXPECT_EQ(plant->qd(), Eigen::Vector2d(0.1, 0.0));
    EXPECT_TRUE(plant->step(Eigen::Vector2d(1, 2), 1e-3));
    EXPECT_NE(plant->qd(), Eigen::Vector2d(0.1, 0.0));
  }
}

TEST(MujocoPlant, BadInputNamesWhatIsWrong) {
  expect_message<std::invalid_argument>(
      [] {
        MujocoPlant(robot_path("planar2r"), {"joint1", "elbow"}, Integrator::RK4, 1e-3);
      },
      {"planar2r.urdf", "no joint 'elbow'", "joint1, joint2"});
  expect_message<std::invalid_argument>(
      [] { MujocoPlant(robot_path("planar2r"), {"joint1"}, Integrator::RK4, 1e-3); },
      {"planar2r.urdf", "2 degrees of freedom but the model has 1 joints (joint1)",
       "not in the model: joint2"});
  expect_message<std::runtime_error>(
      [] { MujocoPlant("/nonexistent/arm.urdf", {"joint1"}, Integrator::RK4, 1e-3); },
      {"/nonexistent/arm.urdf", "cannot open"});
  expect_message<std::invalid_argument>(
      [] {
        MujocoPlant(robot_path("planar2r"), {"joint1", "joint2"}, Integrator::RK4, 0.0);
      },
      {"time step must be positive"});
  MujocoPlant plant(robot_path("planar2r"), {"joint1", "joint2"}, Integrator::RK4, 1e-3);
  expect_message<std::invalid_argument>(
      [&] { plant.reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()); },
      {"expected q and qd of size 2"});
  const std::string malformed = write_temp("malformed_mj.urdf", "<robot name='x'><link name='a'>");
  expect_message<std::invalid_argument>(
      [&] { MujocoPlant(malformed, {"joint1"}, Integrator::RK4, 1e-3); },
      {"malformed_mj.urdf", "malformed XML", "never closed"});
  const std::string massless = write_temp(
      "massless_mj.urdf",
      "<robot name='x'><link name='base'/><link name='a'/>"
      "<joint name='j' type='continuous'><parent link='base'/><child link='a'/></joint></robot>");
  expect_message<std::invalid_argument>(
      [&] { MujocoPlant(massless, {"j"}, Integrator::RK4, 1e-3); },
      {"massless_mj.urdf", "MuJoCo cannot compile the URDF", "<inertial>"});
}

// ---------------------------------------------------------------- what MuJoCo reads
TEST(UrdfForMujoco, AddsTheCompilerSettingsAndDropsGeometry) {
  const std::string text = urdf_for_mujoco(read_file(robot_path("iiwa14")), {}, "iiwa14.urdf");
  EXPECT_NE(text.find("<mujoco><compiler fusestatic=\"false\" discardvisual=\"true\" "
                      "inertiafromgeom=\"false\" balanceinertia=\"false\"/></mujoco>"),
            std::string::npos);
  EXPECT_EQ(text.find("<visual"), std::string::npos);
  EXPECT_NE(text.find("<inertial>"), std::string::npos);
  EXPECT_NE(text.find("<!--"), std::string::npos);  // the rest is untouched
}

TEST(UrdfForMujoco, KeepsTheUrdfsOwnSettingsButNotFusedLinks) {
  const std::string urdf =
      "<robot name='r'>\n<mujoco><compiler balanceinertia=\"true\" fusestatic='true'/>"
      "<option timestep='0.01'/></mujoco>\n<link name='a'><collision><geometry><box size='1 1 "
      "1'/></geometry></collision></link></robot>";
  const std::string text = urdf_for_mujoco(urdf, {}, "r.urdf");
  EXPECT_NE(
      text.find("<compiler balanceinertia=\"true\" fusestatic=\"false\" discardvisual=\"true\" "
                "inertiafromgeom=\"false\"/>"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("<option timestep='0.01'/>"), std::string::npos);
  EXPECT_EQ(text.find("<collision>"), std::string::npos);
  MujocoOptions contacts;
  contacts.contacts = true;
  EXPECT_NE(urdf_for_mujoco(urdf, contacts, "r.urdf").find("<collision>"), std::string::npos);
}

TEST(UrdfForMujoco, RejectsWhatIsNotAUrdf) {
  expect_message<std::invalid_argument>([] { urdf_for_mujoco("<mujoco/>", {}, "m.xml"); },
                                        {"m.xml", "root element is <mujoco>", "not a URDF"});
  expect_message<std::invalid_argument>(
      [] { urdf_for_mujoco("<robot><link></robot>", {}, "x.urdf"); },
      {"x.urdf", "malformed XML at line 1", "</robot> does not close <link>"});
}

// ---------------------------------------------------------------- the evaluator
TEST(MujocoModelEvaluator, AgreesWithTheKdlModelOnIiwa14) {
  KdlModel model(robot_path("iiwa14"), "base", "ee");
  MujocoModelEvaluator mj(robot_path("iiwa14"), model.joint_names(), "base");
  const int ee = model.find_frame("ee");
  model.request_frame(ee);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(7), qd(7);
    for (int i = 0; i < 7; ++i) {
      q(i) = 2.0 * u(rng);
      qd(i) = u(rng);
    }
    model.update(q, qd);
    mj.evaluate(q, qd);
    EXPECT_LT(max_abs(model.inertia() - mj.inertia()), 1e-12);
    EXPECT_LT(max_abs(model.coriolis() * qd + model.gravity() - mj.bias()), 1e-11);
    EXPECT_LT(max_abs(model.gravity() - mj.gravity()), 1e-11);
    Eigen::Isometry3d pose;
    Matrix6Xd J;
    mj.body_kinematics("ee", pose, J);
    EXPECT_LT((pose.matrix() - model.frame(ee).pose.matrix()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT(max_abs(J - model.frame(ee).jacobian), 1e-14);
  }
  const LinkInertia li = mj.body_inertia("link3");
  EXPECT_NEAR(li.mass, 3.5, 1e-12);
  EXPECT_LT((li.com - Eigen::Vector3d(0, 0.03, 0.13)).norm(), 1e-12);
  EXPECT_NEAR(mj.moving_mass(), 5.76 + 6.35 + 3.5 * 3 + 1.8 + 1.2, 1e-12);
}

}  // namespace
}  // namespace hitrack

namespace {

// Found by fuzz/fuzz_mujoco: MuJoCo 2.2's URDF parser crashed (SEGV inside
// mj_loadXML) on a joint of an unknown type. urdfdom now sees the text first,
// and the plant refuses it with urdfdom's reason.
TEST(MujocoPlant, AMalformedUrdfIsRefusedBeforeMujocosParserSeesIt) {
  std::string text = hitrack::test::read_file(hitrack::test::robot_path("panda"));
  const std::string bad_type = "name=\"joint5\" type=\"re{olute\"";
  text = hitrack::test::replaced(text, "name=\"joint5\" type=\"revolute\"", bad_type);
  const std::string path = hitrack::test::write_temp("unknown_joint_type_panda.urdf", text);
  try {
    hitrack::MujocoPlant plant(path, {"joint1"}, hitrack::Integrator::Euler, 1e-3);
    ADD_FAILURE() << "loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a valid URDF"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
