#pragma once
// One joint trajectory q_d(t) evaluated once for all the task references mapped
// from it (TaskMappedReference: x_d = f(q_d), ẋ_d = J q̇_d, ẍ_d = J q̈_d + J̇ q̇_d).
//
// A stack whose references are all mapped from the same q_d (Fig. 6: eight of
// them, two read again by the gated tasks' own updates) would otherwise evaluate
// q_d and the model once per reference. This object owns one copy of the model
// and the joint reference; evaluate(t) computes q_d(t), q̇_d(t), q̈_d(t) and a
// kinematics-only model update (RobotModel::update_kinematics: the requested
// frames, no M, C, g) once, and every later call at the same t reuses them.
// Each TaskMappedReference keeps its own copy of its task and updates it against
// this shared model.
//
// The cache is keyed by t alone, which is exact because a joint reference is a
// function of t: evaluate(t), evaluate(t'), evaluate(t) recomputes at t, and two
// calls at the same t give bit-identical values. A reference evaluated inside a
// task's update at the update's t (a GatedTask reading its desired-signal
// reference mapped from the same q_d) therefore hits the cache and leaves the
// model untouched for the reference that is updating that task.
//
// Frames. Tasks read frames by index in the model they were built on, so the
// copy here must be that model (a clone of it), with every frame the tasks need
// requested. add_task() (setup, called by TaskMappedReference) copies the frame
// requests of the task's model into the copy; if that model has gained frames
// since the copy was taken, the copy is retaken from it (frames are only ever
// appended, so earlier indices stay valid). A model of another backend, another
// number of joints or another frame table is rejected with
// std::invalid_argument.
//
// Setup (construction, add_task) may allocate and throw; evaluate() and the
// accessors are real-time safe (no allocation, no throw). Not thread-safe: the
// references sharing one object are evaluated from one thread (as a controller
// does).

#include <memory>
#include <string>

#include <Eigen/Core>

#include "hitrack/model/robot_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

/// q_d(t) and a kinematics-only model copy, evaluated once per t for every
/// TaskMappedReference that shares it (see the header comment). The accessors
/// are real-time safe.
class MappedJointTrajectory {
 public:
  /// Takes a copy of `model` (with its frame requests); shares `joint_reference`.
  /// @param model            the model the tasks are built on (n joints).
  /// @param joint_reference  q_d(t), dimension n; not null.
  /// @throws std::invalid_argument for a null reference or a size mismatch.
  /// @setup
  MappedJointTrajectory(const RobotModel& model, std::shared_ptr<Reference> joint_reference);

  /// Setup: prepares the shared model for `task`, built on `task_model` (the
  /// model this object was made from, or a clone of it, possibly with frames
  /// added or requested since): its frame requests are added to the copy.
  /// Invalidates the cache.
  /// @param task_model  the model `task` was built on.
  /// @param task        the task a reference will map through.
  /// @throws std::invalid_argument if `task` or `task_model` does not fit this
  ///         model (backend, joints, frame table).
  /// @setup
  void add_task(const RobotModel& task_model, const Task& task);

  /// q_d, q̇_d, q̈_d at t and the model's requested frames at (q_d, q̇_d); a no-op
  /// if the last evaluation was at the same t.
  /// @param t  time, s.
  /// @pre No other thread evaluates this object or its references meanwhile.
  /// @realtime As long as the joint reference is (those of this library are).
  void evaluate(double t);

  /// The shared model after evaluate(): frames and q(), qd() at (q_d, q̇_d);
  /// its inertia(), coriolis(), gravity() are not evaluated.
  const RobotModel& model() const { return *model_; }
  /// q_d at the cached t, size n.
  const Eigen::VectorXd& q() const { return q_; }
  /// q̇_d at the cached t, size n.
  const Eigen::VectorXd& qd() const { return qd_; }
  /// q̈_d at the cached t, size n.
  const Eigen::VectorXd& qdd() const { return qdd_; }
  /// The shared joint reference q_d(t).
  const std::shared_ptr<Reference>& joint_reference() const { return joint_reference_; }
  /// n, the number of joints.
  int dof() const { return model_->dof(); }

  /// True once evaluate() has run since construction or the last add_task().
  bool evaluated() const { return evaluated_; }
  /// The t of the cached evaluation (meaningful while evaluated()).
  double time() const { return time_; }
  /// How many evaluate() calls computed (did not hit the cache).
  long computed_evaluations() const { return computed_evaluations_; }

 private:
  std::unique_ptr<RobotModel> model_;
  std::shared_ptr<Reference> joint_reference_;
  Eigen::VectorXd q_, qd_, qdd_;
  double time_ = 0.0;
  bool evaluated_ = false;
  long computed_evaluations_ = 0;
};

}  // namespace hitrack
