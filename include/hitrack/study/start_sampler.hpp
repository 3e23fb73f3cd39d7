#pragma once
// Random initial states around a reference configuration, for the basin
// study of docs/robustness.md (Theorem 2 is global in continuous time; the
// study measures how much of that a sampled loop keeps).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace hitrack {

/// One initial state (q(0), q̇(0)).
struct InitialState {
  Eigen::VectorXd q, qd;
};

/// Where the starts are drawn from.
struct StartBox {
  /// q(0) = q_ref + δ, δ_j uniform in [−A, A] per joint; A ≥ π means the
  /// whole circle, δ_j uniform in [−π, π).
  double amplitude = 0.5;
  /// q̇_j(0) uniform in [−V, V] per joint (0: at rest).
  double velocity = 0.0;
  /// q(0) is clipped into [lower + margin, upper − margin] where the model
  /// has finite joint limits.
  double limit_margin = 0.01;
};

/// `count` starts drawn independently from `box` around `q_ref`, reproducible
/// from `seed` (std::mt19937_64).
/// @param q_ref   the reference configuration, size n.
/// @param lower   lower joint limits (−inf where none), size n.
/// @param upper   upper joint limits (+inf where none), size n.
/// @param box     amplitude, velocity bound, clipping margin.
/// @param count   how many (≥ 0).
/// @param seed    the generator's seed.
/// @throws std::invalid_argument for sizes that differ, a negative amplitude,
///         velocity or margin.
/// @setup
std::vector<InitialState> sample_starts(const Eigen::VectorXd& q_ref, const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper, const StartBox& box,
                                        int count, std::uint64_t seed);

}  // namespace hitrack
