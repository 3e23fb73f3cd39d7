#include "hitrack/model/kdl_model.hpp"

#include <stdexcept>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include "hitrack/common/join_names.hpp"
#include "hitrack/common/text_file.hpp"
#include "urdf_support.hpp"

namespace hitrack {

namespace {

// ------------------------------------------------------------ conversions
KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

Eigen::Vector3d to_eigen(const KDL::Vector& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// KDL's inertia of a body of mass m, centre of mass c and inertia I_c about c,
// all in the segment (link) frame.
KDL::RigidBodyInertia to_kdl(double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& ic) {
  return KDL::RigidBodyInertia(
      mass, KDL::Vector(com.x(), com.y(), com.z()),
      KDL::RotationalInertia(ic(0, 0), ic(1, 1), ic(2, 2), ic(0, 1), ic(0, 2), ic(1, 2)));
}

Eigen::Matrix3d to_eigen(const KDL::Rotation& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  return m;
}

}  // namespace

// ------------------------------------------------------------ description + workspace
struct KdlModel::Impl {
  using FixedFrame = urdf_support::FixedLink;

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

  // payload: the segment whose inertia in `chain` holds its own ⊕ the payload
  // (−1: none), and that segment's own KDL inertia, to put back bit for bit
  int payload_segment = -1;
  KDL::RigidBodyInertia saved_inertia;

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
        fixed_frames(o.fixed_frames),
        payload_segment(o.payload_segment),
        saved_inertia(o.saved_inertia) {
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

  static std::unique_ptr<Impl> build(const std::string& xml, const std::string& source,
                                     const std::string& base, const std::string& tip,
                                     const Eigen::Vector3d& gravity);
};

// One KDL segment per chain link after the base, its joint the link's parent
// joint; the links fixed to it off the chain lumped into its inertia.
std::unique_ptr<KdlModel::Impl> KdlModel::Impl::build(const std::string& xml,
                                                      const std::string& source,
                                                      const std::string& base,
                                                      const std::string& tip,
                                                      const Eigen::Vector3d& gravity) {
  const urdf_support::SerialChain extracted =
      urdf_support::extract_serial_chain(xml, source, base, tip, gravity);
  auto impl = std::make_unique<Impl>();
  impl->source = source;
  impl->base = base;
  impl->tip = tip;
  impl->gravity = gravity;
  impl->fixed_frames = extracted.fixed_links;
  impl->links.push_back(base);
  std::vector<double> lower, upper, effort;
  for (std::size_t s = 1; s < extracted.links.size(); ++s) {
    const urdf_support::ChainLink& link = extracted.links[s];
    const KDL::Frame f_origin = to_kdl(link.origin);
    KDL::Joint kdl_joint(link.joint, KDL::Joint::Fixed);
    if (link.moving) {
      const Eigen::Vector3d axis_parent = link.origin.linear() * link.axis;
      kdl_joint = KDL::Joint(link.joint, f_origin.p,
                             KDL::Vector(axis_parent.x(), axis_parent.y(), axis_parent.z()),
                             link.prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
      impl->segment_of_joint.push_back(static_cast<int>(s) - 1);
      impl->prismatic.push_back(link.prismatic);
      impl->joint_names.push_back(link.joint);
      lower.push_back(link.limits.lower);
      upper.push_back(link.limits.upper);
      effort.push_back(link.limits.effort);
      impl->joint_of_segment.push_back(impl->dof() - 1);
    } else {
      impl->joint_of_segment.push_back(-1);
    }
    LinkInertia li;
    li.link = link.name;
    li.mass = link.inertia.mass;
    li.com = link.inertia.com();
    li.inertia_com = link.inertia.inertia_com();
    impl->inertias.push_back(li);
    impl->chain.addSegment(
        KDL::Segment(link.name, kdl_joint, f_origin, to_kdl(li.mass, li.com, li.inertia_com)));
    impl->links.push_back(link.name);
  }
  const auto to_vector = [](const std::vector<double>& v) {
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  impl->lower = to_vector(lower);
  impl->upper = to_vector(upper);
  impl->effort = to_vector(effort);
  impl->init_workspace();
  return impl;
}

// ------------------------------------------------------------ KdlModel
KdlModel::KdlModel(const std::string& urdf_path, const std::string& base, const std::string& tip,
                   const Eigen::Vector3d& gravity)
    : KdlModel(
          Impl::build(read_text_file(urdf_path, "the URDF file"), urdf_path, base, tip, gravity)) {}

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

// ------------------------------------------------------------ payload
// The solvers keep a reference to impl_->chain and read each segment's inertia
// at every call (KDL 1.5: ChainDynParam::JntToMass, ChainIdSolver_RNE::CartToJnt),
// so replacing one segment's RigidBodyInertia in place (Segment::setInertia, a
// copy of ten doubles) is all it takes; the chain's structure is unchanged, so
// no solver needs updateInternalDataStructures(). No allocation.
PayloadStatus KdlModel::attach_payload(int native_index, const Payload& payload) {
  Impl& w = *impl_;
  // native frame 0 is the base; segment s = native_index − 1 moves if a joint
  // at or before it does (segments before the first joint are fixed to the base)
  const int s = native_index - 1;
  if (s < w.segment_of_joint.front()) return PayloadStatus::frame_not_on_moving_body;
  detach_payload();  // one payload at a time: the earlier one goes first
  const LinkInertia& own = w.inertias[s];
  Payload nominal;
  nominal.mass = own.mass;
  nominal.com = own.com;
  nominal.inertia_com = own.inertia_com;
  const Payload combined = combine_rigid_bodies(nominal, payload);
  KDL::Segment& segment = w.chain.getSegment(static_cast<unsigned>(s));
  w.saved_inertia = segment.getInertia();
  segment.setInertia(to_kdl(combined.mass, combined.com, combined.inertia_com));
  w.payload_segment = s;
  return PayloadStatus::ok;
}

void KdlModel::detach_payload() {
  Impl& w = *impl_;
  if (w.payload_segment < 0) return;
  w.chain.getSegment(static_cast<unsigned>(w.payload_segment)).setInertia(w.saved_inertia);
  w.payload_segment = -1;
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
