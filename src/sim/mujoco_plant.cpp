#include "hitrack/sim/mujoco_plant.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "mujoco_loader.hpp"

namespace hitrack {

struct MujocoPlant::Impl {
  detail::LoadedMujoco loaded;
  detail::MjDataPtr data;
  std::vector<detail::JointAddress> joints;
  bool failed = false;  // MuJoCo reset its data after a bad state (see the header)
  int warnings() const {
    return data->warning[mjWARN_BADQACC].number + data->warning[mjWARN_BADQVEL].number +
           data->warning[mjWARN_BADQPOS].number;
  }
};

MujocoPlant::MujocoPlant(const std::string& urdf_path, const std::vector<std::string>& joint_names,
                         Integrator integrator, double dt, const Eigen::Vector3d& gravity,
                         const MujocoOptions& options)
    : impl_(std::make_unique<Impl>()), integrator_(integrator) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("MujocoPlant: the time step must be positive and finite, got " +
                                std::to_string(dt));
  if (!gravity.allFinite()) throw std::invalid_argument("MujocoPlant: the gravity must be finite");
  Impl& w = *impl_;
  w.loaded = detail::load_urdf(urdf_path, options);
  mjModel* m = w.loaded.model.get();
  w.joints = detail::map_joints(m, joint_names, urdf_path);
  set_joint_losses(options);
  m->opt.timestep = dt;
  m->opt.integrator = integrator == Integrator::RK4 ? mjINT_RK4 : mjINT_EULER;
  for (int i = 0; i < 3; ++i) m->opt.gravity[i] = gravity(i);
  w.data.reset(mj_makeData(m));
  if (!w.data) throw std::runtime_error(urdf_path + ": MuJoCo could not allocate its data");
  const int n = static_cast<int>(joint_names.size());
  q_.setZero(n);
  qd_.setZero(n);
  reset(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n));
}

MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::set_joint_losses(const MujocoOptions& options) {
  Impl& w = *impl_;
  mjModel* m = w.loaded.model.get();
  const int n = static_cast<int>(w.joints.size());
  auto apply = [&](const Eigen::VectorXd& values, mjtNum* target, const char* what) {
    if (values.size() == 0) return;
    if (values.size() != n || !(values.array() >= 0.0).all() || !values.allFinite())
      throw std::invalid_argument("MujocoPlant: expected " + std::to_string(n) +
                                  " finite values >= 0 of joint " + what + ", got " +
                                  std::to_string(values.size()));
    for (int i = 0; i < n; ++i) target[w.joints[i].dof] = values(i);
  };
  apply(options.joint_damping, m->dof_damping, "damping");
  apply(options.joint_friction, m->dof_frictionloss, "friction");
}

int MujocoPlant::external_force_body(const std::string& body) const {
  return mj_name2id(impl_->loaded.model.get(), mjOBJ_BODY, body.c_str());
}

bool MujocoPlant::set_external_force(int body, const Eigen::Vector3d& force) {
  Impl& w = *impl_;
  if (body <= 0 || body >= w.loaded.model->nbody || !force.allFinite()) return false;
  // xfrc_applied acts at the body's centre of mass, in the world frame
  for (int i = 0; i < 3; ++i) w.data->xfrc_applied[6 * body + i] = force(i);
  return true;
}

void MujocoPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) {
  if (q.size() != dof() || qd.size() != dof())
    throw std::invalid_argument("MujocoPlant::reset: expected q and qd of size " +
                                std::to_string(dof()) + ", got " + std::to_string(q.size()) +
                                " and " + std::to_string(qd.size()));
  Impl& w = *impl_;
  const mjModel* m = w.loaded.model.get();
  mjData* d = w.data.get();
  mj_resetData(m, d);  // also clears external forces
  for (int i = 0; i < dof(); ++i) {
    d->qpos[w.joints[i].qpos] = q(i);
    d->qvel[w.joints[i].dof] = qd(i);
  }
  mj_forward(m, d);
  w.failed = false;
  read_state();
}

bool MujocoPlant::step(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt) {
  if (tau.size() != dof()) return false;
  Impl& w = *impl_;
  mjModel* m = w.loaded.model.get();
  mjData* d = w.data.get();
  if (w.failed) return true;  // the state stays NaN until reset()
  m->opt.timestep = dt;
  for (int i = 0; i < dof(); ++i) d->qfrc_applied[w.joints[i].dof] = tau(i);
  const int before = w.warnings();
  mj_step(m, d);
  if (w.warnings() != before) w.failed = true;
  read_state();
  return true;
}

void MujocoPlant::read_state() {
  const Impl& w = *impl_;
  if (w.failed) {
    q_.setConstant(std::numeric_limits<double>::quiet_NaN());
    qd_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  for (int i = 0; i < dof(); ++i) {
    q_(i) = w.data->qpos[w.joints[i].qpos];
    qd_(i) = w.data->qvel[w.joints[i].dof];
  }
}

double MujocoPlant::time() const { return impl_->data->time; }

}  // namespace hitrack
