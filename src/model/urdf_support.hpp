#pragma once
// What the URDF backends (KdlModel, NativeModel) share: parsing a URDF with
// urdfdom (its messages kept for the exception instead of printed), pose
// conversion, the lumping of link inertias into one rigid body with the checks
// every <inertial> must pass, and the extraction of the serial chain from base
// to tip with every check and message. Setup code only.

#include <string>
#include <vector>

#include <urdf_model/model.h>
#include <urdf_world/types.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hitrack::urdf_support {

/// Parses URDF text; throws std::invalid_argument "<source>: not a valid URDF
/// ...: <what urdfdom reported>".
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source);

Eigen::Isometry3d to_isometry(const urdf::Pose& pose);

/// "revolute", "continuous", "prismatic", "floating", "planar", "fixed".
const char* joint_type_name(int type);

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

/// One link of the chain from base to tip and the joint that moves it.
struct ChainLink {
  std::string name;
  std::string joint;    // the joint from the previous chain link (empty for the base)
  bool moving = false;  // revolute, continuous or prismatic; otherwise fixed
  bool prismatic = false;
  /// previous chain link ← this link at q = 0: the joint's <origin>.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // moving joints: unit, this link's frame
  JointLimits limits{0, 0, 0};                      // moving joints
  /// The moving body the link belongs to (the last moving joint before it, −1:
  /// fixed to the base) and body frame ← link frame.
  int body = -1;
  Eigen::Isometry3d body_from_link = Eigen::Isometry3d::Identity();
  /// Its own <inertial> and those of the links fixed to it off the chain, in the
  /// link's frame.
  LinkInertiaSum inertia;
};

/// A link off the chain, fixed (directly or through other fixed links) to a
/// chain link.
struct FixedLink {
  std::string name, parent;  // parent: the chain link
  Eigen::Isometry3d offset;  // parent ← link
};

/// The serial chain a backend models: the links from base to tip, the joints
/// that move them, the fixed links hanging off it, and the rigid bodies the
/// moving joints move (each joint's child link with the links fixed to it,
/// their inertias lumped).
struct SerialChain {
  std::string source, base, tip;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  std::vector<ChainLink> links;        // base first
  std::vector<FixedLink> fixed_links;  // in the order the tree lists them
  std::vector<int> moving;             // n: the index in `links` of each joint's child
  std::vector<LinkInertiaSum> bodies;  // n: lumped inertia, body (= child link) frame
  std::vector<std::string> link_names() const;
  std::vector<std::string> joint_names() const;  // n
};

/// Reads the chain from `base` to `tip` of the URDF text `xml`. Throws
/// std::invalid_argument, the message starting with `source`, for non-finite
/// gravity, text that is no URDF, unknown or equal base and tip, a tip not below
/// the base, a moving joint off the chain (a tree, or a moving base), mimic,
/// floating or planar joints, bad axes, limits or inertias, a moving body
/// without mass, and a chain without a moving joint.
SerialChain extract_serial_chain(const std::string& xml, const std::string& source,
                                 const std::string& base, const std::string& tip,
                                 const Eigen::Vector3d& gravity);

}  // namespace hitrack::urdf_support
