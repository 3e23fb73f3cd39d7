#include "hitrack/model/native_model.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>

#include "urdf_support.hpp"

namespace hitrack {

namespace {

using namespace urdf_support;
using spatial::SpatialInertia;
using spatial::Vector6d;

constexpr double kInf = std::numeric_limits<double>::infinity();

bool is_ancestor(const urdf::ModelInterface& model, const std::string& ancestor,
                 const std::string& link) {
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l; l = l->getParent())
    if (l->name == ancestor) return true;
  return false;
}

}  // namespace

struct NativeModel::Description {
  std::string source, base, tip;
  Eigen::Vector3d gravity;
  std::vector<std::string> links;
  std::vector<LinkFrame> link_frames;
  std::vector<FixedFrame> fixed_frames;
  std::vector<Body> bodies;
  std::vector<std::string> joint_names;
  std::vector<double> lower, upper, effort;
};

NativeModel::Description NativeModel::describe(const std::string& xml, const std::string& source,
                                               const std::string& base, const std::string& tip,
                                               const Eigen::Vector3d& gravity) {
  if (!gravity.allFinite())
    throw std::invalid_argument(source + ": the gravity vector must be finite");
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, source);

  std::vector<std::string> all_links;
  for (const auto& entry : model->links_) all_links.push_back(entry.first);
  if (!model->getLink(base))
    throw std::invalid_argument(
        source + ": no link named '" + base +
        "' (the base link); the URDF's links are: " + join_names(all_links));
  if (!model->getLink(tip))
    throw std::invalid_argument(source + ": no link named '" + tip +
                                "' (the tip link); the URDF's links are: " + join_names(all_links));
  if (base == tip)
    throw std::invalid_argument(source + ": the base and tip links are the same link '" + base +
                                "'; the chain needs at least one joint between them");

  // the chain: base, then the links on the way down to tip
  std::vector<urdf::LinkConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr l = model->getLink(tip); l->name != base; l = l->getParent()) {
    chain.insert(chain.begin(), l);
    if (!l->getParent()) {
      std::vector<std::string> path;
      for (const auto& c : chain) path.push_back(c->name);
      throw std::invalid_argument(
          source + ": the tip link '" + tip + "' is not below the base link '" + base +
          "' (the path from the root to the tip is " + join_names(path, " -> ") + ")" +
          (is_ancestor(*model, tip, base)
               ? "; '" + base + "' is below '" + tip + "': swap the base and the tip?"
               : std::string()));
    }
  }
  chain.insert(chain.begin(), model->getLink(base));
  std::set<std::string> on_chain;
  for (const auto& l : chain) on_chain.insert(l->name);

  // every moving joint must be on the chain: a moving branch or a moving base
  // would be dynamics this model leaves out
  for (const auto& [name, joint] : model->joints_) {
    if (joint->type == urdf::Joint::FIXED ||
        (on_chain.count(joint->child_link_name) && joint->child_link_name != base))
      continue;
    const bool above_base = is_ancestor(*model, joint->child_link_name, base);
    std::string where;
    if (above_base)
      where = "it lies between the URDF's root '" + model->getRoot()->name + "' and the base '" +
              base + "', so the base would move. Choose a base that is fixed to the root";
    else if (on_chain.count(joint->parent_link_name))
      where = "it hangs off the chain at link '" + joint->parent_link_name +
              "'. The URDF is a tree with a moving branch: choose base/tip so that every moving "
              "joint is on the chain, or make the branch's joints fixed";
    else
      where = "its parent link '" + joint->parent_link_name +
              "' is not on the chain. The URDF is a tree with a moving branch: choose base/tip "
              "so that every moving joint is on the chain, or make the branch's joints fixed";
    throw std::invalid_argument(source + ": hitrack needs a serial chain from '" + base + "' to '" +
                                tip + "' holding every moving joint, but " +
                                joint_type_name(joint->type) + " joint '" + name +
                                "' moves link '" + joint->child_link_name + "' and " + where);
  }

  Description d;
  d.source = source;
  d.base = base;
  d.tip = tip;
  d.gravity = gravity;
  std::vector<LinkInertiaSum> sums;

  // Registers the links fixed to chain link `link` off the chain as frames on
  // it; their inertia goes to `sum` (null: fixed to the base) through
  // `body_from_link`.
  auto attach_fixed = [&](const urdf::Link& link, const Eigen::Isometry3d& body_from_link,
                          LinkInertiaSum* sum) {
    std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> visit =
        [&](const urdf::Link& l, const Eigen::Isometry3d& link_from_l) {
          for (const urdf::LinkSharedPtr& child : l.child_links) {
            if (on_chain.count(child->name)) continue;
            const Eigen::Isometry3d link_from_child =
                link_from_l * to_isometry(child->parent_joint->parent_to_joint_origin_transform);
            d.fixed_frames.push_back({child->name, link.name, link_from_child});
            if (sum && child->inertial)
              sum->add(*child->inertial, body_from_link * link_from_child, source, child->name);
            visit(*child, link_from_child);
          }
        };
    visit(link, Eigen::Isometry3d::Identity());
  };

  d.links.push_back(base);
  d.link_frames.push_back({-1, Eigen::Isometry3d::Identity()});
  attach_fixed(*chain.front(), Eigen::Isometry3d::Identity(), nullptr);
  int body = -1;  // the body the current chain link belongs to
  Eigen::Isometry3d body_from_link = Eigen::Isometry3d::Identity();
  for (std::size_t s = 1; s < chain.size(); ++s) {
    const urdf::Link& link = *chain[s];
    const urdf::Joint& joint = *link.parent_joint;
    const Eigen::Isometry3d origin = to_isometry(joint.parent_to_joint_origin_transform);
    if (joint.mimic)
      throw std::invalid_argument(source + ": joint '" + joint.name + "' mimics joint '" +
                                  joint.mimic->joint_name +
                                  "'; hitrack does not model coupled (mimic) joints");
    const int type = joint.type;
    if (type == urdf::Joint::FIXED) {
      body_from_link = body_from_link * origin;
    } else if (type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS ||
               type == urdf::Joint::PRISMATIC) {
      const Eigen::Vector3d axis = joint_axis(joint, source);
      Body b;
      b.link = link.name;
      b.tree = body_from_link * origin;
      b.axis = axis;
      b.prismatic = type == urdf::Joint::PRISMATIC;
      const JointLimits limits = joint_limits(joint, source);
      const double lo = limits.lower, hi = limits.upper, eff = limits.effort;
      d.bodies.push_back(b);
      d.joint_names.push_back(joint.name);
      d.lower.push_back(lo);
      d.upper.push_back(hi);
      d.effort.push_back(eff);
      sums.emplace_back();
      body = static_cast<int>(d.bodies.size()) - 1;
      body_from_link = Eigen::Isometry3d::Identity();
    } else {
      throw std::invalid_argument(source + ": joint '" + joint.name + "' is " +
                                  joint_type_name(type) +
                                  "; hitrack models revolute, continuous, prismatic and fixed "
                                  "joints only");
    }
    d.links.push_back(link.name);
    d.link_frames.push_back({body, body_from_link});
    LinkInertiaSum* sum = body >= 0 ? &sums[body] : nullptr;
    if (sum && link.inertial) sum->add(*link.inertial, body_from_link, source, link.name);
    attach_fixed(link, body_from_link, sum);
  }
  if (d.bodies.empty())
    throw std::invalid_argument(source + ": the chain from '" + base + "' to '" + tip +
                                "' has no moving joint (links " + join_names(d.links, " -> ") +
                                ")");

  for (std::size_t k = 0; k < d.bodies.size(); ++k) {
    const LinkInertiaSum& sum = sums[k];
    if (!(sum.mass > 0)) {
      const urdf::LinkConstSharedPtr link = model->getLink(d.bodies[k].link);
      throw std::invalid_argument(
          source + ": link '" + d.bodies[k].link + "' is moved by joint '" + d.joint_names[k] +
          "' but has " + (link->inertial ? "zero mass" : "no <inertial>") +
          " (nor do the links fixed to it); every body the chain moves needs a mass and an "
          "inertia, or M may become singular. Give it an <inertial>");
    }
    Body& b = d.bodies[k];
    b.mass = sum.mass;
    b.com = sum.first_moment / sum.mass;
    b.inertia_com =
        sum.about_origin -
        sum.mass * (b.com.squaredNorm() * Eigen::Matrix3d::Identity() - b.com * b.com.transpose());
  }
  return d;
}

