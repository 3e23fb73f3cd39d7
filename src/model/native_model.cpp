#include "hitrack/model/native_model.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace hitrack {

namespace {

using spatial::Vector6d;

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The number of joints of a consistent description (see the header); runs
// before RobotModel, which needs it.
int checked_dof(const NativeModel::Description& d) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument(d.source + ": " + what);
  };
  const std::size_t n = d.bodies.size();
  if (n == 0) fail("the description has no body");
  if (d.joint_names.size() != n || d.lower.size() != n || d.upper.size() != n ||
      d.effort.size() != n)
    fail("the description has " + std::to_string(n) +
         " bodies but not as many joint names and limits");
  if (d.links.empty() || d.links.size() != d.link_frames.size())
    fail("the description needs one link frame per link, the base first");
  if (d.links.front() != d.base || d.links.back() != d.tip)
    fail("the description's base and tip must be its first and last link");
  if (!d.gravity.allFinite()) fail("the gravity vector must be finite");
  for (const NativeModel::LinkFrame& f : d.link_frames)
    if (f.body < -1 || f.body >= static_cast<int>(n) || !f.offset.matrix().allFinite())
      fail("a link frame has no valid body or offset");
  for (std::size_t k = 0; k < n; ++k) {
    const NativeModel::Body& b = d.bodies[k];
    if (!(b.mass > 0) || !std::isfinite(b.mass) || !b.com.allFinite() ||
        !b.inertia_com.allFinite() || !b.tree.matrix().allFinite() ||
        !(std::abs(b.axis.norm() - 1.0) < 1e-9))
      fail("body '" + b.link + "' needs a positive mass, finite parameters and a unit axis");
    if (!(d.lower[k] <= d.upper[k]))
      fail("joint '" + d.joint_names[k] + "' has its lower limit above its upper limit");
  }
  return static_cast<int>(n);
}

// A body's own lumped inertia as mass properties in its frame.
Payload nominal_inertia(const NativeModel::Body& b) {
  Payload p;
  p.mass = b.mass;
  p.com = b.com;
  p.inertia_com = b.inertia_com;
  return p;
}

// The index a of a joint axis that is exactly ±e_a, or −1 for another axis.
int coordinate_axis(const Eigen::Vector3d& u) {
  for (int a = 0; a < 3; ++a)
    if (std::abs(u(a)) == 1.0 && u((a + 1) % 3) == 0.0 && u((a + 2) % 3) == 0.0) return a;
  return -1;
}

// J R_u(q) for a unit axis u, a = coordinate_axis(u). About ±e_a (most URDF
// joints) R_u(q) turns only the two columns of J other than a, in their plane:
// 12 products, where the general path forms R_u(q) from Rodrigues' formula and
// a 3 × 3 product.
void rotate_about_joint_axis(const Eigen::Matrix3d& J, const Eigen::Vector3d& u, int a, double q,
                             Eigen::Matrix3d& out) {
  if (a < 0) {
    out.noalias() = J * Eigen::AngleAxisd(q, u).toRotationMatrix();
    return;
  }
  const int p = (a + 1) % 3, r = (a + 2) % 3;
  const double c = std::cos(q), s = u(a) * std::sin(q);
  out.col(a) = J.col(a);
  out.col(p) = c * J.col(p) + s * J.col(r);
  out.col(r) = c * J.col(r) - s * J.col(p);
}

}  // namespace

// ------------------------------------------------------------ construction
NativeModel::NativeModel(Description d)
    : RobotModel(checked_dof(d)),
      source_(std::move(d.source)),
      base_(std::move(d.base)),
      tip_(std::move(d.tip)),
      gravity_world_(d.gravity),
      links_(std::move(d.links)),
      link_frames_(std::move(d.link_frames)),
      fixed_frames_(std::move(d.fixed_frames)),
      bodies_(std::move(d.bodies)),
      state_(bodies_.size()) {
  effective_.reserve(bodies_.size());
  for (const Body& b : bodies_) {
    effective_.push_back(nominal_inertia(b));
    axis_index_.push_back(coordinate_axis(b.axis));
  }
  // native frame i is links_[i] (base first), as in KdlModel
  for (const std::string& link : links_) add_native_frame(link);
  for (const FixedFrame& f : fixed_frames_) add_frame(f.name, f.parent, f.offset);
  set_joints(std::move(d.joint_names), to_vector(d.lower), to_vector(d.upper), to_vector(d.effort));
}

