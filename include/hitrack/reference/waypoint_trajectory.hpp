#pragma once
// Piecewise trajectory through waypoints w_0 … w_K reached at times
// t_0 < t_1 < … < t_K: on [t_k, t_{k+1}] it moves along the straight segment
// from w_k to w_{k+1} with quintic timing s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, so velocity
// and acceleration vanish at every waypoint. Repeating a waypoint is a dwell.
// Before t_0 it holds w_0, after t_K it holds w_K.
//
// Used both for joint trajectories q_d(t) and for Cartesian straight-line paths.

#include <vector>

#include "hitrack/reference/reference.hpp"

namespace hitrack {

class WaypointTrajectory final : public Reference {
 public:
  /// Throws std::invalid_argument for fewer than one waypoint, sizes that
  /// differ, times that do not strictly increase or are not finite.
  WaypointTrajectory(std::vector<double> times, std::vector<Eigen::VectorXd> waypoints);
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;
  const std::vector<double>& times() const { return times_; }
  const std::vector<Eigen::VectorXd>& waypoints() const { return waypoints_; }

 private:
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> waypoints_;
};

}  // namespace hitrack
