// RobotModel::set_payload(): a payload on a frame must give the dynamics of the
// robot whose URDF carries that payload, computed independently of the
// library's combiner (the test's own parallel-axis sum, or URDF lumping of a
// fixed link), for the native and the KDL backend; clearing restores the
// nominal dynamics bit for bit; invalid calls change nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/model/payload.hpp"
#include "robot_test_support.hpp"

namespace hitrack::test {
namespace {

// robots/iiwa14.urdf: link7 (the last moving body) and the tool frame "ee" on
// it, as the file gives them (checked against the text by replaced()).
const std::string kLink7Inertial =
    "      <origin xyz=\"0 0 0.02\" rpy=\"0 0 0\"/>\n"
    "      <mass value=\"1.2\"/>\n"
    "      <inertia ixx=\"0.001\" iyy=\"0.001\" izz=\"0.001\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n";
constexpr double kLink7Mass = 1.2;
const Eigen::Vector3d kLink7Com(0, 0, 0.02);
const Eigen::Matrix3d kLink7Inertia = 0.001 * Eigen::Matrix3d::Identity();
const Eigen::Vector3d kEeInLink7(0, 0, 0.045);  // ee_joint: translation only

// The tolerance of the comparisons, relative to the largest entry of the
// reference's M, C or g.
constexpr double kRelativeTolerance = 1e-10;

std::string num(double x) {
  std::ostringstream out;
  out << std::setprecision(17) << x;
  return out.str();
}

/// URDF rotation of roll, pitch, yaw: R = R_z(y) R_y(p) R_x(r).
Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// A physical payload: principal moments obeying the triangle inequalities,
/// rotated at random; com within 0.1 m of the frame's origin.
Payload random_payload(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Payload p;
  p.mass = 0.5 + 3.5 * u(rng);
  p.com = random_vector(rng, 3, -0.1, 0.1);
  const double a = 0.002 + 0.02 * u(rng), b = 0.002 + 0.02 * u(rng);
  const double c = std::abs(a - b) + (a + b - std::abs(a - b)) * u(rng);
  const Eigen::Matrix3d R = random_rotation(rng);
  p.inertia_com = R * Eigen::Vector3d(a, b, c).asDiagonal() * R.transpose();
  p.inertia_com = (0.5 * (p.inertia_com + p.inertia_com.transpose())).eval();
  return p;
}

/// <inertial> text for mass m, com c and inertia I about c (axes of the link).
std::string inertial_xml(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I) {
  return "      <origin xyz=\"" + num(c.x()) + " " + num(c.y()) + " " + num(c.z()) +
         "\" rpy=\"0 0 0\"/>\n      <mass value=\"" + num(m) + "\"/>\n      <inertia ixx=\"" +
         num(I(0, 0)) + "\" iyy=\"" + num(I(1, 1)) + "\" izz=\"" + num(I(2, 2)) + "\" ixy=\"" +
         num(I(0, 1)) + "\" ixz=\"" + num(I(0, 2)) + "\" iyz=\"" + num(I(1, 2)) + "\"/>\n";
}

/// The test's own combination of link7 with a payload given in the ee frame,
/// independent of combine_rigid_bodies(): the payload is moved into the link7
/// frame, both bodies' inertias are taken about the link7 ORIGIN and summed
/// there (Steiner: I_o = I_c + m (cᵀc 1 − c cᵀ)), and the sum is moved back to
/// the combined centre of mass (the library instead shifts each body straight
/// to the combined com).
void combined_link7(const Payload& in_ee, double& mass, Eigen::Vector3d& com,
                    Eigen::Matrix3d& inertia_com) {
  const auto steiner = [](double m, const Eigen::Vector3d& c) {
    return Eigen::Matrix3d(m * (c.dot(c) * Eigen::Matrix3d::Identity() - c * c.transpose()));
  };
  const Eigen::Vector3d c_payload = kEeInLink7 + in_ee.com;  // the ee axes are link7's
  mass = kLink7Mass + in_ee.mass;
  com = (kLink7Mass * kLink7Com + in_ee.mass * c_payload) / mass;
  const Eigen::Matrix3d about_origin = kLink7Inertia + steiner(kLink7Mass, kLink7Com) +
                                       in_ee.inertia_com + steiner(in_ee.mass, c_payload);
  inertia_com = about_origin - steiner(mass, com);
}

/// The iiwa 14 URDF with link7's <inertial> replaced by link7 ⊕ `in_ee`.
std::string iiwa_with_combined_link7(const Payload& in_ee) {
  double m = 0;
  Eigen::Vector3d c;
  Eigen::Matrix3d I;
  combined_link7(in_ee, m, c, I);
  return replaced(read_file(robot_path("iiwa14")), kLink7Inertial, inertial_xml(m, c, I));
}

/// `urdf` with two fixed links hanging from `parent`: "tool" at `tool_offset`,
/// "tcp" at `tcp_offset` on it, and "tcp" carries `in_tcp` as its <inertial>
/// (URDF lumping, not the library's payload code, puts it on the body).
std::string with_payload_link(const std::string& urdf, const std::string& parent,
                              const Eigen::Vector3d& tool_xyz, const Eigen::Vector3d& tool_rpy,
                              const Eigen::Vector3d& tcp_xyz, const Eigen::Vector3d& tcp_rpy,
                              const Payload& in_tcp) {
  const auto origin = [](const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
    return "<origin xyz=\"" + num(xyz.x()) + " " + num(xyz.y()) + " " + num(xyz.z()) + "\" rpy=\"" +
           num(rpy.x()) + " " + num(rpy.y()) + " " + num(rpy.z()) + "\"/>";
  };
  const std::string links =
      "  <joint name=\"tool_mount\" type=\"fixed\"><parent link=\"" + parent +
      "\"/><child link=\"tool\"/>" + origin(tool_xyz, tool_rpy) +
      "</joint>\n  <link name=\"tool\"/>\n"
      "  <joint name=\"tcp_mount\" type=\"fixed\"><parent link=\"tool\"/><child link=\"tcp\"/>" +
      origin(tcp_xyz, tcp_rpy) + "</joint>\n  <link name=\"tcp\">\n    <inertial>\n" +
      inertial_xml(in_tcp.mass, in_tcp.com, in_tcp.inertia_com) + "    </inertial>\n  </link>\n";
  return replaced(urdf, "</robot>", links + "</robot>");
}

Eigen::Isometry3d offset(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rpy_rotation(rpy);
  t.translation() = xyz;
  return t;
}

/// The largest relative differences of M, C and g over all comparisons.
struct Errors {
  double m = 0, c = 0, g = 0;
  void print(const char* what) const {
    std::printf("[ payload  ] %s: max relative error M %.2e, C %.2e, g %.2e\n", what, m, c, g);
  }
};

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& reference) {
  return max_abs(a - reference) / max_abs(reference);
}

/// Expects `a` to have the dynamics of `reference` at `trials` random states
/// (to kRelativeTolerance); accumulates the errors.
void expect_same_dynamics(RobotModel& a, RobotModel& reference, std::mt19937& rng, int trials,
                          Errors& errors) {
  ASSERT_EQ(a.dof(), reference.dof());
  for (int t = 0; t < trials; ++t) {
    const Eigen::VectorXd q = random_joint_positions(rng, reference),
                          qd = random_vector(rng, reference.dof(), -2.0, 2.0);
    ASSERT_TRUE(a.update(q, qd));
    ASSERT_TRUE(reference.update(q, qd));
    const double em = relative(a.inertia(), reference.inertia()),
                 ec = relative(a.coriolis(), reference.coriolis()),
                 eg = relative(a.gravity(), reference.gravity());
    EXPECT_LT(em, kRelativeTolerance);
    EXPECT_LT(ec, kRelativeTolerance);
    EXPECT_LT(eg, kRelativeTolerance);
    errors.m = std::max(errors.m, em);
    errors.c = std::max(errors.c, ec);
    errors.g = std::max(errors.g, eg);
  }
}

/// M, C and g of one update().
struct Dynamics {
  Eigen::MatrixXd m, c;
  Eigen::VectorXd g;
};
Dynamics dynamics_at(RobotModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  EXPECT_TRUE(model.update(q, qd));
  return {model.inertia(), model.coriolis(), model.gravity()};
}
/// Bit-for-bit equality.
void expect_identical(const Dynamics& a, const Dynamics& b) {
  EXPECT_EQ(max_abs(a.m - b.m), 0.0);
  EXPECT_EQ(max_abs(a.c - b.c), 0.0);
  EXPECT_EQ(max_abs(a.g - b.g), 0.0);
}

std::vector<std::unique_ptr<RobotModel>> iiwa_backends() {
  std::vector<std::unique_ptr<RobotModel>> out;
  out.push_back(std::make_unique<NativeModel>(robot_path("iiwa14"), "base", "ee"));
  out.push_back(std::make_unique<KdlModel>(robot_path("iiwa14"), "base", "ee"));
  return out;
}

// ------------------------------------------------------------ (a) the tool payload
TEST(Payload, OnTheToolFrameEqualsTheUrdfWithTheCombinedLastLink) {
  std::mt19937 rng(11);
  Errors native_vs_native, native_vs_kdl, kdl_vs_kdl;
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE("payload " + std::to_string(trial));
    const Payload p = random_payload(rng);
    const std::string urdf = iiwa_with_combined_link7(p);
    NativeModel native_ref = NativeModel::from_string(urdf, "base", "ee");
    KdlModel kdl_ref = KdlModel::from_string(urdf, "base", "ee");

    NativeModel native(robot_path("iiwa14"), "base", "ee");
    KdlModel kdl(robot_path("iiwa14"), "base", "ee");
    // the file's link7 is the one this test assumes
    ASSERT_EQ(native.bodies().back().mass, kLink7Mass);
    for (RobotModel* m : {static_cast<RobotModel*>(&native), static_cast<RobotModel*>(&kdl)}) {
      EXPECT_TRUE(m->supports_payload());
      ASSERT_EQ(m->set_payload(m->find_frame("ee"), p), PayloadStatus::ok);
      EXPECT_EQ(m->payload_frame(), m->find_frame("ee"));
      EXPECT_EQ(m->payload().mass, p.mass);
      EXPECT_EQ(m->payload().com, p.com);
      EXPECT_EQ(m->payload().inertia_com, p.inertia_com);
    }
    expect_same_dynamics(native, native_ref, rng, 20, native_vs_native);
    expect_same_dynamics(native, kdl_ref, rng, 20, native_vs_kdl);
    expect_same_dynamics(kdl, kdl_ref, rng, 20, kdl_vs_kdl);
  }
  native_vs_native.print("native + payload vs native of the combined URDF");
  native_vs_kdl.print("native + payload vs KDL of the combined URDF");
  kdl_vs_kdl.print("KDL + payload vs KDL of the combined URDF");
}

