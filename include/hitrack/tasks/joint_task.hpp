#pragma once
// Joint-space task: x = (q_j for j in a chosen subset), J = selection, J̇ = 0.
// Used as the last task of a stack (x_r = q) so that no DoF is left uncontrolled
// (Section III-A), and as the backup coordinates of Fig. 4 (d).

#include <vector>

#include "hitrack/tasks/task.hpp"

namespace hitrack {

/// x = (q_j, j ∈ joints), J = selection, J̇ = 0.
class JointTask final : public Task {
 public:
  /// All joints of `model` (m_i = n).
  /// @param name   the task's name.
  /// @param model  the robot model (n joints); only its size is read.
  /// @setup
  JointTask(std::string name, const RobotModel& model);
  /// The joints with these 0-based indices, in this order (m_i = joints.size()).
  /// @param name    the task's name.
  /// @param model   the robot model (n joints); only its size is read.
  /// @param joints  indices in 0 … n − 1, each at most once.
  /// @throws std::invalid_argument for an empty list, out-of-range or repeated
  ///         indices.
  /// @setup
  JointTask(std::string name, const RobotModel& model, std::vector<int> joints);

  /// "joint".
  std::string type() const override { return "joint"; }
  std::unique_ptr<Task> clone() const override;
  void update(const RobotModel& model, double t) override;
  /// The selected joint indices, in the order of x.
  const std::vector<int>& joints() const { return joints_; }

 private:
  JointTask(const JointTask&) = default;
  std::vector<int> joints_;
};

}  // namespace hitrack
