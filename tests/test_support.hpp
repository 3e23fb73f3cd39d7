#pragma once
// Shared helpers of the test suite: random planar arms and stacks, random
// rotations, central differences along the motion (q, t) ↦ (q + h q̇, t + h),
// and the Fig. 4 arm and run summaries as the scenario files and the recorder
// write them.

#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "hitrack/control/controller.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace hitrack::test {

inline Eigen::VectorXd random_vector(std::mt19937& rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

inline Eigen::MatrixXd random_matrix(std::mt19937& rng, int r, int c) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) A(i, j) = g(rng);
  return A;
}

/// A rotation drawn uniformly (a normalised Gaussian quaternion).
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng)).normalized())
      .toRotationMatrix();
}

/// The axial vector of the skew-symmetric part of s (a = vee(S) for a
/// skew-symmetric S).
inline Eigen::Vector3d vee(const Eigen::Matrix3d& s) {
  return 0.5 * Eigen::Vector3d(s(2, 1) - s(1, 2), s(0, 2) - s(2, 0), s(1, 0) - s(0, 1));
}

/// A planar arm with n links of random but physical parameters.
inline std::shared_ptr<PlanarArm> random_planar_arm(std::mt19937& rng, int n,
                                                    double gravity = 9.81) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PlanarArmParameters p;
  p.gravity = gravity;
  for (int k = 0; k < n; ++k) {
    PlanarLink l;
    l.length = 0.2 + 0.4 * u(rng);
    l.mass = 0.5 + 3.0 * u(rng);
    l.com_x = l.length * (0.2 + 0.6 * u(rng));
    l.com_y = 0.05 * (u(rng) - 0.5);
    l.inertia_zz = l.mass * l.length * l.length / 12.0 * (0.5 + u(rng));
    p.links.push_back(l);
  }
  return std::make_shared<PlanarArm>(p);
}

/// The arm of the Fig. 4 scenarios.
inline std::shared_ptr<PlanarArm> fig4_arm() {
  PlanarArmParameters p;
  p.links = {PlanarLink{0.5, 3.0, 0.25, 0.0, 0.0625}, PlanarLink{0.5, 2.0, 0.25, 0.0, 2.0 / 48.0}};
  return std::make_shared<PlanarArm>(p);
}

/// The arm of fig4_arm() as the `robot:` section of a scenario file.
inline std::string fig4_arm_yaml() {
  return "robot:\n"
         "  planar:\n"
         "    links:\n"
         "      - {length: 0.5, mass: 3.0, com: 0.25, inertia: 0.0625}\n"
         "      - {length: 0.5, mass: 2.0, com: 0.25, inertia: 0.041666666666666664}\n";
}

/// Expects the summary.json `s` to be that of a completed run of `scenario`
/// with the hierarchical controller, the decoupled law and the model plant at
/// dt = 1 ms.
inline void expect_completed_run_summary(const nlohmann::json& s, const std::string& scenario) {
  EXPECT_EQ(s["scenario"], scenario);
  EXPECT_EQ(s["controller"], "hierarchical");
  EXPECT_EQ(s["law"], "decoupled");
  EXPECT_EQ(s["plant"], "model");
  EXPECT_EQ(s["completed"], true);
  EXPECT_TRUE(s["diverged_at"].is_null());
  EXPECT_TRUE(s["stop_reason"].is_null());
  EXPECT_DOUBLE_EQ(s["dt"].get<double>(), 0.001);
}

/// Central difference of a matrix-valued function of (q, t) along (q̇, 1).
inline Eigen::MatrixXd central_difference(
    const std::function<Eigen::MatrixXd(const Eigen::VectorXd&, double)>& f,
    const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double t, double h = 1e-6) {
  return (f(q + h * qd, t + h) - f(q - h * qd, t - h)) / (2.0 * h);
}

inline double max_abs(const Eigen::MatrixXd& A) { return A.size() ? A.cwiseAbs().maxCoeff() : 0.0; }

/// The text of the file at `path` (empty if it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// `text` with the first `from` replaced by `to`; fails the test if `from` is
/// not there (the case built from it would test nothing).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "'" << from << "' not in the text";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

}  // namespace hitrack::test
