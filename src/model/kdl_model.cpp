#include "hitrack/model/kdl_model.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include "urdf_support.hpp"

namespace hitrack {

namespace {

using namespace urdf_support;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ------------------------------------------------------------ conversions
KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

Eigen::Vector3d to_eigen(const KDL::Vector& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

Eigen::Matrix3d to_eigen(const KDL::Rotation& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  return m;
}

bool is_moving(const urdf::Joint& joint) { return joint.type != urdf::Joint::FIXED; }

}  // namespace

// ------------------------------------------------------------ description + workspace
struct KdlModel::Impl {
  struct FixedFrame {
    std::string name, parent;
    Eigen::Isometry3d offset;
  };

  // description
  std::string source, base, tip;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  KDL::Chain chain;
  std::vector<std::string> links;        // base + one per segment
  std::vector<int> joint_of_segment;     // ns; −1: fixed
  std::vector<int> segment_of_joint;     // nj
  std::vector<char> prismatic;           // nj
  std::vector<std::string> joint_names;  // nj
  Eigen::VectorXd lower, upper, effort;  // nj
  std::vector<LinkInertia> inertias;     // ns
  std::vector<FixedFrame> fixed_frames;

  // workspace: KDL solvers keep a reference to `chain`, so Impl never moves
  std::unique_ptr<KDL::ChainDynParam> dynparam;
  std::unique_ptr<KDL::ChainIdSolver_RNE> rne_velocity, rne_gravity;
  KDL::JntArray q, qd, zero, v, tau_plus, tau_minus, tau;
  KDL::JntSpaceInertiaMatrix mass;
  KDL::Wrenches no_wrench;
  // forward pass: world (base) pose and twist of every segment tip; axis, origin
  // and their rates of every joint
  std::vector<Eigen::Matrix3d> seg_R;
  std::vector<Eigen::Vector3d> seg_p, seg_v, seg_w;
  std::vector<Eigen::Vector3d> jnt_z, jnt_o, jnt_zd, jnt_od;

  int dof() const { return static_cast<int>(segment_of_joint.size()); }
  int segments() const { return static_cast<int>(chain.getNrOfSegments()); }

  Impl() = default;
  Impl(const Impl& o)
      : source(o.source),
        base(o.base),
        tip(o.tip),
        gravity(o.gravity),
        chain(o.chain),
        links(o.links),
        joint_of_segment(o.joint_of_segment),
        segment_of_joint(o.segment_of_joint),
        prismatic(o.prismatic),
        joint_names(o.joint_names),
        lower(o.lower),
        upper(o.upper),
        effort(o.effort),
        inertias(o.inertias),
        fixed_frames(o.fixed_frames) {
    init_workspace();
  }

  void init_workspace() {
    const unsigned nj = chain.getNrOfJoints();
    const unsigned ns = chain.getNrOfSegments();
    dynparam = std::make_unique<KDL::ChainDynParam>(chain, KDL::Vector::Zero());
    rne_velocity = std::make_unique<KDL::ChainIdSolver_RNE>(chain, KDL::Vector::Zero());
    rne_gravity = std::make_unique<KDL::ChainIdSolver_RNE>(
        chain, KDL::Vector(gravity.x(), gravity.y(), gravity.z()));
    for (KDL::JntArray* a : {&q, &qd, &zero, &v, &tau_plus, &tau_minus, &tau}) {
      a->resize(nj);
      a->data.setZero();
    }
    mass.resize(nj);
    no_wrench.assign(ns, KDL::Wrench::Zero());
    seg_R.assign(ns, Eigen::Matrix3d::Identity());
    seg_p.assign(ns, Eigen::Vector3d::Zero());
    seg_v = seg_w = seg_p;
    jnt_z.assign(nj, Eigen::Vector3d::Zero());
    jnt_o = jnt_zd = jnt_od = jnt_z;
  }

