// One full model update, as the controller runs it every control cycle: M, C,
// g and the pose, Jacobian and J̇ of the tool frame `ee`, for every backend.
//
//   BM_Model/<robot>/kdl      KdlModel on robots/<robot>.urdf
//   BM_Model/<robot>/native   NativeModel on robots/<robot>.urdf
//   BM_Model/chain<n>/native  NativeModel on a synthetic n-joint chain (URDF
//                             text generated here), for the scaling in n
//
// The state alternates between two random ones so that no cached joint
// transform (KDL keeps the last one per joint) is reused.

#include <cstdio>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"

namespace {

std::string robot_file(const std::string& robot) {
  return std::string(HITRACK_SOURCE_DIR) + "/robots/" + robot + ".urdf";
}

// An n-joint serial chain: revolute joints whose axes cycle through z, y, x,
// offset link frames with a little rotation, inertias with products of
// inertia, and a fixed `ee` frame after the last link.
std::string chain_urdf(int n) {
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n  <link name=\"base\"/>\n";
  const char* axes[] = {"0 0 1", "0 1 0", "1 0 0"};
  char buffer[1024];
  for (int k = 1; k <= n; ++k) {
    const std::string parent = k == 1 ? "base" : "link" + std::to_string(k - 1);
    std::snprintf(
        buffer, sizeof buffer,
        "  <joint name=\"joint%d\" type=\"revolute\">\n"
        "    <parent link=\"%s\"/><child link=\"link%d\"/>\n"
        "    <origin xyz=\"0.01 0.02 0.12\" rpy=\"0.1 -0.05 0.2\"/><axis xyz=\"%s\"/>\n"
        "    <limit lower=\"-2.5\" upper=\"2.5\" effort=\"100\" velocity=\"2\"/>\n"
        "  </joint>\n"
        "  <link name=\"link%d\">\n"
        "    <inertial><origin xyz=\"0.01 0.005 0.06\" rpy=\"0 0 0\"/><mass value=\"%g\"/>\n"
        "      <inertia ixx=\"0.01\" iyy=\"0.012\" izz=\"0.008\" ixy=\"0.001\" "
        "ixz=\"-0.0005\" iyz=\"0.0007\"/></inertial>\n"
        "  </link>\n",
        k, parent.c_str(), k, axes[(k - 1) % 3], k, 2.0 - 1.5 * k / n);
    xml += buffer;
  }
  std::snprintf(buffer, sizeof buffer,
                "  <joint name=\"flange\" type=\"fixed\">\n"
                "    <parent link=\"link%d\"/><child link=\"ee\"/><origin xyz=\"0 0 0.05\"/>\n"
                "  </joint>\n  <link name=\"ee\"/>\n</robot>\n",
                n);
  return xml + buffer;
}

void model_update(benchmark::State& state, hitrack::RobotModel& model) {
  const int ee = model.find_frame("ee");
  model.request_frame(ee);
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
    benchmark::DoNotOptimize(model.frame(ee).jacobian_dot.data());
    benchmark::DoNotOptimize(model.coriolis().data());
    k ^= 1;
  }
  state.SetLabel(std::to_string(n) + " joints");
}

const bool registered = [] {
  for (const char* robot : {"iiwa14", "panda"}) {
    const std::string prefix = std::string("BM_Model/") + robot;
    benchmark::RegisterBenchmark((prefix + "/kdl").c_str(), [robot](benchmark::State& s) {
      hitrack::KdlModel model(robot_file(robot), "base", "ee");
      model_update(s, model);
    });
    benchmark::RegisterBenchmark((prefix + "/native").c_str(), [robot](benchmark::State& s) {
      hitrack::NativeModel model(robot_file(robot), "base", "ee");
      model_update(s, model);
    });
  }
  for (int n : {7, 14, 21, 28, 42})
    benchmark::RegisterBenchmark(("BM_Model/chain" + std::to_string(n) + "/native").c_str(),
                                 [n](benchmark::State& s) {
                                   hitrack::NativeModel model = hitrack::NativeModel::from_string(
                                       chain_urdf(n), "base", "ee", Eigen::Vector3d(0, 0, -9.81),
                                       "chain" + std::to_string(n) + ".urdf");
                                   model_update(s, model);
                                 });
  return true;
}();

}  // namespace
