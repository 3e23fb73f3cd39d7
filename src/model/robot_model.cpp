#include "hitrack/model/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "hitrack/model/frame_point.hpp"

namespace hitrack {

// ------------------------------------------------------------ payload.hpp
const char* to_string(PayloadStatus status) {
  switch (status) {
    case PayloadStatus::ok:
      return "ok";
    case PayloadStatus::unsupported:
      return "this model's backend does not support payloads";
    case PayloadStatus::unknown_frame:
      return "no frame has this index";
    case PayloadStatus::frame_not_on_moving_body:
      return "the frame is fixed to the base, not on a moving body";
    case PayloadStatus::invalid_mass:
      return "the payload mass is negative or not finite";
    case PayloadStatus::invalid_com:
      return "the payload centre of mass is not finite";
    case PayloadStatus::invalid_inertia:
      return "the payload inertia is not finite, symmetric and positive semi-definite "
             "(or not zero for a zero mass)";
  }
  return "unknown payload status";
}

PayloadStatus check_payload(const Payload& payload) {
  if (!std::isfinite(payload.mass) || payload.mass < 0.0) return PayloadStatus::invalid_mass;
  if (!payload.com.allFinite()) return PayloadStatus::invalid_com;
  const Eigen::Matrix3d& I = payload.inertia_com;
  if (!I.allFinite()) return PayloadStatus::invalid_inertia;
  const double scale = I.cwiseAbs().maxCoeff();
  if (payload.mass == 0.0) return scale == 0.0 ? PayloadStatus::ok : PayloadStatus::invalid_inertia;
  if (scale == 0.0) return PayloadStatus::ok;  // a point mass
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > kPayloadInertiaTolerance * scale)
    return PayloadStatus::invalid_inertia;
  // fixed-size 3×3: the closed-form solver works on the stack (no allocation)
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(0.5 * (I + I.transpose()), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d& moments = eigen.eigenvalues();  // ascending
  if (!(moments(0) >= -kPayloadInertiaTolerance * std::max(moments(2), 0.0)))
    return PayloadStatus::invalid_inertia;
  return PayloadStatus::ok;
}

Payload transform_payload(const Payload& body, const Eigen::Isometry3d& target_from_body) {
  Payload out;
  out.mass = body.mass;
  out.com = target_from_body * body.com;
  const Eigen::Matrix3d& R = target_from_body.linear();
  out.inertia_com.noalias() = R * body.inertia_com * R.transpose();
  return out;
}

Payload combine_rigid_bodies(const Payload& a, const Payload& b) {
  Payload out;
  out.mass = a.mass + b.mass;
  if (!(out.mass > 0.0)) {
    out.com = a.com;
    out.inertia_com = a.inertia_com + b.inertia_com;
    return out;
  }
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  // parallel-axis theorem: each body's inertia moved from its own com to the
  // common one
  const auto shifted = [&out](const Payload& p) {
    const Eigen::Vector3d d = p.com - out.com;
    Eigen::Matrix3d shift = d.squaredNorm() * Eigen::Matrix3d::Identity();
    shift.noalias() -= d * d.transpose();
    return Eigen::Matrix3d(p.inertia_com + p.mass * shift);
  };
  out.inertia_com = shifted(a) + shifted(b);
  return out;
}

// ------------------------------------------------------------ RobotModel
RobotModel::RobotModel(int dof)
    : inertia_(Eigen::MatrixXd::Identity(dof, dof)),
      coriolis_(Eigen::MatrixXd::Zero(dof, dof)),
      gravity_(Eigen::VectorXd::Zero(dof)),
      dof_(dof),
      position_lower_(Eigen::VectorXd::Constant(dof, -std::numeric_limits<double>::infinity())),
      position_upper_(Eigen::VectorXd::Constant(dof, std::numeric_limits<double>::infinity())),
      effort_limit_(Eigen::VectorXd::Constant(dof, std::numeric_limits<double>::infinity())),
      q_(Eigen::VectorXd::Zero(dof)),
      qd_(Eigen::VectorXd::Zero(dof)) {
  if (dof < 1) throw std::invalid_argument("RobotModel: the number of joints must be >= 1");
  for (int i = 0; i < dof; ++i) joint_names_.push_back("joint" + std::to_string(i + 1));
}

RobotModel::~RobotModel() = default;

void RobotModel::set_joints(std::vector<std::string> names, Eigen::VectorXd lower,
                            Eigen::VectorXd upper, Eigen::VectorXd effort) {
  if (static_cast<int>(names.size()) != dof_ || lower.size() != dof_ || upper.size() != dof_ ||
      effort.size() != dof_)
    throw std::invalid_argument("RobotModel::set_joints: expected " + std::to_string(dof_) +
                                " names and limits");
  joint_names_ = std::move(names);
  position_lower_ = std::move(lower);
  position_upper_ = std::move(upper);
  effort_limit_ = std::move(effort);
}

int RobotModel::add_native_frame(const std::string& name) {
  if (has_frame(name)) throw std::invalid_argument("RobotModel: duplicate frame '" + name + "'");
  Frame f;
  f.name = name;
  f.native_index = 0;
  for (const Frame& g : frames_)
    if (g.parent < 0) ++f.native_index;
  f.kinematics.jacobian = Matrix6Xd::Zero(6, dof_);
  f.kinematics.jacobian_dot = Matrix6Xd::Zero(6, dof_);
  frames_.push_back(std::move(f));
  return frames_.back().native_index;
}

bool RobotModel::has_frame(const std::string& name) const {
  for (const Frame& f : frames_)
    if (f.name == name) return true;
  return false;
}

int RobotModel::find_frame(const std::string& name) const {
  for (int i = 0; i < frame_count(); ++i)
    if (frames_[i].name == name) return i;
  std::string known;
  for (const Frame& f : frames_) known += (known.empty() ? "" : ", ") + f.name;
  throw std::invalid_argument("unknown frame '" + name + "' (the model has: " + known + ")");
}

int RobotModel::add_frame(const std::string& name, const std::string& parent,
                          const Eigen::Isometry3d& offset) {
  if (has_frame(name)) throw std::invalid_argument("RobotModel: duplicate frame '" + name + "'");
  const int p = find_frame(parent);
  Frame f;
  f.name = name;
  f.parent = p;
  f.offset = offset;
  f.kinematics.jacobian = Matrix6Xd::Zero(6, dof_);
  f.kinematics.jacobian_dot = Matrix6Xd::Zero(6, dof_);
  frames_.push_back(std::move(f));
  return frame_count() - 1;
}

void RobotModel::request_frame(int index) {
  Frame& f = frames_.at(index);
  f.requested = true;
  if (f.parent >= 0) request_frame(f.parent);
}

// A q or q̇ of another size would resize q_ (an allocation) and then be read
// past its end by the backend: refused before anything is touched.
bool RobotModel::accept_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd) {
  if (q.size() != dof_ || qd.size() != dof_) return false;
  q_ = q;
  qd_ = qd;
  return true;
}

