#pragma once
// A task reference derived from a joint trajectory through the task's own map:
//   x_d = f(q_d),  ẋ_d = J(q_d) q̇_d,  ẍ_d = J(q_d) q̈_d + J̇(q_d, q̇_d) q̇_d.
// References derived from one q_d(t) are compatible with each other by
// construction (Section III-B, footnote 3): q_d satisfies every task at once.
//
// It evaluates its own copies of the model and of the task, so it does not
// disturb the controller's workspace; evaluate() is real-time safe.

#include <memory>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

class TaskMappedReference final : public Reference {
 public:
  /// `task` must have been built on `model` (its frames requested there);
  /// `joint_reference` has dimension model.dof(). Copies of the model and task
  /// are taken. Throws std::invalid_argument on size mismatch.
  TaskMappedReference(const RobotModel& model, const Task& task,
                      std::shared_ptr<Reference> joint_reference);
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;

 private:
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<Task> task_;
  std::shared_ptr<Reference> joint_reference_;
  Eigen::VectorXd q_, qd_, qdd_;
};

}  // namespace hitrack
