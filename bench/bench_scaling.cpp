// How one control step grows with the number of joints n (Release build).
//
// Synthetic serial chains, n = 7, 14, 21, 28, 42 (URDF text generated here,
// NativeModel, the default backend of the paper's robots): revolute joints whose axes alternate
// z, y, x, link lengths 0.1–0.3 m, masses 1–3 kg. The stack has total
// dimension m = 2n: n coordinates of Cartesian tasks on frames spread along
// the chain — position (3) + ZYX orientation (3) as two tasks on one frame,
// XYZ orientation (3), single position components (1) — followed by the joint
// task (n). References are constant (x_d = x(q_ref)); the timed states are 32
// random (q, q̇) within the joint limits, visited in turn, so the ranks of the
// lower tasks change from state to state.
//
//   BM_Scaling/n<N>/total       TrackingController::step (law (20), footnote-7 gains)
//   BM_Scaling/n<N>/model       NativeModel::update (M by CRBA, C directly, g, frames)
//   BM_Scaling/n<N>/hierarchy   Hierarchy::compute at the recorded M, Ṁ, J, J̇
//
//   ./build/bench/hitrack_bench --benchmark_filter=BM_Scaling
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "hitrack/control/controller.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace {

// Link k (1..n) has length L_k in 0.1–0.3 m along its z axis (joint k+1, or
// the `ee` frame, sits at its end), mass 1–3 kg at its middle and the inertia
// of a rod (plus a little about its own axis).
std::string chain_urdf(int n) {
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n  <link name=\"base\"/>\n";
  const char* axes[] = {"0 0 1", "0 1 0", "1 0 0"};
  auto length = [](int k) { return 0.1 + 0.2 * ((k * 3) % 5) / 4.0; };
  char buffer[1024];
  for (int k = 1; k <= n; ++k) {
    const std::string parent = k == 1 ? "base" : "link" + std::to_string(k - 1);
    const double offset = k == 1 ? 0.1 : length(k - 1);
    const double L = length(k), mass = 1.0 + 2.0 * ((k * 5) % 7) / 6.0;
    const double I = mass * L * L / 12.0, I_axis = 0.5 * mass * 0.03 * 0.03;
    std::snprintf(buffer, sizeof buffer,
                  "  <joint name=\"joint%d\" type=\"revolute\">\n"
                  "    <parent link=\"%s\"/><child link=\"link%d\"/>\n"
                  "    <origin xyz=\"0 0 %g\" rpy=\"0 0 0\"/><axis xyz=\"%s\"/>\n"
                  "    <limit lower=\"-2.5\" upper=\"2.5\" effort=\"100\" velocity=\"2\"/>\n"
                  "  </joint>\n"
                  "  <link name=\"link%d\">\n"
                  "    <inertial><origin xyz=\"0 0 %g\" rpy=\"0 0 0\"/><mass value=\"%g\"/>\n"
                  "      <inertia ixx=\"%g\" iyy=\"%g\" izz=\"%g\" ixy=\"0\" ixz=\"0\" "
                  "iyz=\"0\"/></inertial>\n"
                  "  </link>\n",
                  k, parent.c_str(), k, offset, axes[(k - 1) % 3], k, 0.5 * L, mass, I, I, I_axis);
    xml += buffer;
  }
  std::snprintf(buffer, sizeof buffer,
                "  <joint name=\"flange\" type=\"fixed\">\n"
                "    <parent link=\"link%d\"/><child link=\"ee\"/><origin xyz=\"0 0 %g\"/>\n"
                "  </joint>\n  <link name=\"ee\"/>\n</robot>\n",
                n, length(n));
  return xml + buffer;
}

struct ScalingSetup {
  std::unique_ptr<hitrack::TrackingController> controller;
  std::vector<int> dims;
  std::vector<Eigen::VectorXd> q, qd;
  std::vector<Eigen::MatrixXd> M, Mdot, J, Jdot;
  std::string label;
};

