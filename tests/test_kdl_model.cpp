// The URDF/KDL model backend: the project's robot files, the passivity identity
// Ṁ = C + Cᵀ, frame kinematics against finite differences, the planar URDF
// against the closed-form PlanarArm, allocation-free updates and every bad-input
// message.

#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/planar_arm.hpp"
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

// A three-joint test robot with what the project's files lack: a prismatic
// joint, joint origins with general rpy, an inertial frame rotated against its
// link, a fixed off-chain sensor link with mass, a fixed link in the middle of
// the chain and a link beyond the tip.
const char* kRprUrdf = R"(<?xml version="1.0"?>
<robot name="rpr">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/>
    <origin xyz="0.1 -0.05 0.3" rpy="0.3 -0.2 0.7"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/>
  </joint>
  <link name="a">
    <inertial><origin xyz="0.05 0.1 0.2" rpy="0.4 0.1 -0.3"/><mass value="2.5"/>
      <inertia ixx="0.03" iyy="0.05" izz="0.04" ixy="0.002" ixz="-0.001" iyz="0.003"/></inertial>
  </link>
  <joint name="j2" type="prismatic">
    <parent link="a"/><child link="b"/>
    <origin xyz="0 0.2 0.25" rpy="-0.5 0.2 0.1"/><axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.4" effort="200" velocity="1"/>
  </joint>
  <link name="b">
    <inertial><origin xyz="0.1 0 0.05" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="b"/><child link="sensor"/><origin xyz="0.05 0.05 0.1" rpy="1.0 0 0.5"/>
  </joint>
  <link name="sensor">
    <inertial><origin xyz="0.01 0 0" rpy="0 0 0"/><mass value="0.4"/>
      <inertia ixx="0.001" iyy="0.002" izz="0.0015" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="b_to_c" type="fixed">
    <parent link="b"/><child link="c"/><origin xyz="0.2 0 0" rpy="0 0.3 0"/>
  </joint>
  <link name="c"/>
  <joint name="j3" type="continuous">
    <parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.1" rpy="0.2 0.1 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="d">
    <inertial><origin xyz="0 0.05 0.1" rpy="0.2 0 0"/><mass value="0.8"/>
      <inertia ixx="0.004" iyy="0.005" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="tool" type="fixed">
    <parent link="d"/><child link="ee"/><origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
  <joint name="beyond" type="fixed">
    <parent link="ee"/><child link="marker"/><origin xyz="0.02 0 0" rpy="0 0 0"/>
  </joint>
  <link name="marker"/>
</robot>
)";

struct RobotCase {
  std::string name;
  int dof;
};

class EachRobot : public ::testing::TestWithParam<RobotCase> {
 protected:
  std::string path() const {
    if (GetParam().name == "rpr") return write_temp("rpr.urdf", kRprUrdf);
    return robot_path(GetParam().name);
  }
  std::unique_ptr<KdlModel> load(const Eigen::Vector3d& g = Eigen::Vector3d(0, 0, -9.81)) const {
    return std::make_unique<KdlModel>(path(), "base", "ee", g);
  }
};

INSTANTIATE_TEST_SUITE_P(Robots, EachRobot,
                         ::testing::Values(RobotCase{"iiwa14", 7}, RobotCase{"panda", 7},
                                           RobotCase{"planar2r", 2}, RobotCase{"rpr", 3}),
                         [](const auto& info) { return info.param.name; });

TEST_P(EachRobot, LoadsAChainWithFramesAndLimits) {
  auto m = load();
  EXPECT_EQ(m->dof(), GetParam().dof);
  EXPECT_EQ(m->backend(), "kdl");
  EXPECT_TRUE(m->has_frame("base"));
  EXPECT_TRUE(m->has_frame("ee"));
  for (int i = 0; i < m->dof(); ++i) EXPECT_LE(m->position_lower()(i), m->position_upper()(i));
}

