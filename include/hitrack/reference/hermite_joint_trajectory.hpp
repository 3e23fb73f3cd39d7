#pragma once
// A C² joint trajectory q_d(t) through samples (t_k, q_k, q̇_k, q̈_k): on each
// interval the unique quintic polynomial that matches position, velocity and
// acceleration at both ends (quintic Hermite interpolation). Its q̇_d and q̈_d
// are the exact derivatives of the q_d it returns, so every task reference
// mapped from it (TaskMappedReference: x_d = f(q_d), ẋ_d = J q̇_d, ẍ_d = J q̈_d
// + J̇ q̇_d) is exactly consistent with it and with every other such reference
// (footnote 3's compatibility), whatever produced the samples.
//
// With τ = t − t_k, h = t_{k+1} − t_k, Δ = q_{k+1} − q_k, the polynomial is
// Σ c_j τ^j with c_0 = q_k, c_1 = q̇_k, c_2 = q̈_k/2 and
//   c_3 = (20Δ − (8q̇_{k+1} + 12q̇_k)h − (3q̈_k − q̈_{k+1})h²) / (2h³)
//   c_4 = (−30Δ + (14q̇_{k+1} + 16q̇_k)h + (3q̈_k − 2q̈_{k+1})h²) / (2h⁴)
//   c_5 = (12Δ − 6(q̇_{k+1} + q̇_k)h + (q̈_{k+1} − q̈_k)h²) / (2h⁵)
// Before t_0 and after the last time it holds the end sample's q with zero rates.
#include <vector>
#include "hitrack/reference/reference.hpp"

namespace hitrack {

/// Quintic Hermite interpolation of joint samples (see the header comment).
class HermiteJointTrajectory final : public Reference {
 public:
  /// @param times          t_0 < … < t_K, s (K ≥ 1).
  /// @param positions      q_k, size n each.
  /// @param velocities     q̇_k, size n each.
  /// @param accelerations  q̈_k, size n each.
  /// @throws std::invalid_argument for fewer than two samples, sizes that
  ///         differ, times that do not strictly increase, or non-finite values.
  /// @setup
  HermiteJointTrajectory(std::vector<double> times, std::vector<Eigen::VectorXd> positions,
                         std::vector<Eigen::VectorXd> velocities,
                         std::vector<Eigen::VectorXd> accelerations);
  /// A binary search for the interval, then the quintic.
  /// @param t    time, s.
  /// @param x    output x_d(t), size dim().
  /// @param xd   output ẋ_d(t), size dim().
  /// @param xdd  output ẍ_d(t), size dim().
  /// @pre The outputs have size dim() (not checked).
  /// @realtime
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override;
  /// t_0 … t_K, s.
  const std::vector<double>& times() const { return times_; }
  /// q_0 … q_K.
  const std::vector<Eigen::VectorXd>& positions() const { return positions_; }
  /// t_0, s.
  double start_time() const { return times_.front(); }
  /// t_K, s.
  double end_time() const { return times_.back(); }

 private:
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> positions_, velocities_, accelerations_;
};

}  // namespace hitrack
