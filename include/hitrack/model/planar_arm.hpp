#pragma once
// Closed-form planar n-link arm with revolute joints about the world z axis.
//
// Link k (1-based) rotates by θ_k = q_1 + … + q_k; its joint sits at the end
// of link k−1 (the first at the origin) and it extends `length` along its own x
// axis. Each link has a mass, a centre of mass at (com_x, com_y) in its own frame
// and an inertia about the z axis through the centre of mass.
//
// Dynamics from the Jacobians of the centres of mass:
//   M = Σ_k m_k J_ckᵀ J_ck + I_k J_ωkᵀ J_ωk,   C = Σ_k m_k J_ckᵀ J̇_ck
// (J_ωk is constant, so it contributes nothing to C). Then Ṁ = C + Cᵀ exactly,
// and C q̇ is the Coriolis/centrifugal vector; in the plane the gyroscopic term
// ω × Iω vanishes. Gravity acts along −y when the arm moves in a vertical plane.
//
// Native frames: "base" (fixed), "link1" … "linkN" (origin at joint k, x along
// the link) and "ee" (the tip of the last link, same orientation as linkN).
// They need the link angles and joint positions only, which is all that
// update_kinematics() computes.

#include "hitrack/model/robot_model.hpp"

namespace hitrack {

struct PlanarLink {
  double length = 0.5;       // m
  double mass = 1.0;         // kg
  double com_x = 0.25;       // m, along the link
  double com_y = 0.0;        // m, across the link
  double inertia_zz = 0.02;  // kg m², about the centre of mass
};

struct PlanarArmParameters {
  std::vector<PlanarLink> links;
  /// Gravity along −y (vertical plane) if > 0; 0 for a horizontal plane.
  double gravity = 0.0;
  /// Joint limits (size n or empty for none).
  Eigen::VectorXd position_lower, position_upper, effort_limit;
};

/// Closed-form planar n-link arm (see the header comment).
class PlanarArm final : public RobotModel {
 public:
  /// @param parameters  n links (length m, mass kg, centre of mass m, inertia
  ///                    kg m²), gravity (m/s², along −y), optional limits (size n).
  /// @throws std::invalid_argument for no links, non-positive lengths or
  ///         masses, negative inertias, a non-finite centre of mass, a negative
  ///         or non-finite gravity, or limits of a size other than 0 or n.
  /// @setup
  explicit PlanarArm(PlanarArmParameters parameters);
  /// "planar".
  std::string backend() const override { return "planar"; }
  /// @setup
  std::unique_ptr<RobotModel> clone() const override;
  /// The parameters, with limits filled in (±inf where none was given).
  const PlanarArmParameters& parameters() const { return parameters_; }

 protected:
  void compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void compute_native_frame(int native_index, FrameKinematics& out) override;

 private:
  PlanarArm(const PlanarArm&) = default;
  // Planar (x, y) Jacobian and its derivative of a point rigidly on link k.
  void point_jacobian(int k, const Eigen::Vector2d& p, const Eigen::Vector2d& pd,
                      Eigen::Ref<Eigen::Matrix2Xd> J, Eigen::Ref<Eigen::Matrix2Xd> Jd) const;

  PlanarArmParameters parameters_;
  // workspace, sized at construction
  Eigen::VectorXd theta_, theta_dot_;     // absolute link angles and rates
  Eigen::Matrix2Xd origin_, origin_dot_;  // joint k position/velocity (k = 0..n, n is the tip)
  Eigen::Matrix2Xd jc_, jcd_;             // COM Jacobian of one link and its derivative
};

}  // namespace hitrack
