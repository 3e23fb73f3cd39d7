#pragma once
// Closed-loop simulation: at t_k = k·dt the controller computes τ from the
// plant's state, the plant advances by dt. The run stops early, and says why,
// when the controller reports a non-usable status (e.g. [13] at a singularity),
// when the state or torque stops being finite or exceeds a bound (divergence
// guard), or when the wall-clock budget is used up.

#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "hitrack/control/controller.hpp"
#include "hitrack/sim/loop_disturbances.hpp"
#include "hitrack/sim/plant.hpp"

namespace hitrack {

struct SimulationSettings {
  double dt = 1e-3;
  double duration = 1.0;
  /// Divergence guard: |τ_j| or |q̇_j| above these stops the run.
  double max_abs_tau = 1e6;
  double max_abs_qd = 1e3;
  /// Wall-clock budget in seconds (the run stops, incomplete, past it).
  double max_wall_seconds = 600.0;
  /// Noise, delay, torque saturation and pushes between controller and plant
  /// (loop_disturbances.hpp); none by default.
  LoopDisturbances disturbances;
};

struct SimulationResult {
  bool completed = false;
  /// Time of the step at which the run stopped early (nullopt if completed).
  std::optional<double> stopped_at;
  /// Why it stopped early: "singular", "non_finite_input", "non_finite_output",
  /// "torque_bound", "velocity_bound", "non_finite_state", "wall_clock"; empty if completed.
  std::string stop_reason;
  /// True for stops that mean the closed loop failed (all but "wall_clock").
  bool diverged = false;
  long steps = 0;
  /// Largest |τ_j| the controller commanded (before any saturation).
  double max_abs_tau = 0.0;
  /// With a torque limit: the steps at which the drive clipped some τ_j, and
  /// the time of the last one (NaN if none).
  long saturated_steps = 0;
  double last_saturated_time = std::numeric_limits<double>::quiet_NaN();
};

/// Called after every control step with the time, the plant's true state (the
/// controller saw it with the measurement noise of the settings, if any) and
/// the controller (its diagnostics() hold τ, errors, ranks).
using StepObserver = std::function<void(double t, const Eigen::VectorXd& q,
                                        const Eigen::VectorXd& qd, const TrackingController&)>;
/// Called about once per wall-clock second with the fraction done.
using ProgressCallback = std::function<void(double fraction)>;

/// Runs the closed loop from t = 0 to `settings.duration`: steps 0 … N, N =
/// round(duration/dt), the last one computed and reported, not applied.
/// @param controller  the controller; its model has the plant's n joints.
/// @param plant       the simulated robot, already reset to the initial state.
/// @param settings    dt (s, > 0), duration (s, ≥ 0), divergence bounds, wall-clock budget.
/// @param observer    called after every step (may be empty).
/// @param progress    called about once per wall-clock second (may be empty).
/// @return how far it got and why it stopped.
/// @throws std::invalid_argument for a dt that is not finite and > 0, a
///         duration that is not finite and ≥ 0, a plant with another number
///         of joints than the controller's model, disturbances that do not fit
///         (a negative delay or noise, a torque limit not of size n or not > 0,
///         a push on a body the plant cannot push); whatever plant.step() or
///         the callbacks throw.
/// @setup An offline loop: it allocates (its buffers, the stop reason).
SimulationResult simulate(TrackingController& controller, Plant& plant,
                          const SimulationSettings& settings, const StepObserver& observer = {},
                          const ProgressCallback& progress = {});

}  // namespace hitrack