namespace {

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

// ------------------------------------------------------------ construction
NativeModel::NativeModel(const std::string& urdf_path, const std::string& base,
                         const std::string& tip, const Eigen::Vector3d& gravity)
    : NativeModel(describe(read_urdf_file(urdf_path), urdf_path, base, tip, gravity)) {}

NativeModel NativeModel::from_string(const std::string& urdf_xml, const std::string& base,
                                     const std::string& tip, const Eigen::Vector3d& gravity,
                                     const std::string& source_name) {
  return NativeModel(describe(urdf_xml, source_name, base, tip, gravity));
}

NativeModel::NativeModel(Description d)
    : RobotModel(static_cast<int>(d.bodies.size())),
      source_(std::move(d.source)),
      base_(std::move(d.base)),
      tip_(std::move(d.tip)),
      gravity_world_(d.gravity),
      links_(std::move(d.links)),
      link_frames_(std::move(d.link_frames)),
      fixed_frames_(std::move(d.fixed_frames)),
      bodies_(std::move(d.bodies)),
      state_(bodies_.size()) {
  // native frame i is links_[i] (base first), as in KdlModel
  for (const std::string& link : links_) add_native_frame(link);
  for (const FixedFrame& f : fixed_frames_) add_frame(f.name, f.parent, f.offset);
  set_joints(std::move(d.joint_names), to_vector(d.lower), to_vector(d.upper), to_vector(d.effort));
}

std::unique_ptr<RobotModel> NativeModel::clone() const {
  return std::unique_ptr<RobotModel>(new NativeModel(*this));
}

// ------------------------------------------------------------ evaluation
void NativeModel::propagate_kinematics(int k, double q, double qd) {
  Eigen::Matrix3d parent_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d parent_position = Eigen::Vector3d::Zero();
  Vector6d parent_twist = Vector6d::Zero();
  if (k > 0) {
    const BodyState& parent = state_[k - 1];
    parent_rotation = parent.rotation;
    parent_position = parent.position;
    parent_twist = parent.twist;
  }
  const Body& b = bodies_[k];
  BodyState& s = state_[k];
  const Eigen::Matrix3d joint_rotation = parent_rotation * b.tree.linear();
  Eigen::Vector3d position = parent_position;
  position.noalias() += parent_rotation * b.tree.translation();
  const Eigen::Vector3d z = joint_rotation * b.axis;
  if (b.prismatic) {
    s.rotation = joint_rotation;
    position += q * z;
    s.motion_subspace << 0, 0, 0, z;
  } else {
    s.rotation.noalias() = joint_rotation * Eigen::AngleAxisd(q, b.axis).toRotationMatrix();
    s.motion_subspace << z, position.cross(z);
  }
  s.position = position;
  // Ṡ_k = V_k × S_k = V_{k−1} × S_k (S_k × S_k = 0); the parent's twist keeps
  // Ṡ_1 exactly zero
  s.motion_subspace_rate = spatial::cross_motion(parent_twist, s.motion_subspace);
  s.twist = parent_twist + qd * s.motion_subspace;
}

// The frames read pose, S, Ṡ and V only (compute_native_frame).
void NativeModel::compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd) {
  for (int k = 0; k < dof(); ++k) propagate_kinematics(k, q(k), qd(k));
}

