#pragma once
// The quintic smooth step s(u) = 10u³ − 15u⁴ + 6u⁵ on [0, 1]: s(0) = 0,
// s(1) = 1, and s′ = s″ = 0 at both ends, so a motion timed by it starts and
// ends at rest without a jump in acceleration. The timing of the waypoint and
// frame trajectories and of a task blending in (TrackingController).

namespace hitrack {

/// s(u) and its first two derivatives in u.
struct SmoothStep {
  double s = 0.0, ds = 0.0, dds = 0.0;
};

/// s(u) = 10u³ − 15u⁴ + 6u⁵ and its derivatives in u; 0 for u ≤ 0 and 1 for
/// u ≥ 1 (derivatives 0 there).
/// @realtime
inline SmoothStep smooth_step(double u) {
  if (u <= 0.0) return {0.0, 0.0, 0.0};
  if (u >= 1.0) return {1.0, 0.0, 0.0};
  return {u * u * u * (10.0 + u * (-15.0 + 6.0 * u)), 30.0 * u * u * (1.0 - u) * (1.0 - u),
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)};
}

}  // namespace hitrack
