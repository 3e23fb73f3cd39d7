// The native spatial-algebra backend against two independent readings of the
// same URDF (KdlModel and MuJoCo), against the closed-form PlanarArm, and
// against its own identities: Ṁ = C + Cᵀ, C's Christoffel symmetry, J and J̇
// against finite differences. Also: allocation-free updates, and the message of
// every bad-input case.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "hitrack/tools/model_check.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/sim/mujoco_model.hpp"
#include "robot_test_support.hpp"

#include "allocation_counter.hpp"

namespace hitrack {
namespace {

using test::expect_message;
using test::max_abs;
using test::random_joint_positions;
using test::random_vector;
using test::robot_path;
using test::vee;
using test::write_temp;

// ‖a − b‖_F / max(‖a‖_F, ‖b‖_F, floor): relative, except for quantities that
// vanish on both sides (g of a horizontal arm, J̇ of the base).
double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor = 1e-6) {
  return (a - b).norm() / std::max({a.norm(), b.norm(), floor});
}

// A test chain with what the project's robots lack: a fixed link between the
// base and the first joint, a prismatic joint, general rpy on joint and
// inertial origins, non-axis-aligned joint axes, a massive fixed link in the
// middle of the chain, a massive off-chain sensor, and a link beyond the tip.
const char* kMixedUrdf = R"(<?xml version="1.0"?>
<robot name="mixed">
  <link name="base"/>
  <joint name="pedestal_mount" type="fixed">
    <parent link="base"/><child link="pedestal"/><origin xyz="0.02 0.01 0.15" rpy="0 0 0.4"/>
  </joint>
  <link name="pedestal">
    <inertial><origin xyz="0 0 0.05"/><mass value="4.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="pedestal"/><child link="upper"/>
    <origin xyz="0.05 -0.03 0.2" rpy="0.2 -0.3 0.6"/><axis xyz="0.3 0.4 0.866"/>
    <limit lower="-2.5" upper="2.5" effort="80" velocity="2"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.04 0.12 0.18" rpy="0.3 0.2 -0.4"/><mass value="2.2"/>
      <inertia ixx="0.031" iyy="0.048" izz="0.037" ixy="0.003" ixz="-0.002" iyz="0.004"/></inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="upper"/><child link="carriage"/>
    <origin xyz="0.01 0.22 0.3" rpy="-0.4 0.25 0.15"/><axis xyz="0.8 0 0.6"/>
    <limit lower="-0.25" upper="0.35" effort="300" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial><origin xyz="0.08 0.01 0.04" rpy="0.1 0 0"/><mass value="1.3"/>
      <inertia ixx="0.012" iyy="0.021" izz="0.016" ixy="0.001" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="carriage"/><child link="camera"/><origin xyz="0.04 0.06 0.09" rpy="0.9 0.1 0.4"/>
  </joint>
  <link name="camera">
    <inertial><origin xyz="0.015 0 0.01" rpy="0 0.3 0"/><mass value="0.35"/>
      <inertia ixx="0.0012" iyy="0.0018" izz="0.0016" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="spacer_mount" type="fixed">
    <parent link="carriage"/><child link="spacer"/><origin xyz="0.18 0 0.02" rpy="0 0.35 0"/>
  </joint>
  <link name="spacer">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="spacer"/><child link="hand"/>
    <origin xyz="0.06 0.01 0.12" rpy="0.15 0.1 -0.2"/><axis xyz="0 1 0"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0.01 0.04 0.09" rpy="0.25 0 0.1"/><mass value="0.9"/>
      <inertia ixx="0.0045" iyy="0.0052" izz="0.0031" ixy="0.0002" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="flange" type="fixed">
    <parent link="hand"/><child link="ee"/><origin xyz="0 0.02 0.16" rpy="0 0 0.3"/>
  </joint>
  <link name="ee"/>
  <joint name="tcp_offset" type="fixed">
    <parent link="ee"/><child link="tcp"/><origin xyz="0.01 0 0.03"/>
  </joint>
  <link name="tcp"/>
</robot>
)";

