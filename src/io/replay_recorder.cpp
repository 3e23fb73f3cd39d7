#include "hitrack/io/replay_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hitrack/common/text_file.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "hitrack/tasks/joint_task.hpp"

namespace hitrack {

namespace {

using nlohmann::json;

json vector_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

json rotation_json(const Eigen::Matrix3d& R) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({R(i, 0), R(i, 1), R(i, 2)});
  return rows;
}

// NaN and ±inf are not JSON: null
json number_json(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// The joint trajectory q_d(t) the stack's references come from: that of the
// first reference mapped from one, or a joint task's over all joints.
std::shared_ptr<Reference> find_joint_reference(const Scenario& s) {
  for (const StackEntry& e : s.stack)
    if (const auto* mapped = dynamic_cast<const TaskMappedReference*>(e.reference.get()))
      return mapped->joint_trajectory().joint_reference();
  for (const StackEntry& e : s.stack)
    if (const auto* joint = dynamic_cast<const JointTask*>(e.task.get());
        joint && joint->dim() == s.dof() && e.reference->dim() == s.dof())
      return e.reference;
  return nullptr;
}

std::string xml_number(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

}  // namespace

std::string planar_arm_urdf(const PlanarArmParameters& p, const std::string& name) {
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<robot name=\"" << name << "\">\n";
  u << "  <material name=\"planar_link\"><color rgba=\"0.85 0.45 0.1 1\"/></material>\n";
  u << "  <link name=\"base\"><visual><geometry><cylinder radius=\"0.04\" length=\"0.02\"/>"
       "</geometry><material name=\"planar_link\"/></visual></link>\n";
  const int n = static_cast<int>(p.links.size());
  for (int k = 0; k < n; ++k) {
    const PlanarLink& link_parameters = p.links[k];
    const double l = link_parameters.length;
    const std::string link = "link" + std::to_string(k + 1);
    // the link's mass and inertia about z as in the planar model (the
    // out-of-plane moments, which planar motion never excites, set equal)
    const std::string izz = xml_number(link_parameters.inertia_zz);
    u << "  <link name=\"" << link << "\"><inertial><origin xyz=\""
      << xml_number(link_parameters.com_x) << " " << xml_number(link_parameters.com_y)
      << " 0\"/><mass value=\"" << xml_number(link_parameters.mass) << "\"/><inertia ixx=\"" << izz
      << "\" iyy=\"" << izz << "\" izz=\"" << izz
      << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial><visual><origin xyz=\""
      << xml_number(0.5 * l)
      << " 0 0\" rpy=\"0 1.5707963267948966 0\"/><geometry><cylinder radius=\"0.02\" length=\""
      << xml_number(l) << "\"/></geometry><material name=\"planar_link\"/></visual></link>\n";
    const std::string parent = k == 0 ? "base" : "link" + std::to_string(k);
    const double offset = k == 0 ? 0.0 : p.links[k - 1].length;
    u << "  <joint name=\"joint" << k + 1 << "\" type=\"continuous\"><parent link=\"" << parent
      << "\"/><child link=\"" << link << "\"/><origin xyz=\"" << xml_number(offset)
      << " 0 0\"/><axis xyz=\"0 0 1\"/></joint>\n";
  }
  u << "  <link name=\"ee\"/>\n  <joint name=\"ee_fixed\" type=\"fixed\"><parent link=\"link" << n
    << "\"/><child link=\"ee\"/><origin xyz=\"" << xml_number(p.links[n - 1].length)
    << " 0 0\"/></joint>\n</robot>\n";
  return u.str();
}

ReplayRecorder::ReplayRecorder(const Scenario& scenario)
    : scenario_(scenario), kinematics_(scenario.model->clone()) {
  if (scenario.robot.kind == RobotDescription::Kind::Planar) {
    urdf_ = planar_arm_urdf(scenario.robot.planar, scenario.name);
    base_ = "base";
    tip_ = "ee";
  } else {
    try {
      urdf_ = read_text_file(scenario.robot.urdf_path, "URDF file");
    } catch (const std::exception& e) {
      throw ScenarioError(scenario.source, "robot.urdf", e.what());
    }
    base_ = scenario.robot.base;
    tip_ = scenario.robot.tip;
  }
  tip_frame_ = kinematics_->find_frame(tip_);
  kinematics_->request_frame(tip_frame_);
  joint_reference_ = find_joint_reference(scenario);
  for (const StackEntry& e : scenario.stack) {
    task_names_.push_back(e.task->name());
    task_types_.push_back(e.task->type());
    task_dims_.push_back(e.task->dim());
  }
}

ReplayRecorder::~ReplayRecorder() = default;

void ReplayRecorder::record(double t, const Eigen::VectorXd& q,
                            const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  const StackLayout& layout = controller.layout();
  Step s{t, q, d.tau, {}, {}, d.ranks};
  for (int i = 0; i < layout.count(); ++i) {
    s.error.push_back(d.error.segment(layout.offsets[i], layout.dims[i]).norm());
    const auto* gated = dynamic_cast<const GatedTask*>(controller.stack()[i].task.get());
    s.gate.push_back(gated ? gated->coefficient() : std::numeric_limits<double>::quiet_NaN());
  }
  steps_.push_back(std::move(s));
}

std::vector<int> ReplayRecorder::sample_indices() const {
  const int count = static_cast<int>(steps_.size());
  std::set<int> samples;
  const int stride = std::max(1, (count + kMaxSamples - 1) / kMaxSamples);
  for (int k = 0; k < count; k += stride) samples.insert(k);
  if (count > 0) samples.insert(count - 1);
  // the steps where a rank or a gate changes, and the step before: the
  // replay shows both sides of every event
  for (int k = 1; k < count; ++k)
    for (size_t i = 0; i < task_names_.size(); ++i)
      if (steps_[k].rank[i] != steps_[k - 1].rank[i] ||
          (std::isfinite(steps_[k].gate[i]) && steps_[k].gate[i] != steps_[k - 1].gate[i])) {
        samples.insert(k - 1);
        samples.insert(k);
      }
  return {samples.begin(), samples.end()};
}

void ReplayRecorder::write(const std::filesystem::path& file, const RunOutcome& outcome) const {
  const std::vector<int> samples = sample_indices();
  const int n = scenario_.dof();
  json j;
  j["format"] = "hitrack-replay-1";
  j["scenario"] = scenario_.name;
  j["description"] = scenario_.description;
  j["controller"] = outcome.controller;
  j["law"] = outcome.law;
  j["plant"] = outcome.plant;
  j["urdf"] = urdf_;
  j["base"] = base_;
  j["tip"] = tip_;
  j["joint_names"] = scenario_.model->joint_names();
  json t = json::array(), q = json::array(), tau = json::array(), ee = json::array();
  json q_desired = joint_reference_ ? json::array() : json(nullptr);
  json ee_desired = joint_reference_ ? json::array() : json(nullptr);
  Eigen::VectorXd x(n), xd(n), xdd(n);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  for (int k : samples) {
    const Step& s = steps_[k];
    t.push_back(s.t);
    q.push_back(vector_json(s.q));
    tau.push_back(vector_json(s.tau));
    kinematics_->update_kinematics(s.q, zero);
    ee.push_back(vector_json(kinematics_->frame(tip_frame_).pose.translation()));
    if (joint_reference_) {
      joint_reference_->evaluate(s.t, x, xd, xdd);
      q_desired.push_back(vector_json(x));
      kinematics_->update_kinematics(x, zero);
      ee_desired.push_back(vector_json(kinematics_->frame(tip_frame_).pose.translation()));
    }
  }
  j["t"] = t;
  j["q"] = q;
  j["q_desired"] = q_desired;
  j["ee"] = ee;
  j["ee_desired"] = ee_desired;
  j["tau"] = tau;
  json tasks = json::array(), events = json::array();
  for (size_t i = 0; i < task_names_.size(); ++i) {
    json error = json::array(), rank = json::array(), gate = json::array();
    const bool gated = !steps_.empty() && std::isfinite(steps_.front().gate[i]);
    for (int k : samples) {
      error.push_back(number_json(steps_[k].error[i]));
      rank.push_back(steps_[k].rank[i]);
      if (gated) gate.push_back(steps_[k].gate[i]);
    }
    tasks.push_back({{"name", task_names_[i]},
                     {"type", task_types_[i]},
                     {"dim", task_dims_[i]},
                     {"error", error},
                     {"rank", rank},
                     {"gate", gated ? gate : json(nullptr)}});
  }
  j["tasks"] = tasks;
  // events in time order: rank changes and gate switches between consecutive
  // steps (at the later one), then an early stop
  for (size_t k = 1; k < steps_.size(); ++k)
    for (size_t i = 0; i < task_names_.size(); ++i) {
      const Step &a = steps_[k - 1], &b = steps_[k];
      if (a.rank[i] != b.rank[i])
        events.push_back({{"t", b.t},
                          {"kind", "rank"},
                          {"task", task_names_[i]},
                          {"from", a.rank[i]},
                          {"to", b.rank[i]},
                          {"label", task_names_[i] + ": rank " + std::to_string(a.rank[i]) +
                                        " -> " + std::to_string(b.rank[i])}});
      if (std::isfinite(b.gate[i]) && a.gate[i] != b.gate[i])
        events.push_back(
            {{"t", b.t},
             {"kind", "gate"},
             {"task", task_names_[i]},
             {"from", a.gate[i]},
             {"to", b.gate[i]},
             {"label", task_names_[i] + ": gate " + (b.gate[i] > 0.5 ? "on" : "off")}});
    }
  const SimulationResult& r = outcome.simulation;
  if (!r.completed && r.stopped_at)
    events.push_back({{"t", *r.stopped_at},
                      {"kind", "stop"},
                      {"task", nullptr},
                      {"from", nullptr},
                      {"to", nullptr},
                      {"label", "stopped: " + r.stop_reason}});
  j["events"] = events;
  // the tip's pose from this library's model at five sample times
  json checks = json::array();
  if (!samples.empty())
    for (int c = 0; c < 5; ++c) {
      const int k = samples[(samples.size() - 1) * c / 4];
      const Step& s = steps_[k];
      kinematics_->update_kinematics(s.q, zero);
      const Eigen::Isometry3d& pose = kinematics_->frame(tip_frame_).pose;
      checks.push_back({{"t", s.t},
                        {"q", vector_json(s.q)},
                        {"position", vector_json(pose.translation())},
                        {"rotation", rotation_json(pose.linear())}});
    }
  j["checks"] = checks;
  j["stopped_at"] = r.stopped_at ? json(*r.stopped_at) : json(nullptr);
  j["stop_reason"] = r.completed ? json(nullptr) : json(r.stop_reason);
  std::ofstream out(file);
  out << j.dump() << '\n';
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace hitrack