  // The forward pass: segment tip poses and twists, joint axes and their rates,
  // at (q, q̇); all that the frames need.
  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& qd) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), vel = Eigen::Vector3d::Zero(),
                    omega = Eigen::Vector3d::Zero();
    for (int s_i = 0; s_i < segments(); ++s_i) {
      const KDL::Segment& seg = chain.getSegment(s_i);
      const int j = joint_of_segment[s_i];
      const double qj = j >= 0 ? q(j) : 0.0;
      const KDL::Frame local = seg.pose(qj);
      const Eigen::Vector3d p_new = p + R * to_eigen(local.p);
      const Eigen::Matrix3d R_new = R * to_eigen(local.M);
      // velocity of the new origin as a point of the parent body
      Eigen::Vector3d v_new = vel + omega.cross(p_new - p);
      Eigen::Vector3d w_new = omega;
      if (j >= 0) {
        const Eigen::Vector3d z = R * to_eigen(seg.getJoint().JointAxis());
        const Eigen::Vector3d o = p + R * to_eigen(seg.getJoint().JointOrigin());
        jnt_z[j] = z;
        jnt_o[j] = o;
        jnt_zd[j] = omega.cross(z);
        jnt_od[j] = vel + omega.cross(o - p);
        if (prismatic[j]) {
          v_new += qd(j) * z;
        } else {
          w_new += qd(j) * z;
          v_new += qd(j) * z.cross(p_new - o);
        }
      }
      R = R_new;
      p = p_new;
      vel = v_new;
      omega = w_new;
      seg_R[s_i] = R;
      seg_p[s_i] = p;
      seg_v[s_i] = vel;
      seg_w[s_i] = omega;
    }
  }

  // Registers the links fixed (directly or through other fixed links) to chain
  // link `link` but not on the chain as frames on it, and adds their inertia to
  // `body` (null for the base, whose mass does not matter).
  void attach_fixed_links(const urdf::Link& link, const std::set<std::string>& on_chain,
                          LinkInertiaSum* body) {
    std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> visit =
        [&](const urdf::Link& l, const Eigen::Isometry3d& t) {
          for (const urdf::LinkSharedPtr& child : l.child_links) {
            if (on_chain.count(child->name)) continue;
            // moving joints off the chain were rejected before
            const Eigen::Isometry3d tc =
                t * to_isometry(child->parent_joint->parent_to_joint_origin_transform);
            fixed_frames.push_back({child->name, link.name, tc});
            if (body && child->inertial) body->add(*child->inertial, tc, source, child->name);
            visit(*child, tc);
          }
        };
    visit(link, Eigen::Isometry3d::Identity());
  }

  static std::unique_ptr<Impl> build(const std::string& xml, const std::string& source,
                                     const std::string& base, const std::string& tip,
                                     const Eigen::Vector3d& gravity);
};

