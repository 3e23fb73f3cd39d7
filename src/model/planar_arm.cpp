#include "hitrack/model/planar_arm.hpp"

#include <cmath>
#include <stdexcept>

namespace hitrack {

namespace {
PlanarArmParameters validated(PlanarArmParameters p) {
  const int n = static_cast<int>(p.links.size());
  if (n < 1) throw std::invalid_argument("PlanarArm: at least one link is required");
  for (int k = 0; k < n; ++k) {
    const PlanarLink& l = p.links[k];
    const std::string which = "PlanarArm: link " + std::to_string(k + 1) + ": ";
    if (!(l.length > 0.0)) throw std::invalid_argument(which + "length must be > 0");
    if (!(l.mass > 0.0)) throw std::invalid_argument(which + "mass must be > 0");
    if (!(l.inertia_zz >= 0.0)) throw std::invalid_argument(which + "inertia_zz must be >= 0");
    if (!std::isfinite(l.com_x) || !std::isfinite(l.com_y))
      throw std::invalid_argument(which + "centre of mass must be finite");
  }
  if (!(p.gravity >= 0.0) || !std::isfinite(p.gravity))
    throw std::invalid_argument("PlanarArm: gravity must be a finite value >= 0");
  const double inf = std::numeric_limits<double>::infinity();
  auto fill = [&](Eigen::VectorXd& v, double value, const char* what) {
    if (v.size() == 0) v = Eigen::VectorXd::Constant(n, value);
    if (v.size() != n)
      throw std::invalid_argument(std::string("PlanarArm: ") + what + " must have " +
                                  std::to_string(n) + " entries, got " + std::to_string(v.size()));
  };
  fill(p.position_lower, -inf, "position_lower");
  fill(p.position_upper, inf, "position_upper");
  fill(p.effort_limit, inf, "effort_limit");
  return p;
}
}  // namespace

PlanarArm::PlanarArm(PlanarArmParameters parameters)
    : RobotModel(static_cast<int>(parameters.links.size())),
      parameters_(validated(std::move(parameters))) {
  const int n = dof();
  std::vector<std::string> names;
  for (int k = 0; k < n; ++k) names.push_back("joint" + std::to_string(k + 1));
  set_joints(names, parameters_.position_lower, parameters_.position_upper,
             parameters_.effort_limit);
  add_native_frame("base");
  for (int k = 0; k < n; ++k) add_native_frame("link" + std::to_string(k + 1));
  add_native_frame("ee");
  theta_.setZero(n);
  theta_dot_.setZero(n);
  origin_.setZero(2, n + 1);
  origin_dot_.setZero(2, n + 1);
  jc_.setZero(2, n);
  jcd_.setZero(2, n);
}

std::unique_ptr<RobotModel> PlanarArm::clone() const {
  return std::unique_ptr<RobotModel>(new PlanarArm(*this));
}

// Columns j ≤ k of the Jacobian of a point p on link k: ẑ × (p − o_j); their
// derivative ẑ × (ṗ − ȯ_j). Columns j > k are zero.
void PlanarArm::point_jacobian(int k, const Eigen::Vector2d& p, const Eigen::Vector2d& pd,
                               Eigen::Ref<Eigen::Matrix2Xd> J,
                               Eigen::Ref<Eigen::Matrix2Xd> Jd) const {
  J.setZero();
  Jd.setZero();
  for (int j = 0; j <= k; ++j) {
    const Eigen::Vector2d d = p - origin_.col(j);
    const Eigen::Vector2d dd = pd - origin_dot_.col(j);
    J.col(j) << -d.y(), d.x();
    Jd.col(j) << -dd.y(), dd.x();
  }
}

// Absolute angles, joint positions and velocities: what the frames need.
void PlanarArm::compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd) {
  const int n = dof();
  double th = 0.0, thd = 0.0;
  for (int k = 0; k < n; ++k) {
    th += q(k);
    thd += qd(k);
    theta_(k) = th;
    theta_dot_(k) = thd;
    const Eigen::Vector2d axis(std::cos(th), std::sin(th));
    const Eigen::Vector2d axis_dot(-std::sin(th) * thd, std::cos(th) * thd);
    origin_.col(k + 1) = origin_.col(k) + parameters_.links[k].length * axis;
    origin_dot_.col(k + 1) = origin_dot_.col(k) + parameters_.links[k].length * axis_dot;
  }
}

void PlanarArm::compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd) {
  const int n = dof();
  PlanarArm::compute_kinematics(q, qd);
  inertia_.setZero();
  coriolis_.setZero();
  gravity_.setZero();
  for (int k = 0; k < n; ++k) {
    const PlanarLink& l = parameters_.links[k];
    const double c = std::cos(theta_(k)), s = std::sin(theta_(k));
    const Eigen::Vector2d r(c * l.com_x - s * l.com_y, s * l.com_x + c * l.com_y);
    const Eigen::Vector2d rd = theta_dot_(k) * Eigen::Vector2d(-r.y(), r.x());
    point_jacobian(k, origin_.col(k) + r, origin_dot_.col(k) + rd, jc_, jcd_);
    inertia_.noalias() += l.mass * jc_.transpose() * jc_;
    coriolis_.noalias() += l.mass * jc_.transpose() * jcd_;
    // J_ω of link k is [1 … 1 0 … 0] (k+1 ones)
    inertia_.topLeftCorner(k + 1, k + 1).array() += l.inertia_zz;
    // g = −Σ m_k J_ckᵀ a_g with a_g = (0, −g0)
    gravity_.noalias() += l.mass * parameters_.gravity * jc_.row(1).transpose();
  }
}

void PlanarArm::compute_native_frame(int native_index, FrameKinematics& out) {
  const int n = dof();
  out.jacobian.setZero();
  out.jacobian_dot.setZero();
  if (native_index == 0) {  // base
    out.pose.setIdentity();
    return;
  }
  // link k (0-based) frames have their origin at joint k; "ee" is the tip.
  const bool tip = native_index == n + 1;
  const int k = tip ? n - 1 : native_index - 1;
  const int o = tip ? n : k;
  const Eigen::Vector2d p = origin_.col(o), pd = origin_dot_.col(o);
  out.pose.setIdentity();
  out.pose.linear() = Eigen::AngleAxisd(theta_(k), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.pose.translation() << p.x(), p.y(), 0.0;
  point_jacobian(k, p, pd, jc_, jcd_);
  out.jacobian.topRows<2>() = jc_;
  out.jacobian_dot.topRows<2>() = jcd_;
  out.jacobian.row(5).head(k + 1).setOnes();
}

}  // namespace hitrack
