#pragma once
// A payload: a rigid body (a tool, a grasped object) attached to a frame of the
// robot between control steps, so that M, C and g include it from the next
// update() on (RobotModel::set_payload()).
//
// Its mass properties are given in the frame it is attached to:
//
//   mass          m ≥ 0 (kg); m = 0 means "no payload"
//   com           c, the centre of mass (m), in that frame
//   inertia_com   I_c, the rotational inertia about c (kg m²), in that frame's
//                 axes; symmetric positive semi-definite
//
// The same three numbers describe any rigid body, so the functions below also
// serve the backends: transform_payload() re-expresses one in another frame,
// combine_rigid_bodies() merges two bodies fixed to each other into one (the
// parallel-axis theorem), which is how a backend adds the payload to the body
// that carries it.
//
// Everything here is fixed-size Eigen: nothing allocates or throws, so all of
// it may run in the control thread.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hitrack {

/// Mass properties of a rigid body in one frame (see the header comment).
struct Payload {
  double mass = 0.0;                                      // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // m, in the frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // kg m², about com, frame axes
};

/// The outcome of RobotModel::set_payload() (and of check_payload(), which
/// gives ok or one of the invalid_* values).
enum class PayloadStatus {
  ok,                        ///< set (or cleared, for a zero mass)
  unsupported,               ///< this backend cannot change its inertias at run time
  unknown_frame,             ///< the frame index is not 0 … frame_count() − 1
  frame_not_on_moving_body,  ///< the frame is on the base (or a link fixed to it)
  invalid_mass,              ///< negative or not finite
  invalid_com,               ///< not finite
  invalid_inertia,           ///< not finite, not symmetric, not positive semi-definite,
                             ///< or not zero for a zero mass
};

/// A short English description of `status` (a string literal).
/// @realtime
const char* to_string(PayloadStatus status);

/// Relative tolerance of check_payload(): |I_ij − I_ji| and the most negative
/// principal moment may reach this fraction of the largest entry (resp.
/// moment), to accept an inertia that went through a rotation R I Rᵀ.
constexpr double kPayloadInertiaTolerance = 1e-9;

/// Checks `payload`: finite mass ≥ 0, finite com, finite symmetric positive
/// semi-definite inertia (a fixed-size 3×3 eigen-decomposition; to
/// kPayloadInertiaTolerance), which must be zero if the mass is (a body
/// without mass has no rotational inertia: a non-zero one there is a mistake
/// in the caller's data, not "no payload"). It does not check the triangle
/// inequalities of the principal moments (what a real body also satisfies).
/// @return PayloadStatus::ok, or the first invalid_* that applies (mass, com,
///         inertia, in this order).
/// @realtime
PayloadStatus check_payload(const Payload& payload);

/// `body` expressed in another frame.
/// @param body          mass properties in frame B.
/// @param target_from_body  pose of B in the target frame A (A ← B).
/// @return the same body in A: com' = A←B · com, I' = R I Rᵀ (the mass is
///         unchanged).
/// @realtime
Payload transform_payload(const Payload& body, const Eigen::Isometry3d& target_from_body);

/// Two rigid bodies given in the same frame, fixed to each other, as one:
///   m = m_a + m_b,  c = (m_a c_a + m_b c_b) / m,
///   I_c = Σ_i I_i + m_i (‖d_i‖² 1 − d_i d_iᵀ),  d_i = c_i − c.
/// @param a, b  mass properties in one frame, masses ≥ 0.
/// @return the combined body in that frame; if both masses are zero, `a`'s
///         com and the sum of the inertias.
/// @realtime
Payload combine_rigid_bodies(const Payload& a, const Payload& b);

}  // namespace hitrack
