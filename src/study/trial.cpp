#include "hitrack/study/trial.hpp"

#include <charconv>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "hitrack/study/error_channels.hpp"

namespace hitrack {

namespace {

// MuJoCo's and urdfdom's loaders are not documented as thread-safe: studies
// run trials on several threads, so building plants is serialised (the runs
// themselves are not).
std::mutex& build_mutex() {
  static std::mutex m;
  return m;
}

// A running maximum that starts at NaN (nothing seen) and takes a non-finite
// value as +inf, so a run that blew up reads as the worst one.
void raise_to(double& maximum, double value) {
  if (std::isnan(value)) value = std::numeric_limits<double>::infinity();
  if (!(maximum >= value)) maximum = value;
}

void require_size(const Eigen::VectorXd& v, int n, const char* what) {
  if (v.size() != n)
    throw std::invalid_argument(std::string("apply_trial: ") + what + " has " +
                                std::to_string(v.size()) + " entries, the model " +
                                std::to_string(n) + " joints");
}

// The shortest text that reads back as the same double (so that a written
// trial reproduces the run bit for bit, and 0.05 stays 0.05).
YAML::Node number(double x) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, x).ptr;
  return YAML::Node(std::string(text, end));
}

YAML::Node sequence(const Eigen::VectorXd& v) {
  YAML::Node s(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < v.size(); ++i) s.push_back(number(v(i)));
  s.SetStyle(YAML::EmitterStyle::Flow);
  return s;
}

YAML::Node disturbances_node(const LoopDisturbances& d) {
  YAML::Node n(YAML::NodeType::Map);
  if (d.actuation_delay > 0) n["actuation_delay"] = d.actuation_delay;
  if (d.noisy()) {
    n["measurement_noise"]["q"] = number(d.q_noise);
    n["measurement_noise"]["qd"] = number(d.qd_noise);
    n["measurement_noise"]["seed"] = d.noise_seed;
  }
  if (d.torque_limit.size() > 0) n["torque_limits"] = sequence(d.torque_limit);
  for (const ExternalPush& p : d.pushes) {
    YAML::Node push;
    push["body"] = p.body;
    push["force"] = sequence(p.force);
    push["start"] = number(p.start);
    push["duration"] = number(p.duration);
    n["pushes"].push_back(push);
  }
  return n;
}

}  // namespace

Scenario apply_trial(const Scenario& base, const TrialSpec& spec) {
  Scenario s = base;
  const int n = base.dof();
  if (spec.q0) {
    require_size(*spec.q0, n, "q0");
    s.q0 = *spec.q0;
  }
  if (spec.qd0) {
    require_size(*spec.qd0, n, "qd0");
    s.qd0 = *spec.qd0;
  }
  if (spec.integrator) s.integrator = *spec.integrator;
  if (spec.dt) s.simulation.dt = *spec.dt;
  if (spec.disturbances) s.simulation.disturbances = *spec.disturbances;
  if (spec.inertial_error) s.mujoco_options.inertial_error = *spec.inertial_error;
  if (spec.joint_damping) s.mujoco_options.joint_damping = *spec.joint_damping;
  if (spec.joint_friction) s.mujoco_options.joint_friction = *spec.joint_friction;
  return s;
}

