#pragma once
// What a real torque loop adds between the controller and the robot, for
// robustness studies (docs/robustness.md); all of it is off by default, and
// none of it is known to the controller:
//   - measurement noise: the controller reads q + n_q, q̇ + n_q̇ with
//     independent zero-mean Gaussian samples per joint and step (seeded, so a
//     run is reproducible), while the observer and the guards see the true state;
//   - actuation delay: τ computed at t_k is applied over [t_{k+d}, t_{k+d+1});
//     before the first command has travelled, the drive holds the first one;
//   - torque saturation: the drive clips each applied τ_j to ±τ_max,j (the
//     URDF effort limits, as a drive does), after the delay;
//   - pushes: a force on a body of the plant (world frame, at the body's centre
//     of mass) over a time window; only plants that can apply external forces
//     (MujocoPlant) accept them.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hitrack {

/// A constant force on one body of the plant over [start, start + duration).
struct ExternalPush {
  /// The body (URDF link) pushed, e.g. "ee".
  std::string body;
  /// Force in the world frame, N.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  /// Start time and duration, s.
  double start = 0.0;
  double duration = 0.0;
  /// True for the step at t, whose torque is held over [t, t + dt).
  bool active_at(double t) const { return t >= start && t < start + duration; }
};

/// The longest actuation delay simulate() accepts, in control periods (its
/// buffer holds d + 1 commands; real delays are a few periods).
inline constexpr int kMaxActuationDelay = 1000;

/// The disturbances of the loop (see the header comment); default: none.
struct LoopDisturbances {
  /// 0 ≤ d ≤ kMaxActuationDelay control periods between computing τ and applying it.
  int actuation_delay = 0;
  /// Standard deviations of the measurement noise on q (rad) and q̇ (rad/s).
  double q_noise = 0.0;
  double qd_noise = 0.0;
  /// Seed of the noise generator (std::mt19937_64).
  std::uint64_t noise_seed = 1;
  /// τ_max,j > 0 per joint (+inf: unlimited); empty for no saturation.
  Eigen::VectorXd torque_limit;
  std::vector<ExternalPush> pushes;

  /// True if measurement noise is on.
  bool noisy() const { return q_noise > 0.0 || qd_noise > 0.0; }
};

}  // namespace hitrack
