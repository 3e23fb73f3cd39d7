#include "hitrack/sim/model_plant.hpp"

#include <stdexcept>

namespace hitrack {

const char* to_string(Integrator integrator) {
  return integrator == Integrator::Euler ? "euler" : "rk4";
}

Plant::~Plant() = default;
int Plant::external_force_body(const std::string&) const { return -1; }
bool Plant::set_external_force(int, const Eigen::Vector3d&) { return false; }

ModelPlant::ModelPlant(const RobotModel& model, Integrator integrator)
    : model_(model.clone()), integrator_(integrator), llt_(model.dof()) {
  const int n = model.dof();
  q_.setZero(n);
  qd_.setZero(n);
  rhs_.setZero(n);
  qs_.setZero(n);
  vs_.setZero(n);
  for (int k = 0; k < 4; ++k) {
    k_q_[k].setZero(n);
    k_v_[k].setZero(n);
  }
}

void ModelPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd) {
  if (q.size() != dof() || qd.size() != dof())
    throw std::invalid_argument("ModelPlant::reset: expected q and qd of size " +
                                std::to_string(dof()));
  q_ = q;
  qd_ = qd;
}

void ModelPlant::acceleration(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& tau,
                              Eigen::Ref<Eigen::VectorXd> qdd) {
  model_->update(q, qd);
  rhs_ = tau - model_->gravity();
  rhs_.noalias() -= model_->coriolis() * qd;
  llt_.compute(model_->inertia());
  qdd = llt_.solve(rhs_);
}

bool ModelPlant::step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) {
  if (tau.size() != dof()) return false;
  if (integrator_ == Integrator::Euler) {
    // explicit (forward) Euler, footnote 7
    acceleration(q_, qd_, tau, k_v_[0]);
    q_ += dt * qd_;
    qd_ += dt * k_v_[0];
    return true;
  }
  // classical RK4 on (q, q̇) with τ held over the step
  static constexpr double c[4] = {0.0, 0.5, 0.5, 1.0};
  for (int k = 0; k < 4; ++k) {
    if (k == 0) {
      qs_ = q_;
      vs_ = qd_;
    } else {
      qs_ = q_ + c[k] * dt * k_q_[k - 1];
      vs_ = qd_ + c[k] * dt * k_v_[k - 1];
    }
    k_q_[k] = vs_;
    acceleration(qs_, vs_, tau, k_v_[k]);
  }
  q_ += dt / 6.0 * (k_q_[0] + 2.0 * k_q_[1] + 2.0 * k_q_[2] + k_q_[3]);
  qd_ += dt / 6.0 * (k_v_[0] + 2.0 * k_v_[1] + 2.0 * k_v_[2] + k_v_[3]);
  return true;
}

}  // namespace hitrack
