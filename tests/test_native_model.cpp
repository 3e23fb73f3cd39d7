// What only the native spatial-algebra backend has: its agreement with two
// independent readings of the same URDF (KdlModel and MuJoCo), its column in
// model-check, its bodies and their frames, and its construction from a plain
// Description without URDF. What both URDF backends must do alike is in
// test_urdf_backends.cpp.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/sim/mujoco_model.hpp"
#include "hitrack/tools/model_check.hpp"
#include "robot_test_support.hpp"

namespace hitrack {
namespace {

using test::expect_message;
using test::kMixedUrdf;
using test::kNegativeAxesUrdf;
using test::max_abs;
using test::random_joint_positions;
using test::random_vector;
using test::robot_path;
using test::write_temp;

// ‖a − b‖_F / max(‖a‖_F, ‖b‖_F, floor): relative, except for quantities that
// vanish on both sides (g of a horizontal arm, J̇ of the base).
double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor = 1e-6) {
  return (a - b).norm() / std::max({a.norm(), b.norm(), floor});
}

struct RobotCase {
  std::string name;
  int dof;
};
void PrintTo(const RobotCase& c, std::ostream* os) { *os << c.name; }

class EachRobot : public ::testing::TestWithParam<RobotCase> {
 protected:
  std::string path() const {
    if (GetParam().name == "mixed") return write_temp("native_mixed.urdf", kMixedUrdf);
    if (GetParam().name == "negative_axes")
      return write_temp("native_negative_axes.urdf", kNegativeAxesUrdf);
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
                                           RobotCase{"planar2r", 2}, RobotCase{"mixed", 3},
                                           RobotCase{"negative_axes", 3}),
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

// ---------------------------------------------------------------- without URDF
// The planar arm of Fig. 4 written as a Description by hand: two bodies turning
// about z, the second 0.5 m along the first's x axis; equals the closed form.
NativeModel::Description planar_description() {
  NativeModel::Description d;
  d.source = "planar description";
  d.base = "base";
  d.tip = "ee";
  d.gravity = Eigen::Vector3d(0, -9.81, 0);
  d.links = {"base", "link1", "link2", "ee"};
  Eigen::Isometry3d along = Eigen::Isometry3d::Identity();
  along.translation() = Eigen::Vector3d(0.5, 0, 0);
  d.link_frames = {{-1, Eigen::Isometry3d::Identity()},
                   {0, Eigen::Isometry3d::Identity()},
                   {1, Eigen::Isometry3d::Identity()},
                   {1, along}};
  const double masses[2] = {3.0, 2.0}, izz[2] = {0.0625, 2.0 / 48.0};
  for (int k = 0; k < 2; ++k) {
    NativeModel::Body b;
    b.link = d.links[k + 1];
    b.tree = k == 0 ? Eigen::Isometry3d::Identity() : along;
    b.mass = masses[k];
    b.com = Eigen::Vector3d(0.25, 0, 0);
    b.inertia_com = Eigen::Vector3d(1e-3, izz[k], izz[k]).asDiagonal();
    d.bodies.push_back(b);
    d.joint_names.push_back("joint" + std::to_string(k + 1));
    d.lower.push_back(-M_PI);
    d.upper.push_back(M_PI);
    d.effort.push_back(100.0);
  }
  return d;
}

TEST(NativeModel, BuiltFromADescriptionEqualsTheClosedFormPlanarArm) {
  PlanarArmParameters p;
  p.gravity = 9.81;
  p.links = {PlanarLink{0.5, 3.0, 0.25, 0.0, 0.0625}, PlanarLink{0.5, 2.0, 0.25, 0.0, 2.0 / 48.0}};
  PlanarArm closed(p);
  NativeModel m(planar_description());
  EXPECT_EQ(m.dof(), 2);
  EXPECT_EQ(m.source(), "planar description");
  EXPECT_EQ(m.chain_links(), (std::vector<std::string>{"base", "link1", "link2", "ee"}));
  test::expect_equals_planar_arm(closed, m);
}

TEST(NativeModel, AnInconsistentDescriptionIsRejected) {
  NativeModel::Description no_mass = planar_description();
  no_mass.bodies[1].mass = 0.0;
  expect_message<std::invalid_argument>([&] { NativeModel m(no_mass); },
                                        {"planar description", "body 'link2'", "positive mass"});
  NativeModel::Description short_names = planar_description();
  short_names.joint_names.pop_back();
  expect_message<std::invalid_argument>([&] { NativeModel m(short_names); },
                                        {"planar description", "2 bodies"});
  NativeModel::Description bad_frame = planar_description();
  bad_frame.link_frames[3].body = 2;
  expect_message<std::invalid_argument>([&] { NativeModel m(bad_frame); },
                                        {"planar description", "link frame"});
  NativeModel::Description no_body = planar_description();
  no_body.bodies.clear();
  expect_message<std::invalid_argument>([&] { NativeModel m(no_body); },
                                        {"planar description", "no body"});
}

}  // namespace
}  // namespace hitrack
