#include "hitrack/tasks/circle_tasks.hpp"

#include <cmath>
#include <stdexcept>

#include "hitrack/model/frame_point.hpp"

namespace hitrack {

namespace {

template <typename Vector>
const Vector& checked_finite(const std::string& task, const char* what, const Vector& v) {
  if (!v.allFinite())
    throw std::invalid_argument(task + ": " + what + " must be finite, got a non-finite entry");
  return v;
}

double checked_scale(const std::string& task, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0))
    throw std::invalid_argument(task + ": scale must be positive and finite, got " +
                                std::to_string(scale));
  return scale;
}

std::vector<int> checked_axes(const std::string& task, std::vector<int> axes) {
  const bool ok = (axes.size() == 1 && (axes[0] == 0 || axes[0] == 1)) ||
                  (axes.size() == 2 && axes[0] == 0 && axes[1] == 1);
  if (!ok) {
    std::string given;
    for (int a : axes) given += (given.empty() ? "" : ", ") + std::to_string(a);
    throw std::invalid_argument(task + ": axes must be {0} (x), {1} (y) or {0, 1}, got {" + given +
                                "}");
  }
  return axes;
}

}  // namespace

// ------------------------------------------------------------------ radius

CircleRadiusTask::CircleRadiusTask(std::string name, RobotModel& model, const std::string& frame,
                                   const Eigen::Vector2d& centre, double scale,
                                   const Eigen::Vector3d& offset)
    : Task(name, 1, model.dof()),
      frame_(model.find_frame(frame)),
      centre_(checked_finite("circle_radius task '" + name + "'", "centre", centre)),
      scale_(checked_scale("circle_radius task '" + name + "'", scale)),
      offset_(checked_finite("circle_radius task '" + name + "'", "offset", offset)),
      Jv_(Eigen::MatrixXd::Zero(3, model.dof())),
      Jv_dot_(Eigen::MatrixXd::Zero(3, model.dof())) {
  model.request_frame(frame_);
}

std::unique_ptr<Task> CircleRadiusTask::clone() const {
  return std::unique_ptr<Task>(new CircleRadiusTask(*this));
}

void CircleRadiusTask::update(const RobotModel& model, double) {
  Eigen::Vector3d p;
  frame_point_kinematics(model.frame(frame_), offset_, model.qd(), p, Jv_, Jv_dot_);
  const double dx = p.x() - centre_.x(), dy = p.y() - centre_.y();
  const double dx_dot = Jv_.row(0).dot(model.qd()), dy_dot = Jv_.row(1).dot(model.qd());
  const double k = 2.0 * scale_;
  value_(0) = scale_ * (dx * dx + dy * dy);
  jacobian_.row(0) = k * dx * Jv_.row(0) + k * dy * Jv_.row(1);
  jacobian_dot_.row(0) = k * dx_dot * Jv_.row(0) + k * dy_dot * Jv_.row(1) +
                         k * dx * Jv_dot_.row(0) + k * dy * Jv_dot_.row(1);
}

// ------------------------------------------------------------------ coordinates

CircleCoordinateTask::CircleCoordinateTask(std::string name, RobotModel& model,
                                           const std::string& frame, const Eigen::Vector2d& centre,
                                           std::vector<int> axes, const Eigen::Vector3d& offset)
    : Task(name, static_cast<int>(axes.size()), model.dof()),
      frame_(model.find_frame(frame)),
      centre_(checked_finite("circle coordinate task '" + name + "'", "centre", centre)),
      axes_(checked_axes("circle coordinate task '" + name + "'", std::move(axes))),
      offset_(checked_finite("circle coordinate task '" + name + "'", "offset", offset)),
      Jv_(Eigen::MatrixXd::Zero(3, model.dof())),
      Jv_dot_(Eigen::MatrixXd::Zero(3, model.dof())) {
  model.request_frame(frame_);
}

std::string CircleCoordinateTask::type() const {
  if (axes_.size() == 2) return "circle_xy";
  return axes_[0] == 0 ? "circle_x" : "circle_y";
}

std::unique_ptr<Task> CircleCoordinateTask::clone() const {
  return std::unique_ptr<Task>(new CircleCoordinateTask(*this));
}

void CircleCoordinateTask::update(const RobotModel& model, double) {
  Eigen::Vector3d p;
  frame_point_kinematics(model.frame(frame_), offset_, model.qd(), p, Jv_, Jv_dot_);
  for (int row = 0; row < dim(); ++row) {
    const int a = axes_[row];
    value_(row) = p(a) - centre_(a);
    jacobian_.row(row) = Jv_.row(a);
    jacobian_dot_.row(row) = Jv_dot_.row(a);
  }
}

}  // namespace hitrack