struct RobotCase {
  std::string name;
  int dof;
};
void PrintTo(const RobotCase& c, std::ostream* os) { *os << c.name; }

class EachRobot : public ::testing::TestWithParam<RobotCase> {
 protected:
  std::string path() const {
    if (GetParam().name == "mixed") return write_temp("native_mixed.urdf", kMixedUrdf);
    return robot_path(GetParam().name);
  }
  void SetUp() override {
    native = std::make_unique<NativeModel>(path(), "base", "ee", gravity);
    kdl = std::make_unique<KdlModel>(path(), "base", "ee", gravity);
    for (int f = 0; f < native->frame_count(); ++f) {
      native->request_frame(f);
      kdl->request_frame(f);
    }
  }
  // tilted, so that gravity also acts on the horizontal planar arm
  const Eigen::Vector3d gravity{0.4, -1.1, -9.81};
  std::unique_ptr<NativeModel> native;
  std::unique_ptr<KdlModel> kdl;
};

INSTANTIATE_TEST_SUITE_P(Robots, EachRobot,
                         ::testing::Values(RobotCase{"iiwa14", 7}, RobotCase{"panda", 7},
                                           RobotCase{"planar2r", 2}, RobotCase{"mixed", 3}),
                         [](const auto& info) { return info.param.name; });

TEST_P(EachRobot, HasTheJointsAndFramesOfTheKdlModel) {
  EXPECT_EQ(native->backend(), "native");
  ASSERT_EQ(native->dof(), GetParam().dof);
  EXPECT_EQ(native->joint_names(), kdl->joint_names());
  EXPECT_EQ(native->position_lower(), kdl->position_lower());
  EXPECT_EQ(native->position_upper(), kdl->position_upper());
  EXPECT_EQ(native->effort_limit(), kdl->effort_limit());
  EXPECT_EQ(native->chain_links(), kdl->chain_links());
  ASSERT_EQ(native->frame_count(), kdl->frame_count());
  for (int f = 0; f < native->frame_count(); ++f)
    EXPECT_EQ(native->frame_name(f), kdl->frame_name(f));
}

// M, C, C q̇, g and every frame's pose, J and J̇ equal KDL's to 1e-10 (relative).
TEST_P(EachRobot, EqualsTheKdlModel) {
  std::mt19937 rng(17);
  const int n = native->dof();
  double worst_dynamics = 0.0, worst_frames = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *native),
                          qd = random_vector(rng, n, -2.0, 2.0);
    native->update(q, qd);
    kdl->update(q, qd);
    SCOPED_TRACE("trial " + std::to_string(trial));
    const double errors[] = {relative_error(native->inertia(), kdl->inertia()),
                             relative_error(native->coriolis(), kdl->coriolis()),
                             relative_error(native->coriolis() * qd, kdl->coriolis() * qd),
                             relative_error(native->gravity(), kdl->gravity())};
    for (double e : errors) EXPECT_LT(e, 1e-10);
    for (double e : errors) worst_dynamics = std::max(worst_dynamics, e);
    for (int f = 0; f < native->frame_count(); ++f) {
      SCOPED_TRACE(native->frame_name(f));
      const FrameKinematics& a = native->frame(f);
      const FrameKinematics& b = kdl->frame(f);
      const double frame_errors[] = {relative_error(a.pose.matrix(), b.pose.matrix()),
                                     relative_error(a.jacobian, b.jacobian),
                                     relative_error(a.jacobian_dot, b.jacobian_dot)};
      for (double e : frame_errors) EXPECT_LT(e, 1e-10);
      for (double e : frame_errors) worst_frames = std::max(worst_frames, e);
    }
  }
  std::printf("[ native vs KDL ] %s: largest relative error M/C/Cq̇/g %.2e, poses/J/J̇ %.2e\n",
              GetParam().name.c_str(), worst_dynamics, worst_frames);
}

