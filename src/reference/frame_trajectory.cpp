#include "hitrack/reference/frame_trajectory.hpp"

#include "hitrack/math/smooth_step.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hitrack {

namespace {

bool is_rotation(const Eigen::Matrix3d& r) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
         std::abs(r.determinant() - 1.0) < 1e-9;
}

}  // namespace

FrameTrajectory::FrameTrajectory(const Eigen::Matrix3d& start_rotation,
                                 std::vector<AxisRotation> rotations,
                                 const Eigen::Vector3d& position)
    : start_rotation_(start_rotation), rotations_(std::move(rotations)) {
  circle_.centre = position;
  circle_.radius = 0.0;
  if (!position.allFinite())
    throw std::invalid_argument("FrameTrajectory: the position is not finite");
  check();
}

FrameTrajectory::FrameTrajectory(const Eigen::Matrix3d& start_rotation,
                                 std::vector<AxisRotation> rotations, const CirclePath& circle)
    : start_rotation_(start_rotation),
      rotations_(std::move(rotations)),
      on_circle_(true),
      circle_(circle) {
  if (!circle.centre.allFinite() || !std::isfinite(circle.start_angle) ||
      !std::isfinite(circle.start) || !std::isfinite(circle.angular_speed))
    throw std::invalid_argument(
        "FrameTrajectory: the circle's centre, start angle, start time "
        "and angular speed must be finite");
  if (!(circle.radius > 0.0) || !std::isfinite(circle.radius))
    throw std::invalid_argument("FrameTrajectory: expected a circle radius > 0, got " +
                                std::to_string(circle.radius));
  if (!(circle.ramp >= 0.0) || !std::isfinite(circle.ramp))
    throw std::invalid_argument("FrameTrajectory: expected a ramp >= 0 s, got " +
                                std::to_string(circle.ramp));
  check();
}

void FrameTrajectory::check() const {
  if (!is_rotation(start_rotation_))
    throw std::invalid_argument(
        "FrameTrajectory: the start orientation is not a rotation (orthonormal, det +1)");
  for (std::size_t k = 0; k < rotations_.size(); ++k) {
    const AxisRotation& r = rotations_[k];
    const std::string which = "FrameTrajectory: rotation " + std::to_string(k) + ": ";
    if (!r.axis.allFinite() || !(r.axis.norm() > 1e-12))
      throw std::invalid_argument(which + "expected a nonzero finite axis");
    if (!std::isfinite(r.angle) || !std::isfinite(r.start) || !std::isfinite(r.end))
      throw std::invalid_argument(which + "angle, start and end must be finite");
    if (!(r.end > r.start))
      throw std::invalid_argument(which + "expected end > start, got start " +
                                  std::to_string(r.start) + " s and end " + std::to_string(r.end) +
                                  " s");
  }
}

void FrameTrajectory::circle_angle(double t, double& theta, double& theta_dot,
                                   double& theta_ddot) const {
  const CirclePath& c = circle_;
  theta = c.start_angle;
  theta_dot = theta_ddot = 0.0;
  if (!on_circle_ || t <= c.start) return;
  const double elapsed = t - c.start;
  if (c.ramp > 0.0 && elapsed < c.ramp) {
    // θ̇ = ω s(u); θ = θ₀ + ω T_r S(u) with S = ∫s = 2.5u⁴ − 3u⁵ + u⁶
    const double u = elapsed / c.ramp;
    const SmoothStep step = smooth_step(u);
    theta = c.start_angle + c.angular_speed * c.ramp * u * u * u * u * (2.5 + u * (-3.0 + u));
    theta_dot = c.angular_speed * step.s;
    theta_ddot = c.angular_speed * step.ds / c.ramp;
    return;
  }
  // after the ramp (∫₀¹ s = 1/2)
  theta = c.start_angle + c.angular_speed * (0.5 * c.ramp + (elapsed - c.ramp));
  theta_dot = c.angular_speed;
}

void FrameTrajectory::evaluate(double t, FrameSample& out) const {
  // orientation: product of the axis rotations, accumulating ω and ω̇
  Eigen::Matrix3d W = start_rotation_;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), omega_dot = Eigen::Vector3d::Zero();
  for (const AxisRotation& r : rotations_) {
    const double T = r.end - r.start;
    const SmoothStep step = smooth_step((t - r.start) / T);
    const double s = step.s;
    const Eigen::Vector3d axis = r.axis.normalized();
    const Eigen::Vector3d world_axis = W * axis;
    const double rate = r.angle * step.ds / T, acceleration = r.angle * step.dds / (T * T);
    omega_dot += world_axis * acceleration + omega.cross(world_axis) * rate;
    omega += world_axis * rate;
    W = W * Eigen::AngleAxisd(r.angle * s, axis).toRotationMatrix();
  }
  out.rotation = W;
  out.angular_velocity = omega;
  out.angular_acceleration = omega_dot;

  // position: fixed point or circle
  if (!on_circle_) {
    out.position = circle_.centre;
    out.velocity.setZero();
    out.acceleration.setZero();
    return;
  }
  double theta, theta_dot, theta_ddot;
  circle_angle(t, theta, theta_dot, theta_ddot);
  const double r = circle_.radius, c = std::cos(theta), s = std::sin(theta);
  out.position = circle_.centre + Eigen::Vector3d(r * c, r * s, 0.0);
  out.velocity = Eigen::Vector3d(-r * s * theta_dot, r * c * theta_dot, 0.0);
  out.acceleration = Eigen::Vector3d(-r * s * theta_ddot - r * c * theta_dot * theta_dot,
                                     r * c * theta_ddot - r * s * theta_dot * theta_dot, 0.0);
}

}  // namespace hitrack
