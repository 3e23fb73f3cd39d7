#include "hitrack/reference/task_mapped_reference.hpp"

#include <stdexcept>

namespace hitrack {

TaskMappedReference::TaskMappedReference(const RobotModel& model, const Task& task,
                                         std::shared_ptr<Reference> joint_reference)
    : Reference(task.dim()),
      model_(model.clone()),
      task_(task.clone()),
      joint_reference_(std::move(joint_reference)) {
  if (!joint_reference_)
    throw std::invalid_argument("TaskMappedReference: no joint reference for task '" + task.name() +
                                "'");
  if (joint_reference_->dim() != model.dof())
    throw std::invalid_argument("TaskMappedReference: task '" + task.name() +
                                "': the joint reference has dimension " +
                                std::to_string(joint_reference_->dim()) + ", the model has " +
                                std::to_string(model.dof()) + " joints");
  if (task.dof() != model.dof())
    throw std::invalid_argument("TaskMappedReference: task '" + task.name() + "' was built for " +
                                std::to_string(task.dof()) + " joints, the model has " +
                                std::to_string(model.dof()));
  q_.setZero(model.dof());
  qd_.setZero(model.dof());
  qdd_.setZero(model.dof());
}

void TaskMappedReference::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x,
                                   Eigen::Ref<Eigen::VectorXd> xd,
                                   Eigen::Ref<Eigen::VectorXd> xdd) {
  joint_reference_->evaluate(t, q_, qd_, qdd_);
  model_->update(q_, qd_);
  task_->update(*model_, t);
  x = task_->value();
  xd.noalias() = task_->jacobian() * qd_;
  xdd.noalias() = task_->jacobian() * qdd_;
  xdd.noalias() += task_->jacobian_dot() * qd_;
}

}  // namespace hitrack
