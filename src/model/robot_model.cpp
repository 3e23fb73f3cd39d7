#include "hitrack/model/robot_model.hpp"

#include <limits>
#include <stdexcept>

#include "hitrack/model/frame_point.hpp"

namespace hitrack {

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
