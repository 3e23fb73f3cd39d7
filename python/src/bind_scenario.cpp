// Simulation and scenario files: plants, simulate(), Scenario (load, run),
// and the run's log and summary as numpy arrays and a dict.
#include <memory>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hitrack/io/run_recorder.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/mujoco_plant.hpp"
#include "hitrack/sim/simulator.hpp"
#include "hitrack/study/controller_comparison.hpp"
#include "run_log.hpp"

namespace hitrack::python {

namespace {

// What a run gives Python: the simulator's result, the summary the CLI writes
// as summary.json (scenario runs) and the log.
struct RunResult {
  bool completed = false;
  std::optional<double> stopped_at;
  std::optional<std::string> stop_reason;  // None for a completed run
  bool diverged = false;
  long steps = 0;
  double max_abs_tau = 0.0;
  double wall_seconds = 0.0;
  py::object summary = py::none();
  py::object log = py::none();
};

RunResult make_result(const SimulationResult& s, double wall_seconds, const RunLog* log) {
  RunResult r;
  r.completed = s.completed;
  r.stopped_at = s.stopped_at;
  if (!s.stop_reason.empty()) r.stop_reason = s.stop_reason;
  r.diverged = s.diverged;
  r.steps = s.steps;
  r.max_abs_tau = s.max_abs_tau;
  r.wall_seconds = wall_seconds;
  if (log) r.log = log->arrays();
  return r;
}

// A Python progress callable for the simulator, called with the GIL taken
// back; Ctrl-C in the interpreter stops the run (KeyboardInterrupt). `callable`
// must outlive the run (the caller holds it).
ProgressCallback progress_callback(const py::object& callable) {
  if (callable.is_none())
    return [](double) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    };
  py::handle handle = callable;  // no reference counting outside the GIL
  return [handle](double fraction) {
    py::gil_scoped_acquire gil;
    handle(fraction);
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  };
}

StepObserver log_observer(RunLog* log) {
  if (!log) return {};
  return [log](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
               const TrackingController& c) { log->record(t, q, qd, c); };
}

RunResult run(const Scenario& scenario, const std::string& controller, const py::object& progress,
              bool log, int log_every) {
  std::unique_ptr<RunLog> recorder = log ? std::make_unique<RunLog>(log_every) : nullptr;
  RunOptions options;
  options.controller = controller;
  options.observer = log_observer(recorder.get());
  options.progress = progress_callback(progress);
  RunOutcome outcome;
  {
    py::gil_scoped_release release;
    outcome = run_scenario(scenario, options);
  }
  RunResult r = make_result(outcome.simulation, outcome.wall_seconds, recorder.get());
  py::dict summary = py::module_::import("json").attr("loads")(summary_json(scenario, outcome));
  if (summary.contains("log")) summary.attr("pop")("log");  // names the CLI's log file
  r.summary = summary;
  return r;
}

RunResult simulate_logged(TrackingController& controller, Plant& plant,
                          const SimulationSettings& settings, const py::object& progress, bool log,
                          int log_every) {
  std::unique_ptr<RunLog> recorder = log ? std::make_unique<RunLog>(log_every) : nullptr;
  const StepObserver observer = log_observer(recorder.get());
  const ProgressCallback callback = progress_callback(progress);
  SimulationResult result;
  const auto start = std::chrono::steady_clock::now();
  {
    py::gil_scoped_release release;
    result = simulate(controller, plant, settings, observer, callback);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return make_result(result, wall, recorder.get());
}

template <class T>
void set_joint_vector(T& target, const Eigen::VectorXd& value, int n, const char* what) {
  require_size(what, value.size(), n);
  target = value;
}

}  // namespace

void bind_scenario(py::module_& m) {
  // ---------------------------------------------------------------- errors
  static py::exception<ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      // the CLI's message, and its parts as attributes
      py::object instance = py::handle(scenario_error.ptr())(e.what());
      instance.attr("file") = e.file();
      instance.attr("key_path") = e.key_path();
      instance.attr("message") = e.message();
      PyErr_SetObject(scenario_error.ptr(), instance.ptr());
    }
  });

  // ---------------------------------------------------------------- plants
  py::enum_<Integrator>(m, "Integrator")
      .value("Euler", Integrator::Euler)
      .value("RK4", Integrator::RK4);
  py::class_<Plant>(m, "Plant", "The simulated robot the controller's torques drive.")
      .def_property_readonly("dof", &Plant::dof)
      .def_property_readonly("name", &Plant::name)
      .def(
          "reset",
          [](Plant& p, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) {
            require_size("q", q.size(), p.dof());
            require_size("qd", qd.size(), p.dof());
            p.reset(q, qd);
          },
          py::arg("q"), py::arg("qd"))
      .def(
          "step",
          [](Plant& p, const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) {
            require_size("tau", tau.size(), p.dof());
            if (!(dt > 0.0)) throw py::value_error("dt must be > 0");
            p.step(tau, dt);
          },
          py::arg("tau"), py::arg("dt"), "Applies tau for dt seconds.")
      .def_property_readonly("q", &Plant::q, py::return_value_policy::reference_internal)
      .def_property_readonly("qd", &Plant::qd, py::return_value_policy::reference_internal);
  py::class_<ModelPlant, Plant>(m, "ModelPlant",
                                "Integrates M q'' = tau - C q' - g of (a copy of) a model.")
      .def(py::init<const RobotModel&, Integrator>(), py::arg("model"),
           py::arg("integrator") = Integrator::Euler);
  py::class_<MujocoPlant, Plant>(m, "MujocoPlant",
                                 "MuJoCo as the independent plant, built from the same URDF.")
      .def(py::init<const std::string&, const std::vector<std::string>&, Integrator, double,
                    const Eigen::Vector3d&>(),
           py::arg("urdf_path"), py::arg("joint_names"), py::arg("integrator") = Integrator::Euler,
           py::arg("dt") = 1e-3, py::arg("gravity") = Eigen::Vector3d(0, 0, -9.81));

  // ---------------------------------------------------------------- simulation
  py::class_<SimulationSettings>(m, "SimulationSettings")
      .def(py::init([](double dt, double duration, double max_abs_tau, double max_abs_qd,
                       double max_wall_seconds) {
             SimulationSettings s;
             s.dt = dt;
             s.duration = duration;
             s.max_abs_tau = max_abs_tau;
             s.max_abs_qd = max_abs_qd;
             s.max_wall_seconds = max_wall_seconds;
             return s;
           }),
           py::arg("dt") = 1e-3, py::arg("duration") = 1.0, py::arg("max_abs_tau") = 1e6,
           py::arg("max_abs_qd") = 1e3, py::arg("max_wall_seconds") = 600.0,
           "dt and duration (s); the run stops (diverged) beyond these torque (N m) and "
           "velocity (rad/s) bounds, and after max_wall_seconds.")
      .def_readwrite("dt", &SimulationSettings::dt)
      .def_readwrite("duration", &SimulationSettings::duration)
      .def_readwrite("max_abs_tau", &SimulationSettings::max_abs_tau)
      .def_readwrite("max_abs_qd", &SimulationSettings::max_abs_qd)
      .def_readwrite("max_wall_seconds", &SimulationSettings::max_wall_seconds);

  py::class_<RunResult>(m, "RunResult",
                        "A run's outcome; `log` (dict of numpy arrays) and `summary` (the "
                        "JSON summary as a dict, scenario runs only).")
      .def_readonly("completed", &RunResult::completed)
      .def_readonly("stopped_at", &RunResult::stopped_at)
      .def_readonly("stop_reason", &RunResult::stop_reason)
      .def_readonly("diverged", &RunResult::diverged)
      .def_readonly("steps", &RunResult::steps)
      .def_readonly("max_abs_tau", &RunResult::max_abs_tau)
      .def_readonly("wall_seconds", &RunResult::wall_seconds)
      .def_readonly("summary", &RunResult::summary)
      .def_readonly("log", &RunResult::log);

  m.def("simulate", &simulate_logged, py::arg("controller"), py::arg("plant"),
        py::arg("settings") = SimulationSettings{}, py::arg("progress") = py::none(),
        py::arg("log") = true, py::arg("log_every") = 1,
        "Closed loop from the plant's state: steps 0 ... duration/dt (the last computes tau "
        "only). progress(fraction) is called about once per second.");

  // ---------------------------------------------------------------- scenarios
  py::class_<Scenario, std::shared_ptr<Scenario>>(
      m, "Scenario", "A scenario file loaded: model, stack, controller, initial state, simulation.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("source", &Scenario::source)
      .def_readonly("model", &Scenario::model)
      .def_readonly("stack", &Scenario::stack)
      .def_readonly("reference_descriptions", &Scenario::reference_descriptions)
      .def_readonly("joint_trajectories", &Scenario::joint_trajectories)
      .def_readonly("frame_trajectories", &Scenario::frame_trajectories)
      .def_readonly("ik_trajectories", &Scenario::ik_trajectories)
      .def_readwrite("controller", &Scenario::controller)
      .def_readwrite("controller_settings", &Scenario::controller_settings)
      .def_property(
          "q0", [](const Scenario& s) { return s.q0; },
          [](Scenario& s, const Eigen::VectorXd& q) { set_joint_vector(s.q0, q, s.dof(), "q0"); })
      .def_property(
          "qd0", [](const Scenario& s) { return s.qd0; },
          [](Scenario& s, const Eigen::VectorXd& q) { set_joint_vector(s.qd0, q, s.dof(), "qd0"); })
      .def_readwrite("integrator", &Scenario::integrator)
      .def_property_readonly("plant",
                             [](const Scenario& s) { return std::string(to_string(s.plant)); })
      .def_readwrite("simulation", &Scenario::simulation)
      .def_readonly("warnings", &Scenario::warnings)
      .def_property_readonly("dof", &Scenario::dof)
      .def_property_readonly("task_dimension", &Scenario::task_dimension)
      .def("run", &run, py::arg("controller") = "", py::arg("progress") = py::none(),
           py::arg("log") = true, py::arg("log_every") = 1,
           "Runs the scenario on a fresh controller and plant (the scenario can be run again). "
           "controller: one of controller_names() instead of the file's.");

  m.def(
      "load_scenario",
      [](const std::string& path) { return std::make_shared<Scenario>(load_scenario(path)); },
      py::arg("path"),
      "Loads and validates a scenario file; ScenarioError (file, key path, message) for every "
      "problem.");
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& source, const std::string& base) {
        return std::make_shared<Scenario>(parse_scenario(text, source, base));
      },
      py::arg("yaml_text"), py::arg("source_name") = "<string>", py::arg("base_directory") = ".",
      "A scenario from YAML text; relative paths are resolved against base_directory.");
  m.def("controller_names", &controller_names);
  m.def(
      "compare",
      [](const Scenario& s, const std::vector<std::string>& controllers, bool leakage,
         double leakage_offset, int leakage_every, const std::string& out) {
        ComparisonOptions options;
        options.leakage.enabled = leakage;
        options.leakage.offset = leakage_offset;
        options.leakage.every = leakage_every;
        options.record_series = !out.empty();
        ControllerComparison comparison;
        {
          py::gil_scoped_release release;
          comparison = compare_controllers(s, controllers, options);
          if (!out.empty()) write_comparison(out, comparison);
        }
        return py::module_::import("json").attr("loads")(comparison_json(comparison));
      },
      py::arg("scenario"), py::arg("controllers"), py::arg("leakage") = true,
      py::arg("leakage_offset") = 0.1, py::arg("leakage_every") = 1, py::arg("out") = "",
      "Runs the scenario once per controller (`hitrack compare`, docs/compare.md) and returns "
      "the table of comparison.json as a dict; with out (an existing folder) also writes "
      "comparison.json/.csv/.md and each controller's leakage.csv there (no run folders, no "
      "plots). ScenarioError for a controller that cannot run the stack.");
  m.def(
      "make_scenario_controller",
      [](const Scenario& s, const std::string& override_name) {
        return make_controller(s, override_name);
      },
      py::arg("scenario"), py::arg("controller") = "",
      "A fresh controller for the scenario (on a clone of its model and tasks).");
  m.def("make_plant", &make_plant, py::arg("scenario"),
        "A plant reset to the scenario's (q0, qd0).");
}

}  // namespace hitrack::python
