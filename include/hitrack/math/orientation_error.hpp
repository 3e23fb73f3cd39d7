#pragma once
// Chart-free orientation error for reporting (Fig. 7's e_O): the vector part of
// the unit quaternion of the relative rotation between actual and desired.
//
// With R = R_e R_d (world-frame error rotation R_e = R R_dᵀ, axis u, angle θ ∈ [0, π])
// and its quaternion q_e = (cos θ/2, u sin θ/2), the sign chosen so that the
// scalar part is ≥ 0 (the shorter of the two quaternions of R_e):
//   e_O = u sin(θ/2),   |e_O| = sin(θ/2) ∈ [0, 1],
// zero iff R = R_d, independent of any Euler chart (so it stays meaningful at
// chart singularities, where the tasks' own errors x ⊖ x_d do not). For small
// errors, R = exp([δθ]×) R_d gives e_O ≈ δθ/2, with the sign of x − x_d.
// The body-frame error R_dᵀ R has the same angle and norm; its vector part is
// R_dᵀ e_O.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hitrack {

/// e_O for rotation matrices.
/// @param rotation          R, world ← frame.
/// @param rotation_desired  R_d, world ← desired frame.
/// @pre Both are orthonormal with determinant +1 (not checked).
/// @realtime
Eigen::Vector3d orientation_error(const Eigen::Matrix3d& rotation,
                                  const Eigen::Matrix3d& rotation_desired);
/// e_O for unit quaternions (either sign of each).
/// @param rotation          q of R.
/// @param rotation_desired  q of R_d.
/// @pre Both have unit norm (not checked).
/// @realtime
Eigen::Vector3d orientation_error(const Eigen::Quaterniond& rotation,
                                  const Eigen::Quaterniond& rotation_desired);
/// θ ∈ [0, π], the angle of R R_dᵀ (= 2 asin |e_O|, computed without the asin).
/// @param rotation          R.
/// @param rotation_desired  R_d.
/// @pre Both are rotation matrices (not checked).
/// @realtime
double orientation_error_angle(const Eigen::Matrix3d& rotation,
                               const Eigen::Matrix3d& rotation_desired);

}  // namespace hitrack
