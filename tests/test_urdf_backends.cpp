// What both URDF backends (KdlModel, NativeModel) must do alike, one typed
// suite over them: on every robot (the project's files and the two test
// robots) the passivity identity Ṁ = C + Cᵀ and C's Christoffel symmetry, g as
// the gradient of the potential, J and J̇ against finite differences,
// allocation-free updates and independent clones; the planar URDF against the
// closed-form PlanarArm; and the message of every bad-input case.

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "robot_test_support.hpp"

#include "allocation_counter.hpp"

namespace hitrack {
namespace {

using test::expect_equals_planar_arm;
using test::expect_message;
using test::kMixedUrdf;
using test::kRprUrdf;
using test::max_abs;
using test::random_joint_positions;
using test::random_vector;
using test::replaced;
using test::robot_path;
using test::vee;
using test::write_temp;

// A point mass of the model: m, its centre in the frame it moves with.
struct PointMass {
  std::string frame;
  double mass;
  Eigen::Vector3d com;
};

// What differs between the backends where the tests look.
template <typename Model>
struct Backend;

template <>
struct Backend<KdlModel> {
  static constexpr const char* name = "kdl";
  // M from KDL's CRBA is symmetric to rounding
  static void expect_symmetric(const Eigen::MatrixXd& m) {
    EXPECT_LT(max_abs(m - m.transpose()), 1e-14);
  }
  // one per segment, in the link's frame
  static std::vector<PointMass> point_masses(const KdlModel& m) {
    std::vector<PointMass> out;
    for (const LinkInertia& li : m.link_inertias()) out.push_back({li.link, li.mass, li.com});
    return out;
  }
};

template <>
struct Backend<NativeModel> {
  static constexpr const char* name = "native";
  // M_ij and M_ji are one value written twice
  static void expect_symmetric(const Eigen::MatrixXd& m) {
    EXPECT_EQ(max_abs(m - m.transpose()), 0.0);
  }
  // one per body, in its frame (the child link of its joint)
  static std::vector<PointMass> point_masses(const NativeModel& m) {
    std::vector<PointMass> out;
    for (const NativeModel::Body& b : m.bodies()) out.push_back({b.link, b.mass, b.com});
    return out;
  }
};

// ---------------------------------------------------------------- every robot
// A robot of the project's robots/ folder.
template <const char* Name, int Dof>
struct RobotFile {
  static constexpr const char* name = Name;
  static constexpr int dof = Dof;
  static std::string path() { return robot_path(name); }
};
constexpr char kIiwa14[] = "iiwa14", kPanda[] = "panda", kPlanar2r[] = "planar2r";
using Iiwa14 = RobotFile<kIiwa14, 7>;
using Panda = RobotFile<kPanda, 7>;
using Planar2r = RobotFile<kPlanar2r, 2>;
// the two test robots, written to this process's temporary folder
struct Rpr {
  static constexpr const char* name = "rpr";
  static constexpr int dof = 3;
  static std::string path() { return write_temp("rpr.urdf", kRprUrdf); }
};
struct Mixed {
  static constexpr const char* name = "mixed";
  static constexpr int dof = 3;
  static std::string path() { return write_temp("native_mixed.urdf", kMixedUrdf); }
};

template <typename M, typename R>
struct Case {
  using Model = M;
  using Robot = R;
};

template <typename C>
class EachRobot : public ::testing::Test {
 protected:
  using Model = typename C::Model;
  using Robot = typename C::Robot;
  // every frame requested: the frame tests see them all, the allocation test
  // counts their updates too
  std::unique_ptr<Model> load(const Eigen::Vector3d& g = Eigen::Vector3d(0, 0, -9.81)) const {
    auto m = std::make_unique<Model>(Robot::path(), "base", "ee", g);
    for (int f = 0; f < m->frame_count(); ++f) m->request_frame(f);
    return m;
  }
};

struct CaseNames {
  template <typename C>
  static std::string GetName(int) {
    return std::string(Backend<typename C::Model>::name) + "_" + C::Robot::name;
  }
};

using Cases =
    ::testing::Types<Case<KdlModel, Iiwa14>, Case<KdlModel, Panda>, Case<KdlModel, Planar2r>,
                     Case<KdlModel, Rpr>, Case<KdlModel, Mixed>, Case<NativeModel, Iiwa14>,
                     Case<NativeModel, Panda>, Case<NativeModel, Planar2r>, Case<NativeModel, Rpr>,
                     Case<NativeModel, Mixed>>;
TYPED_TEST_SUITE(EachRobot, Cases, CaseNames);

TYPED_TEST(EachRobot, LoadsAChainWithFramesAndLimits) {
  auto m = this->load();
  EXPECT_EQ(m->dof(), TestFixture::Robot::dof);
  EXPECT_EQ(m->backend(), Backend<typename TestFixture::Model>::name);
  EXPECT_TRUE(m->has_frame("base"));
  EXPECT_TRUE(m->has_frame("ee"));
  for (int i = 0; i < m->dof(); ++i) EXPECT_LE(m->position_lower()(i), m->position_upper()(i));
}

// Ṁ = C + Cᵀ with Ṁ from central differences along q̇, and C q̇ symmetric in
// its two velocity arguments (the Christoffel form: C(q, v) w = C(q, w) v).
TYPED_TEST(EachRobot, PassivityAndChristoffelSymmetry) {
  auto m = this->load();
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
    Backend<typename TestFixture::Model>::expect_symmetric(m->inertia());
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
// model's own frames; gravity tilted, so that it acts on planar2r too.
TYPED_TEST(EachRobot, GravityIsTheGradientOfThePotential) {
  for (const Eigen::Vector3d& g :
       {Eigen::Vector3d(0.3, -1.2, -9.81), Eigen::Vector3d(0.4, -1.1, -9.81)}) {
    SCOPED_TRACE(::testing::Message() << "gravity " << g.transpose());
    const auto owner = this->load(g);
    auto& tilted = *owner;
    const std::vector<PointMass> masses =
        Backend<typename TestFixture::Model>::point_masses(tilted);
    std::vector<int> frames;
    for (const PointMass& pm : masses) frames.push_back(tilted.find_frame(pm.frame));
    auto potential = [&](const Eigen::VectorXd& q) {
      tilted.update(q, Eigen::VectorXd::Zero(q.size()));
      double v = 0;
      for (std::size_t i = 0; i < masses.size(); ++i)
        v -= masses[i].mass * g.dot(tilted.frame(frames[i]).pose * masses[i].com);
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
}

// Pose → Jacobian (finite differences of position and orientation along q̇)
// and Jacobian → J̇, for every frame of the model.
TYPED_TEST(EachRobot, FrameJacobiansAndDerivativesMatchFiniteDifferences) {
  auto m = this->load();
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

TYPED_TEST(EachRobot, UpdateAllocatesNothing) {
  auto m = this->load();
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

TYPED_TEST(EachRobot, CloneComputesTheSameAndIsIndependent) {
  auto m = this->load();
  auto c = m->clone();
  std::mt19937 rng(9);
  const Eigen::VectorXd q = random_joint_positions(rng, *m),
                        qd = random_vector(rng, m->dof(), -2.0, 2.0);
  m->update(q, qd);
  c->update(q, qd);
  EXPECT_EQ(max_abs(m->inertia() - c->inertia()), 0.0);
  EXPECT_EQ(max_abs(m->coriolis() - c->coriolis()), 0.0);
  EXPECT_EQ(max_abs(m->gravity() - c->gravity()), 0.0);
  const int ee = m->find_frame("ee");
  EXPECT_EQ(max_abs(m->frame(ee).jacobian_dot - c->frame(ee).jacobian_dot), 0.0);
  m.reset();  // the clone owns its description and workspace
  c->update(q, qd);
  EXPECT_TRUE(c->inertia().allFinite());
  c->update(qd, q);
  EXPECT_TRUE(c->inertia().allFinite());
}

// ---------------------------------------------------------------- each backend
// A bad-input case: a URDF, one edit of it, the source name and what the
// message must say.
struct BadCase {
  std::string urdf, from, to, source;
  std::vector<std::string> parts;
};

template <typename Model>
class EachBackend : public ::testing::Test {
 protected:
  static void expect_rejected(const std::vector<BadCase>& cases) {
    for (const BadCase& c : cases) {
      SCOPED_TRACE(c.source);
      const std::string xml = replaced(c.urdf, c.from, c.to);
      expect_message<std::invalid_argument>([&] { from_string(xml, "base", "ee", c.source); },
                                            c.parts);
    }
  }
  static Model from_string(const std::string& xml, const std::string& base, const std::string& tip,
                           const std::string& source) {
    return Model::from_string(xml, base, tip, {0, 0, -9.81}, source);
  }
};

struct BackendNames {
  template <typename Model>
  static std::string GetName(int) {
    return Backend<Model>::name;
  }
};

using Backends = ::testing::Types<KdlModel, NativeModel>;
TYPED_TEST_SUITE(EachBackend, Backends, BackendNames);

// The URDF planar arm equals the closed-form model of Fig. 4 (same M, C, g and
// frames) to 1e-12.
TYPED_TEST(EachBackend, Planar2rEqualsTheClosedFormPlanarArm) {
  PlanarArmParameters p;
  p.links = {PlanarLink{0.5, 3.0, 0.25, 0.0, 0.0625},
             PlanarLink{0.5, 2.0, 0.25, 0.0, 0.041666666666666664}};
  PlanarArm closed(p);
  TypeParam urdf(robot_path("planar2r"), "base", "ee");
  ASSERT_EQ(urdf.joint_names(), (std::vector<std::string>{"joint1", "joint2"}));
  expect_equals_planar_arm(closed, urdf);
}

TYPED_TEST(EachBackend, ChainBetweenInnerLinks) {
  const TypeParam rpr = TypeParam::from_string(kRprUrdf, "base", "d");
  EXPECT_EQ(rpr.dof(), 3);
  EXPECT_TRUE(rpr.has_frame("ee"));  // fixed beyond the tip: a frame, its (zero) mass lumped
  const TypeParam m = TypeParam::from_string(kMixedUrdf, "base", "hand");
  EXPECT_EQ(m.dof(), 3);
  EXPECT_TRUE(m.has_frame("ee"));  // fixed beyond the tip: frames on the last body
  EXPECT_TRUE(m.has_frame("tcp"));
  // a tip before the wrist leaves a moving joint off the chain
  expect_message<std::invalid_argument>(
      [] { TestFixture::from_string(kMixedUrdf, "base", "spacer", "m.urdf"); },
      {"m.urdf", "continuous joint 'wrist' moves link 'hand'",
       "hangs off the chain at link 'spacer'"});
}

// ---------------------------------------------------------------- bad input
TYPED_TEST(EachBackend, MissingFileNamesTheFile) {
  expect_message<std::runtime_error>(
      [] { TypeParam("/nonexistent/robot.urdf", "base", "ee"); },
      {"/nonexistent/robot.urdf", "cannot open the URDF file", "No such file"});
}

TYPED_TEST(EachBackend, MalformedXmlSaysSo) {
  const std::string path = write_temp(std::string(Backend<TypeParam>::name) + "_malformed.urdf",
                                      "<robot name='x'><link name='a'></robot>");
  expect_message<std::invalid_argument>([&] { TypeParam(path, "base", "ee"); },
                                        {path, "not a valid URDF"});
  expect_message<std::invalid_argument>(
      [] { TestFixture::from_string("not xml at all <", "base", "ee", "bad.urdf"); },
      {"bad.urdf", "not a valid URDF"});
  expect_message<std::invalid_argument>(
      [] { TestFixture::from_string("no xml <", "base", "ee", "bad.urdf"); },
      {"bad.urdf", "not a valid URDF"});
}

TYPED_TEST(EachBackend, UnknownBaseOrTipListsTheLinks) {
  expect_message<std::invalid_argument>(
      [] { TypeParam(robot_path("planar2r"), "base", "tool0"); },
      {"planar2r.urdf", "no link named 'tool0' (the tip link)", "base, ee, link1, link2"});
  expect_message<std::invalid_argument>([] { TypeParam(robot_path("planar2r"), "world", "ee"); },
                                        {"planar2r.urdf", "no link named 'world' (the base link)"});
  expect_message<std::invalid_argument>(
      [] { TypeParam(robot_path("planar2r"), "link2", "link1"); },
      {"tip link 'link1' is not below the base link 'link2'", "swap the base and the tip"});
  expect_message<std::invalid_argument>([] { TypeParam(robot_path("planar2r"), "ee", "ee"); },
                                        {"same link 'ee'"});
  expect_message<std::invalid_argument>([] { TypeParam(robot_path("planar2r"), "link1", "ee"); },
                                        {"continuous joint 'joint1' moves link 'link1'",
                                         "between the URDF's root 'base' and the base 'link1'"});
  const std::string rigid = R"(<robot name="rigid"><link name="base"/><link name="ee"/>
    <joint name="weld" type="fixed"><parent link="base"/><child link="ee"/></joint></robot>)";
  expect_message<std::invalid_argument>(
      [&] { TestFixture::from_string(rigid, "base", "ee", "rigid.urdf"); },
      {"rigid.urdf", "from 'base' to 'ee' has no moving joint"});
}

TYPED_TEST(EachBackend, ATreeWhereAChainIsNeeded) {
  this->expect_rejected({
      // a moving sensor on the rpr robot
      {kRprUrdf,
       "<joint name=\"sensor_mount\" type=\"fixed\">",
       "<joint name=\"sensor_mount\" type=\"continuous\"><axis xyz=\"0 0 1\"/>",
       "tree.urdf",
       {"tree.urdf", "serial chain", "tree with a moving branch", "continuous joint 'sensor_mount'",
        "link 'sensor'", "hangs off the chain at link 'b'"}},
      // a moving camera on the mixed one
      {kMixedUrdf,
       "<joint name=\"camera_mount\" type=\"fixed\">",
       "<joint name=\"camera_mount\" type=\"continuous\"><axis xyz=\"0 0 1\"/>",
       "tree.urdf",
       {"tree.urdf", "serial chain", "tree with a moving branch", "continuous joint 'camera_mount'",
        "link 'camera'", "hangs off the chain at link 'carriage'"}},
  });
}

TYPED_TEST(EachBackend, AMovingLinkWithoutInertia) {
  // the <inertial> of the last moving link taken out
  const auto massless = [](const std::string& urdf, const std::string& inertial,
                           const std::string& moved) -> BadCase {
    return {urdf, inertial, "", "massless.urdf", {"massless.urdf", moved, "no <inertial>"}};
  };
  this->expect_rejected({
      massless(kRprUrdf,
               R"(<inertial><origin xyz="0 0.05 0.1" rpy="0.2 0 0"/><mass value="0.8"/>
      <inertia ixx="0.004" iyy="0.005" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>)",
               "link 'd' is moved by joint 'j3'"),
      massless(kMixedUrdf,
               R"(<inertial><origin xyz="0.01 0.04 0.09" rpy="0.25 0 0.1"/><mass value="0.9"/>
      <inertia ixx="0.0045" iyy="0.0052" izz="0.0031" ixy="0.0002" ixz="0" iyz="0"/></inertial>)",
               "link 'hand' is moved by joint 'wrist'"),
  });
  // a massless moving link is fine when a fixed link carries the body's mass
  const std::string carried =
      replaced(kMixedUrdf,
               R"(<inertial><origin xyz="0.08 0.01 0.04" rpy="0.1 0 0"/><mass value="1.3"/>
      <inertia ixx="0.012" iyy="0.021" izz="0.016" ixy="0.001" ixz="0" iyz="0"/></inertial>)",
               "");
  EXPECT_NO_THROW(TypeParam::from_string(carried, "base", "ee"));
}

TYPED_TEST(EachBackend, UnsupportedJointsAndBadInertias) {
  this->expect_rejected({
      {kRprUrdf,
       "type=\"continuous\"",
       "type=\"floating\"",
       "floating.urdf",
       {"floating.urdf", "joint 'j3' is floating", "revolute, continuous, prismatic and fixed"}},
      {kMixedUrdf,
       "type=\"continuous\"",
       "type=\"floating\"",
       "floating.urdf",
       {"floating.urdf", "joint 'wrist' is floating", "revolute, continuous, prismatic and fixed"}},
      {kMixedUrdf,
       "<mass value=\"0.9\"/>",
       "<mass value=\"-0.9\"/>",
       "neg.urdf",
       {"neg.urdf", "link 'hand' has a negative mass"}},
      {kMixedUrdf,
       "ixx=\"0.0045\"",
       "ixx=\"-0.0045\"",
       "indef.urdf",
       {"indef.urdf", "inertia of link 'hand' is not positive semi-definite"}},
      {kMixedUrdf,
       "<axis xyz=\"0 1 0\"/>",
       "<axis xyz=\"0 1 0\"/><mimic joint=\"shoulder\" multiplier=\"2\"/>",
       "mimic.urdf",
       {"mimic.urdf", "joint 'wrist' mimics joint 'shoulder'"}},
      {kMixedUrdf,
       "lower=\"-0.25\" upper=\"0.35\"",
       "lower=\"0.35\" upper=\"-0.25\"",
       "limits.urdf",
       {"limits.urdf", "joint 'slide' has lower limit 0.35", "above its upper limit -0.25"}},
  });
  expect_message<std::invalid_argument>(
      [] {
        TypeParam(robot_path("planar2r"), "base", "ee",
                  Eigen::Vector3d(0, 0, std::numeric_limits<double>::quiet_NaN()));
      },
      {"planar2r.urdf", "gravity vector must be finite"});
}

}  // namespace
}  // namespace hitrack

namespace hitrack {
namespace {

// Found by fuzz/fuzz_urdf: urdfdom accepts a joint whose parent link is its
// own child (a loop apart from the tree); walking up from the tip never ended.
TYPED_TEST(EachBackend, ALoopOfParentLinksIsRefused) {
  std::string text = hitrack::test::read_file(hitrack::test::robot_path("panda"));
  text = hitrack::test::replaced(text, "<parent link=\"link5\"/>\n    <child link=\"link6\"/>",
                                 "<parent link=\"link6\"/>\n    <child link=\"link6\"/>");
  hitrack::test::expect_message<std::invalid_argument>(
      [&] { TestFixture::from_string(text, "base", "ee", "loop.urdf"); },
      {"loop.urdf", "the links above the tip link 'ee' form a loop", "link6 -> link6"});
}

}  // namespace
}  // namespace hitrack

namespace hitrack {
namespace {

// Found by fuzz/fuzz_urdf: TinyXML 2.6.2 (under urdfdom) read past the end of
// its buffer on a truncated UTF-8 sequence at the end of the text. Text that
// is not UTF-8 is refused before it is parsed.
TYPED_TEST(EachBackend, TextThatIsNotUtf8IsRefusedBeforeParsing) {
  const std::string text = test::read_file(test::robot_path("planar2r"));
  for (const std::string& tail : {std::string("\xff\xff~"), std::string("\xe0"),
                                  std::string("\xc3("), std::string(1, '\0')}) {
    const std::string bad = text + tail;
    test::expect_message<std::invalid_argument>(
        [&] { TestFixture::from_string(bad, "base", "ee", "bytes.urdf"); },
        {"bytes.urdf", "not UTF-8", "byte " + std::to_string(text.size())});
  }
  // UTF-8 proper is read: a comment in Greek
  const std::string greek = test::replaced(text, "<robot", "<!-- \xce\xb5 = 0.05 --><robot");
  EXPECT_EQ(TestFixture::from_string(greek, "base", "ee", "greek.urdf").dof(), 2);
}

}  // namespace
}  // namespace hitrack