// M, C q̇ + g, g, and the pose and Jacobian of every frame MuJoCo has as a body,
// against MuJoCo's own reading of the URDF, to 1e-9 (relative).
TEST_P(EachRobot, EqualsMujoco) {
  MujocoModelEvaluator mujoco(path(), native->joint_names(), "base", gravity);
  std::mt19937 rng(23);
  const int n = native->dof();
  double worst_dynamics = 0.0, worst_frames = 0.0;
  int bodies_compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *native),
                          qd = random_vector(rng, n, -2.0, 2.0);
    native->update(q, qd);
    mujoco.evaluate(q, qd);
    SCOPED_TRACE("trial " + std::to_string(trial));
    const double errors[] = {
        relative_error(native->inertia(), mujoco.inertia()),
        relative_error(native->coriolis() * qd + native->gravity(), mujoco.bias()),
        relative_error(native->gravity(), mujoco.gravity())};
    for (double e : errors) EXPECT_LT(e, 1e-9);
    for (double e : errors) worst_dynamics = std::max(worst_dynamics, e);
    for (int f = 0; f < native->frame_count(); ++f) {
      if (!mujoco.has_body(native->frame_name(f))) continue;
      SCOPED_TRACE(native->frame_name(f));
      ++bodies_compared;
      Eigen::Isometry3d pose;
      Matrix6Xd jacobian(6, n);
      mujoco.body_kinematics(native->frame_name(f), pose, jacobian);
      const double frame_errors[] = {relative_error(native->frame(f).pose.matrix(), pose.matrix()),
                                     relative_error(native->frame(f).jacobian, jacobian)};
      for (double e : frame_errors) EXPECT_LT(e, 1e-9);
      for (double e : frame_errors) worst_frames = std::max(worst_frames, e);
    }
  }
  EXPECT_GT(bodies_compared, 0);
  std::printf("[ native vs MuJoCo ] %s: largest relative error M/bias/g %.2e, poses/J %.2e\n",
              GetParam().name.c_str(), worst_dynamics, worst_frames);
}

// Ṁ = C + Cᵀ with Ṁ by central differences along q̇; C(q, v) w = C(q, w) v.
TEST_P(EachRobot, PassivityAndChristoffelSymmetry) {
  std::mt19937 rng(7);
  const int n = native->dof();
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *native),
                          qd = random_vector(rng, n, -2.0, 2.0);
    native->update(q + h * qd, qd);
    const Eigen::MatrixXd m_plus = native->inertia();
    native->update(q - h * qd, qd);
    const Eigen::MatrixXd m_minus = native->inertia();
    native->update(q, qd);
    const Eigen::MatrixXd m_dot = (m_plus - m_minus) / (2 * h);
    const Eigen::MatrixXd C = native->coriolis();
    EXPECT_LT(max_abs(m_dot - C - C.transpose()), 1e-8 * std::max(1.0, max_abs(native->inertia())))
        << "trial " << trial;
    EXPECT_EQ(max_abs(native->inertia() - native->inertia().transpose()), 0.0);
    EXPECT_GT(
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(native->inertia()).eigenvalues().minCoeff(),
        0.0);
    const Eigen::VectorXd w = random_vector(rng, n, -2.0, 2.0);
    native->update(q, w);
    const Eigen::VectorXd cw_v = native->coriolis() * qd;
    native->update(q, qd);
    const Eigen::VectorXd cv_w = native->coriolis() * w;
    EXPECT_LT(max_abs(cw_v - cv_w), 1e-11 * std::max(1.0, max_abs(cv_w)));
  }
}