// A payload differs from the nominal model (the comparisons above are not
// vacuous) and replaces, not adds to, an earlier one.
TEST(Payload, ReplacesTheEarlierPayload) {
  std::mt19937 rng(12);
  const Payload p1 = random_payload(rng), p2 = random_payload(rng);
  const Eigen::VectorXd q = random_vector(rng, 7, -1.5, 1.5), qd = random_vector(rng, 7, -2, 2);
  for (auto& model : iiwa_backends()) {
    SCOPED_TRACE(model->backend());
    auto fresh = model->clone();
    const int ee = model->find_frame("ee");
    const Dynamics nominal = dynamics_at(*model, q, qd);
    ASSERT_EQ(model->set_payload(ee, p1), PayloadStatus::ok);
    const Dynamics with_p1 = dynamics_at(*model, q, qd);
    EXPECT_GT(relative(with_p1.m, nominal.m), 1e-3);
    EXPECT_GT(relative(with_p1.g, nominal.g), 1e-3);
    ASSERT_EQ(model->set_payload(ee, p2), PayloadStatus::ok);
    ASSERT_EQ(fresh->set_payload(ee, p2), PayloadStatus::ok);
    expect_identical(dynamics_at(*model, q, qd), dynamics_at(*fresh, q, qd));
  }
}

