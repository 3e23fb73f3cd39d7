#include "hitrack/reference/task_mapped_reference.hpp"

#include <stdexcept>

namespace hitrack {

namespace {

// The checks of the single-reference constructor, with its messages, before the
// private MappedJointTrajectory is made.
std::shared_ptr<MappedJointTrajectory> private_joint_trajectory(
    const RobotModel& model, const Task& task, std::shared_ptr<Reference> joint_reference) {
  if (!joint_reference)
    throw std::invalid_argument("TaskMappedReference: no joint reference for task '" + task.name() +
                                "'");
  if (joint_reference->dim() != model.dof())
    throw std::invalid_argument("TaskMappedReference: task '" + task.name() +
                                "': the joint reference has dimension " +
                                std::to_string(joint_reference->dim()) + ", the model has " +
                                std::to_string(model.dof()) + " joints");
  return std::make_shared<MappedJointTrajectory>(model, std::move(joint_reference));
}

}  // namespace

TaskMappedReference::TaskMappedReference(const RobotModel& model, const Task& task,
                                         std::shared_ptr<Reference> joint_reference)
    : TaskMappedReference(private_joint_trajectory(model, task, std::move(joint_reference)), model,
                          task) {}

TaskMappedReference::TaskMappedReference(std::shared_ptr<MappedJointTrajectory> joint_trajectory,
                                         const RobotModel& model, const Task& task)
    : Reference(task.dim()),
      joint_trajectory_(std::move(joint_trajectory)),
      task_(task.clone()),
      x_(Eigen::VectorXd::Zero(task.dim())),
      xd_(Eigen::VectorXd::Zero(task.dim())),
      xdd_(Eigen::VectorXd::Zero(task.dim())) {
  if (!joint_trajectory_)
    throw std::invalid_argument("TaskMappedReference: no joint trajectory for task '" +
                                task.name() + "'");
  if (task.dof() != model.dof())
    throw std::invalid_argument("TaskMappedReference: task '" + task.name() + "' was built for " +
                                std::to_string(task.dof()) + " joints, the model has " +
                                std::to_string(model.dof()));
  joint_trajectory_->add_task(model, task);
}

void TaskMappedReference::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x,
                                   Eigen::Ref<Eigen::VectorXd> xd,
                                   Eigen::Ref<Eigen::VectorXd> xdd) {
  // A reference is a function of t alone: asked again at the same t (a gated
  // task's desired signal is read by the controller's copy of the task and by
  // the copy inside the task's own mapped reference), it repeats its result.
  if (t != evaluated_at_) {
    // a cache hit if another reference of the same q_d was evaluated at t; a task
    // that evaluates references in its update (a gated task's desired signal)
    // does so at this t, so the shared model stays at q_d(t) throughout
    MappedJointTrajectory& q_d = *joint_trajectory_;
    q_d.evaluate(t);
    task_->update(q_d.model(), t);
    x_ = task_->value();
    xd_.noalias() = task_->jacobian() * q_d.qd();
    xdd_.noalias() = task_->jacobian() * q_d.qdd();
    xdd_.noalias() += task_->jacobian_dot() * q_d.qd();
    evaluated_at_ = t;
  }
  x = x_;
  xd = xd_;
  xdd = xdd_;
}

}  // namespace hitrack
