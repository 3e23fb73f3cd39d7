#include "hitrack/reference/ik_joint_trajectory.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "hitrack/control/hierarchy.hpp"

namespace hitrack {

namespace {

// The velocity-level law q̇ = J̄⁺ T⁻¹ u of the header comment (setup-time code).
class IkLaw {
 public:
  IkLaw(const RobotModel& model, const std::string& frame, const FrameTrajectory& path,
        const Eigen::VectorXd& posture, const IkTrajectorySettings& settings)
      : model_(model.clone()),
        path_(path),
        posture_(posture),
        settings_(settings),
        hierarchy_(model.dof(), StackLayout({6, model.dof()}), settings.svd_threshold) {
    frame_ = model_->find_frame(frame);
    model_->request_frame(frame_);
    const int n = model.dof();
    J_.setZero(6 + n, n);
    J_.bottomRows(n).setIdentity();
    Jdot_.setZero(6 + n, n);
    Mdot_.setZero(n, n);
  }

  // q̇ at (q, t); with feedforward = false only the error correction (static solve).
  // (static solve: gain 1 for the pose, a tenth for the posture, so the
  // null-space steps do not overshoot)
  Eigen::VectorXd velocity(const Eigen::VectorXd& q, double t, double gain, bool feedforward,
                           double* position_error = nullptr, double* orientation_error = nullptr) {
    const int n = model_->dof();
    model_->update(q, Eigen::VectorXd::Zero(n));
    const FrameKinematics& f = model_->frame(frame_);
    FrameSample d;
    path_.evaluate(t, d);
    const Eigen::Vector3d ep = d.position - f.pose.translation();
    const Eigen::AngleAxisd rotation_error(d.rotation * f.pose.linear().transpose());
    const Eigen::Vector3d eR = rotation_error.angle() * rotation_error.axis();
    if (position_error) *position_error = ep.norm();
    if (orientation_error) *orientation_error = std::abs(rotation_error.angle());
    J_.topRows(6) = f.jacobian;
    const Eigen::MatrixXd M =
        settings_.inertia_weighted ? model_->inertia() : Eigen::MatrixXd::Identity(n, n);
    hierarchy_.compute(M, Mdot_, J_, Jdot_);
    Eigen::VectorXd u(6 + n);
    u.head<3>() = gain * ep;
    u.segment<3>(3) = gain * eR;
    if (feedforward) {
      u.head<3>() += d.velocity;
      u.segment<3>(3) += d.angular_velocity;
    }
    u.tail(n) = (feedforward ? settings_.posture_gain : 0.1) * (posture_ - q);
    const StackDecomposition& r = hierarchy_.result();
    form_transformation(hierarchy_.layout(), J_, Jdot_, r, T_, T_dot_);
    const Eigen::VectorXd w = T_.triangularView<Eigen::UnitLower>().solve(u);
    return r.jbar_pinv * w;
  }

