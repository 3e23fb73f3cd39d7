#pragma once
// The kinematics of a point fixed on a frame, from the frame's own: what a frame
// attached with an offset (RobotModel) and the point-based tasks (position and
// circle tasks) need. With r = R_F offset the world-frame lever arm and
// ṙ = ω × r (ω = J_ω q̇),
//   p   = p_F + r,
//   J_v = J_vF − [r]× J_ω,
//   J̇_v = J̇_vF − [r]× J̇_ω − [ṙ]× J_ω,
// the angular rows being the frame's own. Header-only and allocation-free for
// outputs sized beforehand: the control step calls it.

#include <Eigen/Core>

#include "hitrack/math/skew.hpp"
#include "hitrack/model/robot_model.hpp"

namespace hitrack {

/// Writes the point's world position `p` and the 3×n linear Jacobian `jv` and
/// its derivative `jv_dot` (blocks or matrices of 3 rows and n columns, sized
/// beforehand).
template <typename JvDerived, typename JvDotDerived>
void frame_point_kinematics(const FrameKinematics& f, const Eigen::Vector3d& offset,
                            const Eigen::VectorXd& qd, Eigen::Vector3d& p,
                            const Eigen::MatrixBase<JvDerived>& jv,
                            const Eigen::MatrixBase<JvDotDerived>& jv_dot) {
  // Eigen's idiom for writable block arguments (blocks are temporaries)
  auto& out_jv = const_cast<Eigen::MatrixBase<JvDerived>&>(jv);
  auto& out_jv_dot = const_cast<Eigen::MatrixBase<JvDotDerived>&>(jv_dot);
  const auto angular = f.jacobian.bottomRows<3>();
  const auto angular_dot = f.jacobian_dot.bottomRows<3>();
  out_jv = f.jacobian.topRows<3>();
  out_jv_dot = f.jacobian_dot.topRows<3>();
  if (offset.isZero(0.0)) {  // the frame's origin (the usual case): r = 0
    p = f.pose.translation();
    return;
  }
  const Eigen::Vector3d r = f.pose.linear() * offset;
  const Eigen::Vector3d omega = angular * qd;
  const Eigen::Matrix3d rx = skew(r), rdx = skew(omega.cross(r));
  p = f.pose.translation() + r;
  out_jv.noalias() -= rx * angular;
  out_jv_dot.noalias() -= rx * angular_dot;
  out_jv_dot.noalias() -= rdx * angular;
}

}  // namespace hitrack
