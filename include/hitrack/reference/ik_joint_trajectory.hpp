#pragma once
// Compatible posture references (footnote 3) generated offline: a joint
// trajectory q_d(t) that realises a frame trajectory (frame_trajectory.hpp),
// computed by hierarchical inverse kinematics — the hierarchy of Section IV-A
// at velocity level (hitrack::Hierarchy with the metric E or M) — integrated
// with error correction and stored as a quintic Hermite trajectory with exact
// q̇_d, q̈_d (hermite_joint_trajectory.hpp). Every task reference mapped from it
// is then consistent with every other (x(q_d) = x_d for all of x₁ … x₇ of the
// paper's second experiment), so the configuration error can converge too.
//
// The velocity-level stack: task 1 the frame's pose (6 rows: linear, angular),
// task 2 the joints (posture q_rest). With the hierarchy's J̄⁺, T (15):
//   u₁ = [ṗ_d + K (p_d − p);  ω_d + K log(R_d Rᵀ)],   u₂ = K_q (q_rest − q)
//   q̇ = J̄⁺ T⁻¹ u       (the velocity version of v_d = Π T⁻¹ ẋ_d, J̄⁺Π = J̄⁺)
// The pose task has priority; the posture only uses its null space. At t₀ the
// pose is first solved statically (Gauss–Newton steps of the same law), so
// q_d(t₀) lies on the path. The law is integrated with RK4 at `dt`; every
// `sample_interval` the sample (q, q̇ = law, q̈ = d/dt law along the flow,
// central difference with step 1e−5 s) is stored. The residual pose error of
// the samples is reported (the interpolant is C² and exact in itself; only its
// distance to the frame path depends on the integration).
#include <Eigen/Core>
#include <memory>
#include <string>
#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/frame_trajectory.hpp"
#include "hitrack/reference/hermite_joint_trajectory.hpp"

namespace hitrack {

struct IkTrajectorySettings {
  double start_time = 0.0;
  double duration = 1.0;          // s, > 0
  double dt = 1e-3;               // integration step, s
  double sample_interval = 0.01;  // s, a multiple of dt
  double gain = 50.0;             // K of the pose error correction, 1/s
  double posture_gain = 5.0;      // K_q, 1/s
  double svd_threshold = 1e-3;    // ε of the velocity-level hierarchy
  bool inertia_weighted = false;  // metric M instead of E
  int static_iterations = 500;    // Gauss–Newton steps at t₀
};

struct IkTrajectoryResult {
  std::shared_ptr<HermiteJointTrajectory> trajectory;
  /// Largest pose error of the samples against the frame path: position (m)
  /// and rotation angle (rad), and the static solve's final errors.
  double max_position_error = 0.0, max_orientation_error = 0.0;
  double initial_position_error = 0.0, initial_orientation_error = 0.0;
  /// Smallest distance of a sample to a joint limit (rad; +inf without limits).
  double min_joint_limit_margin = 0.0;
};

/// Generates q_d for `frame` of `model` (cloned; the frame is requested on the
/// clone).
/// @param model     the robot model (n joints).
/// @param frame     the frame that follows `path`.
/// @param path      the frame trajectory (read during the call only).
/// @param seed      starts the static solve at t₀, size n.
/// @param posture   q_rest, size n.
/// @param settings  timing (s), gains (1/s), ε, metric, Gauss–Newton steps.
/// @return the trajectory and its residual errors.
/// @throws std::invalid_argument for wrong sizes, a duration, dt or gain that
///         is not > 0, a sample interval below dt or not a multiple of it, a
///         negative posture gain or SVD threshold, an unknown frame, or an
///         integration that produces non-finite values.
/// @setup
IkTrajectoryResult generate_ik_trajectory(const RobotModel& model, const std::string& frame,
                                          const FrameTrajectory& path, const Eigen::VectorXd& seed,
                                          const Eigen::VectorXd& posture,
                                          const IkTrajectorySettings& settings);

}  // namespace hitrack
