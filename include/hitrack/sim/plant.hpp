#pragma once
// The simulated robot the controller drives: a state (q, q̇) advanced by one
// sampling period under a torque held constant over the period (zero-order
// hold, as a real torque loop applies it).

#include <string>

#include <Eigen/Core>

namespace hitrack {

enum class Integrator { Euler, RK4 };
/// "euler" or "rk4" (a static string).
/// @realtime
const char* to_string(Integrator integrator);

/// A simulated robot with n joints (ModelPlant, MujocoPlant).
class Plant {
 public:
  virtual ~Plant();
  /// n, the number of joints.
  virtual int dof() const = 0;
  /// e.g. "model" or "mujoco".
  virtual std::string name() const = 0;
  /// Sets the state.
  /// @param q, qd  joint positions and velocities, size n each.
  /// @throws std::invalid_argument for wrong sizes (both implementations).
  virtual void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) = 0;
  /// Advances by dt under constant τ (zero-order hold).
  /// @param tau  joint torques (Nm, or N for a prismatic joint), size n.
  /// @param dt   the sampling period, s (> 0).
  /// @return false, with the state unchanged, for a τ not of size n; true otherwise.
  /// @realtime (both implementations)
  virtual bool step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) = 0;
  /// Joint positions, size n.
  virtual const Eigen::VectorXd& q() const = 0;
  /// Joint velocities, size n.
  virtual const Eigen::VectorXd& qd() const = 0;

  /// The index of a body that set_external_force() can push, or −1 if this
  /// plant has no such body or cannot apply external forces (the default).
  /// @param body  the body (URDF link) name.
  /// @setup
  virtual int external_force_body(const std::string& body) const;
  /// Applies a force (N, world frame) at the centre of mass of a body from the
  /// next step() on, until it is changed (zero to stop).
  /// @param body   an index from external_force_body().
  /// @param force  the force, world frame.
  /// @return false if the plant cannot (the default) or the index is invalid.
  /// @realtime (MujocoPlant)
  virtual bool set_external_force(int body, const Eigen::Vector3d& force);
};

}  // namespace hitrack
