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

/// Straight segments between waypoints with quintic timing (see the header comment).
class WaypointTrajectory final : public Reference {
 public:
  /// @param times      t_0 < … < t_K, s.
  /// @param waypoints  w_0 … w_K, all of one size (the reference's dimension).
  /// @throws std::invalid_argument for no waypoint, a number of times other than
  ///         that of waypoints, sizes that differ, values or times that are not finite,
  ///         or times that do not strictly increase.
  /// @setup
  WaypointTrajectory(std::vector<double> times, std::vector<Eigen::VectorXd> waypoints);
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;
  /// t_0 … t_K, s.
  const std::vector<double>& times() const { return times_; }
  /// w_0 … w_K.
  const std::vector<Eigen::VectorXd>& waypoints() const { return waypoints_; }

 private:
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> waypoints_;
};

}  // namespace hitrack
