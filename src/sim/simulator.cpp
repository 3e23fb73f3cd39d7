#include "hitrack/sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace hitrack {

namespace {

// The loop's disturbances (loop_disturbances.hpp) as the simulator applies
// them: checked and sized once, then allocation-free per step.
class DisturbedLoop {
 public:
  DisturbedLoop(const LoopDisturbances& d, Plant& plant) : d_(d), rng_(d.noise_seed) {
    const int n = plant.dof();
    if (d.actuation_delay < 0 || d.actuation_delay > kMaxActuationDelay)
      throw std::invalid_argument("simulate: the actuation delay must be 0 to " +
                                  std::to_string(kMaxActuationDelay) + " control periods");
    history_.setZero(n, d.actuation_delay + 1);
    if (!(d.q_noise >= 0.0) || !(d.qd_noise >= 0.0) || !std::isfinite(d.q_noise) ||
        !std::isfinite(d.qd_noise))
      throw std::invalid_argument("simulate: noise standard deviations must be finite and >= 0");
    if (d.torque_limit.size() != 0) {
      if (d.torque_limit.size() != n)
        throw std::invalid_argument("simulate: the torque limit has " +
                                    std::to_string(d.torque_limit.size()) + " entries, the plant " +
                                    std::to_string(n) + " joints");
      if (!(d.torque_limit.array() > 0.0).all())
        throw std::invalid_argument("simulate: torque limits must be > 0 (or +inf for none)");
    }
    for (const ExternalPush& p : d.pushes) {
      const int body = plant.external_force_body(p.body);
      if (body < 0)
        throw std::invalid_argument("simulate: the " + plant.name() + " plant cannot push body '" +
                                    p.body + "' (pushes need the mujoco plant and a known body)");
      if (!p.force.allFinite() || !std::isfinite(p.start) || !(p.duration >= 0.0))
        throw std::invalid_argument("simulate: a push on '" + p.body +
                                    "' needs a finite force, start and a duration >= 0");
      // several pushes may act on one body: their forces are summed per body
      std::size_t slot = 0;
      while (slot < bodies_.size() && bodies_[slot] != body) ++slot;
      if (slot == bodies_.size()) bodies_.push_back(body);
      push_slot_.push_back(slot);
    }
    q_.setZero(n);
    qd_.setZero(n);
    applied_.setZero(n);
    total_force_.assign(bodies_.size(), Eigen::Vector3d::Zero());
  }

  /// What the controller reads: the true state plus noise (or the state itself).
  void measure(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    q_ = q;
    qd_ = qd;
    if (!d_.noisy()) return;
    for (int j = 0; j < q_.size(); ++j) {
      q_(j) += d_.q_noise * normal_(rng_);
      qd_(j) += d_.qd_noise * normal_(rng_);
    }
  }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }

  /// The torque the drive applies over [t_k, t_k + dt) for the command τ_k of
  /// step k: τ_{k−d} (τ_0 while k < d), clipped to the limits. Returns true if
  /// it clipped.
  bool drive(long k, const Eigen::VectorXd& tau) {
    const long slots = history_.cols();
    if (k == 0)
      for (long c = 0; c < slots; ++c) history_.col(c) = tau;
    history_.col(k % slots) = tau;
    applied_ = history_.col((k + 1) % slots);  // the oldest: k − d
    if (d_.torque_limit.size() == 0) return false;
    bool clipped = false;
    for (int j = 0; j < applied_.size(); ++j) {
      const double limit = d_.torque_limit(j);
      if (std::abs(applied_(j)) > limit) {
        applied_(j) = std::copysign(limit, applied_(j));
        clipped = true;
      }
    }
    return clipped;
  }
  const Eigen::VectorXd& applied() const { return applied_; }

  /// Sets the external forces of the pushes active over [t, t + dt).
  void push(double t, Plant& plant) {
    if (bodies_.empty()) return;
    for (auto& f : total_force_) f.setZero();
    for (std::size_t i = 0; i < push_slot_.size(); ++i)
      if (d_.pushes[i].active_at(t)) total_force_[push_slot_[i]] += d_.pushes[i].force;
    for (std::size_t k = 0; k < bodies_.size(); ++k)
      plant.set_external_force(bodies_[k], total_force_[k]);
  }

 private:
  const LoopDisturbances& d_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  Eigen::MatrixXd history_;  // ring of the last d + 1 commands
  Eigen::VectorXd q_, qd_, applied_;
  std::vector<int> bodies_;             // the bodies pushed, each once
  std::vector<std::size_t> push_slot_;  // per push, its body's index in bodies_
  std::vector<Eigen::Vector3d> total_force_;
};

}  // namespace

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
  DisturbedLoop loop(settings.disturbances, plant);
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
    loop.measure(q, qd);
    const StepStatus status = controller.step(t, loop.q(), loop.qd(), tau);
    result.steps = k + 1;
    if (observer) observer(t, q, qd, controller);
    if (!usable(status)) return stop(t, to_string(status));
    const double tmax = tau.cwiseAbs().maxCoeff();
    result.max_abs_tau = std::max(result.max_abs_tau, tmax);
    if (tmax > settings.max_abs_tau) return stop(t, "torque_bound");
    if (k == steps) break;
    if (loop.drive(k, tau)) {
      ++result.saturated_steps;
      result.last_saturated_time = t;
    }
    loop.push(t, plant);
    plant.step(loop.applied(), settings.dt);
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