std::unique_ptr<KdlModel::Impl> KdlModel::Impl::build(const std::string& xml,
                                                      const std::string& source,
                                                      const std::string& base,
                                                      const std::string& tip,
                                                      const Eigen::Vector3d& gravity) {
  if (!gravity.allFinite())
    throw std::invalid_argument(source + ": the gravity vector must be finite");
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, source);

  auto impl = std::make_unique<Impl>();
  impl->source = source;
  impl->base = base;
  impl->tip = tip;
  impl->gravity = gravity;

  // ---- base and tip exist
  std::vector<std::string> all_links;
  for (const auto& entry : model->links_) all_links.push_back(entry.first);
  for (const auto& [role, name] : {std::pair<std::string, std::string>{"base", base}, {"tip", tip}})
    if (!model->getLink(name))
      throw std::invalid_argument(source + ": no link named '" + name + "' (the " + role +
                                  " link); the URDF's links are: " + join_names(all_links));
  if (base == tip)
    throw std::invalid_argument(source + ": the base and tip links are the same link '" + base +
                                "'; the chain needs at least one joint between them");

  // ---- the path tip → base through parent links
  std::vector<urdf::LinkConstSharedPtr> path;  // tip ... (excluding base)
  for (urdf::LinkConstSharedPtr l = model->getLink(tip); l; l = l->getParent()) {
    if (l->name == base) break;
    path.push_back(l);
    if (!l->getParent()) {
      // reached the root without meeting base
      std::vector<std::string> names;
      for (auto it = path.rbegin(); it != path.rend(); ++it) names.push_back((*it)->name);
      std::string what = source + ": the tip link '" + tip + "' is not below the base link '" +
                         base + "' (the path from the root to the tip is " +
                         join_names(names, " -> ") + ")";
      bool tip_above_base = false;
      for (urdf::LinkConstSharedPtr b = model->getLink(base); b; b = b->getParent())
        if (b->name == tip) tip_above_base = true;
      if (tip_above_base)
        what += "; '" + base + "' is below '" + tip + "': swap the base and the tip?";
      throw std::invalid_argument(what);
    }
  }
  std::vector<urdf::LinkConstSharedPtr> chain_links{model->getLink(base)};
  chain_links.insert(chain_links.end(), path.rbegin(), path.rend());
  std::set<std::string> on_chain;
  for (const auto& l : chain_links) on_chain.insert(l->name);

  // ---- a serial chain: every moving joint of the tree must be on it
  for (const auto& [name, joint] : model->joints_) {
    if (!is_moving(*joint) ||
        (on_chain.count(joint->child_link_name) && joint->child_link_name != base))
      continue;
    // the joint moves a link off the chain (or above base): the dynamics would miss it
    bool above_base = false;
    for (urdf::LinkConstSharedPtr b = model->getLink(base); b; b = b->getParent())
      if (b->name == joint->child_link_name) above_base = true;
    std::string where;
    if (above_base)
      where = "it lies between the URDF's root '" + model->getRoot()->name + "' and the base '" +
              base + "', so the base would move";
    else if (on_chain.count(joint->parent_link_name))
      where = "it hangs off the chain at link '" + joint->parent_link_name + "'";
    else
      where = "its parent link '" + joint->parent_link_name + "' is not on the chain";
    throw std::invalid_argument(
        source + ": hitrack needs a serial chain from '" + base + "' to '" + tip +
        "' holding every moving joint, but " + joint_type_name(joint->type) + " joint '" + name +
        "' moves link '" + joint->child_link_name + "' and " + where +
        (above_base ? ". Choose a base that is fixed to the root"
                    : ". The URDF is a tree with a moving branch: choose base/tip so that every "
                      "moving joint is on the chain, or make the branch's joints fixed"));
  }

  // ---- segments (base first: the links fixed to it become frames)
  impl->links.push_back(base);
  impl->attach_fixed_links(*chain_links.front(), on_chain, nullptr);
  for (std::size_t s = 1; s < chain_links.size(); ++s) {
    const urdf::Link& link = *chain_links[s];
    const urdf::Joint& joint = *link.parent_joint;
    const Eigen::Isometry3d origin = to_isometry(joint.parent_to_joint_origin_transform);
    const KDL::Frame f_origin = to_kdl(origin);

    if (joint.mimic)
      throw std::invalid_argument(source + ": joint '" + joint.name + "' mimics joint '" +
                                  joint.mimic->joint_name +
                                  "'; hitrack does not model coupled (mimic) joints");
    KDL::Joint kdl_joint(joint.name, KDL::Joint::Fixed);
    const int type = joint.type;
    if (type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS ||
        type == urdf::Joint::PRISMATIC) {
      const Eigen::Vector3d axis = joint_axis(joint, source);
      const Eigen::Vector3d axis_parent = origin.linear() * axis;
      kdl_joint = KDL::Joint(
          joint.name, f_origin.p, KDL::Vector(axis_parent.x(), axis_parent.y(), axis_parent.z()),
          type == urdf::Joint::PRISMATIC ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
      const JointLimits limits = joint_limits(joint, source);
      const double lo = limits.lower, hi = limits.upper, eff = limits.effort;
      impl->segment_of_joint.push_back(static_cast<int>(s) - 1);
      impl->prismatic.push_back(type == urdf::Joint::PRISMATIC);
      impl->joint_names.push_back(joint.name);
      impl->lower.conservativeResize(impl->lower.size() + 1);
      impl->upper.conservativeResize(impl->upper.size() + 1);
      impl->effort.conservativeResize(impl->effort.size() + 1);
      impl->lower(impl->lower.size() - 1) = lo;
      impl->upper(impl->upper.size() - 1) = hi;
      impl->effort(impl->effort.size() - 1) = eff;
      impl->joint_of_segment.push_back(impl->dof() - 1);
    } else if (type == urdf::Joint::FIXED) {
      impl->joint_of_segment.push_back(-1);
    } else {
      throw std::invalid_argument(source + ": joint '" + joint.name + "' is " +
                                  joint_type_name(type) +
                                  "; hitrack models revolute, continuous, prismatic and fixed "
                                  "joints only");
    }

    // its own inertia plus that of the links fixed to it off the chain
    LinkInertiaSum body;
    if (link.inertial) body.add(*link.inertial, Eigen::Isometry3d::Identity(), source, link.name);
    impl->attach_fixed_links(link, on_chain, &body);
    LinkInertia li;
    li.link = link.name;
    li.mass = body.mass;
    li.com = body.com();
    li.inertia_com = body.inertia_com();
    impl->inertias.push_back(li);
    const Eigen::Matrix3d& ic = li.inertia_com;
    const KDL::RigidBodyInertia kdl_inertia(
        li.mass, KDL::Vector(li.com.x(), li.com.y(), li.com.z()),
        KDL::RotationalInertia(ic(0, 0), ic(1, 1), ic(2, 2), ic(0, 1), ic(0, 2), ic(1, 2)));
    impl->chain.addSegment(KDL::Segment(link.name, kdl_joint, f_origin, kdl_inertia));
    impl->links.push_back(link.name);
  }
  // every moving body (a link moved by a joint, with the links fixed to it)
  // needs mass: MuJoCo rejects massless moving bodies and M may become singular
  for (int s = 0; s < impl->segments(); ++s) {
    const int j = impl->joint_of_segment[s];
    if (j < 0) continue;
    double m = 0.0;
    for (int t = s; t < impl->segments() && (t == s || impl->joint_of_segment[t] < 0); ++t)
      m += impl->inertias[t].mass;
    if (m > 0) continue;
    const urdf::Link& link = *chain_links[s + 1];
    throw std::invalid_argument(
        source + ": link '" + link.name + "' is moved by joint '" + impl->joint_names[j] +
        "' but has " + (link.inertial ? "zero mass" : "no <inertial>") +
        " (nor do the links fixed to it); every body the chain moves needs a mass and an "
        "inertia (MuJoCo rejects massless moving bodies, and M may become singular). Give it "
        "an <inertial>");
  }
  if (impl->dof() == 0)
    throw std::invalid_argument(source + ": the chain from '" + base + "' to '" + tip +
                                "' has no moving joint (links " + join_names(impl->links, " -> ") +
                                ")");
  impl->init_workspace();
  return impl;
}

