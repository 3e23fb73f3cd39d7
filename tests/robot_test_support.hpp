#pragma once
// Helpers of the tests of the URDF backends, the MuJoCo plant and model-check,
// and two test robots with what the project's robot files lack.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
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

/// The axial vector of the skew-symmetric part of s.
inline Eigen::Vector3d vee(const Eigen::Matrix3d& s) {
  return 0.5 * Eigen::Vector3d(s(2, 1) - s(1, 2), s(0, 2) - s(2, 0), s(1, 0) - s(0, 1));
}

/// robots/<name>.urdf of the source tree.
inline std::string robot_path(const std::string& name) {
  return std::string(HITRACK_SOURCE_DIR) + "/robots/" + name + ".urdf";
}

/// A temporary folder of this process: ctest runs the tests of one binary as
/// parallel processes, which must not share file names.
inline std::string process_temp_dir() {
  const std::string dir = ::testing::TempDir() + "hitrack_test_" + std::to_string(::getpid()) + "/";
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` to a file in this process's temporary folder; returns its path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = process_temp_dir() + name;
  std::ofstream(path) << text;
  return path;
}

// A three-joint test robot with what the project's files lack: a prismatic
// joint, joint origins with general rpy, an inertial frame rotated against its
// link, a fixed off-chain sensor link with mass, a fixed link in the middle of
// the chain and a link beyond the tip.
inline const char* const kRprUrdf = R"(<?xml version="1.0"?>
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

// A test chain with what the project's robots lack: a fixed link between the
// base and the first joint, a prismatic joint, general rpy on joint and
// inertial origins, non-axis-aligned joint axes, a massive fixed link in the
// middle of the chain, a massive off-chain sensor, and a link beyond the tip.
inline const char* const kMixedUrdf = R"(<?xml version="1.0"?>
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

/// `xml` with the first `from` replaced by `to`, for the bad-input cases; fails
/// the test if `from` is not there (the case would test nothing).
inline std::string replaced(std::string xml, const std::string& from, const std::string& to) {
  const std::size_t pos = xml.find(from);
  EXPECT_NE(pos, std::string::npos) << "'" << from << "' not in the URDF";
  if (pos != std::string::npos) xml.replace(pos, from.size(), to);
  return xml;
}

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
