#pragma once
// A desired motion of one frame (orientation and position) with its exact
// first and second time derivatives: the Cartesian description of the paper's
// second experiment (Section VII, Fig. 6), from which the joint trajectory q_d
// and hence every task reference is derived (ik_joint_trajectory.hpp).
//
// Orientation: a start rotation followed by rotations about fixed axes, each
// with quintic timing α_k(t) = angle_k · s((t − t0_k)/(t1_k − t0_k)),
// s(u) = 10u³ − 15u⁴ + 6u⁵ (rest at both ends):
//   R(t) = R_start · Rot(a_1, α_1(t)) · … · Rot(a_K, α_K(t))
// with each axis a_k in the frame reached after the rotations before it (a body
// axis). With W_k = R_start Rot(a_1, α_1) ⋯ Rot(a_{k−1}, α_{k−1}), the
// world-frame angular velocity and acceleration are
//   ω = Σ_k W_k a_k α̇_k,   ω̇ = Σ_k (W_k a_k α̈_k + ω_{<k} × W_k a_k α̇_k),
//   ω_{<k} = Σ_{j<k} W_j a_j α̇_j   (since d/dt (W_k v) = ω_{<k} × W_k v).
//
// Position: a fixed point, or a horizontal circle (centre c, radius r, angle θ
// counter-clockwise about +z from +x) traversed from `start` at angular speed
// ω_c, reached after a smooth ramp of length T_r (θ̇ = ω_c s(u), u = (t −
// start)/T_r, so θ̈ is continuous and the start has no jerk of the reference):
//   p = c + r (cos θ, sin θ, 0),   ṗ = r θ̇ (−sin θ, cos θ, 0),
//   p̈ = r θ̈ (−sin θ, cos θ, 0) − r θ̇² (cos θ, sin θ, 0).
// The height c_z is constant.
//
// evaluate() is real-time safe (no allocation, no throw).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace hitrack {

/// Pose, twist and acceleration of a frame at one instant (world coordinates).
struct FrameSample {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

/// One rotation of the orientation path: `angle` (rad) about the unit body
/// `axis`, with quintic timing from `start` to `end` (s).
struct AxisRotation {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double angle = 0.0;
  double start = 0.0;
  double end = 1.0;
};

/// The circle of the position path (see the header comment).
struct CirclePath {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // c_x, c_y and the height c_z
  double radius = 0.1;                               // m, > 0
  double start_angle = 0.0;                          // θ at and before `start`, rad
  double start = 0.0;                                // s
  double angular_speed = 0.0;                        // ω_c, rad/s (either sign)
  double ramp = 0.0;                                 // T_r ≥ 0, s (0: a step in θ̇)
};

/// A frame's orientation and position path (see the header comment). The
/// accessors are real-time safe.
class FrameTrajectory {
 public:
  /// A fixed point `position` (no circle).
  /// @param start_rotation  R_start, world ← frame (orthonormal, det +1).
  /// @param rotations       the axis rotations, in order.
  /// @param position        the point, m, world coordinates.
  /// @throws std::invalid_argument for a start rotation that is not a rotation,
  ///         a zero or non-finite axis, an angle, start or end that is not
  ///         finite, an end not after its start, or a non-finite position.
  /// @setup
  FrameTrajectory(const Eigen::Matrix3d& start_rotation, std::vector<AxisRotation> rotations,
                  const Eigen::Vector3d& position);
  /// On a circle.
  /// @param start_rotation  R_start, world ← frame (orthonormal, det +1).
  /// @param rotations       the axis rotations, in order.
  /// @param circle          centre (m), radius (m, > 0), start angle (rad), start
  ///                        time (s), angular speed (rad/s), ramp (s, ≥ 0).
  /// @throws std::invalid_argument as above, and for a non-finite centre, start
  ///         angle, start time or speed, a radius ≤ 0 or a negative ramp.
  /// @setup
  FrameTrajectory(const Eigen::Matrix3d& start_rotation, std::vector<AxisRotation> rotations,
                  const CirclePath& circle);

  /// The sample at time t.
  /// @param t    time, s.
  /// @param out  output: rotation, ω, ω̇ (rad/s, rad/s²), p, ṗ, p̈ (m, m/s, m/s²).
  /// @realtime
  void evaluate(double t, FrameSample& out) const;

  const Eigen::Matrix3d& start_rotation() const { return start_rotation_; }
  const std::vector<AxisRotation>& rotations() const { return rotations_; }
  bool on_circle() const { return on_circle_; }
  const CirclePath& circle() const { return circle_; }
  /// θ(t), θ̇(t), θ̈(t) of the circle (0 rates for a fixed point).
  /// @param t           time, s.
  /// @param theta       output θ, rad.
  /// @param theta_dot   output θ̇, rad/s.
  /// @param theta_ddot  output θ̈, rad/s².
  /// @realtime
  void circle_angle(double t, double& theta, double& theta_dot, double& theta_ddot) const;

 private:
  void check() const;
  Eigen::Matrix3d start_rotation_;
  std::vector<AxisRotation> rotations_;
  bool on_circle_ = false;
  CirclePath circle_;
};

}  // namespace hitrack