// ------------------------------------------------------------ KdlModel
KdlModel::KdlModel(const std::string& urdf_path, const std::string& base, const std::string& tip,
                   const Eigen::Vector3d& gravity)
    : KdlModel(Impl::build(read_urdf_file(urdf_path), urdf_path, base, tip, gravity)) {}

KdlModel KdlModel::from_string(const std::string& urdf_xml, const std::string& base,
                               const std::string& tip, const Eigen::Vector3d& gravity,
                               const std::string& source_name) {
  return KdlModel(Impl::build(urdf_xml, source_name, base, tip, gravity));
}

KdlModel::KdlModel(std::unique_ptr<Impl> impl) : RobotModel(impl->dof()), impl_(std::move(impl)) {
  // native frames: base (index 0), then one per segment (index s + 1)
  for (const std::string& link : impl_->links) add_native_frame(link);
  for (const Impl::FixedFrame& f : impl_->fixed_frames) add_frame(f.name, f.parent, f.offset);
  set_joints(impl_->joint_names, impl_->lower, impl_->upper, impl_->effort);
}

KdlModel::KdlModel(const KdlModel& other)
    : RobotModel(other), impl_(std::make_unique<Impl>(*other.impl_)) {}

KdlModel::~KdlModel() = default;

std::unique_ptr<RobotModel> KdlModel::clone() const {
  return std::unique_ptr<RobotModel>(new KdlModel(*this));
}

