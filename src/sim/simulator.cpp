#include "hitrack/sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace hitrack {

SimulationResult simulate(TrackingController& controller, Plant& plant,
                          const SimulationSettings& settings, const StepObserver& observer,
                          const ProgressCallback& progress) {
  if (!(settings.dt > 0.0) || !std::isfinite(settings.dt))
    throw std::invalid_argument("simulate: dt must be a finite value > 0");
  if (!(settings.duration >= 0.0) || !std::isfinite(settings.duration))
    throw std::invalid_argument("simulate: duration must be a finite value >= 0");
  if (plant.dof() != controller.model().dof())
    throw std::invalid_argument("simulate: the plant has " + std::to_string(plant.dof()) +
                                " joints, the controller's model " +
                                std::to_string(controller.model().dof()));
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto last_report = start;
  const long steps = std::lround(settings.duration / settings.dt);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(plant.dof());
  Eigen::VectorXd q = plant.q(), qd = plant.qd();
  SimulationResult result;

  auto stop = [&](double t, const char* reason) {
    result.stopped_at = t;
    result.stop_reason = reason;
    result.diverged = std::string(reason) != "wall_clock";
    return result;
  };

  // Steps 0 … steps: the last one only computes (and reports) the command at
  // the final time, it is not applied.
  for (long k = 0; k <= steps; ++k) {
    const double t = k * settings.dt;
    q = plant.q();
    qd = plant.qd();
    const StepStatus status = controller.step(t, q, qd, tau);
    result.steps = k + 1;
    if (observer) observer(t, q, qd, controller);
    if (!usable(status)) return stop(t, to_string(status));
    const double tmax = tau.cwiseAbs().maxCoeff();
    result.max_abs_tau = std::max(result.max_abs_tau, tmax);
    if (tmax > settings.max_abs_tau) return stop(t, "torque_bound");
    if (k == steps) break;
    plant.step(tau, settings.dt);
    if (!plant.q().allFinite() || !plant.qd().allFinite())
      return stop(t + settings.dt, "non_finite_state");
    if (plant.qd().cwiseAbs().maxCoeff() > settings.max_abs_qd)
      return stop(t + settings.dt, "velocity_bound");
    if ((k & 255) == 0) {
      const auto now = clock::now();
      if (std::chrono::duration<double>(now - start).count() > settings.max_wall_seconds)
        return stop(t, "wall_clock");
      if (progress && now - last_report > std::chrono::seconds(1)) {
        progress(static_cast<double>(k) / static_cast<double>(steps));
        last_report = now;
      }
    }
  }
  result.completed = true;
  if (progress) progress(1.0);
  return result;
}

}  // namespace hitrack
