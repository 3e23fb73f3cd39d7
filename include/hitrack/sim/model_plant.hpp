#pragma once
// Plant = a RobotModel: q̈ = M⁻¹(τ − C q̇ − g), integrated by explicit Euler
// (footnote 7: forward Euler at 1 ms) or classical RK4.

#include <memory>

#include <Eigen/Cholesky>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/sim/plant.hpp"

namespace hitrack {

class ModelPlant final : public Plant {
 public:
  /// Takes its own copy of the model.
  ModelPlant(const RobotModel& model, Integrator integrator);
  int dof() const override { return model_->dof(); }
  std::string name() const override { return "model"; }
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) override;
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) override;
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qd() const override { return qd_; }
  /// Joint accelerations at (q, q̇) under τ.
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
