#include "hitrack/tasks/position_task.hpp"

#include <algorithm>
#include <stdexcept>

#include "hitrack/model/frame_point.hpp"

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
      offset_(offset),
      point_jacobian_(3, model.dof()),
      point_jacobian_dot_(3, model.dof()) {
  model.request_frame(frame_);
}

std::unique_ptr<Task> PositionTask::clone() const {
  return std::unique_ptr<Task>(new PositionTask(*this));
}

void PositionTask::update(const RobotModel& model, double) {
  Eigen::Vector3d p;
  frame_point_kinematics(model.frame(frame_), offset_, model.qd(), p, point_jacobian_,
                         point_jacobian_dot_);
  // x = S p: the selected rows
  for (int a = 0; a < dim(); ++a) {
    const int c = components_[a];
    value_(a) = p(c);
    jacobian_.row(a) = point_jacobian_.row(c);
    jacobian_dot_.row(a) = point_jacobian_dot_.row(c);
  }
}

}  // namespace hitrack
