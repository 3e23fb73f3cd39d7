#include "hitrack/math/orientation_error.hpp"

#include <cmath>

namespace hitrack {

Eigen::Vector3d orientation_error(const Eigen::Quaterniond& rotation,
                                  const Eigen::Quaterniond& rotation_desired) {
  // q_e = q q_d*, the quaternion of R R_dᵀ
  const Eigen::Quaterniond e = rotation * rotation_desired.conjugate();
  return e.w() >= 0.0 ? Eigen::Vector3d(e.vec()) : Eigen::Vector3d(-e.vec());
}

Eigen::Vector3d orientation_error(const Eigen::Matrix3d& rotation,
                                  const Eigen::Matrix3d& rotation_desired) {
  // Eigen converts with Shepperd's method (it pivots on the largest of the trace
  // and the diagonal), so the result is accurate for every angle, θ = π included
  const Eigen::Quaterniond e(Eigen::Matrix3d(rotation * rotation_desired.transpose()));
  return e.w() >= 0.0 ? Eigen::Vector3d(e.vec()) : Eigen::Vector3d(-e.vec());
}

double orientation_error_angle(const Eigen::Matrix3d& rotation,
                               const Eigen::Matrix3d& rotation_desired) {
  const Eigen::Quaterniond e(Eigen::Matrix3d(rotation * rotation_desired.transpose()));
  return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w()));
}

}  // namespace hitrack
