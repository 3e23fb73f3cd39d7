// One control step of the paper's stacks (Release build). The controller is
// stepped along a stored closed-loop trajectory of its own scenario, so the
// timed states include the rank changes at the singular configuration.
//
//   ./build/bench/hitrack_bench --benchmark_filter=ControlStep --benchmark_format=json
#include <benchmark/benchmark.h>

#include <vector>

#include "hitrack/io/scenario.hpp"
#include "hitrack/sim/simulator.hpp"

namespace {

struct Recorded {
  std::unique_ptr<hitrack::TrackingController> controller;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qd;
};

Recorded record(const std::string& name) {
  const hitrack::Scenario s =
      hitrack::load_scenario(std::string(HITRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  Recorded r;
  auto controller = hitrack::make_controller(s);
  auto plant = hitrack::make_plant(s);
  hitrack::simulate(*controller, *plant, s.simulation,
                    [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                        const hitrack::TrackingController&) {
                      r.t.push_back(t);
                      r.q.push_back(q);
                      r.qd.push_back(qd);
                    });
  r.controller = hitrack::make_controller(s);
  return r;
}

void control_step(benchmark::State& state, const std::string& scenario) {
  Recorded r = record(scenario);
  Eigen::VectorXd tau(r.q.front().size());
  std::size_t k = 0;
  for (auto _ : state) {
    r.controller->step(r.t[k], r.q[k], r.qd[k], tau);
    benchmark::DoNotOptimize(tau.data());
    if (++k == r.t.size()) k = 0;
  }
}

}  // namespace

BENCHMARK_CAPTURE(control_step, fig4d_total, std::string("fig4d"))
    ->Name("BM_ControlStep/fig4d/total");
BENCHMARK_CAPTURE(control_step, fig4c_total, std::string("fig4c"))
    ->Name("BM_ControlStep/fig4c/total");
// the [13] baseline up to its singular stop (square stack, m = n = 2)
BENCHMARK_CAPTURE(control_step, fig4b_total, std::string("fig4b"))
    ->Name("BM_ControlStep/fig4b_baseline/total");
