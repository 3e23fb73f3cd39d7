// One control step of the paper's stacks (Release build), and where its time
// goes. Every benchmark steps along a stored closed-loop trajectory of its own
// scenario (plant = the scenario's plant, recorded once per process), so the
// timed states include the rank changes and, for fig6, the gate switches.
//
//   BM_ControlStep/<s>/total        TrackingController::step
//   BM_ControlStep/<s>/model        RobotModel::update on a clone of the controller's model
//   BM_ControlStep/<s>/tasks        every task's update + difference and every reference's
//                                   evaluate, on a model updated (untimed) at the state
//   BM_ControlStep/<s>/references   every reference's evaluate alone (references mapped from
//                                   one q_d share one kinematics-only evaluation per t)
//   BM_ControlStep/<s>/task_updates every task's update + difference alone (a gated task
//                                   evaluates its desired-signal reference here)
//   BM_ControlStep/<s>/hierarchy    Hierarchy::compute at the recorded M, Ṁ = C + Cᵀ, J, J̇
//   BM_ControlStep/<s>/law          TrackingLaw::evaluate on the recorded state and its
//                                   decomposition
//   BM_TruncatedGramPinv/<m>         one per-task m×m eigenproblem + derivatives, for the
//                                   hierarchy's split
//   BM_ControlStep/fig6_joint_limits/{total,bound_active}
//                                   fig6 with a bound on A3 over the whole run, and over
//                                   2–5.5 s, where the bound row is active (two passes a step)
//   BM_ControlStep/fig6/{hierarchical_damped,nullspace_dls,soft_weighted}
//                                   a baseline's whole step along the proposed run's states
//
// The phases that need an untimed preparation per iteration (tasks,
// task_updates, law) use manual timing (two steady_clock reads per
// iteration, small against the phases they time).
//
//   ./build/bench/hitrack_bench --benchmark_filter=ControlStep --benchmark_format=json
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hitrack/control/hierarchy.hpp"
#include "hitrack/control/tracking_law.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/math/truncated_gram_pinv.hpp"
#include "hitrack/sim/simulator.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// A closed-loop run of one scenario and, at each of its states, what a fresh
// controller stepped along it saw: M, C, Ṁ, stacked J and J̇, g, the desired
// rates and the task error.
struct Recorded {
  hitrack::Scenario scenario;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qd;
  std::vector<Eigen::MatrixXd> M, C, Mdot, J, Jdot;
  std::vector<Eigen::VectorXd> g, xd_desired, xdd_desired, error;
  std::vector<int> dims;
  double threshold = 0.05;
  std::string controller_name;
};