void NativeModel::compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd) {
  const int n = dof();

  // forward pass: poses, S, V, Ṡ, and each body's I, İ and momentum (the
  // composite slots hold the body's own values until the backward pass)
  for (int k = 0; k < n; ++k) {
    propagate_kinematics(k, q(k), qd(k));
    const Body& b = bodies_[k];
    BodyState& s = state_[k];
    const Eigen::Vector3d& position = s.position;

    // I_k about the world origin
    const Eigen::Vector3d c = position + s.rotation * b.com;
    const Eigen::Matrix3d inertia_com = s.rotation * b.inertia_com * s.rotation.transpose();
    const Eigen::Matrix3d cc = c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
    s.composite.mass = b.mass;
    s.composite.first_moment = b.mass * c;
    s.composite.inertia_origin = inertia_com + b.mass * cc;
    // İ_k: ċ = v + ω × c,  Ī̇ = [ω]× I_c − I_c [ω]× + m (2 cᵀċ 1 − ċ cᵀ − c ċᵀ)
    const Eigen::Vector3d w = s.twist.head<3>();
    const Eigen::Vector3d c_dot = s.twist.tail<3>() + w.cross(c);
    Eigen::Matrix3d w_ic;  // [ω]× I_c; its transpose is −I_c [ω]×
    for (int i = 0; i < 3; ++i) w_ic.col(i) = w.cross(inertia_com.col(i));
    const Eigen::Matrix3d c_cdot = c_dot * c.transpose();
    s.composite_rate.mass = 0.0;
    s.composite_rate.first_moment = b.mass * c_dot;
    s.composite_rate.inertia_origin =
        w_ic + w_ic.transpose() +
        b.mass * (2.0 * c.dot(c_dot) * Eigen::Matrix3d::Identity() - c_cdot - c_cdot.transpose());
    s.composite_momentum = s.composite.apply(s.twist);
  }

  // backward pass: composites, then the per-joint vectors F, a, d
  for (int k = n - 1; k >= 0; --k) {
    BodyState& s = state_[k];
    if (k + 1 < n) {
      const BodyState& child = state_[k + 1];
      s.composite += child.composite;
      s.composite_rate += child.composite_rate;
      s.composite_momentum += child.composite_momentum;
    }
    const Vector6d& S = s.motion_subspace;
    s.force = s.composite.apply(S);
    const Vector6d half_rate = 0.5 * s.composite_rate.apply(S);
    const Vector6d half_gyro = 0.5 * spatial::cross_force(S, s.composite_momentum);
    s.coriolis_upper = s.composite.apply(s.motion_subspace_rate) + half_rate + half_gyro;
    s.coriolis_lower = half_rate - half_gyro;
    // g_k = S_kᵀ I^c_k [0; −g]
    Vector6d lift;
    lift << -s.composite.first_moment.cross(gravity_world_), -s.composite.mass * gravity_world_;
    gravity_(k) = S.dot(lift);
  }

  // M_ij = S_iᵀ F_j and C (header comment), i ≤ j, mirrored for i > j
  for (int j = 0; j < n; ++j) {
    const BodyState& sj = state_[j];
    for (int i = 0; i <= j; ++i) {
      const BodyState& si = state_[i];
      const double m_ij = si.motion_subspace.dot(sj.force);
      inertia_(i, j) = m_ij;
      inertia_(j, i) = m_ij;
      coriolis_(i, j) = si.motion_subspace.dot(sj.coriolis_upper);
      if (i < j)  // C_ji, row j > column i
        coriolis_(j, i) =
            sj.force.dot(si.motion_subspace_rate) + sj.coriolis_lower.dot(si.motion_subspace);
    }
  }
}

