#include "urdf_support.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>

#include "hitrack/common/enum_names.hpp"
#include "hitrack/common/join_names.hpp"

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

namespace {

// The offset of the first byte that does not belong to a well-formed UTF-8
// sequence (or a NUL), or npos. XML is UTF-8 text; TinyXML 2.6.2 (under
// urdfdom) reads past the end of its buffer on a truncated multi-byte
// sequence at the end of the text (a heap overflow found by fuzz/fuzz_urdf).
std::size_t first_invalid_utf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    std::size_t length = 0;
    if (c == 0) return i;
    if (c < 0x80)
      length = 1;
    else if (c >= 0xC2 && c <= 0xDF)
      length = 2;
    else if (c >= 0xE0 && c <= 0xEF)
      length = 3;
    else if (c >= 0xF0 && c <= 0xF4)
      length = 4;
    else
      return i;
    if (i + length > n) return i;
    for (std::size_t k = 1; k < length; ++k)
      if ((p[i + k] & 0xC0) != 0x80) return i;
    i += length;
  }
  return std::string::npos;
}

}  // namespace

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source) {
  if (const std::size_t at = first_invalid_utf8(xml); at != std::string::npos)
    throw std::invalid_argument(source + ": not a valid URDF: the text is not UTF-8 (byte " +
                                std::to_string(at) + " starts no valid character)");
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
  static constexpr EnumName<int> kJointTypeNames[] = {
      {urdf::Joint::REVOLUTE, "revolute"},   {urdf::Joint::CONTINUOUS, "continuous"},
      {urdf::Joint::PRISMATIC, "prismatic"}, {urdf::Joint::FLOATING, "floating"},
      {urdf::Joint::PLANAR, "planar"},       {urdf::Joint::FIXED, "fixed"}};
  return enum_name(type, kJointTypeNames);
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

std::vector<std::string> SerialChain::link_names() const {
  std::vector<std::string> names;
  for (const ChainLink& l : links) names.push_back(l.name);
  return names;
}

std::vector<std::string> SerialChain::joint_names() const {
  std::vector<std::string> names;
  for (int s : moving) names.push_back(links[s].joint);
  return names;
}

namespace {

bool is_ancestor(const urdf::ModelInterface& model, const std::string& ancestor,
                 const std::string& link) {
  // at most one step per link: a loop of parents (see chain_from_base_to_tip) ends too
  size_t steps = 0;
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l && steps <= model.links_.size();
       l = l->getParent(), ++steps)
    if (l->name == ancestor) return true;
  return false;
}

// base, then the links on the way down to tip; throws if tip is not below base
std::vector<urdf::LinkConstSharedPtr> chain_from_base_to_tip(const urdf::ModelInterface& model,
                                                             const std::string& source,
                                                             const std::string& base,
                                                             const std::string& tip) {
  std::vector<std::string> all_links;
  for (const auto& entry : model.links_) all_links.push_back(entry.first);
  for (const auto& [role, name] : {std::pair<std::string, std::string>{"base", base}, {"tip", tip}})
    if (!model.getLink(name))
      throw std::invalid_argument(source + ": no link named '" + name + "' (the " + role +
                                  " link); the URDF's links are: " + join_names(all_links));
  if (base == tip)
    throw std::invalid_argument(source + ": the base and tip links are the same link '" + base +
                                "'; the chain needs at least one joint between them");
  std::vector<urdf::LinkConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = model.getLink(tip); l->name != base; l = l->getParent()) {
    chain.insert(chain.begin(), l);
    // urdfdom accepts a joint whose parent is its own child (or a loop of
    // them) apart from the tree: walking up from the tip would never end
    // (found by fuzz/fuzz_urdf)
    if (chain.size() > model.links_.size()) {
      std::vector<std::string> path;
      for (size_t k = 0; k < std::min<size_t>(chain.size(), 6); ++k) path.push_back(chain[k]->name);
      throw std::invalid_argument(source + ": the links above the tip link '" + tip +
                                  "' form a loop (" + join_names(path, " -> ") +
                                  "): a joint's parent link must not be below its child");
    }
    if (!l->getParent()) {
      std::vector<std::string> path;
      for (const auto& c : chain) path.push_back(c->name);
      throw std::invalid_argument(
          source + ": the tip link '" + tip + "' is not below the base link '" + base +
          "' (the path from the root to the tip is " + join_names(path, " -> ") + ")" +
          (is_ancestor(model, tip, base)
               ? "; '" + base + "' is below '" + tip + "': swap the base and the tip?"
               : std::string()));
    }
  }
  chain.insert(chain.begin(), model.getLink(base));
  return chain;
}

// Every moving joint must be on the chain: a moving branch or a moving base
// would be dynamics the backends leave out.
void check_every_moving_joint_on_chain(const urdf::ModelInterface& model, const std::string& source,
                                       const std::string& base, const std::string& tip,
                                       const std::set<std::string>& on_chain) {
  const std::string branch =
      ". The URDF is a tree with a moving branch: choose base/tip so that every moving joint is "
      "on the chain, or make the branch's joints fixed";
  for (const auto& [name, joint] : model.joints_) {
    if (joint->type == urdf::Joint::FIXED ||
        (on_chain.count(joint->child_link_name) && joint->child_link_name != base))
      continue;
    std::string where;
    if (is_ancestor(model, joint->child_link_name, base))
      where = "it lies between the URDF's root '" + model.getRoot()->name + "' and the base '" +
              base + "', so the base would move. Choose a base that is fixed to the root";
    else if (on_chain.count(joint->parent_link_name))
      where = "it hangs off the chain at link '" + joint->parent_link_name + "'" + branch;
    else
      where = "its parent link '" + joint->parent_link_name + "' is not on the chain" + branch;
    throw std::invalid_argument(source + ": hitrack needs a serial chain from '" + base + "' to '" +
                                tip + "' holding every moving joint, but " +
                                joint_type_name(joint->type) + " joint '" + name +
                                "' moves link '" + joint->child_link_name + "' and " + where);
  }
}

}  // namespace