// g = ∂V/∂q, V = −Σ_k m_k gᵀ c_k, with the bodies' centres of mass placed by the
// model's own frames (the child link of each joint is its body's frame).
TEST_P(EachRobot, GravityIsTheGradientOfThePotential) {
  const std::vector<NativeModel::Body>& bodies = native->bodies();
  const int n = native->dof();
  std::vector<int> frame_of_body;
  for (const NativeModel::Body& b : bodies) frame_of_body.push_back(native->find_frame(b.link));
  std::mt19937 rng(3);
  auto potential = [&](const Eigen::VectorXd& q) {
    native->update(q, Eigen::VectorXd::Zero(n));
    double v = 0;
    for (int k = 0; k < n; ++k)
      v -= bodies[k].mass * gravity.dot(native->frame(frame_of_body[k]).pose * bodies[k].com);
    return v;
  };
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *native);
    Eigen::VectorXd gradient(n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
      e(i) = 1e-6;
      gradient(i) = (potential(q + e) - potential(q - e)) / 2e-6;
    }
    native->update(q, Eigen::VectorXd::Zero(n));
    EXPECT_LT(max_abs(native->gravity() - gradient), 1e-7 * std::max(1.0, max_abs(gradient)));
  }
}

// Pose → J and J → J̇ by central differences along q̇, for every frame.
TEST_P(EachRobot, JacobiansAndTheirDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(11);
  const int n = native->dof();
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *native),
                          qd = random_vector(rng, n, -2.0, 2.0);
    std::vector<FrameKinematics> plus, minus, now;
    native->update(q + h * qd, qd);
    for (int f = 0; f < native->frame_count(); ++f) plus.push_back(native->frame(f));
    native->update(q - h * qd, qd);
    for (int f = 0; f < native->frame_count(); ++f) minus.push_back(native->frame(f));
    native->update(q, qd);
    for (int f = 0; f < native->frame_count(); ++f) now.push_back(native->frame(f));
    for (int f = 0; f < native->frame_count(); ++f) {
      SCOPED_TRACE(native->frame_name(f));
      const Eigen::Vector3d v_fd =
          (plus[f].pose.translation() - minus[f].pose.translation()) / (2 * h);
      const Eigen::Vector3d w_fd = vee((plus[f].pose.linear() - minus[f].pose.linear()) / (2 * h) *
                                       now[f].pose.linear().transpose());
      const Eigen::VectorXd twist = now[f].jacobian * qd;
      EXPECT_LT((twist.head<3>() - v_fd).norm(), 1e-8);
      EXPECT_LT((twist.tail<3>() - w_fd).norm(), 1e-8);
      EXPECT_LT(max_abs(now[f].jacobian_dot - (plus[f].jacobian - minus[f].jacobian) / (2 * h)),
                1e-8);
    }
  }
}

TEST_P(EachRobot, UpdateAllocatesNothing) {
  std::mt19937 rng(5);
  const Eigen::VectorXd q = random_joint_positions(rng, *native),
                        qd = random_vector(rng, native->dof(), -2.0, 2.0);
  native->update(q, qd);
  g_allocations = 0;
  g_counting = true;
  { std::vector<double> probe(64); }  // the counter does see allocations
  g_counting = false;
  ASSERT_GT(g_allocations, 0);
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 10; ++i) native->update(q, qd);
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
}

TEST_P(EachRobot, CloneComputesTheSameAndIsIndependent) {
  auto copy = native->clone();
  std::mt19937 rng(9);
  const Eigen::VectorXd q = random_joint_positions(rng, *native),
                        qd = random_vector(rng, native->dof(), -2.0, 2.0);
  native->update(q, qd);
  copy->update(q, qd);
  EXPECT_EQ(max_abs(native->inertia() - copy->inertia()), 0.0);
  EXPECT_EQ(max_abs(native->coriolis() - copy->coriolis()), 0.0);
  EXPECT_EQ(max_abs(native->gravity() - copy->gravity()), 0.0);
  const int ee = native->find_frame("ee");
  EXPECT_EQ(max_abs(native->frame(ee).jacobian_dot - copy->frame(ee).jacobian_dot), 0.0);
  native.reset();
  copy->update(qd, q);
  EXPECT_TRUE(copy->inertia().allFinite());
}

