#pragma once
// Helpers of the tests of the URDF backends, the MuJoCo plant and model-check.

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