const Recorded& recorded(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Recorded>> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return *it->second;
  auto r = std::make_unique<Recorded>();
  r->scenario =
      hitrack::load_scenario(std::string(HITRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  const hitrack::Scenario& s = r->scenario;
  r->controller_name = s.controller;
  r->threshold = s.controller_settings.svd_threshold;
  {
    auto controller = hitrack::make_controller(s);
    auto plant = hitrack::make_plant(s);
    hitrack::simulate(*controller, *plant, s.simulation,
                      [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                          const hitrack::TrackingController&) {
                        r->t.push_back(t);
                        r->q.push_back(q);
                        r->qd.push_back(qd);
                      });
  }
  auto c = hitrack::make_controller(s);
  const int n = c->model().dof();
  r->dims = c->layout().dims;
  const int m = c->layout().total;
  Eigen::VectorXd tau(n);
  for (std::size_t k = 0; k < r->t.size(); ++k) {
    c->step(r->t[k], r->q[k], r->qd[k], tau);
    const hitrack::RobotModel& model = c->model();
    r->M.push_back(model.inertia());
    r->C.push_back(model.coriolis());
    r->Mdot.push_back(model.coriolis() + model.coriolis().transpose());
    r->g.push_back(model.gravity());
    Eigen::MatrixXd J(m, n), Jdot(m, n);
    for (std::size_t i = 0; i < c->stack().size(); ++i) {
      const int o = c->layout().offsets[i], mi = c->layout().dims[i];
      J.middleRows(o, mi) = c->stack()[i].task->jacobian();
      Jdot.middleRows(o, mi) = c->stack()[i].task->jacobian_dot();
    }
    r->J.push_back(J);
    r->Jdot.push_back(Jdot);
    r->xd_desired.push_back(c->diagnostics().xd_desired);
    r->xdd_desired.push_back(c->diagnostics().xdd_desired);
    r->error.push_back(c->diagnostics().error);
  }
  it = cache.emplace(name, std::move(r)).first;
  return *it->second;
}

void label(benchmark::State& state, const Recorded& r) {
  int m = 0;
  for (int d : r.dims) m += d;
  state.SetLabel("n=" + std::to_string(r.q.front().size()) + " m=" + std::to_string(m) + " tasks=" +
                 std::to_string(r.dims.size()) + " states=" + std::to_string(r.t.size()));
}

// One whole step along the proposed controller's recorded run; `controller`
// names another controller to step along the same states (a baseline).
void control_step(benchmark::State& state, const std::string& scenario,
                  const std::string& controller_name = "") {
  const Recorded& r = recorded(scenario);
  auto controller = hitrack::make_controller(r.scenario, controller_name);
  Eigen::VectorXd tau(r.q.front().size());
  std::size_t k = 0;
  for (auto _ : state) {
    controller->step(r.t[k], r.q[k], r.qd[k], tau);
    benchmark::DoNotOptimize(tau.data());
    if (++k == r.t.size()) k = 0;
  }
  label(state, r);
}

// The steps of [t0, t1] only, the controller brought there by stepping the
// recorded states before t0 untimed (so that a bound task's active set is
// that of the run): for the stretch of fig6_joint_limits where the bound row
// is active and every step also evaluates the free stack.
void control_window(benchmark::State& state, const std::string& scenario, double t0, double t1) {
  const Recorded& r = recorded(scenario);
  auto controller = hitrack::make_controller(r.scenario);
  Eigen::VectorXd tau(r.q.front().size());
  std::size_t first = 0, last = 0;
  while (first < r.t.size() && r.t[first] < t0) {
    controller->step(r.t[first], r.q[first], r.qd[first], tau);
    ++first;
  }
  last = first;
  while (last < r.t.size() && r.t[last] <= t1) ++last;
  std::size_t k = first;
  long free_steps = 0, steps = 0;
  for (auto _ : state) {
    controller->step(r.t[k], r.q[k], r.qd[k], tau);
    benchmark::DoNotOptimize(tau.data());
    free_steps += controller->diagnostics().free_motion_evaluated;
    ++steps;
    if (++k == last) k = first;
  }
  label(state, r);
  state.counters["free_pass_fraction"] =
      steps > 0 ? static_cast<double>(free_steps) / static_cast<double>(steps) : 0.0;
}

void model_phase(benchmark::State& state, const std::string& scenario) {
  const Recorded& r = recorded(scenario);
  auto controller = hitrack::make_controller(r.scenario);
  std::unique_ptr<hitrack::RobotModel> model = controller->model().clone();
  std::size_t k = 0;
  for (auto _ : state) {
    model->update(r.q[k], r.qd[k]);
    benchmark::DoNotOptimize(model->coriolis().data());
    if (++k == r.t.size()) k = 0;
  }
  label(state, r);
}

// What: 0 = task updates and references, 1 = references only, 2 = task updates only.
void task_phase(benchmark::State& state, const std::string& scenario, int what) {
  const Recorded& r = recorded(scenario);
  auto controller = hitrack::make_controller(r.scenario);
  std::unique_ptr<hitrack::RobotModel> model = controller->model().clone();
  const auto& stack = controller->stack();
  const hitrack::StackLayout& L = controller->layout();
  Eigen::VectorXd x(L.total), xd(L.total), xdv(L.total), xdd(L.total), err(L.total);
  std::size_t k = 0;
  for (auto _ : state) {
    const double t = r.t[k];
    if (what != 1) model->update(r.q[k], r.qd[k]);  // not timed
    const auto start = Clock::now();
    for (std::size_t i = 0; i < stack.size(); ++i) {
      const int o = L.offsets[i], mi = L.dims[i];
      if (what != 1) {
        stack[i].task->update(*model, t);
        x.segment(o, mi) = stack[i].task->value();
      }
      if (what != 2)
        stack[i].reference->evaluate(t, xd.segment(o, mi), xdv.segment(o, mi), xdd.segment(o, mi));
      if (what != 1)
        stack[i].task->difference(x.segment(o, mi), xd.segment(o, mi), err.segment(o, mi));
    }
    benchmark::DoNotOptimize(err.data());
    benchmark::DoNotOptimize(xdd.data());
    const auto stop = Clock::now();
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
    if (++k == r.t.size()) k = 0;
  }
  label(state, r);
}

void hierarchy_phase(benchmark::State& state, const std::string& scenario,
                     hitrack::Hierarchy::Kernel kernel) {
  const Recorded& r = recorded(scenario);
  const int n = static_cast<int>(r.q.front().size());
  hitrack::Hierarchy h(n, hitrack::StackLayout(r.dims), r.threshold, kernel);
  // how many tasks per step get an eigenproblem (the others are skipped:
  // Proposition 3 or gated off)
  long decomposed = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    h.compute(r.M[k], r.Mdot[k], r.J[k], r.Jdot[k]);
    decomposed += h.decomposed_tasks();
  }
  std::size_t k = 0;
  for (auto _ : state) {
    h.compute(r.M[k], r.Mdot[k], r.J[k], r.Jdot[k]);
    benchmark::DoNotOptimize(h.result().jbar_pinv_dot.data());
    if (++k == r.t.size()) k = 0;
  }
  label(state, r);
  state.counters["decomposed_per_step"] = static_cast<double>(decomposed) / r.t.size();
  state.counters["compiled_n"] = h.compiled_dof();
}

// The per-task eigenproblem of the hierarchy: TruncatedGramPinv of an m_i×m_i
// Gram matrix K = B Bᵀ (B random m_i×7, full rank) with its derivatives.
void gram_pinv(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0)), n = 7;
  std::srand(3);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(m, n), Bdot = Eigen::MatrixXd::Random(m, n);
  const Eigen::MatrixXd K = B * B.transpose(), Kdot = Bdot * B.transpose() + B * Bdot.transpose();
  hitrack::TruncatedGramPinv g(m);
  Eigen::MatrixXd Kp(m, m), Pi(m, m), Kp_dot(m, m), Pi_dot(m, m);
  for (auto _ : state) {
    g.decompose(K);
    g.truncate(0.0025);
    g.pinv(Kp);
    g.projector(Pi);
    g.derivatives(Kdot, Kp_dot, Pi_dot);
    benchmark::DoNotOptimize(Pi_dot.data());
  }
}