// ------------------------------------------------------------ (b) clearing
TEST(Payload, ClearingRestoresTheNominalDynamicsExactly) {
  std::mt19937 rng(13);
  for (auto& model : iiwa_backends()) {
    SCOPED_TRACE(model->backend());
    const int ee = model->find_frame("ee"), link4 = model->find_frame("link4");
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = random_joint_positions(rng, *model),
                            qd = random_vector(rng, 7, -2.0, 2.0);
      const Dynamics nominal = dynamics_at(*model, q, qd);
      ASSERT_EQ(model->set_payload(trial % 2 ? ee : link4, random_payload(rng)), PayloadStatus::ok);
      EXPECT_GT(relative(dynamics_at(*model, q, qd).m, nominal.m), 1e-4);
      if (trial < 3) {
        model->clear_payload();
      } else {  // a zero mass clears too
        ASSERT_EQ(model->set_payload(ee, Payload()), PayloadStatus::ok);
      }
      EXPECT_EQ(model->payload_frame(), -1);
      EXPECT_EQ(model->payload().mass, 0.0);
      expect_identical(dynamics_at(*model, q, qd), nominal);
    }
    model->clear_payload();  // clearing nothing is harmless
    EXPECT_EQ(model->payload_frame(), -1);
  }
}

// A clone carries the payload, and the two are independent afterwards.
TEST(Payload, ClonesCarryThePayload) {
  std::mt19937 rng(14);
  const Eigen::VectorXd q = random_vector(rng, 7, -1.5, 1.5), qd = random_vector(rng, 7, -2, 2);
  for (auto& model : iiwa_backends()) {
    SCOPED_TRACE(model->backend());
    const Dynamics nominal = dynamics_at(*model, q, qd);
    ASSERT_EQ(model->set_payload(model->find_frame("ee"), random_payload(rng)), PayloadStatus::ok);
    auto copy = model->clone();
    EXPECT_EQ(copy->payload_frame(), model->payload_frame());
    const Dynamics loaded = dynamics_at(*model, q, qd);
    expect_identical(dynamics_at(*copy, q, qd), loaded);
    model->clear_payload();
    expect_identical(dynamics_at(*copy, q, qd), loaded);
    expect_identical(dynamics_at(*model, q, qd), nominal);
    copy->clear_payload();
    expect_identical(dynamics_at(*copy, q, qd), nominal);
  }
}

