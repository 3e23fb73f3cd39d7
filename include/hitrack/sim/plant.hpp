#pragma once
// The simulated robot the controller drives: a state (q, q̇) advanced by one
// sampling period under a torque held constant over the period (zero-order
// hold, as a real torque loop applies it).

#include <string>

#include <Eigen/Core>

namespace hitrack {

enum class Integrator { Euler, RK4 };
const char* to_string(Integrator integrator);

class Plant {
 public:
  virtual ~Plant();
  virtual int dof() const = 0;
  /// e.g. "model" or "mujoco".
  virtual std::string name() const = 0;
  virtual void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) = 0;
  /// Advances by dt under constant τ.
  virtual void step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) = 0;
  virtual const Eigen::VectorXd& q() const = 0;
  virtual const Eigen::VectorXd& qd() const = 0;
};

}  // namespace hitrack