ScalingSetup make_setup(int n) {
  using namespace hitrack;
  NativeModel description = NativeModel::from_string(chain_urdf(n), "base", "ee");
  std::shared_ptr<RobotModel> model = description.clone();

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_q = [&] {
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q(i) = 1.5 * u(rng);
    return q;
  };
  const Eigen::VectorXd q_ref = random_q();

  // Cartesian tasks filling n coordinates: blocks of 6 (position + ZYX), 3 (XYZ), 1 (z, x, y)
  std::vector<std::shared_ptr<Task>> tasks;
  int remaining = n, block = 0, component = 0;
  const int pattern[] = {6, 3, 1};
  while (remaining > 0) {
    int size = pattern[block % 3];
    while (size > remaining) size = size == 6 ? 3 : 1;
    // frames from the tip towards the base, spaced evenly
    const int link = n - (block * n) / (n / 2 + 1);
    const std::string frame = link >= n ? "ee" : "link" + std::to_string(std::max(link, 1));
    const std::string id = std::to_string(tasks.size());
    if (size == 6) {
      tasks.push_back(std::make_shared<PositionTask>("p" + id, *model, frame));
      tasks.push_back(std::make_shared<EulerTask>("o" + id, *model, frame, EulerSequence::ZYX));
    } else if (size == 3) {
      tasks.push_back(std::make_shared<EulerTask>("o" + id, *model, frame, EulerSequence::XYZ));
    } else {
      const int c = (2 + component++) % 3;  // z first
      tasks.push_back(std::make_shared<PositionTask>("p" + id, *model, frame, std::vector<int>{c}));
    }
    remaining -= size;
    ++block;
  }
  tasks.push_back(std::make_shared<JointTask>("q", *model));

  // constant references: each task's value at q_ref
  model->update(q_ref, Eigen::VectorXd::Zero(n));
  std::vector<StackEntry> stack;
  ScalingSetup s;
  for (auto& task : tasks) {
    task->update(*model, 0.0);
    stack.push_back({task, std::make_shared<ConstantReference>(task->value()),
                     TaskGains::defaults(task->dim())});
    s.dims.push_back(task->dim());
  }
  ControllerSettings settings;  // the law (20), ε = 0.05
  settings.law = ControlLaw::Decoupled;
  settings.svd_threshold = 0.05;
  s.controller = make_hierarchical_tracker(model, std::move(stack), settings);

  // recorded states and what the hierarchy sees at them
  const int m = s.controller->layout().total;
  Eigen::VectorXd tau(n);
  for (int k = 0; k < 32; ++k) {
    s.q.push_back(random_q());
    Eigen::VectorXd qd(n);
    for (int i = 0; i < n; ++i) qd(i) = u(rng);
    s.qd.push_back(qd);
    s.controller->step(0.0, s.q.back(), s.qd.back(), tau);
    const RobotModel& mdl = s.controller->model();
    s.M.push_back(mdl.inertia());
    s.Mdot.push_back(mdl.coriolis() + mdl.coriolis().transpose());
    Eigen::MatrixXd J(m, n), Jdot(m, n);
    for (std::size_t i = 0; i < s.controller->stack().size(); ++i) {
      const int o = s.controller->layout().offsets[i], mi = s.controller->layout().dims[i];
      J.middleRows(o, mi) = s.controller->stack()[i].task->jacobian();
      Jdot.middleRows(o, mi) = s.controller->stack()[i].task->jacobian_dot();
    }
    s.J.push_back(J);
    s.Jdot.push_back(Jdot);
  }
  s.label = "n=" + std::to_string(n) + " m=" + std::to_string(m) +
            " tasks=" + std::to_string(s.dims.size());
  return s;
}

void scaling_total(benchmark::State& state, int n) {
  ScalingSetup s = make_setup(n);
  Eigen::VectorXd tau(n);
  std::size_t k = 0;
  for (auto _ : state) {
    s.controller->step(0.001 * static_cast<double>(k), s.q[k], s.qd[k], tau);
    benchmark::DoNotOptimize(tau.data());
    if (++k == s.q.size()) k = 0;
  }
  state.SetLabel(s.label);
}

void scaling_model(benchmark::State& state, int n) {
  ScalingSetup s = make_setup(n);
  std::unique_ptr<hitrack::RobotModel> model = s.controller->model().clone();
  std::size_t k = 0;
  for (auto _ : state) {
    model->update(s.q[k], s.qd[k]);
    benchmark::DoNotOptimize(model->coriolis().data());
    if (++k == s.q.size()) k = 0;
  }
  state.SetLabel(s.label);
}

void scaling_hierarchy(benchmark::State& state, int n) {
  ScalingSetup s = make_setup(n);
  hitrack::Hierarchy h(n, hitrack::StackLayout(s.dims), 0.05);
  std::size_t k = 0;
  for (auto _ : state) {
    h.compute(s.M[k], s.Mdot[k], s.J[k], s.Jdot[k]);
    benchmark::DoNotOptimize(h.result().jbar_pinv_dot.data());
    if (++k == s.q.size()) k = 0;
  }
  state.SetLabel(s.label);
}

const bool registered = [] {
  for (int n : {7, 14, 21, 28, 42}) {
    const std::string prefix = "BM_Scaling/n" + std::to_string(n);
    benchmark::RegisterBenchmark((prefix + "/total").c_str(),
                                 [n](benchmark::State& st) { scaling_total(st, n); });
    benchmark::RegisterBenchmark((prefix + "/model").c_str(),
                                 [n](benchmark::State& st) { scaling_model(st, n); });
    benchmark::RegisterBenchmark((prefix + "/hierarchy").c_str(),
                                 [n](benchmark::State& st) { scaling_hierarchy(st, n); });
  }
  return true;
}();

}  // namespace
