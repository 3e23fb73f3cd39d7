#pragma once
// Loading a URDF into MuJoCo (2.2.2) the way hitrack needs it, and evaluating
// MuJoCo's rigid-body dynamics at a state (what `hitrack model-check` compares
// the URDF/KDL model with).
//
// MuJoCo parses the URDF itself, so it is an independent reading of the file.
// Before it does, the text is adjusted (urdf_for_mujoco):
//   - a <mujoco><compiler .../></mujoco> block (MuJoCo's URDF extension) is
//     added, or completed if the URDF has one: fusestatic="false" always (fixed
//     links such as `ee` must stay bodies, their frames are needed), and unless
//     the URDF sets them, discardvisual="true", inertiafromgeom="false" (masses
//     come from <inertial> only) and balanceinertia="false" (inertias are not
//     altered). Whatever the URDF's own block sets stays in force, which is what
//     model-check is there to catch;
//   - <visual> elements are removed, and <collision> elements unless contacts
//     are asked for, so that mesh files need not be found.
// After loading: no joint damping, friction loss or armature, and neither joint
// limits nor contacts as constraints, unless MujocoOptions asks for them.
//
// MuJoCo types stay out of this header (the library links MuJoCo privately).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hitrack/model/kdl_model.hpp"    // LinkInertia
#include "hitrack/model/robot_model.hpp"  // Matrix6Xd

namespace hitrack {

/// Random errors of the plant's inertial parameters against the URDF, for
/// model-mismatch studies: the controller keeps the nominal model. Applied to
/// MuJoCo's compiled model, which is the same as handing MuJoCo a URDF with
/// the perturbed numbers. Each moving body with mass (one not welded to the
/// world) gets, in MuJoCo's body order, a factor 1 + u on its mass and its
/// inertia, u uniform in [−mass_inertia, mass_inertia], and its centre of mass
/// moved by a vector uniform in the ball of radius com_shift (its frame).
struct InertialPerturbation {
  /// Relative bound p of the mass and inertia factors (0 ≤ p < 1).
  double mass_inertia = 0.0;
  /// Largest centre-of-mass shift, m (≥ 0).
  double com_shift = 0.0;
  /// Seed of the draws (std::mt19937_64).
  std::uint64_t seed = 1;
  bool any() const { return mass_inertia > 0.0 || com_shift > 0.0; }
};

/// What of the URDF MuJoCo keeps beyond rigid-body dynamics (all off by default).
struct MujocoOptions {
  /// Keep `<collision>` geometry and MuJoCo's contact constraints.
  bool contacts = false;
  /// Enforce the URDF's joint ranges as MuJoCo limit constraints.
  bool joint_limits = false;
  /// Keep the URDF's `<dynamics damping friction>` (MuJoCo damping, friction loss).
  bool joint_dynamics = false;
  /// Errors of the inertial parameters (none by default).
  InertialPerturbation inertial_error;
  /// Viscous damping (N m s/rad) and dry friction (MuJoCo's frictionloss, N m)
  /// per joint in the controller model's order, replacing the URDF's; empty
  /// for none (or the URDF's with joint_dynamics). MujocoPlant only.
  Eigen::VectorXd joint_damping, joint_friction;
};

/// The URDF text handed to MuJoCo (see the header comment).
/// @param urdf_xml  the URDF text.
/// @param options   what to keep (`<collision>` elements for contacts).
/// @param source    the file name, for messages.
/// @throws std::invalid_argument, naming `source`, if the text is not an XML
///         document whose root element is `<robot>`.
/// @setup
std::string urdf_for_mujoco(const std::string& urdf_xml, const MujocoOptions& options,
                            const std::string& source);

/// MuJoCo's M, C q̇ + g, g and body kinematics for the joints of a model, in the
/// model's joint order and the base frame. An offline check (`hitrack
/// model-check`), not for a control loop.
class MujocoModelEvaluator {
 public:
  /// Loads the URDF into MuJoCo and evaluates it at q = q̇ = 0.
  /// \param urdf_path    the URDF file (read by MuJoCo's own parser).
  /// \param joint_names  the model's joints, in its order; MuJoCo must have exactly
  ///                     these (hinge or slide) joints.
  /// \param base         the link whose frame is "world" for poses, Jacobians and
  ///                     `gravity`; it must be fixed to the URDF's root.
  /// \param gravity      gravitational acceleration in the base frame, m/s².
  /// \param inertial_error  errors applied to MuJoCo's inertial parameters
  ///                     (none by default; what a mismatch study's plant has).
  /// @throws std::runtime_error for an unreadable file; std::invalid_argument
  ///         for a file that is not a URDF, that MuJoCo cannot compile, a joint
  ///         list that does not match MuJoCo's joints, an unknown base body or
  ///         one not fixed to the world, an invalid inertial error. All name
  ///         the file.
  /// @setup
  MujocoModelEvaluator(const std::string& urdf_path, const std::vector<std::string>& joint_names,
                       const std::string& base,
                       const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81),
                       const InertialPerturbation& inertial_error = {});
  ~MujocoModelEvaluator();
  MujocoModelEvaluator(const MujocoModelEvaluator&) = delete;
  MujocoModelEvaluator& operator=(const MujocoModelEvaluator&) = delete;

  /// n, the number of joints.
  int dof() const;
  /// Evaluates MuJoCo at (q, q̇): gravity() at (q, 0), then bias() and inertia().
  /// @param q, qd  joint positions and velocities, size n each, in the model's order.
  /// @throws std::invalid_argument if q or q̇ is not of size n.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd);
  /// M(q) from mj_fullM, n×n.
  const Eigen::MatrixXd& inertia() const { return inertia_; }
  /// C(q, q̇) q̇ + g(q): MuJoCo's qfrc_bias, size n.
  const Eigen::VectorXd& bias() const { return bias_; }
  /// g(q): qfrc_bias at q̇ = 0, size n.
  const Eigen::VectorXd& gravity() const { return gravity_; }

  /// True if MuJoCo's model has a body of this name (the URDF link's).
  bool has_body(const std::string& name) const;
  /// Pose (base ← body) and 6×n Jacobian (linear rows first, base coordinates,
  /// the model's joint order) of a body's frame at the last evaluate().
  /// @param body      the body (URDF link) name.
  /// @param pose      output, base ← body.
  /// @param jacobian  output, 6×n (resized).
  /// @throws std::invalid_argument for an unknown body.
  /// @setup
  void body_kinematics(const std::string& body, Eigen::Isometry3d& pose, Matrix6Xd& jacobian) const;
  /// MuJoCo's compiled inertia of a body plus the bodies welded to it without a
  /// joint (as KdlModel lumps fixed links), in the body frame.
  /// @param body  the body (URDF link) name.
  /// @throws std::invalid_argument for an unknown body.
  /// @setup
  LinkInertia body_inertia(const std::string& body) const;
  /// Sum of the masses of the bodies that move (kg).
  double moving_mass() const;
  /// The names of the compiler attributes that the URDF's own `<mujoco>` block sets.
  const std::vector<std::string>& urdf_compiler_attributes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::MatrixXd inertia_;
  Eigen::VectorXd bias_, gravity_;
};

}  // namespace hitrack
