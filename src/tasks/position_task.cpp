#include "hitrack/tasks/position_task.hpp"

#include <algorithm>
#include <stdexcept>

#include "hitrack/math/skew.hpp"

namespace hitrack {

namespace {
std::vector<int> checked(const std::string& name, std::vector<int> c) {
  if (c.empty() || c.size() > 3)
    throw std::invalid_argument("position task '" + name + "': 1 to 3 components expected, got " +
                                std::to_string(c.size()));
  for (int a : c) {
    if (a < 0 || a > 2)
      throw std::invalid_argument("position task '" + name + "': component " + std::to_string(a) +
                                  " is not 0 (x), 1 (y) or 2 (z)");
    if (std::count(c.begin(), c.end(), a) > 1)
      throw std::invalid_argument("position task '" + name + "': component " + std::to_string(a) +
                                  " appears more than once");
  }
  return c;
}
}  // namespace

PositionTask::PositionTask(std::string name, RobotModel& model, const std::string& frame,
                           std::vector<int> components, const Eigen::Vector3d& offset)
    : Task(name, static_cast<int>(components.size()), model.dof()),
      frame_(model.find_frame(frame)),
      components_(checked(name, std::move(components))),
      offset_(offset) {
  model.request_frame(frame_);
}

std::unique_ptr<Task> PositionTask::clone() const {
  return std::unique_ptr<Task>(new PositionTask(*this));
}

void PositionTask::update(const RobotModel& model, double) {
  const FrameKinematics& f = model.frame(frame_);
  const Eigen::Vector3d r = f.pose.linear() * offset_;
  const Eigen::Vector3d p = f.pose.translation() + r;
  const Eigen::Vector3d omega = f.jacobian.bottomRows<3>() * model.qd();
  const Eigen::Matrix3d rx = skew(r), rdx = skew(omega.cross(r));
  for (int a = 0; a < dim(); ++a) {
    const int c = components_[a];
    value_(a) = p(c);
    jacobian_.row(a) = f.jacobian.row(c);
    jacobian_.row(a).noalias() -= rx.row(c) * f.jacobian.bottomRows<3>();
    jacobian_dot_.row(a) = f.jacobian_dot.row(c);
    jacobian_dot_.row(a).noalias() -= rx.row(c) * f.jacobian_dot.bottomRows<3>();
    jacobian_dot_.row(a).noalias() -= rdx.row(c) * f.jacobian.bottomRows<3>();
  }
}

}  // namespace hitrack