void NativeModel::compute_native_frame(int native_index, FrameKinematics& out) {
  const LinkFrame& link = link_frames_[native_index];
  if (link.body < 0) {  // fixed to the base: constant pose, no motion
    out.pose = link.offset;
    out.jacobian.setZero();
    out.jacobian_dot.setZero();
    return;
  }
  const BodyState& body = state_[link.body];
  out.pose.linear().noalias() = body.rotation * link.offset.linear();
  out.pose.translation() = body.position;
  out.pose.translation().noalias() += body.rotation * link.offset.translation();
  const Eigen::Vector3d p = out.pose.translation();
  const Eigen::Vector3d p_dot = body.twist.tail<3>() + body.twist.head<3>().cross(p);
  for (int j = 0; j <= link.body; ++j) {
    const Vector6d& S = state_[j].motion_subspace;
    const Vector6d& S_dot = state_[j].motion_subspace_rate;
    const Eigen::Vector3d s_ang = S.head<3>(), sd_ang = S_dot.head<3>();
    out.jacobian.col(j).head<3>() = S.tail<3>() + s_ang.cross(p);
    out.jacobian.col(j).tail<3>() = s_ang;
    out.jacobian_dot.col(j).head<3>() = S_dot.tail<3>() + sd_ang.cross(p) + s_ang.cross(p_dot);
    out.jacobian_dot.col(j).tail<3>() = sd_ang;
  }
  const int rest = dof() - link.body - 1;
  out.jacobian.rightCols(rest).setZero();
  out.jacobian_dot.rightCols(rest).setZero();
}

}  // namespace hitrack