const std::string& KdlModel::source() const { return impl_->source; }
const std::string& KdlModel::base_link() const { return impl_->base; }
const std::string& KdlModel::tip_link() const { return impl_->tip; }
const Eigen::Vector3d& KdlModel::gravity_vector() const { return impl_->gravity; }
const std::vector<std::string>& KdlModel::chain_links() const { return impl_->links; }
const std::vector<LinkInertia>& KdlModel::link_inertias() const { return impl_->inertias; }

void KdlModel::check_state_size(Eigen::Index size, const std::string& what) const {
  if (size == dof()) return;
  throw std::invalid_argument(impl_->source + ": the chain from '" + impl_->base + "' to '" +
                              impl_->tip + "' has " + std::to_string(dof()) + " joints (" +
                              join_names(impl_->joint_names) + ") but " + what + " has " +
                              std::to_string(size) + " entries");
}

void KdlModel::compute_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd) {
  Impl& w = *impl_;
  const int n = dof();
  w.q.data = q;
  w.qd.data = qd;

  // M by the composite rigid body algorithm
  w.dynparam->JntToMass(w.q, w.mass);
  inertia_ = w.mass.data;

  // g: Newton–Euler with gravity at rest
  w.rne_gravity->CartToJnt(w.q, w.zero, w.zero, w.no_wrench, w.tau);
  gravity_ = w.tau.data;

  // C by polarisation of c(q, v) = C(q, v) v (see the header)
  const double s = qd.cwiseAbs().maxCoeff();
  if (s == 0.0) {
    coriolis_.setZero();
  } else {
    for (int k = 0; k < n; ++k) {
      w.v.data = qd;
      w.v(k) = qd(k) + s;
      w.rne_velocity->CartToJnt(w.q, w.v, w.zero, w.no_wrench, w.tau_plus);
      w.v(k) = qd(k) - s;
      w.rne_velocity->CartToJnt(w.q, w.v, w.zero, w.no_wrench, w.tau_minus);
      coriolis_.col(k) = (w.tau_plus.data - w.tau_minus.data) / (4.0 * s);
    }
  }

  w.forward_kinematics(q, qd);
}

// The frames read the forward pass only (compute_native_frame).
void KdlModel::compute_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qd) {
  impl_->forward_kinematics(q, qd);
}

void KdlModel::compute_native_frame(int native_index, FrameKinematics& out) {
  Impl& w = *impl_;
  out.jacobian.setZero();
  out.jacobian_dot.setZero();
  if (native_index == 0) {  // base: the world frame
    out.pose.setIdentity();
    return;
  }
  const int s = native_index - 1;
  out.pose.linear() = w.seg_R[s];
  out.pose.translation() = w.seg_p[s];
  const Eigen::Vector3d& p = w.seg_p[s];
  const Eigen::Vector3d& pd = w.seg_v[s];
  for (int j = 0; j < dof() && w.segment_of_joint[j] <= s; ++j) {
    const Eigen::Vector3d& z = w.jnt_z[j];
    const Eigen::Vector3d& zd = w.jnt_zd[j];
    if (w.prismatic[j]) {
      out.jacobian.col(j).head<3>() = z;
      out.jacobian_dot.col(j).head<3>() = zd;
    } else {
      const Eigen::Vector3d r = p - w.jnt_o[j];
      const Eigen::Vector3d rd = pd - w.jnt_od[j];
      out.jacobian.col(j).head<3>() = z.cross(r);
      out.jacobian.col(j).tail<3>() = z;
      out.jacobian_dot.col(j).head<3>() = zd.cross(r) + z.cross(rd);
      out.jacobian_dot.col(j).tail<3>() = zd;
    }
  }
}

}  // namespace hitrack
