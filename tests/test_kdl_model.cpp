// What only the URDF/KDL backend has: the reference data of the project's robot
// files and the lumping of fixed links as KDL segment inertias, and the joint
// count check against a scenario's state. What both URDF backends must do alike
// is in test_urdf_backends.cpp.

#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "hitrack/model/kdl_model.hpp"
#include "robot_test_support.hpp"

namespace hitrack {
namespace {

using test::expect_message;
using test::kRprUrdf;
using test::max_abs;
using test::random_joint_positions;
using test::random_vector;
using test::robot_path;

// ---------------------------------------------------------------- the robot files
TEST(KdlModel, Iiwa14FileHoldsTheReferenceData) {
  KdlModel m(robot_path("iiwa14"), "base", "ee");
  EXPECT_EQ(m.joint_names(), (std::vector<std::string>{"joint1", "joint2", "joint3", "joint4",
                                                       "joint5", "joint6", "joint7"}));
  Eigen::VectorXd effort(7), upper(7);
  effort << 320, 320, 176, 176, 110, 40, 40;
  upper << 2.96706, 2.0944, 2.96706, 2.0944, 2.96706, 2.0944, 3.05433;
  EXPECT_EQ(m.effort_limit(), effort);
  EXPECT_EQ(m.position_upper(), upper);
  EXPECT_EQ(m.position_lower(), -upper);
  EXPECT_EQ(m.chain_links(), (std::vector<std::string>{"base", "link1", "link2", "link3", "link4",
                                                       "link5", "link6", "link7", "ee"}));
  double mass = 0;
  for (const LinkInertia& li : m.link_inertias()) mass += li.mass;
  EXPECT_NEAR(mass, 5.76 + 6.35 + 3.5 * 3 + 1.8 + 1.2, 1e-12);
  // stretched upright: 0.36 + 0.42 + 0.40 + 0.081 + 0.045 above the base
  const int ee = m.find_frame("ee");
  m.request_frame(ee);
  m.update(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
  EXPECT_LT((m.frame(ee).pose.translation() - Eigen::Vector3d(0, 0, 1.306)).norm(), 1e-12);
  EXPECT_LT((m.frame(ee).pose.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(KdlModel, PandaFileHoldsTheReferenceData) {
  KdlModel m(robot_path("panda"), "base", "ee");
  Eigen::VectorXd effort(7), lower(7), upper(7);
  effort << 87, 87, 87, 87, 12, 12, 12;
  lower << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  upper << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  EXPECT_EQ(m.effort_limit(), effort);
  EXPECT_EQ(m.position_lower(), lower);
  EXPECT_EQ(m.position_upper(), upper);
  // the file writes each inertia in principal axes: it is the published tensor
  const double published[7][6] = {{0.70337, 0.70661, 0.0091170, -0.00013900, 0.0067720, 0.019169},
                                  {0.0079620, 0.028110, 0.025995, -0.003925, 0.010254, 0.000704},
                                  {0.037242, 0.036155, 0.01083, -0.004761, -0.011396, -0.012805},
                                  {0.025853, 0.019552, 0.028323, 0.007796, -0.001332, 0.008641},
                                  {0.035549, 0.029474, 0.008627, -0.002117, -0.004037, 0.000229},
                                  {0.001964, 0.004354, 0.005433, 0.000109, -0.001158, 0.000341},
                                  {0.012516, 0.010027, 0.004815, -0.000428, -0.001196, -0.000741}};
  const double masses[7] = {4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522};
  for (int k = 0; k < 7; ++k) {
    const double* I = published[k];
    Eigen::Matrix3d expected;
    expected << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    EXPECT_EQ(m.link_inertias()[k].link, "link" + std::to_string(k + 1));
    EXPECT_EQ(m.link_inertias()[k].mass, masses[k]);
    EXPECT_LT((m.link_inertias()[k].inertia_com - expected).cwiseAbs().maxCoeff(), 1e-15);
  }
  // the well-known zero pose: flange at (0.088, 0, 0.926), pointing down
  const int ee = m.find_frame("ee");
  m.request_frame(ee);
  m.update(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
  EXPECT_LT((m.frame(ee).pose.translation() - Eigen::Vector3d(0.088, 0, 0.926)).norm(), 1e-12);
  EXPECT_LT((m.frame(ee).pose.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
}

TEST(KdlModel, FixedLinksOffTheChainAreFramesAndTheirMassIsLumped) {
  KdlModel m = KdlModel::from_string(kRprUrdf, "base", "ee");
  EXPECT_EQ(m.chain_links(), (std::vector<std::string>{"base", "a", "b", "c", "d", "ee"}));
  ASSERT_TRUE(m.has_frame("sensor"));
  ASSERT_TRUE(m.has_frame("marker"));
  EXPECT_NEAR(m.link_inertias()[1].mass, 1.5 + 0.4, 1e-15);  // b carries the sensor

  // the same robot with the sensor's mass moved into link b by hand
  std::string merged = kRprUrdf;
  const Eigen::Vector3d cb(0.1, 0, 0.05);
  const Eigen::Isometry3d t = Eigen::Translation3d(0.05, 0.05, 0.1) *
                              Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d cs = t * Eigen::Vector3d(0.01, 0, 0);
  const double mb = 1.5, ms = 0.4, mt = mb + ms;
  const Eigen::Vector3d c = (mb * cb + ms * cs) / mt;
  auto shift = [](double m, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  const Eigen::Matrix3d Is =
      t.linear() * Eigen::Vector3d(0.001, 0.002, 0.0015).asDiagonal() * t.linear().transpose();
  const Eigen::Matrix3d I = Eigen::Vector3d(0.01, 0.02, 0.015).asDiagonal().toDenseMatrix() +
                            shift(mb, cb - c) + Is + shift(ms, cs - c);
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto pos = merged.find(from);
    ASSERT_NE(pos, std::string::npos);
    merged.replace(pos, from.size(), to);
  };
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "<inertial><origin xyz=\"%.17g %.17g %.17g\" rpy=\"0 0 0\"/><mass value=\"%.17g\"/>"
                "<inertia ixx=\"%.17g\" iyy=\"%.17g\" izz=\"%.17g\" ixy=\"%.17g\" ixz=\"%.17g\" "
                "iyz=\"%.17g\"/></inertial>",
                c.x(), c.y(), c.z(), mt, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  replace(R"(<inertial><origin xyz="0.1 0 0.05" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial>)",
          buf);
  replace(R"(<inertial><origin xyz="0.01 0 0" rpy="0 0 0"/><mass value="0.4"/>
      <inertia ixx="0.001" iyy="0.002" izz="0.0015" ixy="0" ixz="0" iyz="0"/></inertial>)",
          "");
  KdlModel single = KdlModel::from_string(merged, "base", "ee");

  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, m), qd = random_vector(rng, 3, -2.0, 2.0);
    m.update(q, qd);
    single.update(q, qd);
    EXPECT_LT(max_abs(m.inertia() - single.inertia()), 1e-12);
    EXPECT_LT(max_abs(m.coriolis() - single.coriolis()), 1e-12);
    EXPECT_LT(max_abs(m.gravity() - single.gravity()), 1e-12);
  }
  // the sensor frame sits where its fixed joint puts it
  const int s = m.find_frame("sensor"), b = m.find_frame("b");
  m.request_frame(s);
  m.request_frame(b);
  m.update(Eigen::Vector3d(0.3, 0.1, -0.4), Eigen::Vector3d::Zero());
  EXPECT_LT(((m.frame(b).pose * t).matrix() - m.frame(s).pose.matrix()).norm(), 1e-12);
}

// ---------------------------------------------------------------- the scenario's state
TEST(KdlModel, AJointCountThatDiffersFromTheScenarioState) {
  KdlModel m(robot_path("iiwa14"), "base", "ee");
  EXPECT_NO_THROW(m.check_state_size(7, "the initial state q0"));
  expect_message<std::invalid_argument>(
      [&] { m.check_state_size(2, "the scenario's initial state q0"); },
      {"iiwa14.urdf", "from 'base' to 'ee' has 7 joints", "joint1, joint2", "joint7",
       "the scenario's initial state q0 has 2 entries"});
}

}  // namespace
}  // namespace hitrack
