#include "hitrack/reference/waypoint_trajectory.hpp"

#include "hitrack/math/smooth_step.hpp"

#include <cmath>
#include <stdexcept>

namespace hitrack {

namespace {
int checked_dim(const std::vector<double>& times, const std::vector<Eigen::VectorXd>& points) {
  if (points.empty()) throw std::invalid_argument("WaypointTrajectory: no waypoints");
  if (times.size() != points.size())
    throw std::invalid_argument("WaypointTrajectory: " + std::to_string(times.size()) +
                                " times for " + std::to_string(points.size()) + " waypoints");
  const auto dim = points.front().size();
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (points[k].size() != dim)
      throw std::invalid_argument("WaypointTrajectory: waypoint " + std::to_string(k) + " has " +
                                  std::to_string(points[k].size()) + " entries, expected " +
                                  std::to_string(dim));
    if (!points[k].allFinite())
      throw std::invalid_argument("WaypointTrajectory: waypoint " + std::to_string(k) +
                                  " is not finite");
    if (!std::isfinite(times[k]))
      throw std::invalid_argument("WaypointTrajectory: time " + std::to_string(k) +
                                  " is not finite");
    if (k > 0 && !(times[k] > times[k - 1]))
      throw std::invalid_argument("WaypointTrajectory: times must strictly increase (time " +
                                  std::to_string(k) + " is not after time " +
                                  std::to_string(k - 1) + ")");
  }
  return static_cast<int>(dim);
}
}  // namespace

WaypointTrajectory::WaypointTrajectory(std::vector<double> times,
                                       std::vector<Eigen::VectorXd> waypoints)
    : Reference(checked_dim(times, waypoints)),
      times_(std::move(times)),
      waypoints_(std::move(waypoints)) {}

void WaypointTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x,
                                  Eigen::Ref<Eigen::VectorXd> xd, Eigen::Ref<Eigen::VectorXd> xdd) {
  const std::size_t last = waypoints_.size() - 1;
  if (t <= times_.front() || last == 0 || t >= times_[last]) {
    x = t <= times_.front() ? waypoints_.front() : waypoints_[last];
    xd.setZero();
    xdd.setZero();
    return;
  }
  std::size_t k = 0;
  while (t >= times_[k + 1]) ++k;  // bounded by the number of waypoints
  const double T = times_[k + 1] - times_[k];
  const double u = (t - times_[k]) / T;
  // s(u) = 10u³ − 15u⁴ + 6u⁵ and its derivatives with respect to t
  const SmoothStep step = smooth_step(u);
  const double s = step.s;
  const double ds = step.ds / T;
  const double dds = step.dds / (T * T);
  const auto delta = waypoints_[k + 1] - waypoints_[k];
  x = waypoints_[k] + s * delta;
  xd = ds * delta;
  xdd = dds * delta;
}

}  // namespace hitrack
