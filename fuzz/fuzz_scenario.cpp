// libFuzzer target: scenario YAML text → parse_scenario → the controller and
// the plant → a few closed-loop steps. Every rejection must be an exception
// with a message (ScenarioError); a loaded scenario must step without a
// non-finite torque (the step's contract: τ is never non-finite).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "hitrack/io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hitrack;
  const std::string text = fuzz::text_of(data, size);
  try {
    const Scenario s = parse_scenario(text, "<fuzz>", (fuzz::sandbox() / "scenarios").string());
    auto controller = make_controller(s);
    auto plant = make_plant(s);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(s.dof());
    const double dt = s.simulation.dt;
    for (int k = 0; k < 5; ++k) {
      const StepStatus status = controller->step(k * dt, plant->q(), plant->qd(), tau);
      if (!tau.allFinite()) {
        std::fprintf(stderr, "non-finite torque (status %s)\n", to_string(status));
        std::abort();
      }
      if (!usable(status)) break;
      plant->step(tau, dt);
    }
  } catch (const std::exception&) {
    // rejected with a message: what the loader promises for bad input
  }
  return 0;
}