bool RobotModel::update(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) {
  if (!accept_state(q, qd)) return false;
  compute_dynamics(q, qd);
  update_frames();
  return true;
}

bool RobotModel::update_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd) {
  if (!accept_state(q, qd)) return false;
  compute_kinematics(q, qd);
  update_frames();
  return true;
}

void RobotModel::compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd) {
  compute_dynamics(q, qd);
}

PayloadStatus RobotModel::set_payload(int frame_index, const Payload& payload) {
  if (!supports_payload()) return PayloadStatus::unsupported;
  if (frame_index < 0 || frame_index >= frame_count()) return PayloadStatus::unknown_frame;
  const PayloadStatus valid = check_payload(payload);
  if (valid != PayloadStatus::ok) return valid;
  if (payload.mass == 0.0) {
    clear_payload();
    return PayloadStatus::ok;
  }
  // native ← frame: the offsets from the frame up to the native frame it hangs on
  Eigen::Isometry3d native_from_frame = Eigen::Isometry3d::Identity();
  int native = frame_index;
  while (frames_[native].parent >= 0) {
    native_from_frame = frames_[native].offset * native_from_frame;
    native = frames_[native].parent;
  }
  // the backends combine with the symmetric part only (check_payload() allows
  // rounding-level asymmetry), so their M stays exactly symmetric
  Payload in_native = transform_payload(payload, native_from_frame);
  const Eigen::Matrix3d symmetric =
      0.5 * (in_native.inertia_com + in_native.inertia_com.transpose());
  in_native.inertia_com = symmetric;
  const PayloadStatus attached = attach_payload(frames_[native].native_index, in_native);
  if (attached != PayloadStatus::ok) return attached;
  payload_ = payload;
  payload_frame_ = frame_index;
  return PayloadStatus::ok;
}

void RobotModel::clear_payload() {
  detach_payload();
  payload_ = Payload();
  payload_frame_ = -1;
}

PayloadStatus RobotModel::attach_payload(int /*native_index*/, const Payload& /*payload*/) {
  return PayloadStatus::unsupported;
}

void RobotModel::update_frames() {
  // parents precede children in frames_, so one pass suffices
  for (Frame& f : frames_) {
    if (!f.requested) continue;
    if (f.parent < 0)
      compute_native_frame(f.native_index, f.kinematics);
    else
      derive_frame(frames_[f.parent], f.offset, f.kinematics);
  }
}

// A frame fixed on its parent: its origin is a point fixed on the parent
// (frame_point.hpp), its rotation the parent's, so the angular rows are the
// parent's.
void RobotModel::derive_frame(const Frame& parent, const Eigen::Isometry3d& offset,
                              FrameKinematics& out) const {
  const FrameKinematics& p = parent.kinematics;
  Eigen::Vector3d origin;
  frame_point_kinematics(p, offset.translation(), qd_, origin, out.jacobian.topRows<3>(),
                         out.jacobian_dot.topRows<3>());
  out.pose.linear().noalias() = p.pose.linear() * offset.linear();
  out.pose.translation() = origin;
  out.jacobian.bottomRows<3>() = p.jacobian.bottomRows<3>();
  out.jacobian_dot.bottomRows<3>() = p.jacobian_dot.bottomRows<3>();
}

}  // namespace hitrack