// ---------------------------------------------------------------- = PlanarArm
TEST(NativeModel, Planar2rEqualsTheClosedFormPlanarArm) {
  PlanarArmParameters p;
  p.links = {PlanarLink{0.5, 3.0, 0.25, 0.0, 0.0625},
             PlanarLink{0.5, 2.0, 0.25, 0.0, 0.041666666666666664}};
  PlanarArm closed(p);
  NativeModel urdf(robot_path("planar2r"), "base", "ee");
  ASSERT_EQ(urdf.joint_names(), (std::vector<std::string>{"joint1", "joint2"}));
  const std::vector<std::string> frames{"base", "link1", "link2", "ee"};
  for (const std::string& f : frames) {
    closed.request_frame(closed.find_frame(f));
    urdf.request_frame(urdf.find_frame(f));
  }
  std::mt19937 rng(4);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, 2, -M_PI, M_PI),
                          qd = random_vector(rng, 2, -3.0, 3.0);
    closed.update(q, qd);
    urdf.update(q, qd);
    EXPECT_LT(max_abs(closed.inertia() - urdf.inertia()), 1e-12);
    EXPECT_LT(max_abs(closed.coriolis() - urdf.coriolis()), 1e-12);
    EXPECT_LT(max_abs(closed.gravity() - urdf.gravity()), 1e-12);
    for (const std::string& f : frames) {
      SCOPED_TRACE(f);
      const FrameKinematics& a = closed.frame(closed.find_frame(f));
      const FrameKinematics& b = urdf.frame(urdf.find_frame(f));
      EXPECT_LT(max_abs(a.pose.matrix() - b.pose.matrix()), 1e-12);
      EXPECT_LT(max_abs(a.jacobian - b.jacobian), 1e-12);
      EXPECT_LT(max_abs(a.jacobian_dot - b.jacobian_dot), 1e-12);
    }
  }
}

// `hitrack model-check` carries the native backend as a third column.
TEST(NativeModel, ModelCheckComparesItWithMujoco) {
  ModelCheckOptions o;
  o.urdf_path = robot_path("panda");
  o.samples = 20;
  const ModelCheckReport r = check_model(o);
  EXPECT_TRUE(r.passed());
  for (const QuantityCheck& q : r.quantities) {
    EXPECT_LE(q.native_max_rel_error, 1e-9) << q.name;
    EXPECT_TRUE(q.native_passed) << q.name;
  }
  EXPECT_NE(format_text(r).find("native rel. err"), std::string::npos);
  EXPECT_NE(format_json(r).find("\"native_max_rel_error\""), std::string::npos);
}

// The lumping of fixed links: the mixed chain's link frames sit where the fixed
// joints put them, and only requested frames are computed.
TEST(NativeModel, FixedLinksAreFramesOnTheirBody) {
  NativeModel m = NativeModel::from_string(kMixedUrdf, "base", "ee");
  EXPECT_EQ(m.chain_links(), (std::vector<std::string>{"base", "pedestal", "upper", "carriage",
                                                       "spacer", "hand", "ee"}));
  ASSERT_EQ(m.bodies().size(), 3u);
  EXPECT_NEAR(m.bodies()[1].mass, 1.3 + 0.35 + 0.5, 1e-15);  // carriage + camera + spacer
  const int camera = m.find_frame("camera"), carriage = m.find_frame("carriage");
  const int tcp = m.find_frame("tcp");
  m.request_frame(camera);
  m.request_frame(carriage);
  m.update(Eigen::Vector3d(0.3, 0.1, -0.4), Eigen::Vector3d(0.2, -0.1, 0.5));
  const Eigen::Isometry3d mount = Eigen::Translation3d(0.04, 0.06, 0.09) *
                                  Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX());
  EXPECT_LT(max_abs((m.frame(carriage).pose * mount).matrix() - m.frame(camera).pose.matrix()),
            1e-12);
  EXPECT_FALSE(m.frame_requested(tcp));
  // the pedestal is fixed to the base: constant pose, no Jacobian
  const int pedestal = m.find_frame("pedestal");
  m.request_frame(pedestal);
  m.update(Eigen::Vector3d(0.3, 0.1, -0.4), Eigen::Vector3d(0.2, -0.1, 0.5));
  EXPECT_EQ(max_abs(m.frame(pedestal).jacobian), 0.0);
  EXPECT_NEAR(m.frame(pedestal).pose.translation().z(), 0.15, 1e-15);
}