std::unique_ptr<RobotModel> NativeModel::clone() const {
  return std::unique_ptr<RobotModel>(new NativeModel(*this));
}

// ------------------------------------------------------------ payload
// Fixed-size arithmetic on the preallocated effective_: no allocation.
PayloadStatus NativeModel::attach_payload(int native_index, const Payload& payload) {
  const LinkFrame& link = link_frames_[native_index];
  if (link.body < 0) return PayloadStatus::frame_not_on_moving_body;
  detach_payload();  // one payload at a time: the earlier one goes first
  effective_[link.body] = combine_rigid_bodies(nominal_inertia(bodies_[link.body]),
                                               transform_payload(payload, link.offset));
  payload_body_ = link.body;
  return PayloadStatus::ok;
}

void NativeModel::detach_payload() {
  if (payload_body_ < 0) return;
  effective_[payload_body_] = nominal_inertia(bodies_[payload_body_]);
  payload_body_ = -1;
}

// ------------------------------------------------------------ evaluation
void NativeModel::propagate_kinematics(int k, double q, double qd) {
  Eigen::Matrix3d parent_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d parent_position = Eigen::Vector3d::Zero();
  Vector6d parent_twist = Vector6d::Zero();
  if (k > 0) {
    const BodyState& parent = state_[k - 1];
    parent_rotation = parent.rotation;
    parent_position = parent.position;
    parent_twist = parent.twist;
  }
  const Body& b = bodies_[k];
  BodyState& s = state_[k];
  const Eigen::Matrix3d joint_rotation = parent_rotation * b.tree.linear();
  Eigen::Vector3d position = parent_position;
  position.noalias() += parent_rotation * b.tree.translation();
  // the joint axis in the world: ± a column of the joint frame's rotation for ±e_a
  const int a = axis_index_[k];
  const Eigen::Vector3d z = a < 0 ? Eigen::Vector3d(joint_rotation * b.axis)
                                  : Eigen::Vector3d(b.axis(a) * joint_rotation.col(a));
  if (b.prismatic) {
    s.rotation = joint_rotation;
    position += q * z;
    s.motion_subspace << 0, 0, 0, z;
  } else {
    rotate_about_joint_axis(joint_rotation, b.axis, a, q, s.rotation);
    s.motion_subspace << z, position.cross(z);
  }
  s.position = position;
  // Ṡ_k = V_k × S_k = V_{k−1} × S_k (S_k × S_k = 0); the parent's twist keeps
  // Ṡ_1 exactly zero
  s.motion_subspace_rate = spatial::cross_motion(parent_twist, s.motion_subspace);
  s.twist = parent_twist + qd * s.motion_subspace;
}

// The frames read pose, S, Ṡ and V only (compute_native_frame).
void NativeModel::compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd) {
  for (int k = 0; k < dof(); ++k) propagate_kinematics(k, q(k), qd(k));
}

