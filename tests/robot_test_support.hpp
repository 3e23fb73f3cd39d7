#pragma once
// Helpers of the tests of the URDF backends, the MuJoCo plant and model-check,
// and two test robots with what the project's robot files lack.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/model/robot_model.hpp"
#include "test_support.hpp"

namespace hitrack::test {

/// Joint positions drawn uniformly within the model's limits (±π where a joint
/// has none).
inline Eigen::VectorXd random_joint_positions(std::mt19937& rng, const RobotModel& m) {
  Eigen::VectorXd q(m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    double lo = m.position_lower()(i), hi = m.position_upper()(i);
    if (!std::isfinite(lo)) lo = -M_PI;
    if (!std::isfinite(hi)) hi = M_PI;
    q(i) = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

/// robots/<name>.urdf of the source tree.
inline std::string robot_path(const std::string& name) {
  return std::string(HITRACK_SOURCE_DIR) + "/robots/" + name + ".urdf";
}

/// A temporary folder of this process: ctest runs the tests of one binary as
/// parallel processes, which must not share file names. It is removed when the
/// process exits normally.
inline std::string process_temp_dir() {
  struct Folder {
    std::string path;
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder{::testing::TempDir() + "hitrack_test_" + std::to_string(::getpid()) +
                             "/"};
  std::filesystem::create_directories(folder.path);
  return folder.path;
}

/// Writes `text` to a file in this process's temporary folder; returns its path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = process_temp_dir() + name;
  std::ofstream(path) << text;
  return path;
}

/// An <origin>: xyz and rpy as URDF text, rpy left out where empty.
struct UrdfOrigin {
  std::string xyz, rpy;
};

/// A link's <inertial>: its frame, the mass and "ixx iyy izz ixy ixz iyz".
struct UrdfInertial {
  UrdfOrigin origin;
  std::string mass, inertia;
};

/// A joint of a test URDF and the child link it carries. A fixed joint has no
/// axis; an empty limit ("lower upper effort velocity") leaves <limit> out; a
/// child without an inertial is a bare link.
struct UrdfJoint {
  std::string name, type, parent, child;
  UrdfOrigin origin;
  std::string axis, limit;
  std::optional<UrdfInertial> inertial;

  static UrdfJoint moving(const std::string& name, const std::string& type,
                          const std::string& parent, const std::string& child,
                          const UrdfOrigin& origin, const std::string& axis,
                          const std::string& limit, const UrdfInertial& inertial) {
    return {name, type, parent, child, origin, axis, limit, inertial};
  }
  static UrdfJoint fixed(const std::string& name, const std::string& parent,
                         const std::string& child, const UrdfOrigin& origin,
                         const std::optional<UrdfInertial>& inertial = std::nullopt) {
    return {name, "fixed", parent, child, origin, "", "", inertial};
  }
};

/// The URDF text of the robot `name`: `root`, then each joint followed by its
/// child link, one element a line or two; `head` (e.g. a <mujoco> block) goes
/// before the root link.
inline std::string chain_urdf(const std::string& name, const std::string& root,
                              const std::vector<UrdfJoint>& joints, const std::string& head = "") {
  const auto origin = [](const UrdfOrigin& o) {
    return "<origin xyz=\"" + o.xyz + "\"" + (o.rpy.empty() ? "" : " rpy=\"" + o.rpy + "\"") + "/>";
  };
  // `keys` paired with the whitespace-separated `values`, as XML attributes
  const auto attributes = [](const std::vector<std::string>& keys, const std::string& values) {
    std::istringstream in(values);
    std::string out, value;
    for (const std::string& key : keys) {
      in >> value;
      out += " " + key + "=\"" + value + "\"";
    }
    return out;
  };
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"" + name + "\">\n" + head;
  xml += "  <link name=\"" + root + "\"/>\n";
  for (const UrdfJoint& j : joints) {
    xml += "  <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n";
    xml += "    <parent link=\"" + j.parent + "\"/><child link=\"" + j.child + "\"/>";
    if (j.type == "fixed") {
      xml += origin(j.origin) + "\n";
    } else {
      xml += "\n    " + origin(j.origin) + "<axis xyz=\"" + j.axis + "\"/>\n";
      if (!j.limit.empty())
        xml +=
            "    <limit" + attributes({"lower", "upper", "effort", "velocity"}, j.limit) + "/>\n";
    }
    xml += "  </joint>\n";
    if (!j.inertial) {
      xml += "  <link name=\"" + j.child + "\"/>\n";
      continue;
    }
    const UrdfInertial& i = *j.inertial;
    xml += "  <link name=\"" + j.child + "\">\n";
    xml += "    <inertial>" + origin(i.origin) + "<mass value=\"" + i.mass + "\"/>\n";
    xml += "      <inertia" + attributes({"ixx", "iyy", "izz", "ixy", "ixz", "iyz"}, i.inertia) +
           "/></inertial>\n";
    xml += "  </link>\n";
  }
  return xml + "</robot>\n";
}

// A three-joint test robot with what the project's files lack: a prismatic
// joint, joint origins with general rpy, an inertial frame rotated against its
// link, a fixed off-chain sensor link with mass, a fixed link in the middle of
// the chain and a link beyond the tip.
inline const std::string kRprUrdf = chain_urdf(
    "rpr", "base",
    {UrdfJoint::moving(
         "j1", "revolute", "base", "a", {"0.1 -0.05 0.3", "0.3 -0.2 0.7"}, "0 0.6 0.8", "-2 2 50 2",
         {{"0.05 0.1 0.2", "0.4 0.1 -0.3"}, "2.5", "0.03 0.05 0.04 0.002 -0.001 0.003"}),
     UrdfJoint::moving("j2", "prismatic", "a", "b", {"0 0.2 0.25", "-0.5 0.2 0.1"}, "1 0 0",
                       "-0.3 0.4 200 1", {{"0.1 0 0.05", "0 0 0"}, "1.5", "0.01 0.02 0.015 0 0 0"}),
     UrdfJoint::fixed("sensor_mount", "b", "sensor", {"0.05 0.05 0.1", "1.0 0 0.5"},
                      UrdfInertial{{"0.01 0 0", "0 0 0"}, "0.4", "0.001 0.002 0.0015 0 0 0"}),
     UrdfJoint::fixed("b_to_c", "b", "c", {"0.2 0 0", "0 0.3 0"}),
     UrdfJoint::moving("j3", "continuous", "c", "d", {"0 0 0.1", "0.2 0.1 0"}, "0 0 1", "",
                       {{"0 0.05 0.1", "0.2 0 0"}, "0.8", "0.004 0.005 0.003 0 0 0"}),
     UrdfJoint::fixed("tool", "d", "ee", {"0 0 0.15", "0 0 0"}),
     UrdfJoint::fixed("beyond", "ee", "marker", {"0.02 0 0", "0 0 0"})});

// A test chain with what the project's robots lack: a fixed link between the
// base and the first joint, a prismatic joint, general rpy on joint and
// inertial origins, non-axis-aligned joint axes, a massive fixed link in the
// middle of the chain, a massive off-chain sensor, and a link beyond the tip.
inline const std::string kMixedUrdf = chain_urdf(
    "mixed", "base",
    {UrdfJoint::fixed("pedestal_mount", "base", "pedestal", {"0.02 0.01 0.15", "0 0 0.4"},
                      UrdfInertial{{"0 0 0.05", ""}, "4.0", "0.02 0.02 0.01 0 0 0"}),
     UrdfJoint::moving(
         "shoulder", "revolute", "pedestal", "upper", {"0.05 -0.03 0.2", "0.2 -0.3 0.6"},
         "0.3 0.4 0.866", "-2.5 2.5 80 2",
         {{"0.04 0.12 0.18", "0.3 0.2 -0.4"}, "2.2", "0.031 0.048 0.037 0.003 -0.002 0.004"}),
     UrdfJoint::moving("slide", "prismatic", "upper", "carriage",
                       {"0.01 0.22 0.3", "-0.4 0.25 0.15"}, "0.8 0 0.6", "-0.25 0.35 300 1",
                       {{"0.08 0.01 0.04", "0.1 0 0"}, "1.3", "0.012 0.021 0.016 0.001 0 0"}),
     UrdfJoint::fixed(
         "camera_mount", "carriage", "camera", {"0.04 0.06 0.09", "0.9 0.1 0.4"},
         UrdfInertial{{"0.015 0 0.01", "0 0.3 0"}, "0.35", "0.0012 0.0018 0.0016 0 0 0"}),
     UrdfJoint::fixed("spacer_mount", "carriage", "spacer", {"0.18 0 0.02", "0 0.35 0"},
                      UrdfInertial{{"0.03 0 0", ""}, "0.5", "0.001 0.002 0.002 0 0 0"}),
     UrdfJoint::moving(
         "wrist", "continuous", "spacer", "hand", {"0.06 0.01 0.12", "0.15 0.1 -0.2"}, "0 1 0", "",
         {{"0.01 0.04 0.09", "0.25 0 0.1"}, "0.9", "0.0045 0.0052 0.0031 0.0002 0 0"}),
     UrdfJoint::fixed("flange", "hand", "ee", {"0 0.02 0.16", "0 0 0.3"}),
     UrdfJoint::fixed("tcp_offset", "ee", "tcp", {"0.01 0 0.03", ""})});

// Three revolute joints about negative coordinate axes (−z, −x, −y), the one
// kind of axis the project's robots and the mixed chain leave out.
inline const std::string kNegativeAxesUrdf = chain_urdf(
    "negative_axes", "base",
    {UrdfJoint::moving("j1", "revolute", "base", "a", {"0.03 -0.02 0.25", "0.1 -0.2 0.3"}, "0 0 -1",
                       "-2.5 2.5 80 2",
                       {{"0.02 0.05 0.12", "0.2 0 0.1"}, "2.0", "0.03 0.04 0.02 0.002 0 0.001"}),
     UrdfJoint::moving("j2", "revolute", "a", "b", {"0.05 0.1 0.2", "0 0.4 -0.2"}, "-1 0 0",
                       "-2 2 60 2",
                       {{"0.1 0.02 0.03", "0 0.2 0"}, "1.4", "0.012 0.02 0.018 0 0.001 0"}),
     UrdfJoint::moving("j3", "continuous", "b", "c", {"0.25 0 0.05", "0.3 0 0.2"}, "0 -1 0", "",
                       {{"0.04 0.03 0.06", "0 0 0.3"}, "0.7", "0.004 0.006 0.005 0 0 0.0003"}),
     UrdfJoint::fixed("tool", "c", "ee", {"0.1 0.02 0.08", "0 0.2 0"})});

/// Expects `m` to equal the closed-form `closed` (same M, C, g, and pose, J
/// and J̇ of the frames base, link1, link2 and ee) to 1e-12 on random states.
inline void expect_equals_planar_arm(RobotModel& closed, RobotModel& m) {
  const std::vector<std::string> frames{"base", "link1", "link2", "ee"};
  for (const std::string& f : frames) {
    closed.request_frame(closed.find_frame(f));
    m.request_frame(m.find_frame(f));
  }
  std::mt19937 rng(4);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, 2, -M_PI, M_PI),
                          qd = random_vector(rng, 2, -3.0, 3.0);
    closed.update(q, qd);
    m.update(q, qd);
    EXPECT_LT(max_abs(closed.inertia() - m.inertia()), 1e-12);
    EXPECT_LT(max_abs(closed.coriolis() - m.coriolis()), 1e-12);
    EXPECT_LT(max_abs(closed.gravity() - m.gravity()), 1e-12);
    for (const std::string& f : frames) {
      SCOPED_TRACE(f);
      const FrameKinematics& a = closed.frame(closed.find_frame(f));
      const FrameKinematics& b = m.frame(m.find_frame(f));
      EXPECT_LT(max_abs(a.pose.matrix() - b.pose.matrix()), 1e-12);
      EXPECT_LT(max_abs(a.jacobian - b.jacobian), 1e-12);
      EXPECT_LT(max_abs(a.jacobian_dot - b.jacobian_dot), 1e-12);
    }
  }
}

/// Expects `f()` to throw E with a message containing every piece of `parts`.
template <typename E, typename F>
void expect_message(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

}  // namespace hitrack::test