SerialChain extract_serial_chain(const std::string& xml, const std::string& source,
                                 const std::string& base, const std::string& tip,
                                 const Eigen::Vector3d& gravity) {
  if (!gravity.allFinite())
    throw std::invalid_argument(source + ": the gravity vector must be finite");
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, source);
  const std::vector<urdf::LinkConstSharedPtr> path =
      chain_from_base_to_tip(*model, source, base, tip);
  std::set<std::string> on_chain;
  for (const auto& l : path) on_chain.insert(l->name);
  check_every_moving_joint_on_chain(*model, source, base, tip, on_chain);

  SerialChain chain;
  chain.source = source;
  chain.base = base;
  chain.tip = tip;
  chain.gravity = gravity;

  // Registers the links fixed to chain link `link` off the chain, adding their
  // inertia to the link's sum and (if the link moves) to its body's.
  auto attach_fixed = [&](const urdf::Link& link, ChainLink& c) {
    // links fixed to the base carry no dynamics: no inertia to add or check
    const bool on_base = &c == &chain.links.front();
    LinkInertiaSum* body = c.body >= 0 ? &chain.bodies[c.body] : nullptr;
    std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> visit =
        [&](const urdf::Link& l, const Eigen::Isometry3d& link_from_l) {
          for (const urdf::LinkSharedPtr& child : l.child_links) {
            if (on_chain.count(child->name)) continue;
            // moving joints off the chain were rejected above
            const Eigen::Isometry3d link_from_child =
                link_from_l * to_isometry(child->parent_joint->parent_to_joint_origin_transform);
            chain.fixed_links.push_back({child->name, link.name, link_from_child});
            if (child->inertial && !on_base) {
              c.inertia.add(*child->inertial, link_from_child, source, child->name);
              if (body)
                body->add(*child->inertial, c.body_from_link * link_from_child, source,
                          child->name);
            }
            visit(*child, link_from_child);
          }
        };
    visit(link, Eigen::Isometry3d::Identity());
  };

  chain.links.emplace_back();
  chain.links.back().name = base;
  attach_fixed(*path.front(), chain.links.back());
  for (std::size_t s = 1; s < path.size(); ++s) {
    const urdf::Link& link = *path[s];
    const urdf::Joint& joint = *link.parent_joint;
    ChainLink c;
    c.name = link.name;
    c.joint = joint.name;
    c.origin = to_isometry(joint.parent_to_joint_origin_transform);
    c.body = chain.links.back().body;
    if (joint.mimic)
      throw std::invalid_argument(source + ": joint '" + joint.name + "' mimics joint '" +
                                  joint.mimic->joint_name +
                                  "'; hitrack does not model coupled (mimic) joints");
    const int type = joint.type;
    if (type == urdf::Joint::FIXED) {
      c.body_from_link = chain.links.back().body_from_link * c.origin;
    } else if (type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS ||
               type == urdf::Joint::PRISMATIC) {
      c.moving = true;
      c.prismatic = type == urdf::Joint::PRISMATIC;
      c.axis = joint_axis(joint, source);
      c.limits = joint_limits(joint, source);
      c.body = static_cast<int>(chain.bodies.size());
      chain.moving.push_back(static_cast<int>(s));
      chain.bodies.emplace_back();
    } else {
      throw std::invalid_argument(source + ": joint '" + joint.name + "' is " +
                                  joint_type_name(type) +
                                  "; hitrack models revolute, continuous, prismatic and fixed "
                                  "joints only");
    }
    if (link.inertial) {
      c.inertia.add(*link.inertial, Eigen::Isometry3d::Identity(), source, link.name);
      if (c.body >= 0)
        chain.bodies[c.body].add(*link.inertial, c.body_from_link, source, link.name);
    }
    chain.links.push_back(std::move(c));
    attach_fixed(link, chain.links.back());
  }
  if (chain.moving.empty())
    throw std::invalid_argument(source + ": the chain from '" + base + "' to '" + tip +
                                "' has no moving joint (links " +
                                join_names(chain.link_names(), " -> ") + ")");
  // every moving body (a link moved by a joint, with the links fixed to it)
  // needs mass: MuJoCo rejects massless moving bodies and M may become singular
  for (std::size_t k = 0; k < chain.bodies.size(); ++k) {
    if (chain.bodies[k].mass > 0) continue;
    const ChainLink& c = chain.links[chain.moving[k]];
    throw std::invalid_argument(
        source + ": link '" + c.name + "' is moved by joint '" + c.joint + "' but has " +
        (model->getLink(c.name)->inertial ? "zero mass" : "no <inertial>") +
        " (nor do the links fixed to it); every body the chain moves needs a mass and an "
        "inertia (MuJoCo rejects massless moving bodies, and M may become singular). Give it "
        "an <inertial>");
  }
  return chain;
}

}  // namespace hitrack::urdf_support
