#pragma once
// Private helper of the point-based tasks: world position, linear Jacobian and
// its derivative of a point fixed on a frame.
//   p = p_F + r,  r = R_F offset,  J_v = J_vF − [r]× J_ω,
//   J̇_v = J̇_vF − [r]× J̇_ω − [ω × r]× J_ω   (ṙ = ω × r)

#include <Eigen/Core>

#include "hitrack/model/robot_model.hpp"

namespace hitrack::detail {

inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

/// Writes p (3), J_v (3×n) and J̇_v (3×n); allocation-free for preallocated outputs.
inline void frame_point_kinematics(const FrameKinematics& f, const Eigen::Vector3d& offset,
                                   const Eigen::VectorXd& qd, Eigen::Vector3d& p,
                                   Eigen::MatrixXd& Jv, Eigen::MatrixXd& Jv_dot) {
  if (offset.isZero(0.0)) {  // the frame's origin (the usual case): r = 0
    p = f.pose.translation();
    Jv = f.jacobian.topRows<3>();
    Jv_dot = f.jacobian_dot.topRows<3>();
    return;
  }
  const Eigen::Vector3d r = f.pose.linear() * offset;
  const Eigen::Vector3d omega = f.jacobian.bottomRows<3>() * qd;
  const Eigen::Matrix3d rx = cross_matrix(r), rdx = cross_matrix(omega.cross(r));
  p = f.pose.translation() + r;
  Jv = f.jacobian.topRows<3>();
  Jv.noalias() -= rx * f.jacobian.bottomRows<3>();
  Jv_dot = f.jacobian_dot.topRows<3>();
  Jv_dot.noalias() -= rx * f.jacobian_dot.bottomRows<3>();
  Jv_dot.noalias() -= rdx * f.jacobian.bottomRows<3>();
}

}  // namespace hitrack::detail
