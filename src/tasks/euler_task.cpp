#include "hitrack/tasks/euler_task.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hitrack {

namespace {

const Eigen::Matrix3d& checked_rotation(const std::string& name, const Eigen::Matrix3d& R) {
  const double orthonormality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  const double det = R.determinant();
  if (!R.allFinite() || !(orthonormality <= 1e-9) || !(det > 0.0)) {
    std::ostringstream msg;
    msg << "euler task '" << name
        << "': reference_orientation must be a rotation matrix (orthonormal, determinant +1), got "
           "|RᵀR − E| = "
        << orthonormality << ", det = " << det;
    throw std::invalid_argument(msg.str());
  }
  return R;
}

double checked_band(const std::string& name, double band) {
  if (!(band > 0.0 && band < 1.0))
    throw std::invalid_argument("euler task '" + name + "': singular_band must be in (0, 1), got " +
                                std::to_string(band));
  return band;
}

}  // namespace

EulerTask::EulerTask(std::string name, RobotModel& model, const std::string& frame,
                     EulerSequence sequence, const Eigen::Matrix3d& reference_orientation,
                     double singular_band)
    : Task(name, 3, model.dof()),
      frame_(model.find_frame(frame)),
      sequence_(sequence),
      reference_orientation_(checked_rotation(name, reference_orientation)),
      singular_band_(checked_band(name, singular_band)) {
  model.request_frame(frame_);
}

std::unique_ptr<Task> EulerTask::clone() const {
  return std::unique_ptr<Task>(new EulerTask(*this));
}

void EulerTask::update(const RobotModel& model, double) {
  const FrameKinematics& f = model.frame(frame_);
  const auto Jw = f.jacobian.bottomRows<3>();
  const auto Jw_dot = f.jacobian_dot.bottomRows<3>();
  // the chart's rotation and its world-frame angular velocity (R₀ᵀ ω)
  const Eigen::Matrix3d R0T = reference_orientation_.transpose();
  const Eigen::Matrix3d R = R0T * f.pose.linear();
  const Eigen::Vector3d phi = euler_from_rotation(sequence_, R);
  const Eigen::Vector3d omega = R0T * (Jw * model.qd());
  value_ = phi;
  // J = E⁻¹ R₀ᵀ J_ω; J̇ by the product rule, with φ̇ = E⁻¹ R₀ᵀ ω
  const EulerRateInverse E = euler_rate_inverse_along(sequence_, phi, omega, singular_band_);
  const Eigen::Matrix3d A = E.inverse * R0T;
  const Eigen::Matrix3d A_dot = E.inverse_dot * R0T;
  jacobian_.noalias() = A * Jw;
  jacobian_dot_.noalias() = A_dot * Jw;
  jacobian_dot_.noalias() += A * Jw_dot;
}

void EulerTask::difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& xd,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  for (int k = 0; k < 3; ++k) out(k) = wrap_angle(x(k) - xd(k));
}

double EulerTask::singularity_distance() const {
  return euler_singularity_distance(sequence_, value_.head<3>());
}

}  // namespace hitrack
