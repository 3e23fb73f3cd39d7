// Robot models: the dynamics (3) M q̈ + C q̇ + g = τ and frame kinematics.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/model/payload.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/model/robot_model.hpp"

namespace hitrack::python {

namespace {

Eigen::Isometry3d isometry_from_matrix(const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if (!T.allFinite() || (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12 ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      R.determinant() < 0)
    throw py::value_error("expected a 4x4 homogeneous transform with a rotation block");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = R;
  pose.translation() = T.topRightCorner<3, 1>();
  return pose;
}

void update_checked(RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd, bool kinematics_only) {
  require_size("q", q.size(), model.dof());
  require_size("qd", qd.size(), model.dof());
  if (kinematics_only)
    model.update_kinematics(q, qd);
  else
    model.update(q, qd);
}

// The two URDF backends have the same constructors and chain accessors.
template <class Model>
void bind_urdf_model(py::module_& m, const char* name, const char* backend) {
  const std::string doc = std::string("A serial chain base -> tip read from a URDF file, ") +
                          backend + " (gravity in the base frame, m/s^2).";
  py::class_<Model, RobotModel, std::shared_ptr<Model>>(m, name, doc.c_str())
      .def(py::init<const std::string&, const std::string&, const std::string&,
                    const Eigen::Vector3d&>(),
           py::arg("urdf_path"), py::arg("base"), py::arg("tip"),
           py::arg("gravity") = Eigen::Vector3d(0, 0, -9.81))
      .def_static(
          "from_string",
          [](const std::string& xml, const std::string& base, const std::string& tip,
             const Eigen::Vector3d& gravity, const std::string& source) {
            // through clone(): the backends have no public copy or move constructor
            return std::shared_ptr<RobotModel>(
                Model::from_string(xml, base, tip, gravity, source).clone());
          },
          py::arg("urdf_xml"), py::arg("base"), py::arg("tip"),
          py::arg("gravity") = Eigen::Vector3d(0, 0, -9.81),
          py::arg("source_name") = "<urdf string>")
      .def_property_readonly("base_link", &Model::base_link)
      .def_property_readonly("tip_link", &Model::tip_link)
      .def_property_readonly("chain_links", &Model::chain_links);
}

}  // namespace

void bind_models(py::module_& m) {
  py::class_<FrameKinematics>(m, "FrameKinematics",
                              "Kinematics of one frame at the model's last (q, qd), world "
                              "coordinates (views into the model's buffers).")
      .def_property_readonly(
          "pose", [](const FrameKinematics& f) -> Eigen::Matrix4d { return f.pose.matrix(); },
          "world <- frame, a 4x4 homogeneous transform (a copy).")
      .def_property_readonly(
          "position",
          [](const FrameKinematics& f) -> Eigen::Vector3d { return f.pose.translation(); })
      .def_property_readonly(
          "rotation", [](const FrameKinematics& f) -> Eigen::Matrix3d { return f.pose.linear(); })
      .def_readonly("jacobian", &FrameKinematics::jacobian,
                    "6 x n: rows 0-2 linear velocity of the origin, rows 3-5 angular velocity.")
      .def_readonly("jacobian_dot", &FrameKinematics::jacobian_dot,
                    "6 x n: the time derivative of the Jacobian along the current motion.");

  py::class_<Payload>(m, "Payload",
                      "Mass (kg), centre of mass (m) and inertia about it (kg m^2), "
                      "in the frame it is attached to.")
      .def(py::init([](double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia) {
             Payload p;
             p.mass = mass;
             p.com = com;
             p.inertia_com = inertia;
             return p;
           }),
           py::arg("mass") = 0.0, py::arg("com") = Eigen::Vector3d::Zero(),
           py::arg("inertia_com") = Eigen::Matrix3d::Zero())
      .def_readwrite("mass", &Payload::mass)
      .def_readwrite("com", &Payload::com)
      .def_readwrite("inertia_com", &Payload::inertia_com);
  py::enum_<PayloadStatus>(m, "PayloadStatus")
      .value("ok", PayloadStatus::ok)
      .value("unsupported", PayloadStatus::unsupported)
      .value("unknown_frame", PayloadStatus::unknown_frame)
      .value("frame_not_on_moving_body", PayloadStatus::frame_not_on_moving_body)
      .value("invalid_mass", PayloadStatus::invalid_mass)
      .value("invalid_com", PayloadStatus::invalid_com)
      .value("invalid_inertia", PayloadStatus::invalid_inertia);

  py::class_<RobotModel, std::shared_ptr<RobotModel>>(
      m, "RobotModel",
      "The dynamics (3) M(q) q'' + C(q, q') q' + g(q) = tau (with Mdot = C + C^T) and the "
      "kinematics of frames on the links. Call update(q, qd) before reading M, C, g or frames; "
      "the arrays returned are read-only views, overwritten by the next update.")
      .def("set_payload", &RobotModel::set_payload, py::arg("frame_index"), py::arg("payload"),
           "A payload rigidly on this frame from the next update (replaces an earlier one); "
           "returns a PayloadStatus.")
      .def("clear_payload", &RobotModel::clear_payload)
      .def_property_readonly("payload", &RobotModel::payload)
      .def_property_readonly("payload_frame", &RobotModel::payload_frame, "-1: none.")
      .def_property_readonly("supports_payload", &RobotModel::supports_payload)
      .def_property_readonly("dof", &RobotModel::dof, "Number of joints n.")
      .def_property_readonly("backend", &RobotModel::backend, "'planar', 'native' or 'kdl'.")
      .def(
          "clone", [](const RobotModel& r) { return std::shared_ptr<RobotModel>(r.clone()); },
          "Deep copy with its own workspace.")
      .def_property_readonly("joint_names", &RobotModel::joint_names)
      .def_property_readonly("position_lower", &RobotModel::position_lower,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("position_upper", &RobotModel::position_upper,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("effort_limit", &RobotModel::effort_limit,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("frame_count", &RobotModel::frame_count)
      .def_property_readonly("frame_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> names;
                               for (int i = 0; i < r.frame_count(); ++i)
                                 names.push_back(r.frame_name(i));
                               return names;
                             })
      .def("frame_name", &RobotModel::frame_name, py::arg("index"))
      .def("find_frame", &RobotModel::find_frame, py::arg("name"),
           "Index of a frame; ValueError naming the known frames if there is none.")
      .def("has_frame", &RobotModel::has_frame, py::arg("name"))
      .def(
          "add_frame",
          [](RobotModel& r, const std::string& name, const std::string& parent,
             const Eigen::Matrix4d& offset) {
            return r.add_frame(name, parent, isometry_from_matrix(offset));
          },
          py::arg("name"), py::arg("parent"), py::arg("offset") = Eigen::Matrix4d::Identity(),
          "Adds a frame rigidly attached to `parent` (offset: parent <- new, 4x4); returns its "
          "index.")
      .def("request_frame", &RobotModel::request_frame, py::arg("index"),
           "Asks update() to compute this frame.")
      .def("frame_requested", &RobotModel::frame_requested, py::arg("index"))
      .def(
          "update",
          [](RobotModel& r, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) { update_checked(r, q, qd, false); },
          py::arg("q"), py::arg("qd"),
          "Evaluates M, C, g and every requested frame at (q, qd) (size n each).")
      .def(
          "update_kinematics",
          [](RobotModel& r, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd) { update_checked(r, q, qd, true); },
          py::arg("q"), py::arg("qd"),
          "Evaluates the requested frames only (M, C, g are then stale).")
      .def_property_readonly("inertia", &RobotModel::inertia,
                             py::return_value_policy::reference_internal, "M(q), n x n.")
      .def_property_readonly("coriolis", &RobotModel::coriolis,
                             py::return_value_policy::reference_internal,
                             "C(q, qd), n x n, with Mdot = C + C^T.")
      .def_property_readonly("gravity", &RobotModel::gravity,
                             py::return_value_policy::reference_internal, "g(q), size n.")
      .def(
          "frame",
          [](const RobotModel& r, int index) -> const FrameKinematics& {
            if (index < 0 || index >= r.frame_count())
              throw py::index_error("frame index " + std::to_string(index) + " outside 0 ... " +
                                    std::to_string(r.frame_count() - 1));
            if (!r.frame_requested(index))
              throw py::value_error("frame '" + r.frame_name(index) +
                                    "' is not requested: call request_frame() before update()");
            return r.frame(index);
          },
          py::arg("index"), py::return_value_policy::reference_internal,
          "A requested frame's kinematics after update().")
      .def_property_readonly("q", &RobotModel::q, py::return_value_policy::reference_internal)
      .def_property_readonly("qd", &RobotModel::qd, py::return_value_policy::reference_internal);

  py::class_<PlanarLink>(m, "PlanarLink", "One link of a planar arm (SI units).")
      .def(py::init([](double length, double mass, double com_x, double com_y, double inertia_zz) {
             return PlanarLink{length, mass, com_x, com_y, inertia_zz};
           }),
           py::arg("length") = 0.5, py::arg("mass") = 1.0, py::arg("com_x") = 0.25,
           py::arg("com_y") = 0.0, py::arg("inertia_zz") = 0.02,
           "length (m), mass (kg), centre of mass along/across the link (m), inertia about "
           "the centre of mass (kg m^2).")
      .def_readwrite("length", &PlanarLink::length)
      .def_readwrite("mass", &PlanarLink::mass)
      .def_readwrite("com_x", &PlanarLink::com_x)
      .def_readwrite("com_y", &PlanarLink::com_y)
      .def_readwrite("inertia_zz", &PlanarLink::inertia_zz);

  py::class_<PlanarArm, RobotModel, std::shared_ptr<PlanarArm>>(
      m, "PlanarArm",
      "A planar serial arm of revolute joints in closed form (the robot of Fig. 4); frames "
      "'link1' ... 'linkN' and 'ee' at the tip.")
      .def(py::init([](std::vector<PlanarLink> links, double gravity) {
             PlanarArmParameters p;
             p.links = std::move(links);
             p.gravity = gravity;
             return std::make_shared<PlanarArm>(std::move(p));
           }),
           py::arg("links"), py::arg("gravity") = 0.0,
           "gravity: acceleration along -y of the plane (m/s^2; 0 for a horizontal arm).")
      .def_property_readonly("links", [](const PlanarArm& a) { return a.parameters().links; });

  bind_urdf_model<NativeModel>(m, "NativeModel", "the native spatial-algebra backend");
  bind_urdf_model<KdlModel>(m, "KdlModel", "the Orocos KDL backend (the reference)");
}

}  // namespace hitrack::python
