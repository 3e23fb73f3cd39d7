#include "urdf_support.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>

namespace hitrack::urdf_support {

namespace {
// Collects what urdfdom reports through console_bridge while it parses.
class CollectingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};
}  // namespace

std::string read_urdf_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw std::runtime_error(path + ": cannot open the URDF file (" +
                             (err ? std::strerror(err) : "unknown error") + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source) {
  // console_bridge's handler is process-global: parse one model at a time
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CollectingOutputHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.messages.push_back(e.what());
    model.reset();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model)
    throw std::invalid_argument(
        source + ": not a valid URDF (malformed XML or a missing required element/attribute): " +
        (handler.messages.empty() ? std::string("urdfdom gave no reason")
                                  : join_names(handler.messages, "; ", 10)));
  return model;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

const char* joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

std::string join_names(const std::vector<std::string>& names, const std::string& separator,
                       std::size_t max_names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i == max_names) {
      out += separator + "... (" + std::to_string(names.size() - max_names) + " more)";
      break;
    }
    out += (i ? separator : "") + names[i];
  }
  return out;
}

Eigen::Vector3d joint_axis(const urdf::Joint& joint, const std::string& source) {
  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (!axis.allFinite() || !(axis.norm() > 1e-12))
    throw std::invalid_argument(source + ": joint '" + joint.name + "' has a zero axis");
  return axis.normalized();
}

JointLimits joint_limits(const urdf::Joint& joint, const std::string& source) {
  const double inf = std::numeric_limits<double>::infinity();
  JointLimits l{-inf, inf, inf};
  if (!joint.limits) return l;
  if (joint.type != urdf::Joint::CONTINUOUS) {
    l.lower = joint.limits->lower;
    l.upper = joint.limits->upper;
    if (!(l.lower <= l.upper))
      throw std::invalid_argument(source + ": joint '" + joint.name + "' has lower limit " +
                                  std::to_string(l.lower) + " above its upper limit " +
                                  std::to_string(l.upper));
  }
  if (joint.limits->effort > 0) l.effort = joint.limits->effort;
  return l;
}

void LinkInertiaSum::add(const urdf::Inertial& in, const Eigen::Isometry3d& body_from_link,
                         const std::string& source, const std::string& link) {
  const Eigen::Isometry3d origin = body_from_link * to_isometry(in.origin);
  Eigen::Matrix3d ic;
  ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!std::isfinite(in.mass) || !ic.allFinite() || !origin.matrix().allFinite())
    throw std::invalid_argument(source + ": link '" + link + "' has a non-finite mass or inertia");
  if (in.mass < 0)
    throw std::invalid_argument(source + ": link '" + link + "' has a negative mass (" +
                                std::to_string(in.mass) + " kg)");
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ic).eigenvalues().minCoeff();
  if (smallest < -1e-12 * std::max(1.0, ic.trace()))
    throw std::invalid_argument(source + ": the inertia of link '" + link +
                                "' is not positive semi-definite (smallest principal moment " +
                                std::to_string(smallest) + " kg m^2)");
  // parallel-axis theorem after rotating into the body frame
  const Eigen::Vector3d c = origin.translation();
  mass += in.mass;
  first_moment += in.mass * c;
  about_origin += origin.linear() * ic * origin.linear().transpose() +
                  in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

Eigen::Vector3d LinkInertiaSum::com() const {
  return mass > 0 ? Eigen::Vector3d(first_moment / mass) : Eigen::Vector3d::Zero();
}

Eigen::Matrix3d LinkInertiaSum::inertia_com() const {
  const Eigen::Vector3d c = com();
  return about_origin - mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

}  // namespace hitrack::urdf_support
