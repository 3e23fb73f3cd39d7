#pragma once
// Joint-space task: x = (q_j for j in a chosen subset), J = selection, J̇ = 0.
// Used as the last task of a stack (x_r = q) so that no DoF is left uncontrolled
// (Section III-A), and as the backup coordinates of Fig. 4 (d).

#include <vector>

#include "hitrack/tasks/task.hpp"

namespace hitrack {

class JointTask final : public Task {
 public:
  /// All joints of `model`.
  JointTask(std::string name, const RobotModel& model);
  /// The joints with these 0-based indices, in this order. Throws
  /// std::invalid_argument for an empty list, out-of-range or repeated indices.
  JointTask(std::string name, const RobotModel& model, std::vector<int> joints);

  std::string type() const override { return "joint"; }
  std::unique_ptr<Task> clone() const override;
  void update(const RobotModel& model, double t) override;
  const std::vector<int>& joints() const { return joints_; }

 private:
  JointTask(const JointTask&) = default;
  std::vector<int> joints_;
};

}  // namespace hitrack
