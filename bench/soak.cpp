// `hitrack_soak [--steps N] [--seed S] [--offset A] [--scenario FILE]`: the
// soak test of the robustness envelope. Closed-loop runs of a scenario (default
// scenarios/fig6.yaml: the full Fig. 6 stack on the iiwa 14) from random
// starts (each joint offset from the scenario's q0 uniformly within ±A rad,
// clipped inside the joint limits), one after another until N control steps
// have run. Counts non-finite torques (there must be none: the step's
// contract), the statuses, the runs that stopped early; times every
// TrackingController::step with the monotonic clock and prints the
// distribution (p50, p99, p99.9, max). Exit 1 if any τ was not finite.
//
// The timings are of a shared, noisy machine: compare medians and ratios of
// runs made back to back, and read the tail as an upper bound, not a property
// of the code (a real-time kernel and an isolated core are what bound it).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "hitrack/io/scenario.hpp"

namespace {

using namespace hitrack;

double percentile(std::vector<float>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(p * (sorted.size() - 1) + 0.5));
  return sorted[k];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Soak test: closed-loop runs from random starts, non-finite torques and step times"};
  long steps = 10'000'000;
  unsigned seed = 1;
  double offset = 0.1;
  std::string file = std::string(HITRACK_SOURCE_DIR) + "/scenarios/fig6.yaml";
  app.add_option("--steps", steps, "control steps in all (default 1e7)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "of the random starts (default 1)");
  app.add_option("--offset", offset, "A: each joint starts within ±A rad of q0 (default 0.1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--scenario", file, "scenario file (default scenarios/fig6.yaml)");
  CLI11_PARSE(app, argc, argv);

  Scenario scenario;
  try {
    scenario = load_scenario(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitrack_soak: %s\n", e.what());
    return 2;
  }
  const int n = scenario.dof();
  const double dt = scenario.simulation.dt;
  const long per_run = std::lround(scenario.simulation.duration / dt) + 1;
  auto controller = make_controller(scenario);
  auto plant = make_plant(scenario);
  const RobotModel& model = controller->model();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-offset, offset);

  std::vector<float> step_us;
  step_us.reserve(static_cast<size_t>(steps));
  std::map<std::string, long> statuses;
  long non_finite_tau = 0, runs = 0, stopped_early = 0, done = 0;
  Eigen::VectorXd tau(n), q0(n);
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto last_report = start;
  while (done < steps) {
    for (int j = 0; j < n; ++j)
      q0(j) = std::clamp(scenario.q0(j) + u(rng), model.position_lower()(j) + 1e-3,
                         model.position_upper()(j) - 1e-3);
    plant->reset(q0, scenario.qd0);
    tau.setZero();
    ++runs;
    for (long k = 0; k < per_run && done < steps; ++k, ++done) {
      const auto before = clock::now();
      const StepStatus status = controller->step(k * dt, plant->q(), plant->qd(), tau);
      const auto after = clock::now();
      step_us.push_back(std::chrono::duration<float, std::micro>(after - before).count());
      ++statuses[to_string(status)];
      if (!tau.allFinite()) ++non_finite_tau;
      if (!usable(status) || !plant->step(tau, dt) || !plant->q().allFinite() ||
          !plant->qd().allFinite() ||
          plant->qd().cwiseAbs().maxCoeff() > scenario.simulation.max_abs_qd) {
        ++stopped_early;
        break;
      }
    }
    if (clock::now() - last_report > std::chrono::seconds(5)) {
      std::fprintf(stderr, "hitrack_soak: %3.0f%% (%ld steps, %ld runs)\n", 100.0 * done / steps,
                   done, runs);
      last_report = clock::now();
    }
  }
  const double wall = std::chrono::duration<double>(clock::now() - start).count();
  std::sort(step_us.begin(), step_us.end());
  std::printf(
      "scenario %s, %ld steps in %ld runs (%ld stopped early), seed %u, offsets ±%g rad, "
      "%.1f s\n",
      scenario.name.c_str(), done, runs, stopped_early, seed, offset, wall);
  std::printf("non-finite tau: %ld\n", non_finite_tau);
  for (const auto& [name, count] : statuses) std::printf("status %s: %ld\n", name.c_str(), count);
  std::printf("step time (us): p50 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n",
              percentile(step_us, 0.5), percentile(step_us, 0.99), percentile(step_us, 0.999),
              step_us.empty() ? 0.0 : static_cast<double>(step_us.back()));
  return non_finite_tau == 0 ? 0 : 1;
}
