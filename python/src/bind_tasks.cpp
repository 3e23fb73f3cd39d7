// Tasks x_i = f_i(q) (4), the charts of Section VII and gated tasks.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hitrack/math/euler_angles.hpp"
#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/gate_rules.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack::python {

namespace {

// GatedTask owns its inner and signal tasks: it takes deep copies, so the
// Python objects passed stay independent of it.
std::unique_ptr<Task> owned_copy(const std::shared_ptr<Task>& task) {
  return task ? task->clone() : nullptr;
}

}  // namespace

void bind_tasks(py::module_& m) {
  py::enum_<EulerSequence> sequence(m, "EulerSequence",
                                    "Euler (ZYZ, ...) and Tait-Bryan (XYZ, ...) sequences.");
  for (EulerSequence s : kAllEulerSequences) sequence.value(to_string(s), s);

  py::class_<Task, std::shared_ptr<Task>>(
      m, "Task",
      "A task x_i = f_i(q), xdot_i = J_i(q) qdot (4) in its own coordinates (chart). "
      "value, jacobian and jacobian_dot are read-only views, refreshed by update().")
      .def_property_readonly("name", &Task::name)
      .def_property_readonly("dim", &Task::dim, "Task dimension m_i.")
      .def_property_readonly("dof", &Task::dof, "Number of joints n the task was built for.")
      .def_property_readonly("type", &Task::type, "The type name of scenario files.")
      .def("clone", [](const Task& t) { return std::shared_ptr<Task>(t.clone()); })
      .def(
          "update",
          [](Task& task, const RobotModel& model, double t) {
            if (model.dof() != task.dof())
              throw py::value_error("the model has " + std::to_string(model.dof()) +
                                    " joints, task '" + task.name() + "' was built for " +
                                    std::to_string(task.dof()));
            task.update(model, t);
          },
          py::arg("model"), py::arg("t") = 0.0,
          "Refreshes value, jacobian, jacobian_dot from a model updated at (q, qd).")
      .def_property_readonly("value", &Task::value, py::return_value_policy::reference_internal,
                             "x_i, size m_i.")
      .def_property_readonly("jacobian", &Task::jacobian,
                             py::return_value_policy::reference_internal, "J_i, m_i x n.")
      .def_property_readonly("jacobian_dot", &Task::jacobian_dot,
                             py::return_value_policy::reference_internal, "Jdot_i, m_i x n.")
      .def(
          "difference",
          [](const Task& task, const Eigen::Ref<const Eigen::VectorXd>& x,
             const Eigen::Ref<const Eigen::VectorXd>& xd) {
            require_size("x", x.size(), task.dim(), "the task dimension");
            require_size("xd", xd.size(), task.dim(), "the task dimension");
            Eigen::VectorXd out(task.dim());
            task.difference(x, xd, out);
            return out;
          },
          py::arg("x"), py::arg("xd"),
          "The task error x (-) x_d (angles wrapped to (-pi, pi] for Euler charts).");

  py::class_<JointTask, Task, std::shared_ptr<JointTask>>(m, "JointTask",
                                                          "x = (q_j, j in joints), J = selection.")
      .def(py::init([](std::string name, const RobotModel& model,
                       std::optional<std::vector<int>> joints) {
             return joints ? std::make_shared<JointTask>(std::move(name), model, *joints)
                           : std::make_shared<JointTask>(std::move(name), model);
           }),
           py::arg("name"), py::arg("model"), py::arg("joints") = py::none(),
           "All joints (joints=None) or these 0-based indices, in this order.")
      .def_property_readonly("joints", &JointTask::joints);

  py::class_<PositionTask, Task, std::shared_ptr<PositionTask>>(
      m, "PositionTask", "World position components (0 = x, 1 = y, 2 = z) of a point on a frame.")
      .def(py::init<std::string, RobotModel&, const std::string&, std::vector<int>,
                    const Eigen::Vector3d&>(),
           py::arg("name"), py::arg("model"), py::arg("frame"),
           py::arg("components") = std::vector<int>{0, 1, 2},
           py::arg("offset") = Eigen::Vector3d::Zero())
      .def_property_readonly("frame", &PositionTask::frame)
      .def_property_readonly("components", &PositionTask::components);

  py::class_<EulerTask, Task, std::shared_ptr<EulerTask>>(
      m, "EulerTask",
      "Euler or Tait-Bryan angles of a frame's orientation relative to R0 (m_i = 3), with the "
      "regularised inverse of the rate matrix within `singular_band` of its singularity.")
      .def(py::init<std::string, RobotModel&, const std::string&, EulerSequence,
                    const Eigen::Matrix3d&, double>(),
           py::arg("name"), py::arg("model"), py::arg("frame"), py::arg("sequence"),
           py::arg("reference_orientation") = Eigen::Matrix3d::Identity(),
           py::arg("singular_band") = kDefaultEulerSingularBand)
      .def_property_readonly("frame", &EulerTask::frame)
      .def_property_readonly("sequence", &EulerTask::sequence)
      .def_property_readonly("reference_orientation", &EulerTask::reference_orientation)
      .def_property_readonly("singular_band", &EulerTask::singular_band)
      .def("singularity_distance", &EulerTask::singularity_distance,
           "Distance (rad) of the second angle from the chart's singularity.");

  py::class_<CircleRadiusTask, Task, std::shared_ptr<CircleRadiusTask>>(
      m, "CircleRadiusTask", "x3 = s ((p_x - p_x0)^2 + (p_y - p_y0)^2) of Section VII (m_i = 1).")
      .def(py::init<std::string, RobotModel&, const std::string&, const Eigen::Vector2d&, double,
                    const Eigen::Vector3d&>(),
           py::arg("name"), py::arg("model"), py::arg("frame"), py::arg("centre"),
           py::arg("scale") = 1.0, py::arg("offset") = Eigen::Vector3d::Zero())
      .def_static("unit_gradient_scale", &CircleRadiusTask::unit_gradient_scale, py::arg("radius"),
                  "s = 1/(2 r): a unit radial Jacobian row on radius r.")
      .def_property_readonly("centre", &CircleRadiusTask::centre)
      .def_property_readonly("scale", &CircleRadiusTask::scale);

  py::class_<CircleCoordinateTask, Task, std::shared_ptr<CircleCoordinateTask>>(
      m, "CircleCoordinateTask",
      "x4 = p_x - p_x0 (axes [0]), x5 = p_y - p_y0 (axes [1]) or both (axes [0, 1]).")
      .def(py::init<std::string, RobotModel&, const std::string&, const Eigen::Vector2d&,
                    std::vector<int>, const Eigen::Vector3d&>(),
           py::arg("name"), py::arg("model"), py::arg("frame"), py::arg("centre"), py::arg("axes"),
           py::arg("offset") = Eigen::Vector3d::Zero())
      .def_property_readonly("centre", &CircleCoordinateTask::centre)
      .def_property_readonly("axes", &CircleCoordinateTask::axes);

  py::class_<GateRule, std::shared_ptr<GateRule>>(
      m, "GateRule", "A chart's validity rule: signal -> coefficient in {0, 1}.")
      .def_property_readonly("type", &GateRule::type)
      .def("accepts", &GateRule::accepts, py::arg("signal_dim"))
      .def(
          "evaluate",
          [](const GateRule& rule, const Eigen::Ref<const Eigen::VectorXd>& signal) {
            if (!rule.accepts(static_cast<int>(signal.size())))
              throw py::value_error("rule '" + rule.type() + "' expects " + rule.expected_signal() +
                                    ", got " + std::to_string(signal.size()) + " entries");
            return rule.evaluate(signal);
          },
          py::arg("signal"));
  py::class_<EulerSingularityGate, GateRule, std::shared_ptr<EulerSingularityGate>>(
      m, "EulerSingularityGate",
      "beta = 0 within `margin` (rad) of the Euler chart's singularity, 1 elsewhere.")
      .def(py::init<EulerSequence, double>(), py::arg("sequence"),
           py::arg("margin") = EulerSingularityGate::kDefaultMargin)
      .def_property_readonly("sequence", &EulerSingularityGate::sequence)
      .def_property_readonly("margin", &EulerSingularityGate::margin);
  py::class_<CircleQuadrantGate, GateRule, std::shared_ptr<CircleQuadrantGate>>(
      m, "CircleQuadrantGate",
      "b = 1 on [theta1, theta2) and [theta3, theta4), 0 elsewhere (Section VII).")
      .def(py::init([](std::optional<std::array<double, 4>> thetas) {
             return std::make_shared<CircleQuadrantGate>(
                 thetas ? *thetas : CircleQuadrantGate::default_thetas());
           }),
           py::arg("thetas") = py::none(), "Default: pi/4, 3pi/4, 5pi/4, 7pi/4.")
      .def_property_readonly("thetas", &CircleQuadrantGate::thetas);

  py::enum_<GateSource>(m, "GateSource", "Which signal a gate reads.")
      .value("current", GateSource::current)
      .value("desired", GateSource::desired)
      .value("both", GateSource::both);

  py::class_<GatedTask, Task, std::shared_ptr<GatedTask>>(
      m, "GatedTask",
      "x = beta x_inner: a chart switched on and off by a GateRule. The inner and signal tasks "
      "are copied (the gated task owns them); the rule and the desired-signal reference are "
      "shared.")
      .def(py::init([](std::string name, const std::shared_ptr<Task>& inner,
                       std::shared_ptr<GateRule> rule, GateSource source,
                       const py::object& desired_signal,
                       const std::shared_ptr<Task>& current_signal) {
             if (!inner) throw py::value_error("GatedTask: inner must be a Task");
             return std::make_shared<GatedTask>(
                 std::move(name), owned_copy(inner), std::move(rule), source,
                 keep_alive_shared<Reference>(desired_signal), owned_copy(current_signal));
           }),
           py::arg("name"), py::arg("inner"), py::arg("rule"),
           py::arg("source") = GateSource::desired, py::arg("desired_signal") = py::none(),
           py::arg("current_signal") = nullptr)
      .def_property_readonly(
          "inner", [](const GatedTask& g) { return std::shared_ptr<Task>(g.inner().clone()); },
          "A copy of the inner chart.")
      .def_property_readonly("source", &GatedTask::source)
      .def_property_readonly("coefficient", &GatedTask::coefficient,
                             "beta of the last update (0 before the first).")
      .def_property_readonly("switch_count", &GatedTask::switch_count)
      .def_property_readonly("last_switch_time", &GatedTask::last_switch_time)
      .def_property_readonly("current_signal", &GatedTask::current_signal,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("desired_signal", &GatedTask::desired_signal,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("desired_signal_reference", &GatedTask::desired_signal_reference)
      .def("reset_switch_record", &GatedTask::reset_switch_record);

  py::class_<BoundSettings>(m, "BoundSettings",
                            "The activation rule of a BoundTask's rows (docs/limits.md).")
      .def(py::init<>())
      .def_readwrite("stop_margin", &BoundSettings::stop_margin)
      .def_readwrite("braking_acceleration", &BoundSettings::braking_acceleration)
      .def_readwrite("release_acceleration", &BoundSettings::release_acceleration)
      .def_readwrite("release_velocity", &BoundSettings::release_velocity)
      .def_readwrite("min_braking_time", &BoundSettings::min_braking_time)
      .def_readwrite("max_braking_time", &BoundSettings::max_braking_time);

  py::class_<BoundTask, Task, std::shared_ptr<BoundTask>>(
      m, "BoundTask",
      "Bounds lower <= x <= upper on the rows of an inner task (copied), as an active set: an "
      "inactive row has J = 0, an active one follows its own braking profile to the stop point. "
      "Its StackEntry takes no reference.")
      .def(py::init([](std::string name, const std::shared_ptr<Task>& inner, Eigen::VectorXd lower,
                       Eigen::VectorXd upper, BoundSettings settings) {
             if (!inner) throw py::value_error("BoundTask: inner must be a Task");
             return std::make_shared<BoundTask>(std::move(name), owned_copy(inner),
                                                std::move(lower), std::move(upper), settings);
           }),
           py::arg("name"), py::arg("inner"), py::arg("lower"), py::arg("upper"),
           py::arg("settings") = BoundSettings{}, "lower/upper: -inf/inf where a row has none.")
      .def_static(
          "joint_limits",
          [](std::string name, const RobotModel& model, std::vector<int> joints,
             std::optional<Eigen::VectorXd> lower, std::optional<Eigen::VectorXd> upper,
             BoundSettings settings) {
            const int rows = static_cast<int>(joints.size());
            Eigen::VectorXd lo(rows), hi(rows);
            for (int a = 0; a < rows; ++a) {
              if (joints[a] < 0 || joints[a] >= model.dof())
                throw py::value_error("BoundTask.joint_limits: joint index out of range");
              lo(a) = model.position_lower()(joints[a]);
              hi(a) = model.position_upper()(joints[a]);
            }
            if (lower) lo = *lower;
            if (upper) hi = *upper;
            return std::make_shared<BoundTask>(
                name, std::make_unique<JointTask>(name, model, joints), lo, hi, settings);
          },
          py::arg("name"), py::arg("model"), py::arg("joints"), py::arg("lower") = py::none(),
          py::arg("upper") = py::none(), py::arg("settings") = BoundSettings{},
          "Joint limits on these joints, at the model's (URDF) limits unless given.")
      .def_property_readonly("lower", &BoundTask::lower)
      .def_property_readonly("upper", &BoundTask::upper)
      .def_property_readonly("settings", &BoundTask::settings)
      .def("active", &BoundTask::active, py::arg("row"))
      .def_property_readonly("active_count", &BoundTask::active_count)
      .def_property_readonly("activations", &BoundTask::activations)
      .def_property_readonly("releases", &BoundTask::releases)
      .def_property_readonly("last_switch_time", &BoundTask::last_switch_time)
      .def_property_readonly("margin", &BoundTask::margin,
                             "Per row min(x - lower, upper - x) at the last update.")
      .def_property_readonly("min_margin", &BoundTask::min_margin,
                             "Smallest margin over all updates (negative: crossed).")
      .def("reset_record", &BoundTask::reset_record);
}

}  // namespace hitrack::python