// TrackingLaw::evaluate with the scenario's gains on the recorded state and its
// decomposition (Hierarchy::compute untimed before each iteration).
void law_phase(benchmark::State& state, const std::string& scenario) {
  const Recorded& r = recorded(scenario);
  auto controller = hitrack::make_controller(r.scenario);
  const int n = static_cast<int>(r.q.front().size());
  const hitrack::StackLayout& L = controller->layout();
  std::vector<hitrack::LawGains> gains;
  for (const hitrack::StackEntry& e : controller->stack())
    gains.push_back({e.gains.stiffness, e.gains.damping, e.gains.damping_factor});
  hitrack::TrackingLaw law(n, L, gains, controller->law());
  hitrack::Hierarchy h(n, L, r.threshold);
  Eigen::VectorXd v(L.total), v_r(L.total), s(L.total), tau(n);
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
  label(state, r);
}

const bool registered = [] {
  // the proposed controller; fig6: iiwa 14 (KDL model), m = 17
  for (const char* s : {"fig4d", "fig6"}) {
    const std::string name(s), prefix = "BM_ControlStep/" + name;
    benchmark::RegisterBenchmark((prefix + "/total").c_str(),
                                 [name](benchmark::State& st) { control_step(st, name); });
    benchmark::RegisterBenchmark((prefix + "/model").c_str(),
                                 [name](benchmark::State& st) { model_phase(st, name); });
    benchmark::RegisterBenchmark((prefix + "/tasks").c_str(), [name](benchmark::State& st) {
      task_phase(st, name, 0);
    })->UseManualTime();
    benchmark::RegisterBenchmark((prefix + "/references").c_str(), [name](benchmark::State& st) {
      task_phase(st, name, 1);
    })->UseManualTime();
    benchmark::RegisterBenchmark((prefix + "/task_updates").c_str(), [name](benchmark::State& st) {
      task_phase(st, name, 2);
    })->UseManualTime();
    benchmark::RegisterBenchmark((prefix + "/hierarchy").c_str(), [name](benchmark::State& st) {
      hierarchy_phase(st, name, hitrack::Hierarchy::Kernel::automatic);
    });
    // the same with the run-time-size kernel (no difference where n has none)
    benchmark::RegisterBenchmark((prefix + "/hierarchy_dynamic").c_str(),
                                 [name](benchmark::State& st) {
                                   hierarchy_phase(st, name, hitrack::Hierarchy::Kernel::dynamic);
                                 });
    benchmark::RegisterBenchmark((prefix + "/law").c_str(), [name](benchmark::State& st) {
      law_phase(st, name);
    })->UseManualTime();
  }
  // per-task eigenproblem inside the hierarchy: m_i = 1, 3, 7 as in fig6
  for (int m : {1, 3, 7})
    benchmark::RegisterBenchmark(("BM_TruncatedGramPinv/" + std::to_string(m)).c_str(), gram_pinv)
        ->Args({m});
  // a joint limit inside the hierarchy (fig6 + a bound on A3): the whole run,
  // and the stretch where the bound row is active (a second, free pass per step)
  benchmark::RegisterBenchmark("BM_ControlStep/fig6_joint_limits/total",
                               [](benchmark::State& st) { control_step(st, "fig6_joint_limits"); });
  benchmark::RegisterBenchmark(
      "BM_ControlStep/fig6_joint_limits/bound_active",
      [](benchmark::State& st) { control_window(st, "fig6_joint_limits", 2.0, 5.5); });
  benchmark::RegisterBenchmark("BM_ControlStep/fig4c/total",
                               [](benchmark::State& st) { control_step(st, "fig4c"); });
  // the other baselines, stepped along the proposed controller's fig6 run
  for (const char* b : {"hierarchical_damped", "nullspace_dls", "soft_weighted"}) {
    const std::string baseline(b);
    benchmark::RegisterBenchmark(
        ("BM_ControlStep/fig6/" + baseline).c_str(),
        [baseline](benchmark::State& st) { control_step(st, "fig6", baseline); });
  }
  // the [13] baseline up to its singular stop (square stack, m = n = 2)
  benchmark::RegisterBenchmark("BM_ControlStep/fig4b_baseline/total",
                               [](benchmark::State& st) { control_step(st, "fig4b"); });
  return true;
}();

}  // namespace
