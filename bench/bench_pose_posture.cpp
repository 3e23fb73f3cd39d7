// The step a user compares with a weighted QP controller (TSID and its kin):
// one end-effector pose and a posture on the iiwa 14, as three strict levels
//   x1 = p_ee (3),  x2 = ZYX Euler angles of ee (3),  x3 = q (7)     (m = 13)
// with constant references (the start pose moved by (0.10, −0.05, 0.05) m, the
// start orientation, the posture q0) and the default gains (K′ = 100, D′ = 5Λ,
// ε = 0.05). Every phase steps along the stack's own closed loop from q0 at
// rest: 2000 steps of 1 ms, semi-implicit Euler on the controller's own model.
//
//   BM_ControlStep/pose_posture/total      TrackingController::step
//   BM_ControlStep/pose_posture/model      RobotModel::update
//   BM_ControlStep/pose_posture/tasks      task updates + differences + references
//   BM_ControlStep/pose_posture/hierarchy  Hierarchy::compute at the recorded M, Ṁ, J, J̇
//   BM_ControlStep/pose_posture/law        TrackingLaw::evaluate on the recorded decomposition
//
// The file uses only the public API that the library has had since the
// second performance round, so that the same file builds against an older
// tree for a side-by-side comparison (it builds its stack in C++, not from a
// scenario file).
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

// the control headers moved into control/ after the second round
#if __has_include("hitrack/control/controller.hpp")
#include "hitrack/control/controller.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/control/tracking_law.hpp"
#else
#include "hitrack/controller.hpp"
#include "hitrack/hierarchy.hpp"
#include "hitrack/tracking_law.hpp"
#endif
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kSteps = 2000;
constexpr double kDt = 1e-3;
constexpr double kThreshold = 0.05;

Eigen::VectorXd posture() {
  Eigen::VectorXd q0(7);
  q0 << 0, 0.67, 0, -1.46, 0, 1.0, 0;
  return q0;
}

// A fresh model and stack (their tasks request the frames of that model).
struct PosePostureStack {
  std::shared_ptr<hitrack::RobotModel> model;
  std::vector<hitrack::StackEntry> stack;
};

PosePostureStack make_stack() {
  PosePostureStack s;
  s.model = std::make_shared<hitrack::NativeModel>(
      std::string(HITRACK_SOURCE_DIR) + "/robots/iiwa14.urdf", "base", "ee");
  auto position = std::make_shared<hitrack::PositionTask>("p_ee", *s.model, "ee");
  auto orientation =
      std::make_shared<hitrack::EulerTask>("phi_zyx", *s.model, "ee", hitrack::EulerSequence::ZYX);
  auto joints = std::make_shared<hitrack::JointTask>("q", *s.model);
  const Eigen::VectorXd q0 = posture();
  s.model->update(q0, Eigen::VectorXd::Zero(7));
  position->update(*s.model, 0.0);
  orientation->update(*s.model, 0.0);
  const Eigen::Vector3d p_goal = position->value() + Eigen::Vector3d(0.10, -0.05, 0.05);
  s.stack.push_back({position, std::make_shared<hitrack::ConstantReference>(p_goal),
                     hitrack::TaskGains::defaults(3)});
  s.stack.push_back(
      {orientation,
       std::make_shared<hitrack::ConstantReference>(Eigen::VectorXd(orientation->value())),
       hitrack::TaskGains::defaults(3)});
  s.stack.push_back(
      {joints, std::make_shared<hitrack::ConstantReference>(q0), hitrack::TaskGains::defaults(7)});
  return s;
}

std::unique_ptr<hitrack::TrackingController> make_pose_posture_controller() {
  PosePostureStack s = make_stack();
  hitrack::ControllerSettings settings;
  settings.svd_threshold = kThreshold;
  return hitrack::make_controller("hierarchical", s.model, std::move(s.stack), settings);
}

// The closed loop and, at each of its states, what the controller saw.
struct Recorded {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qd, g, xd_desired, xdd_desired, error;
  std::vector<Eigen::MatrixXd> M, C, Mdot, J, Jdot;
  std::vector<int> dims;
};

const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded out;
    auto controller = make_pose_posture_controller();
    std::unique_ptr<hitrack::RobotModel> plant = controller->model().clone();
    Eigen::VectorXd q = posture(), qd = Eigen::VectorXd::Zero(7), tau(7);
    for (int k = 0; k < kSteps; ++k) {
      const double t = k * kDt;
      out.t.push_back(t);
      out.q.push_back(q);
      out.qd.push_back(qd);
      if (!hitrack::usable(controller->step(t, q, qd, tau)))
        throw std::runtime_error("pose_posture: the recorded closed loop failed");
      plant->update(q, qd);
      const Eigen::VectorXd qdd =
          plant->inertia().llt().solve(tau - plant->coriolis() * qd - plant->gravity());
      qd += kDt * qdd;
      q += kDt * qd;
    }
    // what a fresh controller stepped along the states sees
    auto c = make_pose_posture_controller();
    const int n = c->model().dof(), m = c->layout().total;
    out.dims = c->layout().dims;
    for (int k = 0; k < kSteps; ++k) {
      c->step(out.t[k], out.q[k], out.qd[k], tau);
      const hitrack::RobotModel& model = c->model();
      out.M.push_back(model.inertia());
      out.C.push_back(model.coriolis());
      out.Mdot.push_back(model.coriolis() + model.coriolis().transpose());
      out.g.push_back(model.gravity());
      Eigen::MatrixXd J(m, n), Jdot(m, n);
      for (std::size_t i = 0; i < c->stack().size(); ++i) {
        const int o = c->layout().offsets[i], mi = c->layout().dims[i];
        J.middleRows(o, mi) = c->stack()[i].task->jacobian();
        Jdot.middleRows(o, mi) = c->stack()[i].task->jacobian_dot();
      }
      out.J.push_back(J);
      out.Jdot.push_back(Jdot);
      out.xd_desired.push_back(c->diagnostics().xd_desired);
      out.xdd_desired.push_back(c->diagnostics().xdd_desired);
      out.error.push_back(c->diagnostics().error);
    }
    return out;
  }();
  return r;
}

