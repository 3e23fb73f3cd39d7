#include "hitrack/baselines/weighted_tasks_law.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hitrack {

std::vector<double> default_task_weights(int tasks) {
  std::vector<double> w;
  for (int i = 0; i < tasks; ++i) w.push_back(std::pow(10.0, -i));
  return w;
}

WeightedTasksLaw::WeightedTasksLaw(int dof, StackLayout layout, const std::vector<LawGains>& gains,
                                   std::vector<double> weights, double regularization)
    : targets_(layout, gains),
      weights_(std::move(weights)),
      regularization_(regularization),
      llt_(dof) {
  if (static_cast<int>(weights_.size()) != layout.count())
    throw std::invalid_argument("soft priorities: " + std::to_string(weights_.size()) +
                                " weights for " + std::to_string(layout.count()) + " tasks");
  for (double w : weights_)
    if (!(w > 0.0) || !std::isfinite(w))
      throw std::invalid_argument("soft priorities: every task weight must be finite and > 0");
  if (!(regularization >= 0.0) || !std::isfinite(regularization))
    throw std::invalid_argument("soft priorities: the regularisation must be finite and >= 0");
  H_.setZero(dof, dof);
  qdd_.setZero(dof);
  b_.setZero(dof);
}

void WeightedTasksLaw::set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                                 const Eigen::Ref<const Eigen::MatrixXd>& /*damping*/,
                                 double damping_factor, double /*max_feedback_velocity*/) {
  targets_.set_gains(i, stiffness, damping_factor);
}

void WeightedTasksLaw::evaluate(const StackDecomposition& /*d*/, const LawInputs& in,
                                const LawOutputs& out) {
  targets_.evaluate(in, out);
  const StackLayout& L = targets_.layout();
  const Eigen::VectorXd& a = targets_.targets();
  // H = Σ w_i J_iᵀ J_i + ρ E,  b = Σ w_i J_iᵀ a_i
  H_.setIdentity();
  H_ *= regularization_;
  b_.setZero();
  for (int i = 0; i < L.count(); ++i) {
    const int o = L.offsets[i], mi = L.dims[i];
    const auto Ji = in.J->middleRows(o, mi);
    H_.noalias() += weights_[i] * Ji.transpose() * Ji;
    b_.noalias() += weights_[i] * Ji.transpose() * a.segment(o, mi);
  }
  llt_.compute(H_);
  if (llt_.info() != Eigen::Success) {
    out.tau->setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  qdd_ = llt_.solve(b_);
  // τ = M q̈ + C q̇ + g
  *out.tau = *in.g;
  out.tau->noalias() += *in.M * qdd_;
  out.tau->noalias() += *in.C * *in.qd;
}

}  // namespace hitrack
