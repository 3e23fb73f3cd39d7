#include "hitrack/baselines/task_acceleration_targets.hpp"

#include <cmath>

namespace hitrack {

TaskAccelerationTargets::TaskAccelerationTargets(StackLayout layout,
                                                 const std::vector<LawGains>& gains)
    : layout_(std::move(layout)) {
  const int m = layout_.total;
  Kp_.setZero(m, m);
  c_.setZero(m);
  a_.setZero(m);
  e_.setZero(m);
  for (int i = 0; i < layout_.count(); ++i)
    set_gains(i, gains.at(i).stiffness, gains.at(i).damping_factor);
}

const char* TaskAccelerationTargets::unsupported(bool fixed_damping, double max_feedback_velocity) {
  if (fixed_damping)
    return "a fixed damping D' is a term of laws (20)/(22); the acceleration-level baselines take "
           "D' = c Lambda (damping_factor) as the pole c";
  if (std::isfinite(max_feedback_velocity))
    return "max_feedback_velocity is a term of laws (20)/(22); the acceleration-level baselines "
           "have no reference velocity to bound";
  return nullptr;
}

void TaskAccelerationTargets::set_gains(int i, const Eigen::Ref<const Eigen::MatrixXd>& stiffness,
                                        double damping_factor) {
  const int o = layout_.offsets[i], mi = layout_.dims[i];
  Kp_.block(o, o, mi, mi) = stiffness;
  c_.segment(o, mi).setConstant(damping_factor);
}

void TaskAccelerationTargets::evaluate(const LawInputs& in, const LawOutputs& out) {
  // v = J q̇, ẋ̃ = v − ẋ_d, v_r = ẋ_d − K′ x̃, s = v − v_r = ẋ̃ + K′ x̃
  out.v->noalias() = *in.J * *in.qd;
  e_ = *out.v - *in.xd_d;
  for (int i = 0; i < layout_.count(); ++i) {
    const int o = layout_.offsets[i], mi = layout_.dims[i];
    const auto K = Kp_.block(o, o, mi, mi);
    out.v_r->segment(o, mi).noalias() = -K * in.error->segment(o, mi);
    // a = ẍ_d − J̇ q̇ − K′ ẋ̃ − c s (a_ holds K′ ẋ̃ first)
    a_.segment(o, mi).noalias() = K * e_.segment(o, mi);
  }
  *out.v_r += *in.xd_d;
  *out.s = *out.v - *out.v_r;
  a_ = *in.xdd_d - a_;
  a_.noalias() -= *in.Jdot * *in.qd;
  a_ -= c_.cwiseProduct(*out.s);
}

}  // namespace hitrack
