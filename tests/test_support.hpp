#pragma once
// Shared helpers of the test suite: random planar arms and stacks, and central
// differences along the motion (q, t) ↦ (q + h q̇, t + h).

#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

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

/// Central difference of a matrix-valued function of (q, t) along (q̇, 1).
inline Eigen::MatrixXd central_difference(
    const std::function<Eigen::MatrixXd(const Eigen::VectorXd&, double)>& f,
    const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double t, double h = 1e-6) {
  return (f(q + h * qd, t + h) - f(q - h * qd, t - h)) / (2.0 * h);
}

inline double max_abs(const Eigen::MatrixXd& A) { return A.size() ? A.cwiseAbs().maxCoeff() : 0.0; }

}  // namespace hitrack::test
