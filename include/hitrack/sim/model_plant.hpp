#pragma once
// Plant = a RobotModel: q̈ = M⁻¹(τ − C q̇ − g), integrated by explicit Euler
// (footnote 7: forward Euler at 1 ms) or classical RK4.

#include <memory>

#include <Eigen/Cholesky>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/sim/plant.hpp"

namespace hitrack {

/// A Plant integrating the dynamics (3) of a RobotModel.
class ModelPlant final : public Plant {
 public:
  /// Takes its own copy of the model (model.clone()); the state starts at zero.
  /// @param model       the model to simulate (n joints).
  /// @param integrator  explicit Euler or classical RK4.
  /// @setup
  ModelPlant(const RobotModel& model, Integrator integrator);
  int dof() const override { return model_->dof(); }
  std::string name() const override { return "model"; }
  /// As Plant::reset(); allocates nothing.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  /// As Plant::step(): one Euler step or four RK4 stages of
  /// q̈ = M⁻¹(τ − C q̇ − g), τ held. @realtime
  bool step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) override;
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qd() const override { return qd_; }
  /// Joint accelerations q̈ = M⁻¹(τ − C q̇ − g) at (q, q̇) under τ. Updates the
  /// plant's own model copy, not the state.
  /// @param q, qd  joint positions and velocities, size n each.
  /// @param tau    joint torques, size n.
  /// @param qdd    output, size n.
  /// @pre Every argument has size n (not checked).
  /// @realtime
  void acceleration(const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                    const Eigen::Ref<const Eigen::VectorXd>& tau, Eigen::Ref<Eigen::VectorXd> qdd);

 private:
  std::unique_ptr<RobotModel> model_;
  Integrator integrator_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd q_, qd_, rhs_;
  Eigen::VectorXd k_q_[4], k_v_[4], qs_, vs_;
};

}  // namespace hitrack