TEST(NativeModel, ChainBetweenInnerLinks) {
  NativeModel m = NativeModel::from_string(kMixedUrdf, "base", "hand");
  EXPECT_EQ(m.dof(), 3);
  EXPECT_TRUE(m.has_frame("ee"));  // fixed beyond the tip: frames on the last body
  EXPECT_TRUE(m.has_frame("tcp"));
  // a tip before the wrist leaves a moving joint off the chain
  expect_message<std::invalid_argument>(
      [] {
        NativeModel::from_string(kMixedUrdf, "base", "spacer", {0, 0, -9.81}, "m.urdf");
      },
      {"m.urdf", "continuous joint 'wrist' moves link 'hand'",
       "hangs off the chain at link 'spacer'"});
}

// ---------------------------------------------------------------- bad input
TEST(NativeModel, MissingFileNamesTheFile) {
  expect_message<std::runtime_error>(
      [] { NativeModel("/nonexistent/robot.urdf", "base", "ee"); },
      {"/nonexistent/robot.urdf", "cannot open the URDF file", "No such file"});
}

TEST(NativeModel, MalformedXmlSaysSo) {
  const std::string path =
      write_temp("native_malformed.urdf", "<robot name='x'><link name='a'></robot>");
  expect_message<std::invalid_argument>([&] { NativeModel(path, "base", "ee"); },
                                        {path, "not a valid URDF"});
  expect_message<std::invalid_argument>(
      [] {
        NativeModel::from_string("no xml <", "base", "ee", {0, 0, -9.81}, "bad.urdf");
      },
      {"bad.urdf", "not a valid URDF"});
}

TEST(NativeModel, UnknownBaseOrTipListsTheLinks) {
  expect_message<std::invalid_argument>(
      [] { NativeModel(robot_path("planar2r"), "base", "tool0"); },
      {"planar2r.urdf", "no link named 'tool0' (the tip link)", "base, ee, link1, link2"});
  expect_message<std::invalid_argument>([] { NativeModel(robot_path("planar2r"), "world", "ee"); },
                                        {"planar2r.urdf", "no link named 'world' (the base link)"});
  expect_message<std::invalid_argument>(
      [] { NativeModel(robot_path("planar2r"), "link2", "link1"); },
      {"tip link 'link1' is not below the base link 'link2'", "swap the base and the tip"});
  expect_message<std::invalid_argument>([] { NativeModel(robot_path("planar2r"), "ee", "ee"); },
                                        {"same link 'ee'"});
  expect_message<std::invalid_argument>([] { NativeModel(robot_path("planar2r"), "link1", "ee"); },
                                        {"continuous joint 'joint1' moves link 'link1'",
                                         "between the URDF's root 'base' and the base 'link1'"});
  const std::string rigid = R"(<robot name="rigid"><link name="base"/><link name="ee"/>
    <joint name="weld" type="fixed"><parent link="base"/><child link="ee"/></joint></robot>)";
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(rigid, "base", "ee", {0, 0, -9.81}, "rigid.urdf");
      },
      {"rigid.urdf", "from 'base' to 'ee' has no moving joint"});
}

TEST(NativeModel, ATreeWhereAChainIsNeeded) {
  std::string tree = kMixedUrdf;
  const std::string fixed = "<joint name=\"camera_mount\" type=\"fixed\">";
  tree.replace(tree.find(fixed), fixed.size(),
               "<joint name=\"camera_mount\" type=\"continuous\"><axis xyz=\"0 0 1\"/>");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(tree, "base", "ee", {0, 0, -9.81}, "tree.urdf");
      },
      {"tree.urdf", "serial chain", "tree with a moving branch", "continuous joint 'camera_mount'",
       "link 'camera'",
       "hangs off the chain at link "
       "'carriage'"});
}