// Ṁ = C + Cᵀ with Ṁ from central differences along q̇, and C q̇ symmetric in
// its two velocity arguments (the Christoffel form: C(q, v) w = C(q, w) v).
TEST_P(EachRobot, PassivityAndChristoffelSymmetry) {
  auto m = load();
  std::mt19937 rng(7);
  const int n = m->dof();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *m),
                          qd = random_vector(rng, n, -2.0, 2.0);
    const double h = 1e-6;
    m->update(q + h * qd, qd);
    const Eigen::MatrixXd Mp = m->inertia();
    m->update(q - h * qd, qd);
    const Eigen::MatrixXd Mm = m->inertia();
    m->update(q, qd);
    const Eigen::MatrixXd Mdot = (Mp - Mm) / (2 * h);
    const Eigen::MatrixXd C = m->coriolis();
    EXPECT_LT(max_abs(Mdot - C - C.transpose()), 1e-8 * std::max(1.0, max_abs(m->inertia())))
        << "trial " << trial;
    EXPECT_LT(max_abs(m->inertia() - m->inertia().transpose()), 1e-14);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m->inertia()).eigenvalues().minCoeff(),
              0.0);

    const Eigen::VectorXd w = random_vector(rng, n, -2.0, 2.0);
    m->update(q, w);
    const Eigen::VectorXd Cw_v = m->coriolis() * qd;
    m->update(q, qd);
    const Eigen::VectorXd Cv_w = m->coriolis() * w;
    EXPECT_LT(max_abs(Cw_v - Cv_w), 1e-11 * std::max(1.0, max_abs(Cv_w)));
  }
}

// g = ∂V/∂q with V = −Σ m_i gravityᵀ c_i, the centres of mass placed by the
// model's own link frames.
TEST_P(EachRobot, GravityIsTheGradientOfThePotential) {
  const Eigen::Vector3d g(0.3, -1.2, -9.81);  // tilted, so that it acts on planar2r too
  const auto owner = load(g);
  KdlModel& tilted = *owner;
  std::vector<int> tframes;
  for (const LinkInertia& li : tilted.link_inertias()) {
    tframes.push_back(tilted.find_frame(li.link));
    tilted.request_frame(tframes.back());
  }
  auto potential = [&](const Eigen::VectorXd& q) {
    tilted.update(q, Eigen::VectorXd::Zero(q.size()));
    double v = 0;
    for (std::size_t i = 0; i < tframes.size(); ++i) {
      const LinkInertia& li = tilted.link_inertias()[i];
      v -= li.mass * g.dot(tilted.frame(tframes[i]).pose * li.com);
    }
    return v;
  };
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, tilted);
    Eigen::VectorXd grad(q.size());
    for (int i = 0; i < q.size(); ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(q.size());
      e(i) = 1e-6;
      grad(i) = (potential(q + e) - potential(q - e)) / 2e-6;
    }
    tilted.update(q, Eigen::VectorXd::Zero(q.size()));
    EXPECT_LT(max_abs(tilted.gravity() - grad), 1e-7 * std::max(1.0, max_abs(grad)));
  }
}

// Pose → Jacobian (finite differences of position and orientation along q̇)
// and Jacobian → J̇, for every frame of the model.
TEST_P(EachRobot, FrameJacobiansAndDerivativesMatchFiniteDifferences) {
  auto m = load();
  for (int f = 0; f < m->frame_count(); ++f) m->request_frame(f);
  std::mt19937 rng(11);
  const int n = m->dof();
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *m),
                          qd = random_vector(rng, n, -2.0, 2.0);
    std::vector<FrameKinematics> plus, minus, now;
    m->update(q + h * qd, qd);
    for (int f = 0; f < m->frame_count(); ++f) plus.push_back(m->frame(f));
    m->update(q - h * qd, qd);
    for (int f = 0; f < m->frame_count(); ++f) minus.push_back(m->frame(f));
    m->update(q, qd);
    for (int f = 0; f < m->frame_count(); ++f) now.push_back(m->frame(f));
    for (int f = 0; f < m->frame_count(); ++f) {
      SCOPED_TRACE(m->frame_name(f));
      const Eigen::Vector3d v_fd =
          (plus[f].pose.translation() - minus[f].pose.translation()) / (2 * h);
      const Eigen::Vector3d w_fd = vee((plus[f].pose.linear() - minus[f].pose.linear()) / (2 * h) *
                                       now[f].pose.linear().transpose());
      const Eigen::VectorXd twist = now[f].jacobian * qd;
      EXPECT_LT((twist.head<3>() - v_fd).norm(), 1e-8);
      EXPECT_LT((twist.tail<3>() - w_fd).norm(), 1e-8);
      const Matrix6Xd Jdot_fd = (plus[f].jacobian - minus[f].jacobian) / (2 * h);
      EXPECT_LT(max_abs(now[f].jacobian_dot - Jdot_fd), 1e-8);
    }
  }
}