// ------------------------------------------------------------ (c) invalid calls
TEST(Payload, InvalidPayloadsAreRefusedAndChangeNothing) {
  std::mt19937 rng(15);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  const Payload good = random_payload(rng);
  struct Case {
    std::string what;
    Payload payload;
    PayloadStatus status;
  };
  std::vector<Case> cases;
  const auto with = [&](const std::string& what, PayloadStatus status, auto change) {
    Payload p = good;
    change(p);
    cases.push_back({what, p, status});
  };
  with("negative mass", PayloadStatus::invalid_mass, [](Payload& p) { p.mass = -0.1; });
  with("NaN mass", PayloadStatus::invalid_mass, [&](Payload& p) { p.mass = nan; });
  with("infinite mass", PayloadStatus::invalid_mass, [&](Payload& p) { p.mass = inf; });
  with("NaN com", PayloadStatus::invalid_com, [&](Payload& p) { p.com.y() = nan; });
  with("infinite com", PayloadStatus::invalid_com, [&](Payload& p) { p.com.z() = -inf; });
  with("NaN inertia", PayloadStatus::invalid_inertia,
       [&](Payload& p) { p.inertia_com(1, 2) = nan; });
  with("asymmetric inertia", PayloadStatus::invalid_inertia,
       [](Payload& p) { p.inertia_com(0, 1) += 1e-4; });
  with("indefinite inertia", PayloadStatus::invalid_inertia,
       [](Payload& p) { p.inertia_com = Eigen::Vector3d(0.01, 0.01, -1e-6).asDiagonal(); });
  with("negative definite inertia", PayloadStatus::invalid_inertia,
       [](Payload& p) { p.inertia_com = -0.01 * Eigen::Matrix3d::Identity(); });
  with("zero mass with an inertia", PayloadStatus::invalid_inertia, [](Payload& p) { p.mass = 0; });

  for (auto& model : iiwa_backends()) {
    SCOPED_TRACE(model->backend());
    const int ee = model->find_frame("ee");
    ASSERT_EQ(model->set_payload(ee, good), PayloadStatus::ok);
    const Eigen::VectorXd q = random_joint_positions(rng, *model),
                          qd = random_vector(rng, 7, -2.0, 2.0);
    const Dynamics before = dynamics_at(*model, q, qd);
    const auto expect_unchanged = [&] {
      EXPECT_EQ(model->payload_frame(), ee);
      EXPECT_EQ(model->payload().mass, good.mass);
      EXPECT_EQ(model->payload().com, good.com);
      EXPECT_EQ(model->payload().inertia_com, good.inertia_com);
      expect_identical(dynamics_at(*model, q, qd), before);
    };
    for (const Case& c : cases) {
      SCOPED_TRACE(c.what);
      EXPECT_EQ(check_payload(c.payload), c.status);
      EXPECT_EQ(model->set_payload(ee, c.payload), c.status) << to_string(c.status);
      expect_unchanged();
    }
    for (const int index : {-1, model->frame_count(), 1000}) {
      SCOPED_TRACE("frame " + std::to_string(index));
      EXPECT_EQ(model->set_payload(index, good), PayloadStatus::unknown_frame);
      expect_unchanged();
    }
    // the base carries no joint; neither does a frame added on it
    const int on_base = model->add_frame("on_base", "base", offset({0.1, 0, 0.2}, {0, 0.3, 0}));
    for (const int index : {model->find_frame("base"), on_base}) {
      EXPECT_EQ(model->set_payload(index, good), PayloadStatus::frame_not_on_moving_body);
      expect_unchanged();
    }
  }
}

