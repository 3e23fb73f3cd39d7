#pragma once
// A Plant simulated by MuJoCo (2.2.2) from the same URDF the controller's model
// reads: an independent simulator for the closed loop.
//
// MuJoCo parses the URDF itself (see mujoco_model.hpp for how the text is
// adjusted first: fixed links kept as bodies, inertias as written). The time
// step is dt; τ is applied as generalized forces (qfrc_applied) on the model's
// joints, mapped by name to MuJoCo's qpos/qvel addresses, so the state is read
// back in the model's joint order. No joint damping, friction, armature, joint
// limits or contacts unless MujocoOptions asks for them.
//
// Integrators: Integrator::Euler is MuJoCo's Euler, which is semi-implicit
// (q̇ is advanced first and q with the new q̇); it differs from ModelPlant's
// explicit Euler at O(dt²) per step. Integrator::RK4 is MuJoCo's classical RK4
// (mjINT_RK4), the same scheme as ModelPlant's.
//
// When MuJoCo finds the state or acceleration non-finite or huge it resets its
// data; the plant reports that as a non-finite state (q and q̇ become NaN and
// stay so until reset()) instead of silently restarting from the home pose.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/sim/mujoco_model.hpp"
#include "hitrack/sim/plant.hpp"

namespace hitrack {

/// A Plant simulated by MuJoCo from a URDF (see the header comment).
class MujocoPlant final : public Plant {
 public:
  /// Loads the URDF into MuJoCo and resets to q = q̇ = 0.
  /// \param urdf_path    the URDF file (read by MuJoCo's own parser).
  /// \param joint_names  the controller model's joints, in its order (e.g.
  ///                     RobotModel::joint_names()); MuJoCo must have exactly these.
  /// \param integrator   MuJoCo's semi-implicit Euler or RK4 (see the header comment).
  /// \param dt           the time step, s (> 0, finite).
  /// \param gravity      gravitational acceleration in the URDF's root frame, m/s².
  /// \param options      contacts, joint limits, joint damping and friction,
  ///                     inertial errors.
  /// @throws std::invalid_argument for a dt that is not positive and finite, a
  ///         non-finite gravity, a file that is not a URDF, MuJoCo's compiler
  ///         error, a missing or extra joint, joint damping or friction
  ///         not of n finite values >= 0; std::runtime_error for an
  ///         unreadable file. Both name the file and what is wrong.
  /// @setup
  MujocoPlant(const std::string& urdf_path, const std::vector<std::string>& joint_names,
              Integrator integrator, double dt,
              const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81),
              const MujocoOptions& options = {});
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  int dof() const override { return static_cast<int>(q_.size()); }
  std::string name() const override { return "mujoco"; }
  /// As Plant::reset(); also restarts the time at 0 and clears a failed state.
  /// @setup
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  /// As Plant::step(): one MuJoCo step, dt becoming MuJoCo's time step. After
  /// MuJoCo reset its data (a bad state), q and q̇ are NaN and step() does
  /// nothing until reset(). @realtime (MuJoCo works in the arena of its
  /// preallocated data.)
  bool step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) override;
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qd() const override { return qd_; }

  /// The MuJoCo body id of a URDF link, −1 if there is none (or the world).
  int external_force_body(const std::string& body) const override;
  /// As Plant::set_external_force(): MuJoCo's xfrc_applied of the body, kept
  /// until changed or reset(). @realtime
  bool set_external_force(int body, const Eigen::Vector3d& force) override;

  /// Simulated time since reset(), s.
  double time() const;
  Integrator integrator() const { return integrator_; }

 private:
  struct Impl;
  void read_state();
  void set_joint_losses(const MujocoOptions& options);
  std::unique_ptr<Impl> impl_;
  Integrator integrator_;
  Eigen::VectorXd q_, qd_;
};

}  // namespace hitrack
