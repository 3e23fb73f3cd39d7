#pragma once
// A task reference derived from a joint trajectory through the task's own map:
//   x_d = f(q_d),  ẋ_d = J(q_d) q̇_d,  ẍ_d = J(q_d) q̈_d + J̇(q_d, q̇_d) q̇_d.
// References derived from one q_d(t) are compatible with each other by
// construction (Section III-B, footnote 3): q_d satisfies every task at once.
//
// It evaluates its own copy of the task on a model copy that is not the
// controller's, so it does not disturb the controller's workspace; evaluate() is
// real-time safe. q_d and the model copy live in a MappedJointTrajectory, which
// evaluates them once per t (kinematics only: f, J and J̇ need the frames, not
// M, C, g) for every reference that shares it: give all references mapped from
// one joint trajectory on one model the same MappedJointTrajectory (the
// scenario loader does). The first constructor makes a private one. Asked
// again at the t of its last evaluation, it repeats that result.

#include <limits>
#include <memory>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/mapped_joint_trajectory.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

/// x_d = f(q_d), ẋ_d = J q̇_d, ẍ_d = J q̈_d + J̇ q̇_d of one task (see the
/// header comment).
class TaskMappedReference final : public Reference {
 public:
  /// Copies of the model and task are taken (the model's in a
  /// MappedJointTrajectory of its own); `joint_reference` is shared.
  /// @param model            the model `task` was built on (n joints).
  /// @param task             the task (m_i rows); its frames requested on `model`.
  /// @param joint_reference  q_d(t), dimension n; not null.
  /// @throws std::invalid_argument for a null joint reference or a size mismatch.
  /// @setup
  TaskMappedReference(const RobotModel& model, const Task& task,
                      std::shared_ptr<Reference> joint_reference);
  /// The same on a shared evaluation of q_d: its frames are requested in the
  /// shared copy (MappedJointTrajectory::add_task). A copy of the task is
  /// taken; `joint_trajectory` is shared.
  /// @param joint_trajectory  the shared q_d evaluation; not null.
  /// @param model             the model `task` was built on: the one
  ///                          `joint_trajectory` was made from, or a clone of it.
  /// @param task              the task (m_i rows).
  /// @throws std::invalid_argument for a null `joint_trajectory`, a size
  ///         mismatch or a model that does not fit.
  /// @setup
  TaskMappedReference(std::shared_ptr<MappedJointTrajectory> joint_trajectory,
                      const RobotModel& model, const Task& task);
  /// Maps q_d(t) through the task; repeats the last result at the same t.
  /// @param t    time, s.
  /// @param x    output x_d(t), size m_i.
  /// @param xd   output ẋ_d(t), size m_i.
  /// @param xdd  output ẍ_d(t), size m_i.
  /// @pre The outputs have size m_i; no other thread evaluates a reference of
  ///      the same MappedJointTrajectory meanwhile.
  /// @realtime
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;

  /// The (possibly shared) evaluation of q_d this reference maps.
  const MappedJointTrajectory& joint_trajectory() const { return *joint_trajectory_; }

 private:
  std::shared_ptr<MappedJointTrajectory> joint_trajectory_;
  std::unique_ptr<Task> task_;
  double evaluated_at_ = std::numeric_limits<double>::quiet_NaN();  // t of x_, xd_, xdd_
  Eigen::VectorXd x_, xd_, xdd_;
};

}  // namespace hitrack
