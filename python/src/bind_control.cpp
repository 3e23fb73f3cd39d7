// The control layer: gains and stack entries, the decompositions (the
// truncated hierarchy (5), (6) and the [13] baseline), the controller with
// laws (20) and (22), and the hierarchy's quantities for analysis.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hitrack/baselines/inverse_extended_jacobian.hpp"
#include "hitrack/control/controller.hpp"
#include "hitrack/control/hierarchy.hpp"
#include "hitrack/control/stack_decomposition.hpp"
#include "hitrack/tasks/bound_task.hpp"

namespace hitrack::python {

namespace {

// The quantities of the hierarchy at one state, per task (for analysis: the
// law itself never forms Λ).
struct HierarchyAnalysis {
  std::vector<Eigen::MatrixXd> jbar, jbar_pinv, jbar_dot, jbar_pinv_dot, projectors, Lambda;
  Eigen::MatrixXd Pi, Pi_dot;
  std::vector<int> ranks;
  std::vector<double> smallest_retained, largest_discarded;
  int total_rank = 0;
};

HierarchyAnalysis analyze_hierarchy(RobotModel& model,
                                    const std::vector<std::shared_ptr<Task>>& tasks,
                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    double svd_threshold, double t) {
  const int n = model.dof();
  require_size("q", q.size(), n);
  require_size("qd", qd.size(), n);
  if (tasks.empty()) throw py::value_error("analyze_hierarchy: expected at least one task");
  std::vector<int> dims;
  for (const auto& task : tasks) {
    if (!task) throw py::value_error("analyze_hierarchy: a task is None");
    if (task->dof() != n)
      throw py::value_error("task '" + task->name() + "' was built for " +
                            std::to_string(task->dof()) + " joints, the model has " +
                            std::to_string(n));
    dims.push_back(task->dim());
  }
  const StackLayout layout(dims);
  model.update(q, qd);
  Eigen::MatrixXd J(layout.total, n), Jdot(layout.total, n);
  for (int i = 0; i < layout.count(); ++i) {
    tasks[i]->update(model, t);
    J.middleRows(layout.offsets[i], dims[i]) = tasks[i]->jacobian();
    Jdot.middleRows(layout.offsets[i], dims[i]) = tasks[i]->jacobian_dot();
  }
  Hierarchy hierarchy(n, layout, svd_threshold);
  const Eigen::MatrixXd Mdot = model.coriolis() + model.coriolis().transpose();
  if (!hierarchy.compute(model.inertia(), Mdot, J, Jdot))
    throw py::value_error("analyze_hierarchy: M is not positive definite at this q");
  const StackDecomposition& d = hierarchy.result();
  Eigen::MatrixXd jbar_dot(layout.total, n);
  hierarchy.jbar_dot(jbar_dot);
  HierarchyAnalysis a;
  for (int i = 0; i < layout.count(); ++i) {
    const int o = layout.offsets[i], mi = dims[i];
    a.jbar.push_back(d.jbar.middleRows(o, mi));
    a.jbar_dot.push_back(jbar_dot.middleRows(o, mi));
    a.jbar_pinv.push_back(d.jbar_pinv.middleCols(o, mi));
    a.jbar_pinv_dot.push_back(d.jbar_pinv_dot.middleCols(o, mi));
    // Λ_i = J̄_i⁺ᵀ M J̄_i⁺, the task-space inertia of the block-diagonal Λ
    a.Lambda.push_back(d.jbar_pinv.middleCols(o, mi).transpose() * model.inertia() *
                       d.jbar_pinv.middleCols(o, mi));
  }
  for (int i = 0; i <= layout.count(); ++i) a.projectors.push_back(hierarchy.projector(i));
  a.Pi = d.Pi;
  a.Pi_dot = d.Pi_dot;
  a.ranks = d.ranks;
  a.smallest_retained = d.smallest_retained;
  a.largest_discarded = d.largest_discarded;
  a.total_rank = d.total_rank;
  return a;
}

void check_state(const TrackingController& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& qd) {
  require_size("q", q.size(), c.model().dof());
  require_size("qd", qd.size(), c.model().dof());
}

}  // namespace

void bind_control(py::module_& m) {
  py::class_<TaskGains>(m, "TaskGains",
                        "K'_i (stiffness, m_i x m_i, positive definite) and either a fixed D'_i "
                        "(damping) or D'_i = damping_factor * Lambda_i (damping empty).")
      .def(py::init([](Eigen::MatrixXd stiffness, std::optional<Eigen::MatrixXd> damping,
                       double damping_factor) {
             TaskGains g;
             g.stiffness = std::move(stiffness);
             if (damping) g.damping = std::move(*damping);
             g.damping_factor = damping_factor;
             return g;
           }),
           py::arg("stiffness"), py::arg("damping") = py::none(), py::arg("damping_factor") = 5.0)
      .def_static("defaults", &TaskGains::defaults, py::arg("dim"),
                  "Footnote 7: K' = 100 E, D' = 5 Lambda.")
      .def_readwrite("stiffness", &TaskGains::stiffness)
      .def_readwrite("damping", &TaskGains::damping)
      .def_readwrite("damping_factor", &TaskGains::damping_factor)
      .def_readwrite("max_feedback_velocity", &TaskGains::max_feedback_velocity,
                     "Bound on |K'_i Pi_i x~_i| in v_r,i (inf: the paper's law).");

  py::class_<StackEntry>(m, "StackEntry", "One level of the stack: a task, its reference, gains.")
      .def(py::init([](std::shared_ptr<Task> task, const py::object& reference,
                       std::optional<TaskGains> gains) {
             if (!task) throw py::value_error("StackEntry: task must be a Task");
             const bool bound = dynamic_cast<const BoundTask*>(task.get()) != nullptr;
             if (reference.is_none() && !bound)
               throw py::value_error("StackEntry: reference must be a Reference");
             if (!reference.is_none() && bound)
               throw py::value_error(
                   "StackEntry: a BoundTask carries its own reference; pass reference=None");
             StackEntry e;
             e.gains = gains ? *gains : TaskGains::defaults(task->dim());
             e.task = std::move(task);
             if (!bound) e.reference = keep_alive_shared<Reference>(reference);
             return e;
           }),
           py::arg("task"), py::arg("reference") = py::none(), py::arg("gains") = py::none(),
           "gains=None: footnote 7's defaults (K' = 100 E, D' = 5 Lambda). A BoundTask takes "
           "no reference (reference=None): it has its own.")
      .def_readonly("task", &StackEntry::task)
      .def_readonly("reference", &StackEntry::reference)
      .def_readwrite("gains", &StackEntry::gains);

  py::enum_<ControlLaw>(m, "ControlLaw")
      .value("Decoupled", ControlLaw::Decoupled, "Law (20): the closed loop decouples the tasks.")
      .value("Feedforward", ControlLaw::Feedforward,
             "Law (22): the coupling Gamma_s fed forward with v_r.");
  py::enum_<StepStatus>(m, "StepStatus")
      .value("ok", StepStatus::ok)
      .value("degraded", StepStatus::degraded)
      .value("singular", StepStatus::singular)
      .value("non_finite_input", StepStatus::non_finite_input)
      .value("non_finite_output", StepStatus::non_finite_output)
      .value("invalid_input", StepStatus::invalid_input);
  m.def("usable", &usable, py::arg("status"), "True for ok and degraded (tau is a command).");

  py::enum_<TorqueLimitMode>(m, "TorqueLimitMode")
      .value("off", TorqueLimitMode::off, "The law's torque as it is (the paper).")
      .value("clip", TorqueLimitMode::clip, "Each joint saturated on its own.")
      .value("scale", TorqueLimitMode::scale,
             "Priority-preserving: the task shares scaled from the top down.");
  py::class_<TorqueLimitReport>(m, "TorqueLimitReport", "What the torque limits did in a step.")
      .def_readonly("exceeded", &TorqueLimitReport::exceeded)
      .def_readonly("excess", &TorqueLimitReport::excess, "max_j (|tau_j| - limit_j), N m.")
      .def_readonly("first_scaled_level", &TorqueLimitReport::first_scaled_level,
                    "0-based; -1: none scaled.")
      .def_readonly("first_scale", &TorqueLimitReport::first_scale)
      .def_readonly("clipped_joints", &TorqueLimitReport::clipped_joints);
  py::enum_<UpdateStatus>(m, "UpdateStatus")
      .value("ok", UpdateStatus::ok)
      .value("invalid_level", UpdateStatus::invalid_level)
      .value("wrong_size", UpdateStatus::wrong_size)
      .value("not_positive_definite", UpdateStatus::not_positive_definite)
      .value("invalid_value", UpdateStatus::invalid_value);

  py::class_<ControllerSettings>(m, "ControllerSettings")
      .def(py::init([](ControlLaw law, double svd_threshold, double singular_tolerance,
                       TorqueLimitMode torque_limit_mode,
                       std::optional<Eigen::VectorXd> torque_limits, double enable_blend_time,
                       double damping, std::vector<double> task_weights, double regularization) {
             ControllerSettings s;
             s.law = law;
             s.svd_threshold = svd_threshold;
             s.singular_tolerance = singular_tolerance;
             s.torque_limit_mode = torque_limit_mode;
             if (torque_limits) s.torque_limits = *torque_limits;
             s.enable_blend_time = enable_blend_time;
             s.damping = damping;
             s.task_weights = std::move(task_weights);
             s.regularization = regularization;
             return s;
           }),
           py::arg("law") = ControlLaw::Decoupled, py::arg("svd_threshold") = 0.05,
           py::arg("singular_tolerance") = 1e-6,
           py::arg("torque_limit_mode") = TorqueLimitMode::off,
           py::arg("torque_limits") = py::none(), py::arg("enable_blend_time") = 0.5,
           py::arg("damping") = 0.05, py::arg("task_weights") = std::vector<double>{},
           py::arg("regularization") = 1e-9,
           "svd_threshold: epsilon of the truncated SVD (footnote 7: 0.05), proposed controller, "
           "and the band below which the damped baselines damp; "
           "singular_tolerance: reciprocal condition number of Jbar, [13] baseline; "
           "torque_limits=None: the model's effort limits; damping: lambda_max of "
           "hierarchical_damped and nullspace_dls; task_weights (empty: 10^-(i-1)) and "
           "regularization: soft_weighted.")
      .def_readwrite("law", &ControllerSettings::law)
      .def_readwrite("svd_threshold", &ControllerSettings::svd_threshold)
      .def_readwrite("singular_tolerance", &ControllerSettings::singular_tolerance)
      .def_readwrite("torque_limit_mode", &ControllerSettings::torque_limit_mode)
      .def_readwrite("torque_limits", &ControllerSettings::torque_limits)
      .def_readwrite("enable_blend_time", &ControllerSettings::enable_blend_time)
      .def_readwrite("damping", &ControllerSettings::damping)
      .def_readwrite("task_weights", &ControllerSettings::task_weights)
      .def_readwrite("regularization", &ControllerSettings::regularization);

  py::class_<ControllerDiagnostics>(m, "ControllerDiagnostics",
                                    "What one step computed (a snapshot: copies).")
      .def_readonly("status", &ControllerDiagnostics::status)
      .def_readonly("x", &ControllerDiagnostics::x)
      .def_readonly("x_desired", &ControllerDiagnostics::x_desired)
      .def_readonly("xd_desired", &ControllerDiagnostics::xd_desired)
      .def_readonly("xdd_desired", &ControllerDiagnostics::xdd_desired)
      .def_readonly("error", &ControllerDiagnostics::error, "x (-) x_d, size m.")
      .def_readonly("v", &ControllerDiagnostics::v, "v = Jbar qdot.")
      .def_readonly("v_r", &ControllerDiagnostics::v_r)
      .def_readonly("s", &ControllerDiagnostics::s, "s = v - v_r.")
      .def_readonly("tau", &ControllerDiagnostics::tau)
      .def_readonly("ranks", &ControllerDiagnostics::ranks, "rank of each Jbar_i.")
      .def_readonly("smallest_retained", &ControllerDiagnostics::smallest_retained)
      .def_readonly("largest_discarded", &ControllerDiagnostics::largest_discarded)
      .def_readonly("total_rank", &ControllerDiagnostics::total_rank)
      .def_readonly("bound_switches", &ControllerDiagnostics::bound_switches,
                    "Bound rows switched on or off in this step.")
      .def_readonly("free_motion_evaluated", &ControllerDiagnostics::free_motion_evaluated,
                    "The stack was also evaluated without its bound rows.")
      .def_readonly("tau_unlimited", &ControllerDiagnostics::tau_unlimited,
                    "tau of the law before the torque limits.")
      .def_readonly("torque_limit", &ControllerDiagnostics::torque_limit);

  py::class_<StackDecomposition>(m, "StackDecomposition",
                                 "Jbar (m x n), Jbar^+ (n x m), Pi = Jbar Jbar^+ (m x m) and their "
                                 "derivatives at the last compute (views).")
      .def_readonly("jbar", &StackDecomposition::jbar)
      .def_readonly("jbar_pinv", &StackDecomposition::jbar_pinv)
      .def_readonly("jbar_pinv_dot", &StackDecomposition::jbar_pinv_dot)
      .def_readonly("Pi", &StackDecomposition::Pi)
      .def_readonly("Pi_dot", &StackDecomposition::Pi_dot)
      .def_readonly("ranks", &StackDecomposition::ranks)
      .def_readonly("smallest_retained", &StackDecomposition::smallest_retained)
      .def_readonly("largest_discarded", &StackDecomposition::largest_discarded)
      .def_readonly("total_rank", &StackDecomposition::total_rank);

  py::class_<TaskSpaceDecomposition>(m, "TaskSpaceDecomposition")
      .def(
          "compute",
          [](TaskSpaceDecomposition& d, const Eigen::Ref<const Eigen::MatrixXd>& M,
             const Eigen::Ref<const Eigen::MatrixXd>& Mdot,
             const Eigen::Ref<const Eigen::MatrixXd>& J,
             const Eigen::Ref<const Eigen::MatrixXd>& Jdot) {
            const long n = d.dof(), mm = d.layout().total;
            if (M.rows() != n || M.cols() != n || Mdot.rows() != n || Mdot.cols() != n)
              throw py::value_error("M and Mdot must be " + std::to_string(n) + "x" +
                                    std::to_string(n));
            if (J.rows() != mm || J.cols() != n || Jdot.rows() != mm || Jdot.cols() != n)
              throw py::value_error("J and Jdot must be " + std::to_string(mm) + "x" +
                                    std::to_string(n));
            return d.compute(M, Mdot, J, Jdot);
          },
          py::arg("M"), py::arg("Mdot"), py::arg("J"), py::arg("Jdot"),
          "Decomposes the stack at one instant; False if it cannot (M not positive definite, "
          "or the [13] baseline at a singularity).")
      .def_property_readonly("result", &TaskSpaceDecomposition::result,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("dims",
                             [](const TaskSpaceDecomposition& d) { return d.layout().dims; })
      .def_property_readonly("dof", &TaskSpaceDecomposition::dof);

  py::class_<Hierarchy, TaskSpaceDecomposition> hierarchy(
      m, "Hierarchy",
      "The truncated dynamically consistent hierarchy (5), (6) with the weighted Moore-Penrose "
      "inverse (2): Jbar_i = J_i P_{i-1}, P_i = P_{i-1}(E - Jbar_i^+ Jbar_i), truncated at "
      "epsilon.");
  py::enum_<Hierarchy::Kernel>(hierarchy, "Kernel")
      .value("automatic", Hierarchy::Kernel::automatic)
      .value("dynamic", Hierarchy::Kernel::dynamic);
  hierarchy
      .def(py::init([](int dof, std::vector<int> dims, double threshold, Hierarchy::Kernel kernel) {
             return std::make_unique<Hierarchy>(dof, StackLayout(std::move(dims)), threshold,
                                                kernel);
           }),
           py::arg("dof"), py::arg("dims"), py::arg("threshold") = 0.05,
           py::arg("kernel") = Hierarchy::Kernel::automatic)
      .def_property_readonly("threshold", &Hierarchy::threshold)
      .def("projector", &Hierarchy::projector, py::arg("i"), "P_i (i = 0 ... r), n x n.")
      .def("projector_dot", &Hierarchy::projector_dot, py::arg("i"))
      .def(
          "jbar_dot",
          [](const Hierarchy& h) {
            Eigen::MatrixXd out(h.layout().total, h.dof());
            h.jbar_dot(out);
            return out;
          },
          "d(Jbar)/dt, m x n.")
      .def_property_readonly("decomposed_tasks", &Hierarchy::decomposed_tasks)
      .def_property_readonly("compiled_dof", &Hierarchy::compiled_dof);

  py::class_<InverseExtendedJacobian, TaskSpaceDecomposition>(
      m, "InverseExtendedJacobian",
      "The decomposition of [13]: the extended Jacobian Jbar (m = n) inverted.")
      .def(py::init([](int dof, std::vector<int> dims, double tolerance) {
             return std::make_unique<InverseExtendedJacobian>(dof, StackLayout(std::move(dims)),
                                                              tolerance);
           }),
           py::arg("dof"), py::arg("dims"), py::arg("singular_tolerance") = 1e-6);

  py::class_<HierarchyAnalysis>(m, "HierarchyAnalysis",
                                "The hierarchy's quantities at one state, per task i.")
      .def_readonly("jbar", &HierarchyAnalysis::jbar, "Jbar_i (m_i x n), truncated (Pi_i Jbar_i).")
      .def_readonly("jbar_pinv", &HierarchyAnalysis::jbar_pinv, "Jbar_i^+ (n x m_i).")
      .def_readonly("jbar_dot", &HierarchyAnalysis::jbar_dot)
      .def_readonly("jbar_pinv_dot", &HierarchyAnalysis::jbar_pinv_dot)
      .def_readonly("projectors", &HierarchyAnalysis::projectors, "P_0 = E, P_1, ..., P_r (n x n).")
      .def_readonly("Lambda", &HierarchyAnalysis::Lambda,
                    "Lambda_i = Jbar_i^+T M Jbar_i^+ (m_i x m_i), the blocks of (16).")
      .def_readonly("Pi", &HierarchyAnalysis::Pi, "Pi = Jbar Jbar^+ (m x m, block-diagonal).")
      .def_readonly("Pi_dot", &HierarchyAnalysis::Pi_dot)
      .def_readonly("ranks", &HierarchyAnalysis::ranks)
      .def_readonly("smallest_retained", &HierarchyAnalysis::smallest_retained)
      .def_readonly("largest_discarded", &HierarchyAnalysis::largest_discarded)
      .def_readonly("total_rank", &HierarchyAnalysis::total_rank);
  m.def("analyze_hierarchy", &analyze_hierarchy, py::arg("model"), py::arg("tasks"), py::arg("q"),
        py::arg("qd"), py::arg("svd_threshold") = 0.05, py::arg("t") = 0.0,
        "Updates the model and the tasks at (q, qd, t) and returns the truncated hierarchy's "
        "Jbar_i, Jbar_i^+, P_i, Pi and Lambda_i (eqs. 2, 5, 6, 16).");

  py::class_<TrackingController>(
      m, "TrackingController",
      "The control law (20) or (22) on a task stack; one step() per sampling period. The "
      "model, tasks and references are shared and updated in place by each step.")
      .def(
          "step",
          [](TrackingController& c, double t, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) {
            check_state(c, q, qd);
            Eigen::VectorXd tau = Eigen::VectorXd::Zero(c.model().dof());
            const StepStatus status = c.step(t, q, qd, tau);
            return py::make_tuple(std::move(tau), status);
          },
          py::arg("t"), py::arg("q"), py::arg("qd"),
          "One step at time t (s) and state (q, qd): returns (tau, status), tau a new array "
          "(on a status that is not usable(), the last usable command).")
      .def(
          "step_into",
          [](TrackingController& c, double t, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd, Eigen::Ref<Eigen::VectorXd> tau) {
            check_state(c, q, qd);
            require_size("tau", tau.size(), c.model().dof());
            return c.step(t, q, qd, tau);
          },
          py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("tau").noconvert(),
          "As step(), writing tau into the caller's array (float64, contiguous, writable, size "
          "n; anything else raises TypeError): no allocation for tau.")
      .def_property_readonly("name", &TrackingController::name)
      .def_property_readonly("law", &TrackingController::law)
      .def_property_readonly("law_name", &TrackingController::law_name,
                             "The running law: 'decoupled', 'feedforward' or a baseline's.")
      .def_property_readonly("model", &TrackingController::model,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("stack", &TrackingController::stack)
      .def_property_readonly("dims", [](const TrackingController& c) { return c.layout().dims; })
      .def_property_readonly("decomposition", &TrackingController::decomposition,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("diagnostics", &TrackingController::diagnostics,
                             py::return_value_policy::copy, "The last step's quantities (a copy).")
      .def_property_readonly("warnings", &TrackingController::warnings)
      .def("set_gains", &TrackingController::set_gains, py::arg("level"), py::arg("gains"),
           "New gains of a stack level from the next step, checked as at construction.")
      .def("set_enabled", &TrackingController::set_enabled, py::arg("level"), py::arg("enabled"),
           "Switch a level off (J_i = 0) or on (its reference blends in from the current value).")
      .def("enabled", &TrackingController::enabled, py::arg("level"))
      .def("set_reference", &TrackingController::set_reference, py::arg("level"),
           py::arg("reference"),
           "A new reference for a level from the next step (no blend); not a bound task's.")
      .def_property_readonly(
          "torque_limits", [](const TrackingController& c) { return c.torque_limiter().limits(); },
          "tau_max per joint.")
      .def_property_readonly("torque_limit_mode",
                             [](const TrackingController& c) { return c.torque_limiter().mode(); });

  m.def("make_hierarchical_tracker", &make_hierarchical_tracker, py::arg("model"), py::arg("stack"),
        py::arg("settings") = ControllerSettings{},
        "The proposed controller: the truncated hierarchy with threshold settings.svd_threshold "
        "and law (20) or (22).");
  m.def("make_inverse_tracker", &make_inverse_tracker, py::arg("model"), py::arg("stack"),
        py::arg("settings") = ControllerSettings{},
        "The baseline of [13] (m = n): the extended Jacobian inverted.");
  m.def("make_controller",
        py::overload_cast<const std::string&, std::shared_ptr<RobotModel>, std::vector<StackEntry>,
                          const ControllerSettings&>(&make_controller),
        py::arg("name"), py::arg("model"), py::arg("stack"),
        py::arg("settings") = ControllerSettings{},
        "One of controller_kinds(): 'hierarchical', 'dietrich_ott', 'hierarchical_damped', "
        "'nullspace_dls', 'soft_weighted'.");
  m.def("controller_kinds", &controller_kinds, "The names make_controller() takes.");
}

}  // namespace hitrack::python
