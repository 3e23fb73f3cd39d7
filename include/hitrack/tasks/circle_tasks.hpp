#pragma once
// The circle S¹ of Section VII as scalar position tasks of a point p on a frame,
// the circle lying in the world x–y plane with centre (p_x0, p_y0):
//
//   x₃ = s ((p_x − p_x0)² + (p_y − p_y0)²)     CircleRadiusTask ("circle_radius")
//   x₄ = p_x − p_x0,   x₅ = p_y − p_y0          CircleCoordinateTask ("circle_x",
//                                                "circle_y", or both: "circle_xy")
// (the paper's x₄ = b (p_x − p_x0) is a GatedTask with CircleQuadrantGate around
// the "circle_x" task). With d = (p_x − p_x0, p_y − p_y0) and J_x, J_y the rows
// of the point's linear Jacobian J_v (and J̇_x, J̇_y those of J̇_v):
//   x₃:  J = 2s (d_x J_x + d_y J_y),   J̇ = 2s (ḋ_x J_x + ḋ_y J_y + d_x J̇_x + d_y J̇_y),
//        ḋ = (J_x q̇, J_y q̇)
//   x₄, x₅: J = J_x resp. J_y,  J̇ = J̇_x resp. J̇_y
// where J_v = J_vF − [r]× J_ω, J̇_v = J̇_vF − [r]× J̇_ω − [ω × r]× J_ω for the
// point p = p_F + r, r = R_F · offset.
//
// Why a scale s for x₃: the controller truncates singular values of the
// M-weighted Jacobians at ε (0.05 in footnote 7). Unscaled, x₃ has units of m²
// and |J| = 2r |J_v| on the circle of radius r; for r ≈ 0.1 m that is a fifth
// of a position task's and can fall below ε although the task is perfectly
// regular. s = 1/(2 r_d) (unit_gradient_scale) makes J on the desired circle
// exactly the radial row n_rᵀ J_v, as well conditioned as a position task, and
// the stiffness K′ then acts on s·2r·δr = δr, a radial error in metres. The
// reference must be scaled alike: x₃,d = s r_d².
//
// Scenario parameters: frame, centre ([p_x0, p_y0]), offset (point in frame
// coordinates, default 0); circle_radius also scale (s > 0, default 1).

#include <vector>

#include "hitrack/tasks/task.hpp"

namespace hitrack {

/// x₃ = s |d|², m_i = 1 (see the header comment).
class CircleRadiusTask final : public Task {
 public:
  /// Requests `frame` from `model`.
  /// @param name    the task's name.
  /// @param model   the robot model (n joints); the frame is requested.
  /// @param frame   the frame the point p is fixed on.
  /// @param centre  (p_x0, p_y0), m, world coordinates.
  /// @param scale   s > 0 (1/m); unit_gradient_scale(r_d) for a radial error in m.
  /// @param offset  the point in the frame's coordinates, m.
  /// @throws std::invalid_argument for an unknown frame, a non-finite centre or
  ///         offset, or a scale that is not positive and finite.
  /// @setup
  CircleRadiusTask(std::string name, RobotModel& model, const std::string& frame,
                   const Eigen::Vector2d& centre, double scale = 1.0,
                   const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

  /// s = 1/(2r): J is the unit radial row on the circle of radius r > 0.
  /// @param radius  r_d, m (> 0).
  /// @realtime
  static double unit_gradient_scale(double radius) { return 0.5 / radius; }

  /// "circle_radius".
  std::string type() const override { return "circle_radius"; }
  std::unique_ptr<Task> clone() const override;
  void update(const RobotModel& model, double t) override;

  int frame() const { return frame_; }
  const Eigen::Vector2d& centre() const { return centre_; }
  double scale() const { return scale_; }
  const Eigen::Vector3d& offset() const { return offset_; }

 private:
  CircleRadiusTask(const CircleRadiusTask&) = default;
  int frame_;
  Eigen::Vector2d centre_;
  double scale_;
  Eigen::Vector3d offset_;
  Eigen::MatrixXd Jv_, Jv_dot_;  // 3×n workspace
};

/// x₄ = p_x − p_x0 and/or x₅ = p_y − p_y0, m_i = 1 or 2 (see the header comment).
class CircleCoordinateTask final : public Task {
 public:
  /// Requests `frame` from `model`.
  /// @param name    the task's name.
  /// @param model   the robot model (n joints); the frame is requested.
  /// @param frame   the frame the point p is fixed on.
  /// @param centre  (p_x0, p_y0), m, world coordinates.
  /// @param axes    {0} (x₄ = p_x − p_x0, "circle_x"), {1} (x₅ = p_y − p_y0,
  ///                "circle_y") or {0, 1} (both, "circle_xy", e.g. the signal of
  ///                a quadrant gate).
  /// @param offset  the point in the frame's coordinates, m.
  /// @throws std::invalid_argument for an unknown frame, other axes, or a
  ///         non-finite centre or offset.
  /// @setup
  CircleCoordinateTask(std::string name, RobotModel& model, const std::string& frame,
                       const Eigen::Vector2d& centre, std::vector<int> axes,
                       const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

  /// "circle_x", "circle_y" or "circle_xy".
  std::string type() const override;
  std::unique_ptr<Task> clone() const override;
  void update(const RobotModel& model, double t) override;

  int frame() const { return frame_; }
  const Eigen::Vector2d& centre() const { return centre_; }
  const std::vector<int>& axes() const { return axes_; }
  const Eigen::Vector3d& offset() const { return offset_; }

 private:
  CircleCoordinateTask(const CircleCoordinateTask&) = default;
  int frame_;
  Eigen::Vector2d centre_;
  std::vector<int> axes_;
  Eigen::Vector3d offset_;
  Eigen::MatrixXd Jv_, Jv_dot_;  // 3×n workspace
};

}  // namespace hitrack