 private:
  std::unique_ptr<RobotModel> model_;
  const FrameTrajectory& path_;
  Eigen::VectorXd posture_;
  IkTrajectorySettings settings_;
  Hierarchy hierarchy_;
  int frame_ = -1;
  Eigen::MatrixXd J_, Jdot_, Mdot_, T_, T_dot_;
};

double limit_margin(const RobotModel& model, const Eigen::VectorXd& q) {
  double margin = std::numeric_limits<double>::infinity();
  for (int j = 0; j < model.dof(); ++j)
    margin = std::min({margin, q[j] - model.position_lower()[j], model.position_upper()[j] - q[j]});
  return margin;
}

}  // namespace

IkTrajectoryResult generate_ik_trajectory(const RobotModel& model, const std::string& frame,
                                          const FrameTrajectory& path, const Eigen::VectorXd& seed,
                                          const Eigen::VectorXd& posture,
                                          const IkTrajectorySettings& s) {
  const int n = model.dof();
  if (seed.size() != n || posture.size() != n)
    throw std::invalid_argument("generate_ik_trajectory: expected a seed and a posture of " +
                                std::to_string(n) + " joints, got " + std::to_string(seed.size()) +
                                " and " + std::to_string(posture.size()));
  if (!(s.duration > 0) || !(s.dt > 0) || !(s.sample_interval >= s.dt) || !(s.gain > 0) ||
      !(s.posture_gain >= 0))
    throw std::invalid_argument(
        "generate_ik_trajectory: expected duration > 0, dt > 0, sample_interval >= dt, gain > 0 "
        "and posture_gain >= 0");
  const int substeps = static_cast<int>(std::lround(s.sample_interval / s.dt));
  if (std::abs(substeps * s.dt - s.sample_interval) > 1e-9 * s.sample_interval)
    throw std::invalid_argument("generate_ik_trajectory: sample_interval (" +
                                std::to_string(s.sample_interval) +
                                " s) must be a multiple of dt (" + std::to_string(s.dt) + " s)");
  IkLaw law(model, frame, path, posture, s);
  IkTrajectoryResult result;

  // static solve at t₀: Gauss–Newton steps q ← q + J̄⁺T⁻¹[e; K_q(q_rest − q)],
  // each at most 0.2 rad (far from the solution the linearisation misleads)
  Eigen::VectorXd q = seed;
  double ep = 0, eo = 0;
  for (int i = 0; i < s.static_iterations; ++i) {
    Eigen::VectorXd step = law.velocity(q, s.start_time, 1.0, false, &ep, &eo);
    if (ep < 1e-13 && eo < 1e-13) break;
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > 0.2) step *= 0.2 / largest;
    q += step;
  }
  law.velocity(q, s.start_time, 1.0, false, &ep, &eo);
  result.initial_position_error = ep;
  result.initial_orientation_error = eo;

  const double h = 1e-5;  // for q̈ = d/dt law along the flow
  auto sample_acceleration = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& v, double t) {
    return ((law.velocity(x + h * v, t + h, s.gain, true) -
             law.velocity(x - h * v, t - h, s.gain, true)) /
            (2 * h))
        .eval();
  };
  const int samples = static_cast<int>(std::ceil(s.duration / s.sample_interval - 1e-9)) + 1;
  std::vector<double> times;
  std::vector<Eigen::VectorXd> qs, vs, as;
  result.min_joint_limit_margin = std::numeric_limits<double>::infinity();
  double t = s.start_time;
  for (int k = 0; k < samples; ++k) {
    const Eigen::VectorXd v = law.velocity(q, t, s.gain, true, &ep, &eo);
    if (!q.allFinite() || !v.allFinite())
      throw std::invalid_argument(
          "generate_ik_trajectory: non-finite joint values at t = " + std::to_string(t) + " s");
    times.push_back(t);
    qs.push_back(q);
    vs.push_back(v);
    as.push_back(sample_acceleration(q, v, t));
    result.max_position_error = std::max(result.max_position_error, ep);
    result.max_orientation_error = std::max(result.max_orientation_error, eo);
    result.min_joint_limit_margin = std::min(result.min_joint_limit_margin, limit_margin(model, q));
    if (k + 1 == samples) break;
    for (int i = 0; i < substeps; ++i) {  // RK4
      const Eigen::VectorXd k1 = law.velocity(q, t, s.gain, true);
      const Eigen::VectorXd k2 = law.velocity(q + 0.5 * s.dt * k1, t + 0.5 * s.dt, s.gain, true);
      const Eigen::VectorXd k3 = law.velocity(q + 0.5 * s.dt * k2, t + 0.5 * s.dt, s.gain, true);
      const Eigen::VectorXd k4 = law.velocity(q + s.dt * k3, t + s.dt, s.gain, true);
      q += s.dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      t = s.start_time + (k * substeps + i + 1) * s.dt;
    }
  }
  result.trajectory = std::make_shared<HermiteJointTrajectory>(std::move(times), std::move(qs),
                                                               std::move(vs), std::move(as));
  return result;
}

}  // namespace hitrack
