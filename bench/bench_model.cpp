// One full model update, as the controller runs it every control cycle: M, C,
// g and the pose, Jacobian and J̇ of the tool frame `ee`.
//
//   BM_Model/<robot>/kdl   KdlModel on robots/<robot>.urdf
//
// The state alternates between two random ones so that no cached joint
// transform (KDL keeps the last one per joint) is reused.

#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "hitrack/model/kdl_model.hpp"

namespace {

void model_update(benchmark::State& state, const std::string& robot) {
  hitrack::KdlModel model(std::string(HITRACK_SOURCE_DIR) + "/robots/" + robot + ".urdf", "base",
                          "ee");
  model.request_frame(model.find_frame("ee"));
  const int n = model.dof();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q[2], qd[2];
  for (int k = 0; k < 2; ++k) {
    q[k].resize(n);
    qd[k].resize(n);
    for (int i = 0; i < n; ++i) {
      const double lo = model.position_lower()(i), hi = model.position_upper()(i);
      q[k](i) = 0.5 * (lo + hi) + 0.4 * (hi - lo) * u(rng);
      qd[k](i) = u(rng);
    }
  }
  int k = 0;
  for (auto _ : state) {
    model.update(q[k], qd[k]);
    benchmark::DoNotOptimize(model.frame(model.find_frame("ee")).jacobian_dot.data());
    k ^= 1;
  }
  state.SetLabel(std::to_string(n) + " joints");
}

const bool registered = [] {
  for (const char* robot : {"iiwa14", "panda"})
    benchmark::RegisterBenchmark((std::string("BM_Model/") + robot + "/kdl").c_str(),
                                 [robot](benchmark::State& s) { model_update(s, robot); });
  return true;
}();

}  // namespace