void label(benchmark::State& state) {
  state.SetLabel("iiwa14 n=7 m=13 tasks=3 states=" + std::to_string(kSteps));
}

void total(benchmark::State& state) {
  const Recorded& r = recorded();
  auto controller = make_pose_posture_controller();
  Eigen::VectorXd tau(7);
  std::size_t k = 0;
  for (auto _ : state) {
    controller->step(r.t[k], r.q[k], r.qd[k], tau);
    benchmark::DoNotOptimize(tau.data());
    if (++k == r.t.size()) k = 0;
  }
  label(state);
}

void model(benchmark::State& state) {
  const Recorded& r = recorded();
  auto controller = make_pose_posture_controller();
  std::unique_ptr<hitrack::RobotModel> model = controller->model().clone();
  std::size_t k = 0;
  for (auto _ : state) {
    model->update(r.q[k], r.qd[k]);
    benchmark::DoNotOptimize(model->coriolis().data());
    if (++k == r.t.size()) k = 0;
  }
  label(state);
}

// Task updates, differences and references on the controller's model, updated
// (untimed) at the recorded state.
void tasks(benchmark::State& state) {
  const Recorded& r = recorded();
  PosePostureStack s = make_stack();
  const hitrack::StackLayout L(r.dims);
  Eigen::VectorXd x(L.total), xd(L.total), xdv(L.total), xdd(L.total), err(L.total);
  std::size_t k = 0;
  for (auto _ : state) {
    const double t = r.t[k];
    s.model->update(r.q[k], r.qd[k]);
    const auto start = Clock::now();
    for (std::size_t i = 0; i < s.stack.size(); ++i) {
      const int o = L.offsets[i], mi = L.dims[i];
      s.stack[i].task->update(*s.model, t);
      x.segment(o, mi) = s.stack[i].task->value();
      s.stack[i].reference->evaluate(t, xd.segment(o, mi), xdv.segment(o, mi), xdd.segment(o, mi));
      s.stack[i].task->difference(x.segment(o, mi), xd.segment(o, mi), err.segment(o, mi));
    }
    benchmark::DoNotOptimize(err.data());
    benchmark::DoNotOptimize(xdd.data());
    const auto stop = Clock::now();
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
    if (++k == r.t.size()) k = 0;
  }
  label(state);
}

void hierarchy(benchmark::State& state) {
  const Recorded& r = recorded();
  hitrack::Hierarchy h(7, hitrack::StackLayout(r.dims), kThreshold);
  std::size_t k = 0;
  for (auto _ : state) {
    h.compute(r.M[k], r.Mdot[k], r.J[k], r.Jdot[k]);
    benchmark::DoNotOptimize(h.result().jbar_pinv_dot.data());
    if (++k == r.t.size()) k = 0;
  }
  label(state);
}

// TrackingLaw::evaluate (law (20)) on the recorded state and its decomposition
// (Hierarchy::compute untimed before each iteration).
void law(benchmark::State& state) {
  const Recorded& r = recorded();
  const hitrack::StackLayout L(r.dims);
  std::vector<hitrack::LawGains> gains;
  for (int mi : r.dims) {
    const hitrack::TaskGains g = hitrack::TaskGains::defaults(mi);
    gains.push_back({g.stiffness, g.damping, g.damping_factor});
  }
  hitrack::TrackingLaw law(7, L, gains, hitrack::ControlLaw::Decoupled);
  hitrack::Hierarchy h(7, L, kThreshold);
  Eigen::VectorXd v(L.total), v_r(L.total), s(L.total), tau(7);
  std::size_t k = 0;
  for (auto _ : state) {
    h.compute(r.M[k], r.Mdot[k], r.J[k], r.Jdot[k]);  // not timed
    hitrack::LawInputs in;
    in.M = &r.M[k];
    in.C = &r.C[k];
    in.g = &r.g[k];
    in.qd = &r.qd[k];
    in.J = &r.J[k];
    in.Jdot = &r.Jdot[k];
    in.xd_d = &r.xd_desired[k];
    in.xdd_d = &r.xdd_desired[k];
    in.error = &r.error[k];
    const auto start = Clock::now();
    law.evaluate(h.result(), in, {&v, &v_r, &s, &tau});
    benchmark::DoNotOptimize(tau.data());
    const auto stop = Clock::now();
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
    if (++k == r.t.size()) k = 0;
  }
  label(state);
}

const bool registered = [] {
  benchmark::RegisterBenchmark("BM_ControlStep/pose_posture/total", total);
  benchmark::RegisterBenchmark("BM_ControlStep/pose_posture/model", model);
  benchmark::RegisterBenchmark("BM_ControlStep/pose_posture/tasks", tasks)->UseManualTime();
  benchmark::RegisterBenchmark("BM_ControlStep/pose_posture/hierarchy", hierarchy);
  benchmark::RegisterBenchmark("BM_ControlStep/pose_posture/law", law)->UseManualTime();
  return true;
}();

}  // namespace