// A link fixed to the base (a pedestal before the first joint) is on no moving
// body either, for both backends.
TEST(Payload, ALinkFixedToTheBaseCarriesNoPayload) {
  std::vector<std::unique_ptr<RobotModel>> models;
  models.push_back(NativeModel::from_string(kMixedUrdf, "base", "ee").clone());
  models.push_back(KdlModel::from_string(kMixedUrdf, "base", "ee").clone());
  Payload p;
  p.mass = 1.0;
  for (auto& m : models) {
    SCOPED_TRACE(m->backend());
    EXPECT_EQ(m->set_payload(m->find_frame("pedestal"), p),
              PayloadStatus::frame_not_on_moving_body);
    EXPECT_EQ(m->payload_frame(), -1);
    EXPECT_EQ(m->set_payload(m->find_frame("upper"), p), PayloadStatus::ok);
  }
}

// Accepted edge cases: a point mass, a thin rod (a zero principal moment that a
// rotation turns into rounding-level negative eigenvalues).
TEST(Payload, CheckAcceptsPointMassesAndThinRods) {
  std::mt19937 rng(16);
  Payload point;
  point.mass = 2.0;
  point.com << 0.01, 0.02, 0.03;
  EXPECT_EQ(check_payload(point), PayloadStatus::ok);
  EXPECT_EQ(check_payload(Payload()), PayloadStatus::ok);
  for (int i = 0; i < 100; ++i) {
    Payload rod = point;
    const Eigen::Matrix3d R = random_rotation(rng);
    rod.inertia_com = R * Eigen::Vector3d(0.01, 0.01, 0.0).asDiagonal() * R.transpose();
    EXPECT_EQ(check_payload(rod), PayloadStatus::ok) << rod.inertia_com;
  }
  EXPECT_STREQ(to_string(PayloadStatus::ok), "ok");
}

