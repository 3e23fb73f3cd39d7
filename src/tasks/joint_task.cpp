#include "hitrack/tasks/joint_task.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace hitrack {

namespace {
std::vector<int> all_joints(const RobotModel& model) {
  std::vector<int> j(model.dof());
  std::iota(j.begin(), j.end(), 0);
  return j;
}
std::vector<int> checked(const std::string& name, const RobotModel& model, std::vector<int> j) {
  if (j.empty()) throw std::invalid_argument("joint task '" + name + "': no joints selected");
  for (std::size_t a = 0; a < j.size(); ++a) {
    if (j[a] < 0 || j[a] >= model.dof())
      throw std::invalid_argument("joint task '" + name + "': joint index " + std::to_string(j[a]) +
                                  " out of range [0, " + std::to_string(model.dof() - 1) + "]");
    if (std::count(j.begin(), j.end(), j[a]) > 1)
      throw std::invalid_argument("joint task '" + name + "': joint index " + std::to_string(j[a]) +
                                  " appears more than once");
  }
  return j;
}
}  // namespace

JointTask::JointTask(std::string name, const RobotModel& model)
    : JointTask(std::move(name), model, all_joints(model)) {}

JointTask::JointTask(std::string name, const RobotModel& model, std::vector<int> joints)
    : Task(name, static_cast<int>(joints.size()), model.dof()),
      joints_(checked(name, model, std::move(joints))) {
  for (int a = 0; a < dim(); ++a) jacobian_(a, joints_[a]) = 1.0;
}

std::unique_ptr<Task> JointTask::clone() const {
  return std::unique_ptr<Task>(new JointTask(*this));
}

void JointTask::update(const RobotModel& model, double) {
  for (int a = 0; a < dim(); ++a) value_(a) = model.q()(joints_[a]);
}

}  // namespace hitrack