TrialResult run_trial(const Scenario& base, const TrialSpec& spec, const TrialCriteria& criteria) {
  TrialResult out;
  out.spec = spec;
  try {
    const Scenario s = apply_trial(base, spec);
    std::unique_ptr<TrackingController> controller;
    std::unique_ptr<Plant> plant;
    {
      std::lock_guard<std::mutex> lock(build_mutex());
      controller = make_controller(s);
      plant = make_plant(s);
    }
    ErrorChannels channels(s, *controller, s.simulation.disturbances.noisy());
    out.channels = channels.names();
    out.deciding = channels.deciding();
    const std::size_t count = out.channels.size();
    out.figures.assign(count, ChannelFigures{});
    const double dt = s.simulation.dt, duration = s.simulation.duration;
    out.dt = dt;
    const std::vector<ExternalPush>& pushes = s.simulation.disturbances.pushes;
    const double push_start =
        pushes.empty() ? std::numeric_limits<double>::infinity() : pushes.front().start;
    const double push_end = pushes.empty() ? push_start : push_start + pushes.front().duration;
    std::vector<double> last_bad_after_push(count, -1.0);
    double last_bad = -1.0;  // the last step at which a deciding channel was not below tolerance
    bool window_violated = false;
    double last_t = 0.0;

    const StepObserver observer = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                      const TrackingController& c) {
      channels.evaluate(t, q, qd, c);
      last_t = t;
      for (std::size_t i = 0; i < count; ++i) {
        const double v = channels.values()(static_cast<Eigen::Index>(i));
        ChannelFigures& f = out.figures[i];
        const bool bad = !(v < criteria.tolerance);  // NaN counts as bad
        f.final = v;
        if (std::abs(t - criteria.settle_time) < 0.5 * dt) f.at_settle = v;
        if (t >= criteria.settle_time - 0.5 * dt) raise_to(f.max_after_settle, v);
        if (t >= push_start - 0.5 * dt) raise_to(f.push_peak, v);
        if (bad && t >= push_end - 0.5 * dt) last_bad_after_push[i] = t;
        if (bad && channels.deciding()[i]) {
          last_bad = t;
          if (t >= duration - criteria.final_window - 0.5 * dt) window_violated = true;
        }
      }
    };
    out.simulation = simulate(*controller, *plant, s.simulation, observer);
    out.converged = out.simulation.completed && !window_violated;
    if (out.converged) out.time_to_converge = last_bad < 0 ? 0.0 : last_bad + dt;
    if (!pushes.empty())
      for (std::size_t i = 0; i < count; ++i) {
        const double bad = last_bad_after_push[i];
        out.figures[i].push_recovery = bad < 0 ? 0.0
                                       : (!out.simulation.completed || bad >= last_t - 0.5 * dt)
                                           ? std::numeric_limits<double>::infinity()
                                           : bad + dt - push_end;
      }
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

std::string trial_yaml(const std::string& base_yaml, const TrialSpec& spec, const std::string& name,
                       const std::string& comment, const std::string& urdf) {
  YAML::Node root = YAML::Load(base_yaml);
  if (!root.IsMap()) throw std::invalid_argument("trial_yaml: the scenario is not a YAML map");
  root["name"] = name;
  if (!urdf.empty()) root["robot"]["urdf"] = urdf;
  if (spec.q0) root["initial"]["q"] = sequence(*spec.q0);
  if (spec.qd0) root["initial"]["qd"] = sequence(*spec.qd0);
  YAML::Node sim = root["simulation"];
  if (spec.integrator) sim["integrator"] = to_string(*spec.integrator);
  if (spec.dt) sim["dt"] = number(*spec.dt);
  if (spec.disturbances) {
    sim.remove("disturbances");
    const YAML::Node d = disturbances_node(*spec.disturbances);
    if (d.size() > 0) sim["disturbances"] = d;
  }
  if (spec.inertial_error) {
    sim["mujoco"].remove("inertial_error");
    if (spec.inertial_error->any()) {
      YAML::Node e = sim["mujoco"]["inertial_error"];
      e["mass_inertia"] = number(spec.inertial_error->mass_inertia);
      e["com_shift"] = number(spec.inertial_error->com_shift);
      e["seed"] = spec.inertial_error->seed;
    }
  }
  if (spec.joint_damping) sim["mujoco"]["joint_damping"] = sequence(*spec.joint_damping);
  if (spec.joint_friction) sim["mujoco"]["joint_friction"] = sequence(*spec.joint_friction);
  YAML::Emitter emitter;
  emitter << root;
  std::string text;
  if (!comment.empty()) {
    std::size_t begin = 0;
    while (begin <= comment.size()) {
      const std::size_t end = comment.find('\n', begin);
      text += "# " + comment.substr(begin, end == std::string::npos ? end : end - begin) + "\n";
      if (end == std::string::npos) break;
      begin = end + 1;
    }
  }
  return text + emitter.c_str() + "\n";
}

}  // namespace hitrack