void NativeModel::compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd) {
  const int n = dof();

  // forward pass: poses, S, V, Ṡ, and each body's I, İ and momentum (the
  // composite slots hold the body's own values until the backward pass)
  for (int k = 0; k < n; ++k) {
    propagate_kinematics(k, q(k), qd(k));
    const Payload& b = effective_[k];  // the body's own inertia, or with the payload
    BodyState& s = state_[k];
    const Eigen::Vector3d& position = s.position;

    // I_k about the world origin
    const Eigen::Vector3d c = position + s.rotation * b.com;
    const Eigen::Matrix3d inertia_com = s.rotation * b.inertia_com * s.rotation.transpose();
    const Eigen::Matrix3d cc = c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
    s.composite.mass = b.mass;
    s.composite.first_moment = b.mass * c;
    s.composite.inertia_origin = inertia_com + b.mass * cc;
    // İ_k: ċ = v + ω × c,  Ī̇ = [ω]× I_c − I_c [ω]× + m (2 cᵀċ 1 − ċ cᵀ − c ċᵀ)
    const Eigen::Vector3d w = s.twist.head<3>();
    const Eigen::Vector3d c_dot = s.twist.tail<3>() + w.cross(c);
    Eigen::Matrix3d w_ic;  // [ω]× I_c; its transpose is −I_c [ω]×
    for (int i = 0; i < 3; ++i) w_ic.col(i) = w.cross(inertia_com.col(i));
    const Eigen::Matrix3d c_cdot = c_dot * c.transpose();
    s.composite_rate.mass = 0.0;
    s.composite_rate.first_moment = b.mass * c_dot;
    s.composite_rate.inertia_origin =
        w_ic + w_ic.transpose() +
        b.mass * (2.0 * c.dot(c_dot) * Eigen::Matrix3d::Identity() - c_cdot - c_cdot.transpose());
    s.composite_momentum = s.composite.apply(s.twist);
  }

  // backward pass: composites, then the per-joint vectors F, a, d
  for (int k = n - 1; k >= 0; --k) {
    BodyState& s = state_[k];
    if (k + 1 < n) {
      const BodyState& child = state_[k + 1];
      s.composite += child.composite;
      s.composite_rate += child.composite_rate;
      s.composite_momentum += child.composite_momentum;
    }
    const Vector6d& S = s.motion_subspace;
    s.force = s.composite.apply(S);
    const Vector6d half_rate = 0.5 * s.composite_rate.apply(S);
    const Vector6d half_gyro = 0.5 * spatial::cross_force(S, s.composite_momentum);
    s.coriolis_upper = s.composite.apply(s.motion_subspace_rate) + half_rate + half_gyro;
    s.coriolis_lower = half_rate - half_gyro;
    // g_k = S_kᵀ I^c_k [0; −g]
    Vector6d lift;
    lift << -s.composite.first_moment.cross(gravity_world_), -s.composite.mass * gravity_world_;
    gravity_(k) = S.dot(lift);
  }

  // M_ij = S_iᵀ F_j and C (header comment), i ≤ j, mirrored for i > j
  for (int j = 0; j < n; ++j) {
    const BodyState& sj = state_[j];
    for (int i = 0; i <= j; ++i) {
      const BodyState& si = state_[i];
      const double m_ij = si.motion_subspace.dot(sj.force);
      inertia_(i, j) = m_ij;
      inertia_(j, i) = m_ij;
      coriolis_(i, j) = si.motion_subspace.dot(sj.coriolis_upper);
      if (i < j)  // C_ji, row j > column i
        coriolis_(j, i) =
            sj.force.dot(si.motion_subspace_rate) + sj.coriolis_lower.dot(si.motion_subspace);
    }
  }
}

void NativeModel::compute_native_frame(int native_index, FrameKinematics& out) {
  const LinkFrame& link = link_frames_[native_index];
  if (link.body < 0) {  // fixed to the base: constant pose, no motion
    out.pose = link.offset;
    out.jacobian.setZero();
    out.jacobian_dot.setZero();
    return;
  }
  const BodyState& body = state_[link.body];
  out.pose.linear().noalias() = body.rotation * link.offset.linear();
  out.pose.translation() = body.position;
  out.pose.translation().noalias() += body.rotation * link.offset.translation();
  const Eigen::Vector3d p = out.pose.translation();
  const Eigen::Vector3d p_dot = body.twist.tail<3>() + body.twist.head<3>().cross(p);
  for (int j = 0; j <= link.body; ++j) {
    const Vector6d& S = state_[j].motion_subspace;
    const Vector6d& S_dot = state_[j].motion_subspace_rate;
    const Eigen::Vector3d s_ang = S.head<3>(), sd_ang = S_dot.head<3>();
    out.jacobian.col(j).head<3>() = S.tail<3>() + s_ang.cross(p);
    out.jacobian.col(j).tail<3>() = s_ang;
    out.jacobian_dot.col(j).head<3>() = S_dot.tail<3>() + sd_ang.cross(p) + s_ang.cross(p_dot);
    out.jacobian_dot.col(j).tail<3>() = sd_ang;
  }
  const int rest = dof() - link.body - 1;
  out.jacobian.rightCols(rest).setZero();
  out.jacobian_dot.rightCols(rest).setZero();
}

}  // namespace hitrack
