#include "hitrack/io/run_recorder.hpp"

#include "hitrack/math/orientation_error.hpp"
#include "hitrack/tasks/gated_task.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/position_task.hpp"

namespace hitrack {

namespace {

// Appends a number; returns false if it is not finite.
bool append_number(std::string& row, double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, ",%.10g", x);
  row += buffer;
  return std::isfinite(x);
}

bool append_vector(std::string& row, const Eigen::VectorXd& v, int offset, int size) {
  bool finite = true;
  for (int k = 0; k < size; ++k) {
    const double x = offset + k < v.size() ? v[offset + k] : std::nan("");
    finite = append_number(row, x) && finite;
  }
  return finite;
}

// JSON null for a non-finite number (NaN means "never measured" here).
nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

RunRecorder::RunRecorder(const std::filesystem::path& directory, const Scenario& scenario,
                         int log_every)
    : directory_(directory), log_every_(log_every < 1 ? 1 : log_every) {
  const std::filesystem::path path = directory / "log.csv";
  log_ = std::fopen(path.c_str(), "w");
  if (!log_)
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  const int n = scenario.dof();
  columns_.push_back("t");
  for (const char* prefix : {"q", "qd", "tau"})
    for (int j = 1; j <= n; ++j) columns_.push_back(prefix + std::to_string(j));
  for (size_t i = 0; i < scenario.stack.size(); ++i) {
    const std::string task = "task" + std::to_string(i + 1) + ".";
    const int m = scenario.stack[i].task->dim();
    for (int k = 1; k <= m; ++k) columns_.push_back(task + "x" + std::to_string(k));
    for (int k = 1; k <= m; ++k) columns_.push_back(task + "xd" + std::to_string(k));
    columns_.push_back(task + "error");
    columns_.push_back(task + "rank");
    // the gate coefficient (β or b of Section VII) of gated tasks
    const bool gated = dynamic_cast<const GatedTask*>(scenario.stack[i].task.get()) != nullptr;
    gated_.push_back(gated);
    if (gated) columns_.push_back(task + "gate");
  }
  // chart-free errors of Fig. 7 and the frame's path (scenario `metrics`)
  if (scenario.metrics.enabled) {
    metrics_ = &scenario.metrics;
    for (const char* c : {"e_O", "e_p", "e_q", "p_x", "p_y", "p_z", "pd_x", "pd_y", "pd_z"})
      columns_.push_back(c);
  }
  for (const char* c : {"s_norm", "status", "finite"}) columns_.push_back(c);
  std::string header;
  for (size_t c = 0; c < columns_.size(); ++c) header += (c ? "," : "") + columns_[c];
  header += '\n';
  std::fputs(header.c_str(), log_);
}

RunRecorder::~RunRecorder() {
  if (log_) std::fclose(log_);
}

void RunRecorder::record(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                         const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  const StackLayout& layout = controller.layout();
  const int n = static_cast<int>(q.size());
  pending_.clear();
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", t);
  pending_ += buffer;
  bool finite = std::isfinite(t);
  finite = append_vector(pending_, q, 0, n) && finite;
  finite = append_vector(pending_, qd, 0, n) && finite;
  finite = append_vector(pending_, d.tau, 0, n) && finite;
  for (int i = 0; i < layout.count(); ++i) {
    const int offset = layout.offsets[i], m = layout.dims[i];
    finite = append_vector(pending_, d.x, offset, m) && finite;
    finite = append_vector(pending_, d.x_desired, offset, m) && finite;
    const double e =
        d.error.size() == layout.total ? d.error.segment(offset, m).norm() : std::nan("");
    finite = append_number(pending_, e) && finite;
    const int rank = i < static_cast<int>(d.ranks.size()) ? d.ranks[i] : -1;
    pending_ += "," + std::to_string(rank);
    if (i < static_cast<int>(gated_.size()) && gated_[i]) {
      const auto& g = static_cast<const GatedTask&>(*controller.stack()[i].task);
      pending_ += g.coefficient() != 0.0 ? ",1" : ",0";
    }
  }
  if (metrics_) {
    const FrameKinematics& frame = controller.model().frame(metrics_->frame_index);
    FrameSample desired;
    metrics_->path->evaluate(t, desired);
    const Eigen::Vector3d p = frame.pose.translation();
    double e_q = std::nan("");
    if (metrics_->posture_task >= 0 && d.x_desired.size() == layout.total)
      e_q = (q - d.x_desired.segment(layout.offsets[metrics_->posture_task], n)).norm();
    finite =
        append_number(pending_, orientation_error(frame.pose.linear(), desired.rotation).norm()) &&
        finite;
    finite = append_number(pending_, (p - desired.position).norm()) && finite;
    append_number(pending_, e_q);  // NaN without a posture task, not an error
    for (int k = 0; k < 3; ++k) finite = append_number(pending_, p[k]) && finite;
    for (int k = 0; k < 3; ++k) finite = append_number(pending_, desired.position[k]) && finite;
  }
  finite = append_number(pending_, d.s.size() ? d.s.norm() : 0.0) && finite;
  pending_ += ",";
  pending_ += to_string(d.status);
  pending_ += finite ? ",1\n" : ",0\n";
  pending_written_ = false;
  if (steps_seen_ % log_every_ == 0) write_pending();
  ++steps_seen_;
}

void RunRecorder::write_pending() {
  if (pending_written_ || !log_) return;
  std::fputs(pending_.c_str(), log_);
  pending_written_ = true;
  ++rows_written_;
}

StepObserver RunRecorder::observer() {
  return [this](double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                const TrackingController& c) { record(t, q, qd, c); };
}

void RunRecorder::finish(const Scenario& scenario, const RunOutcome& outcome) {
  write_pending();
  if (log_) {
    const bool ok = std::fflush(log_) == 0 && !std::ferror(log_);
    std::fclose(log_);
    log_ = nullptr;
    if (!ok) throw std::runtime_error("cannot write " + (directory_ / "log.csv").string());
  }
  const std::filesystem::path path = directory_ / "summary.json";
  std::ofstream out(path);
  out << summary_json(scenario, outcome) << '\n';
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string summary_json(const Scenario& scenario, const RunOutcome& outcome) {
  using nlohmann::json;
  const SimulationResult& r = outcome.simulation;
  json j;
  j["scenario"] = outcome.scenario;
  j["description"] = scenario.description;
  j["source"] = scenario.source;
  j["controller"] = outcome.controller;
  j["law"] = outcome.law;
  j["plant"] = outcome.plant;
  j["integrator"] = outcome.integrator;
  j["svd_threshold"] = outcome.svd_threshold;
  j["completed"] = r.completed;
  j["stopped_at"] = r.stopped_at ? json(*r.stopped_at) : json(nullptr);
  j["diverged_at"] = (r.stopped_at && r.diverged) ? json(*r.stopped_at) : json(nullptr);
  j["stop_reason"] = r.stop_reason.empty() ? json(nullptr) : json(r.stop_reason);
  j["dt"] = scenario.simulation.dt;
  j["duration"] = scenario.simulation.duration;
  j["steps"] = r.steps;
  j["max_abs_tau"] = number_or_null(r.max_abs_tau);
  j["wall_seconds"] = outcome.wall_seconds;

  json robot;
  robot["backend"] = scenario.model->backend();
  robot["dof"] = scenario.model->dof();
  robot["joint_names"] = scenario.model->joint_names();
  if (scenario.robot.kind == RobotDescription::Kind::Planar) {
    std::vector<double> lengths;
    for (const PlanarLink& l : scenario.robot.planar.links) lengths.push_back(l.length);
    robot["link_lengths"] = lengths;
  } else {
    robot["urdf"] = scenario.robot.urdf_path;
    robot["base"] = scenario.robot.base;
    robot["tip"] = scenario.robot.tip;
  }
  j["robot"] = robot;

  json tasks = json::array();
  for (size_t i = 0; i < outcome.tasks.size(); ++i) {
    const TaskStatistics& s = outcome.tasks[i];
    json t;
    t["name"] = s.name;
    t["type"] = s.type;
    t["dim"] = s.dim;
    if (i < scenario.reference_descriptions.size())
      t["reference"] = scenario.reference_descriptions[i];
    // position tasks say where they act, for plots of the end-effector path
    if (i < scenario.stack.size()) {
      if (const auto* p = dynamic_cast<const PositionTask*>(scenario.stack[i].task.get())) {
        t["frame"] = scenario.model->frame_name(p->frame());
        t["components"] = p->components();
      }
      // bound tasks give their bounds, for plots of the rows against them
      if (const auto* b = dynamic_cast<const BoundTask*>(scenario.stack[i].task.get())) {
        json lower = json::array(), upper = json::array();
        for (int a = 0; a < b->dim(); ++a) {
          lower.push_back(number_or_null(b->lower()(a)));
          upper.push_back(number_or_null(b->upper()(a)));
        }
        t["lower"] = lower;
        t["upper"] = upper;
        t["stop_margin"] = b->settings().stop_margin;
      }
    }
    t["final_error"] = number_or_null(s.final_error);
    t["max_error"] = number_or_null(s.max_error);
    t["rank_changes"] = s.rank_changes;
    t["min_rank"] = s.min_rank;
    t["final_rank"] = s.final_rank;
    t["closest_singular_value_to_threshold"] =
        number_or_null(s.closest_singular_value_to_threshold);
    tasks.push_back(t);
  }
  j["tasks"] = tasks;

  // chart-free errors (Fig. 7), gate switches, joint-limit margin
  const RunMetrics& m = outcome.metrics;
  auto norm_json = [](const ErrorNormStatistics& e) {
    json x;
    x["at_1s"] = number_or_null(e.at_1s);
    x["at_3s"] = number_or_null(e.at_3s);
    x["final"] = number_or_null(e.final);
    x["max_after_3s"] = number_or_null(e.max_after_3s);
    return x;
  };
  if (m.enabled) {
    json metrics;
    metrics["frame"] = scenario.metrics.frame;
    metrics["path"] = scenario.metrics.path_name;
    metrics["posture_task"] = scenario.metrics.posture_task >= 0
                                  ? json(scenario.stack[scenario.metrics.posture_task].task->name())
                                  : json(nullptr);
    metrics["e_O"] = norm_json(m.e_O);
    metrics["e_p"] = norm_json(m.e_p);
    metrics["e_q"] = norm_json(m.e_q);
    j["metrics"] = metrics;
  } else {
    j["metrics"] = nullptr;
  }
  json switches;
  json gates = json::object();
  for (const GateStatistics& g : m.gates) {
    json x;
    x["count"] = g.switches;
    x["max_tau_jump"] = number_or_null(g.max_tau_jump);
    x["max_tau_jump_time"] = number_or_null(g.max_tau_jump_time);
    gates[g.task] = x;
  }
  switches["gates"] = gates;
  switches["max_tau_jump_at_switch"] = number_or_null(m.max_tau_jump_at_switch);
  switches["max_tau_jump_elsewhere"] = number_or_null(m.max_tau_jump_elsewhere);
  switches["max_tau_jump_at_bound_switch"] = number_or_null(m.max_tau_jump_at_bound_switch);
  j["switches"] = switches;
  json bounds = json::object();
  for (const BoundStatistics& b : m.bounds) {
    json x;
    x["activations"] = b.activations;
    x["releases"] = b.releases;
    x["active_time"] = b.active_time;
    x["min_margin"] = number_or_null(b.min_margin);
    x["min_margin_time"] = number_or_null(b.min_margin_time);
    x["max_tau_jump"] = number_or_null(b.max_tau_jump);
    x["max_tau_jump_time"] = number_or_null(b.max_tau_jump_time);
    bounds[b.task] = x;
  }
  j["bounds"] = bounds;
  json limits;
  const TorqueLimitStatistics& tl = m.torque_limits;
  limits["mode"] = to_string(scenario.controller_settings.torque_limit_mode);
  limits["exceeded_steps"] = tl.exceeded_steps;
  limits["scaled_steps"] = tl.scaled_steps;
  limits["clipped_steps"] = tl.clipped_steps;
  limits["max_excess"] = tl.max_excess;
  limits["highest_scaled_level"] = tl.highest_scaled_level;
  j["torque_limits"] = limits;
  json margin;
  margin["min"] = number_or_null(m.min_joint_limit_margin);
  margin["joint"] = m.min_margin_joint >= 0
                        ? json(scenario.model->joint_names()[m.min_margin_joint])
                        : json(nullptr);
  margin["time"] = number_or_null(m.min_margin_time);
  j["joint_limit_margin"] = margin;
  json ik = json::object();
  for (const auto& kv : scenario.ik_trajectories) {
    json x;
    x["max_position_error"] = kv.second.max_position_error;
    x["max_orientation_error"] = kv.second.max_orientation_error;
    x["min_joint_limit_margin"] = number_or_null(kv.second.min_joint_limit_margin);
    x["samples"] = kv.second.trajectory->times().size();
    ik[kv.first] = x;
  }
  j["ik_trajectories"] = ik;
  j["warnings"] = outcome.warnings;
  j["log"] = "log.csv";
  return j.dump(2);
}

}  // namespace hitrack