TEST_P(EachRobot, UpdateAllocatesNothing) {
  auto m = load();
  m->request_frame(m->find_frame("ee"));
  std::mt19937 rng(5);
  const Eigen::VectorXd q = random_joint_positions(rng, *m),
                        qd = random_vector(rng, m->dof(), -2.0, 2.0);
  m->update(q, qd);  // warm-up
  g_allocations = 0;
  g_counting = true;
  {
    std::vector<double> probe(100);
    (void)probe;
  }  // the counter sees allocations
  g_counting = false;
  ASSERT_GT(g_allocations, 0);
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 10; ++i) m->update(q, qd);
  g_counting = false;
  EXPECT_EQ(g_allocations, 0);
}

TEST_P(EachRobot, CloneComputesTheSameAndIsIndependent) {
  auto m = load();
  auto c = m->clone();
  std::mt19937 rng(9);
  const Eigen::VectorXd q = random_joint_positions(rng, *m),
                        qd = random_vector(rng, m->dof(), -2.0, 2.0);
  m->update(q, qd);
  c->update(q, qd);
  EXPECT_EQ(max_abs(m->inertia() - c->inertia()), 0.0);
  EXPECT_EQ(max_abs(m->coriolis() - c->coriolis()), 0.0);
  EXPECT_EQ(max_abs(m->gravity() - c->gravity()), 0.0);
  m.reset();  // the clone owns its chain and solvers
  c->update(q, qd);
  EXPECT_TRUE(c->inertia().allFinite());
}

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

TEST(KdlModel, ChainBetweenInnerLinks) {
  KdlModel m = KdlModel::from_string(kRprUrdf, "base", "d");
  EXPECT_EQ(m.dof(), 3);
  EXPECT_TRUE(m.has_frame("ee"));  // fixed beyond the tip: a frame, its (zero) mass lumped
}

// ---------------------------------------------------------------- bad input
TEST(KdlModel, MissingFileNamesTheFile) {
  expect_message<std::runtime_error>([] { KdlModel("/nonexistent/robot.urdf", "base", "ee"); },
                                     {"/nonexistent/robot.urdf", "cannot open", "No such file"});
}

TEST(KdlModel, MalformedXmlSaysSo) {
  const std::string path = write_temp("malformed.urdf", "<robot name='x'><link name='a'></robot>");
  expect_message<std::invalid_argument>([&] { KdlModel(path, "base", "ee"); },
                                        {path, "not a valid URDF"});
  expect_message<std::invalid_argument>(
      [&] {
        KdlModel::from_string("not xml at all <", "base", "ee", {0, 0, -9.81}, "bad.urdf");
      },
      {"bad.urdf", "not a valid URDF"});
}

TEST(KdlModel, UnknownBaseOrTipListsTheLinks) {
  expect_message<std::invalid_argument>(
      [] { KdlModel(robot_path("planar2r"), "base", "tool0"); },
      {"planar2r.urdf", "no link named 'tool0'", "tip", "base, ee, link1, link2"});
  expect_message<std::invalid_argument>([] { KdlModel(robot_path("planar2r"), "world", "ee"); },
                                        {"planar2r.urdf", "no link named 'world'", "base link"});
  expect_message<std::invalid_argument>(
      [] { KdlModel(robot_path("planar2r"), "link2", "link1"); },
      {"tip link 'link1' is not below the base link 'link2'", "swap"});
  expect_message<std::invalid_argument>([] { KdlModel(robot_path("planar2r"), "ee", "ee"); },
                                        {"same link 'ee'"});
  expect_message<std::invalid_argument>([] { KdlModel(robot_path("planar2r"), "link1", "ee"); },
                                        {"continuous joint 'joint1' moves link 'link1'",
                                         "between the URDF's root 'base' and the base 'link1'"});
  const std::string rigid = R"(<robot name="rigid"><link name="base"/><link name="ee"/>
    <joint name="weld" type="fixed"><parent link="base"/><child link="ee"/></joint></robot>)";
  expect_message<std::invalid_argument>(
      [&] {
        KdlModel::from_string(rigid, "base", "ee", {0, 0, -9.81}, "rigid.urdf");
      },
      {"rigid.urdf", "from 'base' to 'ee' has no moving joint"});
}

