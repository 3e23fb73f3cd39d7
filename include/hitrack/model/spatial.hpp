#pragma once
// Spatial (6-D) vector algebra for rigid-body dynamics, in the notation of
// R. Featherstone, Rigid Body Dynamics Algorithms, Springer 2008 (Ch. 2).
//
// A motion vector (twist) is m = [ω; v] (angular first): ω the angular
// velocity, v the velocity of the body-fixed point that passes through the
// origin of the coordinate frame. A force vector (wrench) is f = [n; f]: the
// moment about that origin and the force. hitrack's NativeModel expresses both
// in world (base) coordinates, so no coordinate transform is needed between
// bodies and every body's quantities add up directly.
//
// Cross products (Featherstone eqs. 2.31–2.33):
//   m × m' = [ω × ω';  ω × v' + v × ω']          (crm(m) m')
//   m ×* f = [ω × n + v × f;  ω × f]             (crf(m) f = −crm(m)ᵀ f)
//
// A spatial inertia about the coordinate origin, for a body of mass m with
// centre of mass c and rotational inertia I_c about c (world axes), is
//
//   I = [ Ī      [h]× ]      h = m c,   Ī = I_c + m [c]× [c]×ᵀ  (about the origin)
//       [ [h]×ᵀ  m 1  ]
//
// ten numbers (m, h, Ī) instead of 36. The set of such matrices is a linear
// space, so a sum of inertias (a composite body) and the time derivative of one
// (İ = m ×* I − I m×, Featherstone eq. 2.65) have the same form: İ has ṁ = 0,
// ḣ = m ċ and Ī̇ = [ω]× I_c − I_c [ω]× + m (2 cᵀċ 1 − ċ cᵀ − c ċᵀ), with
// I_c already in world axes. SpatialInertia stores the ten numbers and applies
// the 6×6 matrix without forming it:
//
//   I [ω; v] = [ Ī ω + h × v;  m v − h × ω ].

#include <Eigen/Core>

namespace hitrack {
namespace spatial {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// m × m' (motion cross product).
inline Vector6d cross_motion(const Vector6d& m, const Vector6d& other) {
  const Eigen::Vector3d w = m.head<3>(), v = m.tail<3>();
  const Eigen::Vector3d w2 = other.head<3>(), v2 = other.tail<3>();
  Vector6d out;
  out.head<3>() = w.cross(w2);
  out.tail<3>() = w.cross(v2) + v.cross(w2);
  return out;
}

/// m ×* f (force cross product).
inline Vector6d cross_force(const Vector6d& m, const Vector6d& f) {
  const Eigen::Vector3d w = m.head<3>(), v = m.tail<3>();
  const Eigen::Vector3d n = f.head<3>(), lin = f.tail<3>();
  Vector6d out;
  out.head<3>() = w.cross(n) + v.cross(lin);
  out.tail<3>() = w.cross(lin);
  return out;
}

/// A spatial inertia (or a time derivative or sum of inertias) in the compact
/// form (m, h, Ī) of the header comment.
struct SpatialInertia {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();    // h = m c
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();  // Ī, about the origin

  void set_zero() {
    mass = 0.0;
    first_moment.setZero();
    inertia_origin.setZero();
  }
  SpatialInertia& operator+=(const SpatialInertia& other) {
    mass += other.mass;
    first_moment += other.first_moment;
    inertia_origin += other.inertia_origin;
    return *this;
  }
  /// I m for a motion vector m (a force vector).
  Vector6d apply(const Vector6d& motion) const {
    const Eigen::Vector3d w = motion.head<3>(), v = motion.tail<3>();
    Vector6d out;
    out.head<3>().noalias() = inertia_origin * w;
    out.head<3>() += first_moment.cross(v);
    out.tail<3>() = mass * v - first_moment.cross(w);
    return out;
  }
  /// The full 6×6 matrix (tests and debugging; the algorithms use apply()).
  Eigen::Matrix<double, 6, 6> matrix() const {
    Eigen::Matrix3d hx;
    hx << 0, -first_moment.z(), first_moment.y(), first_moment.z(), 0, -first_moment.x(),
        -first_moment.y(), first_moment.x(), 0;
    Eigen::Matrix<double, 6, 6> out;
    out.topLeftCorner<3, 3>() = inertia_origin;
    out.topRightCorner<3, 3>() = hx;
    out.bottomLeftCorner<3, 3>() = hx.transpose();
    out.bottomRightCorner<3, 3>() = mass * Eigen::Matrix3d::Identity();
    return out;
  }
};

}  // namespace spatial
}  // namespace hitrack
