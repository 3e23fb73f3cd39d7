#pragma once
// A task x_i = f_i(q), ẋ_i = J_i(q) q̇ (4) in its own coordinates (chart).
//
// A task owns its buffers (value, Jacobian, Jacobian derivative) and refreshes
// them from an updated RobotModel; the hierarchy reads them by reference. Frames
// are resolved and requested from the model at construction (setup may throw);
// update() is real-time safe (no allocation, no throw).
//
// The task error is x̃ = x ⊖ x_d: plain subtraction by default, overridden by
// charts with angular coordinates to wrap to (−π, π].

#include <memory>
#include <string>

#include <Eigen/Core>

#include "hitrack/model/robot_model.hpp"

namespace hitrack {

/// A task x_i = f_i(q) of m_i rows on an n-joint model (see the header
/// comment). The accessors are real-time safe.
class Task {
 public:
  virtual ~Task();

  const std::string& name() const { return name_; }
  /// Task dimension m_i.
  int dim() const { return static_cast<int>(value_.size()); }
  /// Number of joints n the task was built for.
  int dof() const { return static_cast<int>(jacobian_.cols()); }
  /// Short type name as in scenario files, e.g. "joint", "position".
  virtual std::string type() const = 0;
  /// Deep copy. The copy reads frames by index, so it works on `model.clone()`
  /// of the model it was built on.
  /// @setup
  virtual std::unique_ptr<Task> clone() const = 0;

  /// Refresh value(), jacobian(), jacobian_dot() from `model`, which has been
  /// updated at (q, q̇) = (model.q(), model.qd()).
  /// @param model  the model the task was built on (or a clone of it), after
  ///               RobotModel::update() or update_kinematics() at (q, q̇).
  /// @param t      time, s (for tasks whose validity rule depends on it).
  /// @pre `model` has the frames the task requested at construction.
  /// @realtime For every task of this library.
  virtual void update(const RobotModel& model, double t) = 0;

  /// x_i, size m_i.
  const Eigen::VectorXd& value() const { return value_; }
  /// J_i, m_i×n.
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }
  /// J̇_i, m_i×n, the exact time derivative along the current motion.
  const Eigen::MatrixXd& jacobian_dot() const { return jacobian_dot_; }

  /// out = x ⊖ x_d. Default: x − x_d.
  /// @param x    task value, size m_i.
  /// @param xd   desired value, size m_i.
  /// @param out  output x̃, size m_i.
  /// @pre All three have size m_i (not checked).
  /// @realtime
  virtual void difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& xd,
                          Eigen::Ref<Eigen::VectorXd> out) const;

 protected:
  /// Zero value, J and J̇ of m_i rows and n columns.
  /// @param name  the task's name, for messages and logs.
  /// @param dim   m_i (≥ 1).
  /// @param dof   n (≥ 1).
  /// @throws std::invalid_argument for dim < 1 or dof < 1.
  Task(std::string name, int dim, int dof);
  Task(const Task&) = default;
  Task& operator=(const Task&) = delete;

  Eigen::VectorXd value_;
  Eigen::MatrixXd jacobian_;
  Eigen::MatrixXd jacobian_dot_;

 private:
  std::string name_;
};

}  // namespace hitrack
