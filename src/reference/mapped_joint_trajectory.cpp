#include "hitrack/reference/mapped_joint_trajectory.hpp"

#include <stdexcept>

namespace hitrack {

MappedJointTrajectory::MappedJointTrajectory(const RobotModel& model,
                                             std::shared_ptr<Reference> joint_reference)
    : model_(model.clone()), joint_reference_(std::move(joint_reference)) {
  if (!joint_reference_) throw std::invalid_argument("MappedJointTrajectory: no joint reference");
  if (joint_reference_->dim() != model.dof())
    throw std::invalid_argument("MappedJointTrajectory: the joint reference has dimension " +
                                std::to_string(joint_reference_->dim()) + ", the model has " +
                                std::to_string(model.dof()) + " joints");
  q_.setZero(model.dof());
  qd_.setZero(model.dof());
  qdd_.setZero(model.dof());
}

void MappedJointTrajectory::add_task(const RobotModel& task_model, const Task& task) {
  const std::string what = "MappedJointTrajectory: task '" + task.name() + "'";
  if (task.dof() != model_->dof())
    throw std::invalid_argument(what + " was built for " + std::to_string(task.dof()) +
                                " joints, the shared model has " + std::to_string(model_->dof()));
  if (task_model.backend() != model_->backend() || task_model.dof() != model_->dof())
    throw std::invalid_argument(
        what + " was built on a " + task_model.backend() + " model with " +
        std::to_string(task_model.dof()) + " joints, the shared model is " + model_->backend() +
        " with " + std::to_string(model_->dof()) +
        " joints; share a joint trajectory only between tasks of one model");
  // the task reads frames by index: the shared copy's frame table must be that
  // of the task's model, or a beginning of it (frames added since)
  if (task_model.frame_count() < model_->frame_count())
    throw std::invalid_argument(
        what + ": its model has " + std::to_string(task_model.frame_count()) +
        " frames, the shared model " + std::to_string(model_->frame_count()) +
        "; it is not the model the shared one was copied from");
  for (int i = 0; i < model_->frame_count(); ++i)
    if (task_model.frame_name(i) != model_->frame_name(i))
      throw std::invalid_argument(what + ": frame " + std::to_string(i) + " of its model is '" +
                                  task_model.frame_name(i) + "', of the shared model '" +
                                  model_->frame_name(i) +
                                  "'; it is not the model the shared one was copied from");
  if (task_model.frame_count() > model_->frame_count()) {
    // frames were added after the copy: retake it, keeping the earlier requests
    std::unique_ptr<RobotModel> fresh = task_model.clone();
    for (int i = 0; i < model_->frame_count(); ++i)
      if (model_->frame_requested(i)) fresh->request_frame(i);
    model_ = std::move(fresh);
  } else {
    for (int i = 0; i < task_model.frame_count(); ++i)
      if (task_model.frame_requested(i)) model_->request_frame(i);
  }
  // newly requested frames were not computed at the cached t
  evaluated_ = false;
}

void MappedJointTrajectory::evaluate(double t) {
  if (evaluated_ && t == time_) return;
  joint_reference_->evaluate(t, q_, qd_, qdd_);
  model_->update_kinematics(q_, qd_);
  time_ = t;
  evaluated_ = true;
  ++computed_evaluations_;
}

}  // namespace hitrack