TEST(Payload, ThePlanarArmDoesNotSupportPayloads) {
  auto arm = fig4_arm();
  Payload p;
  p.mass = 1.0;
  EXPECT_FALSE(arm->supports_payload());
  EXPECT_EQ(arm->set_payload(arm->find_frame("ee"), p), PayloadStatus::unsupported);
  EXPECT_EQ(arm->set_payload(-1, p), PayloadStatus::unsupported);  // checked first
  EXPECT_EQ(arm->payload_frame(), -1);
  arm->clear_payload();
}

// ------------------------------------------------------------ (d) frame offsets
// A payload on a frame added with add_frame() (two levels: a rotated,
// translated "tool" on a link and a rotated "tcp" on it) equals the URDF in
// which those frames are fixed links and "tcp" carries the payload as its
// <inertial>: urdfdom's rpy and the backends' lumping are the reference. On the
// tool link and on a middle link (link4).
TEST(Payload, OnAnAddedFrameHonoursItsOffsets) {
  std::mt19937 rng(17);
  const Eigen::Vector3d tool_xyz(0.03, -0.02, 0.11), tool_rpy(0.4, -0.7, 1.1);
  const Eigen::Vector3d tcp_xyz(-0.01, 0.05, 0.04), tcp_rpy(-1.2, 0.3, 0.5);
  Errors native_vs_native, native_vs_kdl, kdl_vs_kdl;
  for (const char* parent : {"ee", "link4"}) {
    SCOPED_TRACE(parent);
    for (int trial = 0; trial < 3; ++trial) {
      const Payload p = random_payload(rng);
      const std::string urdf = with_payload_link(read_file(robot_path("iiwa14")), parent, tool_xyz,
                                                 tool_rpy, tcp_xyz, tcp_rpy, p);
      NativeModel native_ref = NativeModel::from_string(urdf, "base", "ee");
      KdlModel kdl_ref = KdlModel::from_string(urdf, "base", "ee");
      NativeModel native(robot_path("iiwa14"), "base", "ee");
      KdlModel kdl(robot_path("iiwa14"), "base", "ee");
      for (RobotModel* m : {static_cast<RobotModel*>(&native), static_cast<RobotModel*>(&kdl)}) {
        m->add_frame("tool", parent, offset(tool_xyz, tool_rpy));
        const int tcp = m->add_frame("tcp", "tool", offset(tcp_xyz, tcp_rpy));
        ASSERT_EQ(m->set_payload(tcp, p), PayloadStatus::ok);
        EXPECT_EQ(m->payload_frame(), tcp);
      }
      expect_same_dynamics(native, native_ref, rng, 20, native_vs_native);
      expect_same_dynamics(native, kdl_ref, rng, 20, native_vs_kdl);
      expect_same_dynamics(kdl, kdl_ref, rng, 20, kdl_vs_kdl);
    }
  }
  native_vs_native.print("offset frame: native + payload vs native of the URDF");
  native_vs_kdl.print("offset frame: native + payload vs KDL of the URDF");
  kdl_vs_kdl.print("offset frame: KDL + payload vs KDL of the URDF");
}

}  // namespace
}  // namespace hitrack::test