TEST(KdlModel, ATreeWhereAChainIsNeeded) {
  std::string tree = kRprUrdf;
  tree.replace(tree.find("<joint name=\"sensor_mount\" type=\"fixed\">"),
               std::string("<joint name=\"sensor_mount\" type=\"fixed\">").size(),
               "<joint name=\"sensor_mount\" type=\"continuous\"><axis xyz=\"0 0 1\"/>");
  expect_message<std::invalid_argument>(
      [&] {
        KdlModel::from_string(tree, "base", "ee", {0, 0, -9.81}, "tree.urdf");
      },
      {"tree.urdf", "serial chain", "tree with a moving branch", "continuous joint 'sensor_mount'",
       "link 'sensor'", "hangs off the chain at link 'b'"});
}

TEST(KdlModel, AMovingLinkWithoutInertia) {
  std::string bad = kRprUrdf;
  const std::string d_inertial =
      R"(<inertial><origin xyz="0 0.05 0.1" rpy="0.2 0 0"/><mass value="0.8"/>
      <inertia ixx="0.004" iyy="0.005" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>)";
  bad.replace(bad.find(d_inertial), d_inertial.size(), "");
  expect_message<std::invalid_argument>(
      [&] {
        KdlModel::from_string(bad, "base", "ee", {0, 0, -9.81}, "massless.urdf");
      },
      {"massless.urdf", "link 'd' is moved by joint 'j3'", "no <inertial>"});
}

TEST(KdlModel, AFloatingJointIsRejected) {
  std::string bad = kRprUrdf;
  bad.replace(bad.find("type=\"continuous\""), std::string("type=\"continuous\"").size(),
              "type=\"floating\"");
  expect_message<std::invalid_argument>(
      [&] {
        KdlModel::from_string(bad, "base", "ee", {0, 0, -9.81}, "floating.urdf");
      },
      {"floating.urdf", "joint 'j3' is floating", "revolute, continuous, prismatic and fixed"});
}

TEST(KdlModel, AJointCountThatDiffersFromTheScenarioState) {
  KdlModel m(robot_path("iiwa14"), "base", "ee");
  EXPECT_NO_THROW(m.check_state_size(7, "the initial state q0"));
  expect_message<std::invalid_argument>(
      [&] { m.check_state_size(2, "the scenario's initial state q0"); },
      {"iiwa14.urdf", "from 'base' to 'ee' has 7 joints", "joint1, joint2", "joint7",
       "the scenario's initial state q0 has 2 entries"});
}

// ---------------------------------------------------------------- = PlanarArm
// Done last in the file: the URDF planar arm equals the closed-form model of
// Fig. 4 (same M, C, g and frames) to 1e-12.
TEST(KdlModel, Planar2rEqualsTheClosedFormPlanarArm) {
  PlanarArmParameters p;
  p.links = {PlanarLink{0.5, 3.0, 0.25, 0.0, 0.0625},
             PlanarLink{0.5, 2.0, 0.25, 0.0, 0.041666666666666664}};
  PlanarArm closed(p);
  KdlModel urdf(robot_path("planar2r"), "base", "ee");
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
      EXPECT_LT((a.pose.matrix() - b.pose.matrix()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT(max_abs(a.jacobian - b.jacobian), 1e-12);
      EXPECT_LT(max_abs(a.jacobian_dot - b.jacobian_dot), 1e-12);
    }
  }
}

}  // namespace
}  // namespace hitrack