TEST(NativeModel, AMovingLinkWithoutInertia) {
  std::string bad = kMixedUrdf;
  const std::string hand =
      R"(<inertial><origin xyz="0.01 0.04 0.09" rpy="0.25 0 0.1"/><mass value="0.9"/>
      <inertia ixx="0.0045" iyy="0.0052" izz="0.0031" ixy="0.0002" ixz="0" iyz="0"/></inertial>)";
  ASSERT_NE(bad.find(hand), std::string::npos);
  bad.replace(bad.find(hand), hand.size(), "");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(bad, "base", "ee", {0, 0, -9.81}, "massless.urdf");
      },
      {"massless.urdf", "link 'hand' is moved by joint 'wrist'", "no <inertial>"});
  // a massless moving link is fine when a fixed link carries the body's mass
  std::string carried = kMixedUrdf;
  const std::string carriage =
      R"(<inertial><origin xyz="0.08 0.01 0.04" rpy="0.1 0 0"/><mass value="1.3"/>
      <inertia ixx="0.012" iyy="0.021" izz="0.016" ixy="0.001" ixz="0" iyz="0"/></inertial>)";
  ASSERT_NE(carried.find(carriage), std::string::npos);
  carried.replace(carried.find(carriage), carriage.size(), "");
  EXPECT_NO_THROW(NativeModel::from_string(carried, "base", "ee"));
}

TEST(NativeModel, UnsupportedJointsAndBadInertias) {
  std::string floating = kMixedUrdf;
  floating.replace(floating.find("type=\"continuous\""), std::string("type=\"continuous\"").size(),
                   "type=\"floating\"");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(floating, "base", "ee", {0, 0, -9.81}, "floating.urdf");
      },
      {"floating.urdf", "joint 'wrist' is floating", "revolute, continuous, prismatic and fixed"});
  std::string negative = kMixedUrdf;
  negative.replace(negative.find("<mass value=\"0.9\"/>"),
                   std::string("<mass value=\"0.9\"/>").size(), "<mass value=\"-0.9\"/>");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(negative, "base", "ee", {0, 0, -9.81}, "neg.urdf");
      },
      {"neg.urdf", "link 'hand' has a negative mass"});
  std::string indefinite = kMixedUrdf;
  indefinite.replace(indefinite.find("ixx=\"0.0045\""), std::string("ixx=\"0.0045\"").size(),
                     "ixx=\"-0.0045\"");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(indefinite, "base", "ee", {0, 0, -9.81}, "indef.urdf");
      },
      {"indef.urdf", "inertia of link 'hand' is not positive semi-definite"});
  expect_message<std::invalid_argument>(
      [] {
        NativeModel(robot_path("planar2r"), "base", "ee",
                    Eigen::Vector3d(0, 0, std::numeric_limits<double>::quiet_NaN()));
      },
      {"planar2r.urdf", "gravity vector must be finite"});
  std::string mimic = kMixedUrdf;
  const std::string wrist_axis = "<axis xyz=\"0 1 0\"/>";
  mimic.replace(mimic.find(wrist_axis), wrist_axis.size(),
                wrist_axis + "<mimic joint=\"shoulder\" multiplier=\"2\"/>");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(mimic, "base", "ee", {0, 0, -9.81}, "mimic.urdf");
      },
      {"mimic.urdf", "joint 'wrist' mimics joint 'shoulder'"});
  std::string limits = kMixedUrdf;
  const std::string range = "lower=\"-0.25\" upper=\"0.35\"";
  limits.replace(limits.find(range), range.size(), "lower=\"0.35\" upper=\"-0.25\"");
  expect_message<std::invalid_argument>(
      [&] {
        NativeModel::from_string(limits, "base", "ee", {0, 0, -9.81}, "limits.urdf");
      },
      {"limits.urdf", "joint 'slide' has lower limit 0.35", "above its upper limit -0.25"});
}

}  // namespace
}  // namespace hitrack
