#pragma once
// What the URDF backends (KdlModel, NativeModel) share: reading and parsing a
// URDF with urdfdom (its messages kept for the exception instead of printed),
// pose conversion, names for messages, and the lumping of link inertias into
// one rigid body with the checks every <inertial> must pass. Setup code only.

#include <string>
#include <vector>

#include <urdf_model/model.h>
#include <urdf_world/types.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hitrack::urdf_support {

/// The contents of a URDF file; throws std::runtime_error naming the file.
std::string read_urdf_file(const std::string& path);

/// Parses URDF text; throws std::invalid_argument "<source>: not a valid URDF
/// ...: <what urdfdom reported>".
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source);

Eigen::Isometry3d to_isometry(const urdf::Pose& pose);

/// "revolute", "continuous", "prismatic", "floating", "planar", "fixed".
const char* joint_type_name(int type);

/// Names joined by `separator`, at most `max_names` of them (then "... (k more)").
std::string join_names(const std::vector<std::string>& names, const std::string& separator = ", ",
                       std::size_t max_names = 40);

/// The unit axis of a moving joint; throws std::invalid_argument for a zero or
/// non-finite axis, naming `source` and the joint.
Eigen::Vector3d joint_axis(const urdf::Joint& joint, const std::string& source);

/// Position limits (±inf for continuous joints or none given) and the effort
/// limit (+inf if none or not positive) of a moving joint; throws for lower > upper.
struct JointLimits {
  double lower, upper, effort;
};
JointLimits joint_limits(const urdf::Joint& joint, const std::string& source);

/// Mass, first moment and rotational inertia about the origin of a body frame;
/// the links lumped into one body (fixed joints) add up here.
struct LinkInertiaSum {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();  // mass · centre of mass
  Eigen::Matrix3d about_origin = Eigen::Matrix3d::Zero();  // about the body frame origin

  /// Adds a link's <inertial> (URDF: inertia about the centre of mass, in the
  /// axes of <inertial><origin>), the link frame given by `body_from_link`.
  /// Throws std::invalid_argument for a non-finite or negative mass or an
  /// inertia that is not positive semi-definite, naming `source` and `link`.
  void add(const urdf::Inertial& inertial, const Eigen::Isometry3d& body_from_link,
           const std::string& source, const std::string& link);
  Eigen::Vector3d com() const;
  /// Rotational inertia about the centre of mass, body axes.
  Eigen::Matrix3d inertia_com() const;
};

}  // namespace hitrack::urdf_support
