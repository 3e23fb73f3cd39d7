// References x_d(t), xdot_d(t), xddot_d(t) (Section III-B), and the Python
// subclass hook (not real-time: each evaluation calls the interpreter).
#include <limits>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hitrack/reference/frame_trajectory.hpp"
#include "hitrack/reference/hermite_joint_trajectory.hpp"
#include "hitrack/reference/ik_joint_trajectory.hpp"
#include "hitrack/reference/mapped_joint_trajectory.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/reference/waypoint_trajectory.hpp"

namespace hitrack::python {

namespace {

// A Reference whose evaluate() is a Python method `evaluate(self, t)`
// returning (x, xd, xdd). Called from the controller's step, possibly with the
// GIL released (simulate, Scenario.run), so it takes the GIL itself.
class PyReference : public Reference {
 public:
  explicit PyReference(int dim) : Reference(dim) {}

  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override {
    py::gil_scoped_acquire gil;
    py::function method = py::get_override(static_cast<const Reference*>(this), "evaluate");
    if (!method)
      throw py::type_error("a Python subclass of hitrack.Reference must define evaluate(self, t)");
    const py::object result = method(t);
    const auto values =
        result.cast<std::tuple<Eigen::VectorXd, Eigen::VectorXd, Eigen::VectorXd>>();
    const char* names[3] = {"x_d", "xdot_d", "xddot_d"};
    const Eigen::VectorXd* parts[3] = {&std::get<0>(values), &std::get<1>(values),
                                       &std::get<2>(values)};
    for (int k = 0; k < 3; ++k)
      if (parts[k]->size() != dim())
        throw py::value_error(std::string("Reference.evaluate returned ") + names[k] + " of size " +
                              std::to_string(parts[k]->size()) + ", expected " +
                              std::to_string(dim()));
    x = *parts[0];
    xd = *parts[1];
    xdd = *parts[2];
  }
};

// (x_d, xdot_d, xddot_d) at t for any reference, as new arrays.
py::tuple evaluate_reference(Reference& reference, double t) {
  Eigen::VectorXd x(reference.dim()), xd(reference.dim()), xdd(reference.dim());
  reference.evaluate(t, x, xd, xdd);
  return py::make_tuple(x, xd, xdd);
}

}  // namespace

void bind_references(py::module_& m) {
  py::class_<Reference, PyReference, std::shared_ptr<Reference>>(
      m, "Reference",
      "A desired trajectory x_d(t) with its first and second derivatives (Section III-B).\n\n"
      "Subclass it in Python for research (not real-time: the controller calls the "
      "interpreter at every step):\n\n"
      "    class Sine(hitrack.Reference):\n"
      "        def __init__(self):\n"
      "            super().__init__(1)\n"
      "        def evaluate(self, t):\n"
      "            return np.array([np.sin(t)]), np.array([np.cos(t)]), np.array([-np.sin(t)])\n\n"
      "A controller keeps the Python object alive as long as it uses it.")
      .def(py::init_alias<int>(), py::arg("dim"))
      .def_property_readonly("dim", &Reference::dim)
      .def("evaluate", &evaluate_reference, py::arg("t"),
           "(x_d, xdot_d, xddot_d) at time t (s), each of size dim.");

  py::class_<ConstantReference, Reference, std::shared_ptr<ConstantReference>>(
      m, "ConstantReference", "x_d = constant, xdot_d = xddot_d = 0.")
      .def(py::init<Eigen::VectorXd>(), py::arg("value"));

  py::class_<WaypointTrajectory, Reference, std::shared_ptr<WaypointTrajectory>>(
      m, "WaypointTrajectory",
      "Quintic segments through waypoints at rest (zero velocity and acceleration at each); "
      "holds the first waypoint before and the last after.")
      .def(py::init<std::vector<double>, std::vector<Eigen::VectorXd>>(), py::arg("times"),
           py::arg("waypoints"))
      .def_property_readonly("times", &WaypointTrajectory::times)
      .def_property_readonly("waypoints", &WaypointTrajectory::waypoints);

  py::class_<HermiteJointTrajectory, Reference, std::shared_ptr<HermiteJointTrajectory>>(
      m, "HermiteJointTrajectory",
      "Quintic Hermite interpolation of sampled positions, velocities and accelerations.")
      .def(py::init<std::vector<double>, std::vector<Eigen::VectorXd>, std::vector<Eigen::VectorXd>,
                    std::vector<Eigen::VectorXd>>(),
           py::arg("times"), py::arg("positions"), py::arg("velocities"), py::arg("accelerations"))
      .def_property_readonly("times", &HermiteJointTrajectory::times)
      .def_property_readonly("positions", &HermiteJointTrajectory::positions)
      .def_property_readonly("start_time", &HermiteJointTrajectory::start_time)
      .def_property_readonly("end_time", &HermiteJointTrajectory::end_time);

  py::class_<MappedJointTrajectory, std::shared_ptr<MappedJointTrajectory>>(
      m, "MappedJointTrajectory",
      "q_d(t) with a kinematics-only copy of the model, evaluated once per t for every "
      "TaskMappedReference that shares it (compatible references, footnote 3).")
      .def(py::init([](const RobotModel& model, const py::object& joint_reference) {
             return std::make_shared<MappedJointTrajectory>(
                 model, keep_alive_shared<Reference>(joint_reference));
           }),
           py::arg("model"), py::arg("joint_reference"))
      .def_property_readonly("dof", &MappedJointTrajectory::dof)
      .def_property_readonly("joint_reference", &MappedJointTrajectory::joint_reference);

  py::class_<TaskMappedReference, Reference, std::shared_ptr<TaskMappedReference>>(
      m, "TaskMappedReference",
      "x_d = f(q_d(t)) through a task's own map, with xdot_d = J qdot_d and "
      "xddot_d = J qddot_d + Jdot qdot_d: references of several tasks mapped from one q_d are "
      "compatible (Section III-B, footnote 3). The task is copied.")
      .def(py::init(
               [](const RobotModel& model, const Task& task, const py::object& joint_reference) {
                 return std::make_shared<TaskMappedReference>(
                     model, task, keep_alive_shared<Reference>(joint_reference));
               }),
           py::arg("model"), py::arg("task"), py::arg("joint_reference"))
      .def(py::init<std::shared_ptr<MappedJointTrajectory>, const RobotModel&, const Task&>(),
           py::arg("joint_trajectory"), py::arg("model"), py::arg("task"),
           "Sharing one evaluation of q_d with the other references made from joint_trajectory.");

  // ---------------------------------------------------------------- frame paths and IK
  py::class_<AxisRotation>(m, "AxisRotation",
                           "A rotation by `angle` (rad) about a world `axis`, smoothly from "
                           "`start` to `end` (s).")
      .def(py::init([](const Eigen::Vector3d& axis, double angle, double start, double end) {
             return AxisRotation{axis, angle, start, end};
           }),
           py::arg("axis"), py::arg("angle"), py::arg("start"), py::arg("end"))
      .def_readwrite("axis", &AxisRotation::axis)
      .def_readwrite("angle", &AxisRotation::angle)
      .def_readwrite("start", &AxisRotation::start)
      .def_readwrite("end", &AxisRotation::end);
  py::class_<CirclePath>(m, "CirclePath",
                         "A horizontal circle: centre (x, y, height), radius (m), the angle "
                         "theta held until `start`, then angular_speed reached after a smooth "
                         "`ramp` (s).")
      .def(py::init([](const Eigen::Vector3d& centre, double radius, double start_angle,
                       double start, double angular_speed, double ramp) {
             return CirclePath{centre, radius, start_angle, start, angular_speed, ramp};
           }),
           py::arg("centre"), py::arg("radius"), py::arg("start_angle") = 0.0,
           py::arg("start") = 0.0, py::arg("angular_speed") = 0.0, py::arg("ramp") = 0.0)
      .def_readwrite("centre", &CirclePath::centre)
      .def_readwrite("radius", &CirclePath::radius)
      .def_readwrite("start_angle", &CirclePath::start_angle)
      .def_readwrite("start", &CirclePath::start)
      .def_readwrite("angular_speed", &CirclePath::angular_speed)
      .def_readwrite("ramp", &CirclePath::ramp);
  py::class_<FrameSample>(m, "FrameSample", "A frame path's pose, velocity and acceleration at t.")
      .def_readonly("rotation", &FrameSample::rotation)
      .def_readonly("angular_velocity", &FrameSample::angular_velocity)
      .def_readonly("angular_acceleration", &FrameSample::angular_acceleration)
      .def_readonly("position", &FrameSample::position)
      .def_readonly("velocity", &FrameSample::velocity)
      .def_readonly("acceleration", &FrameSample::acceleration);
  py::class_<FrameTrajectory, std::shared_ptr<FrameTrajectory>>(
      m, "FrameTrajectory",
      "A frame path: orientation from start_rotation through axis rotations, position fixed or "
      "on a circle.")
      .def(py::init<const Eigen::Matrix3d&, std::vector<AxisRotation>, const Eigen::Vector3d&>(),
           py::arg("start_rotation"), py::arg("rotations"), py::arg("position"))
      .def(py::init<const Eigen::Matrix3d&, std::vector<AxisRotation>, const CirclePath&>(),
           py::arg("start_rotation"), py::arg("rotations"), py::arg("circle"))
      .def(
          "evaluate",
          [](const FrameTrajectory& path, double t) {
            FrameSample s;
            path.evaluate(t, s);
            return s;
          },
          py::arg("t"))
      .def_property_readonly("on_circle", &FrameTrajectory::on_circle);

  py::class_<IkTrajectorySettings>(m, "IkTrajectorySettings",
                                   "Settings of the hierarchical inverse kinematics that turns a "
                                   "frame path into q_d(t).")
      .def(py::init<>())
      .def_readwrite("start_time", &IkTrajectorySettings::start_time)
      .def_readwrite("duration", &IkTrajectorySettings::duration)
      .def_readwrite("dt", &IkTrajectorySettings::dt)
      .def_readwrite("sample_interval", &IkTrajectorySettings::sample_interval)
      .def_readwrite("gain", &IkTrajectorySettings::gain)
      .def_readwrite("posture_gain", &IkTrajectorySettings::posture_gain)
      .def_readwrite("svd_threshold", &IkTrajectorySettings::svd_threshold)
      .def_readwrite("inertia_weighted", &IkTrajectorySettings::inertia_weighted)
      .def_readwrite("static_iterations", &IkTrajectorySettings::static_iterations);
  py::class_<IkTrajectoryResult>(m, "IkTrajectoryResult")
      .def_readonly("trajectory", &IkTrajectoryResult::trajectory)
      .def_readonly("max_position_error", &IkTrajectoryResult::max_position_error)
      .def_readonly("max_orientation_error", &IkTrajectoryResult::max_orientation_error)
      .def_readonly("initial_position_error", &IkTrajectoryResult::initial_position_error)
      .def_readonly("initial_orientation_error", &IkTrajectoryResult::initial_orientation_error)
      .def_readonly("min_joint_limit_margin", &IkTrajectoryResult::min_joint_limit_margin);
  m.def("generate_ik_trajectory", &generate_ik_trajectory, py::arg("model"), py::arg("frame"),
        py::arg("path"), py::arg("seed"), py::arg("posture"), py::arg("settings"),
        "q_d(t) following a frame path by hierarchical inverse kinematics (pose first, then the "
        "posture), sampled and interpolated (HermiteJointTrajectory).");
}

}  // namespace hitrack::python
