#pragma once
// Cartesian position of a point fixed on a frame of the model, all or some of
// its world components: x = S (p_frame + R_frame·offset), with S selecting the
// components (e.g. {0, 1} for a planar arm's x and y).
//
// J = S (J_v − [R·offset]× J_ω),  J̇ = S (J̇_v − [R·offset]× J̇_ω − [ω × R·offset]× J_ω).

#include <vector>

#include "hitrack/tasks/task.hpp"

namespace hitrack {

class PositionTask final : public Task {
 public:
  /// `components`: world axes 0 (x), 1 (y), 2 (z), each at most once, in the
  /// order they appear in x. `offset`: the point in the frame's coordinates.
  /// Throws std::invalid_argument for an unknown frame or bad components.
  PositionTask(std::string name, RobotModel& model, const std::string& frame,
               std::vector<int> components = {0, 1, 2},
               const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

  std::string type() const override { return "position"; }
  std::unique_ptr<Task> clone() const override;
  void update(const RobotModel& model, double t) override;
  int frame() const { return frame_; }
  const std::vector<int>& components() const { return components_; }

 private:
  PositionTask(const PositionTask&) = default;
  int frame_;
  std::vector<int> components_;
  Eigen::Vector3d offset_;
  // workspace, 3×n: the point's J_v and J̇_v before the selection S
  Eigen::Matrix<double, 3, Eigen::Dynamic> point_jacobian_, point_jacobian_dot_;
};

}  // namespace hitrack
