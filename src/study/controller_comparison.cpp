#include "hitrack/study/controller_comparison.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/gated_task.hpp"

namespace hitrack {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A running maximum that also replaces the initial NaN.
void raise(double& max, double& when, double value, double t) {
  if (!(max >= value)) {
    max = value;
    when = t;
  }
}

}  // namespace

// ------------------------------------------------------------------ OffsetReference

OffsetReference::OffsetReference(std::shared_ptr<Reference> inner, Eigen::VectorXd offset)
    : Reference(inner ? inner->dim() : 1), inner_(std::move(inner)), offset_(std::move(offset)) {
  if (!inner_) throw std::invalid_argument("OffsetReference: no reference to offset");
  if (offset_.size() != inner_->dim())
    throw std::invalid_argument("OffsetReference: an offset of size " +
                                std::to_string(offset_.size()) + " for a reference of dimension " +
                                std::to_string(inner_->dim()));
  if (!offset_.allFinite())
    throw std::invalid_argument("OffsetReference: the offset is not finite");
}

OffsetReference::OffsetReference(std::shared_ptr<Reference> inner, double offset)
    : OffsetReference(inner, Eigen::VectorXd::Constant(inner ? inner->dim() : 1, offset)) {}

void OffsetReference::evaluate(double t, Eigen::Ref<Eigen::VectorXd> x,
                               Eigen::Ref<Eigen::VectorXd> xd, Eigen::Ref<Eigen::VectorXd> xdd) {
  inner_->evaluate(t, x, xd, xdd);
  x += offset_;
}

// ------------------------------------------------------------------ PriorityLeakageProbe

PriorityLeakageProbe::PriorityLeakageProbe(const std::vector<StackEntry>& stack,
                                           const InstanceFactory& factory,
                                           const LeakageOptions& options)
    : options_(options) {
  if (!(options_.offset != 0.0) || !std::isfinite(options_.offset))
    throw std::invalid_argument("the leakage offset must be finite and non-zero, got " +
                                std::to_string(options_.offset));
  if (options_.every < 1)
    throw std::invalid_argument("the leakage sampling must be >= 1 step, got " +
                                std::to_string(options_.every));
  const int r = static_cast<int>(stack.size());
  levels_.assign(r, LevelLeakage{});
  instances_.resize(r);
  last_ = Eigen::VectorXd::Constant(r, kNaN);
  last_full_rank_.assign(r, 0);
  int n = 0, widest = 1;
  for (int i = 0; i < r; ++i) {
    widest = std::max(widest, stack[i].task->dim());
    // something below to offset: a level with a reference (bound tasks have none)
    bool below = false;
    for (int j = i + 1; j < r; ++j) below = below || stack[j].reference != nullptr;
    if (!below) continue;
    levels_[i].measured = true;
    std::unique_ptr<TrackingController> c = factory(i);
    if (!c)
      throw std::invalid_argument("the factory gave no controller for level " +
                                  std::to_string(i + 1));
    const std::vector<StackEntry>& own = c->stack();
    bool fits = static_cast<int>(own.size()) == r;
    for (int j = 0; fits && j < r; ++j) fits = own[j].task->dim() == stack[j].task->dim();
    if (!fits)
      throw std::invalid_argument("controller '" + c->name() +
                                  "': a second instance has another stack than the run's");
    for (int j = i + 1; j < r; ++j) {
      if (!own[j].reference) continue;
      const UpdateStatus s =
          c->set_reference(j, std::make_shared<OffsetReference>(own[j].reference, options_.offset));
      if (s != UpdateStatus::ok)
        throw std::invalid_argument("controller '" + c->name() + "' does not accept a replaced " +
                                    "reference for task '" + own[j].task->name() + "' (level " +
                                    std::to_string(j + 1) + "): " + to_string(s));
    }
    n = c->model().dof();
    instances_[i] = std::move(c);
  }
  inertia_llt_ = Eigen::LLT<Eigen::MatrixXd>(std::max(n, 1));
  tau_other_.setZero(n);
  dtau_.setZero(n);
  dq_acc_.setZero(n);
  da_.setZero(widest);
}

int PriorityLeakageProbe::instances() const {
  int k = 0;
  for (const auto& c : instances_) k += c != nullptr;
  return k;
}

bool PriorityLeakageProbe::full_rank(const TrackingController& c, int level) const {
  const Task& task = *c.stack()[level].task;
  int asked = task.dim();
  if (!c.enabled(level)) {
    asked = 0;
  } else if (const auto* b = dynamic_cast<const BoundTask*>(&task)) {
    asked = b->active_count();
  } else if (const auto* g = dynamic_cast<const GatedTask*>(&task)) {
    if (g->coefficient() == 0.0) asked = 0;
  }
  // and none of those rows damped or dropped: no singular value below the
  // threshold (a damped decomposition counts its damped directions in its
  // rank, the truncated one reports 0 here whenever its rank is full)
  const ControllerDiagnostics& d = c.diagnostics();
  return level < static_cast<int>(d.ranks.size()) && d.ranks[level] == asked &&
         (asked == 0 || d.largest_discarded[level] == 0.0);
}

bool PriorityLeakageProbe::same_active_rows(const TrackingController& a,
                                            const TrackingController& b, int level) const {
  const auto* x = dynamic_cast<const BoundTask*>(a.stack()[level].task.get());
  const auto* y = dynamic_cast<const BoundTask*>(b.stack()[level].task.get());
  if (!x || !y) return true;
  for (int row = 0; row < x->dim(); ++row)
    if (x->active(row) != y->active(row)) return false;
  return true;
}

void PriorityLeakageProbe::observe(double t, const TrackingController& primary, long step) {
  last_.setConstant(kNaN);
  std::fill(last_full_rank_.begin(), last_full_rank_.end(), 0);
  if (step % options_.every != 0) return;
  const ControllerDiagnostics& d = primary.diagnostics();
  const bool primary_usable = usable(d.status) && d.tau.size() == tau_other_.size();
  if (primary_usable) inertia_llt_.compute(primary.model().inertia());
  const bool solvable = primary_usable && inertia_llt_.info() == Eigen::Success;
  // the state the primary stepped at (its measurement, noise included)
  const Eigen::VectorXd& q = primary.model().q();
  const Eigen::VectorXd& qd = primary.model().qd();
  const int r = static_cast<int>(levels_.size());
  const StackLayout& layout = primary.layout();
  for (int i = 0; i < r; ++i) {
    if (!instances_[i]) continue;
    LevelLeakage& L = levels_[i];
    // a level switched off has no priority (and J_i is not what the
    // controller uses for it): not compared
    if (!solvable || !primary.enabled(i)) {
      ++L.skipped_steps;
      continue;
    }
    TrackingController& c = *instances_[i];
    const auto start = std::chrono::steady_clock::now();
    const StepStatus s = c.step(t, q, qd, tau_other_);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++instance_steps_;
    if (!usable(s)) {
      ++L.skipped_steps;
      continue;
    }
    // Δa_i = J_i M⁻¹ (τ − τ′), J_i and M of the primary at q
    dtau_ = d.tau;
    dtau_ -= tau_other_;
    dq_acc_ = dtau_;
    inertia_llt_.solveInPlace(dq_acc_);
    const int mi = layout.dims[i];
    da_.head(mi).noalias() = primary.stack()[i].task->jacobian() * dq_acc_;
    const double value = da_.head(mi).norm();
    last_(i) = value;
    ++L.steps;
    raise(L.max, L.max_time, value, t);
    bool full = true;
    for (int j = 0; full && j <= i; ++j)
      full = full_rank(primary, j) && full_rank(c, j) && same_active_rows(primary, c, j);
    if (!full) continue;
    last_full_rank_[i] = 1;
    ++L.full_rank_steps;
    raise(L.max_full_rank, L.max_full_rank_time, value, t);
  }
}

// ------------------------------------------------------------------ ControllerRunTracker

ControllerRunTracker::ControllerRunTracker(const Scenario& scenario, const std::string& name,
                                           const ComparisonOptions& options)
    : scenario_(scenario), options_(options) {
  std::unique_ptr<TrackingController> sample = make_controller(scenario, name);
  run_.name = name;
  run_.controller = sample->name();
  run_.law = sample->law_name();
  for (int i = 0; i < static_cast<int>(sample->stack().size()); ++i) {
    const Task& task = *sample->stack()[i].task;
    TaskComparison t;
    t.level = i;
    t.name = task.name();
    t.type = task.type();
    t.dim = task.dim();
    run_.tasks.push_back(t);
  }
  tau_previous_.setZero(sample->model().dof());
  if (!options_.leakage.enabled) return;
  try {
    probe_ = std::make_unique<PriorityLeakageProbe>(
        sample->stack(), [&scenario, name](int) { return make_controller(scenario, name); },
        options_.leakage);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(
        scenario.source, "controller",
        "cannot measure the priority leakage of controller '" + name + "': " + e.what());
  }
  if (options_.record_series) {
    const std::size_t r = run_.tasks.size();
    run_.series.value.resize(r);
    run_.series.full_rank.resize(r);
  }
}

void ControllerRunTracker::observe(double t, const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  const StackLayout& layout = controller.layout();
  if (usable(d.status) && d.tau.size() == tau_previous_.size()) {
    run_.max_abs_tau = std::max(run_.max_abs_tau, d.tau.cwiseAbs().maxCoeff());
    if (has_previous_)
      raise(run_.max_tau_step, run_.max_tau_step_time,
            (d.tau - tau_previous_).cwiseAbs().maxCoeff(), t);
    tau_previous_ = d.tau;
    has_previous_ = true;
  }
  const double dt = scenario_.simulation.dt;
  for (int i = 0; i < layout.count() && i < static_cast<int>(run_.tasks.size()); ++i) {
    TaskComparison& task = run_.tasks[i];
    const double e = d.error.size() == layout.total
                         ? d.error.segment(layout.offsets[i], layout.dims[i]).norm()
                         : kNaN;
    if (std::isfinite(e)) {
      task.final_error = e;
      if (!(task.max_error >= e)) task.max_error = e;
    }
    if (!(e <= options_.error_threshold)) task.time_above_threshold += dt;
  }
  if (probe_) {
    probe_->observe(t, controller, step_);
    if (options_.record_series && step_ % options_.leakage.every == 0) {
      run_.series.t.push_back(t);
      for (std::size_t i = 0; i < run_.series.value.size(); ++i) {
        run_.series.value[i].push_back(probe_->last()(static_cast<int>(i)));
        run_.series.full_rank[i].push_back(probe_->last_full_rank()[i]);
      }
    }
  }
  ++step_;
}

StepObserver ControllerRunTracker::observer() {
  return [this](double t, const Eigen::VectorXd&, const Eigen::VectorXd&,
                const TrackingController& c) { observe(t, c); };
}

ControllerRun ControllerRunTracker::finish(const RunOutcome& outcome) const {
  ControllerRun run = run_;
  const SimulationResult& r = outcome.simulation;
  run.completed = r.completed;
  run.stop_reason = r.stop_reason;
  run.stopped_at = r.stopped_at;
  run.steps = r.steps;
  if (probe_) {
    run.leakage_seconds = probe_->seconds();
    if (probe_->instance_steps() > 0)
      run.step_microseconds =
          1e6 * probe_->seconds() / static_cast<double>(probe_->instance_steps());
    for (std::size_t i = 0; i < run.tasks.size(); ++i) run.tasks[i].leakage = probe_->levels()[i];
  }
  run.wall_seconds = std::max(0.0, outcome.wall_seconds - run.leakage_seconds);
  return run;
}

// ------------------------------------------------------------------ running

void check_comparison(const Scenario& scenario, const std::vector<std::string>& names,
                      const ComparisonOptions& options) {
  if (names.empty())
    throw ScenarioError(scenario.source, "controllers", "no controller to compare");
  std::set<std::string> seen;
  for (const std::string& name : names) {
    // make_controller() reads "" as the scenario's own controller: here every
    // name is explicit (it also names the run's folder)
    if (name.empty())
      throw ScenarioError(scenario.source, "controllers", "an empty controller name in the list");
    if (!seen.insert(name).second)
      throw ScenarioError(scenario.source, "controllers",
                          "controller '" + name + "' is listed twice");
    // builds the controller and its leakage instances, as the run will
    ControllerRunTracker trial(scenario, name, options);
  }
}

ControllerComparison compare_controllers(const Scenario& scenario,
                                         const std::vector<std::string>& names,
                                         const ComparisonOptions& options,
                                         const ComparisonRunner& runner) {
  check_comparison(scenario, names, options);
  ControllerComparison out;
  out.scenario = scenario.name;
  out.source = scenario.source;
  out.duration = scenario.simulation.duration;
  out.dt = scenario.simulation.dt;
  out.options = options;
  for (const std::string& name : names) {
    ControllerRunTracker tracker(scenario, name, options);
    RunOptions run;
    run.controller = name;
    run.observer = tracker.observer();
    const RunOutcome outcome = runner ? runner(scenario, run) : run_scenario(scenario, run);
    out.controllers.push_back(tracker.finish(outcome));
  }
  return out;
}

// ------------------------------------------------------------------ tables

namespace {

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

std::string format(const char* pattern, double x) {
  if (std::isnan(x)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, x);
  return buffer;
}

// A CSV field: quoted when it holds a separator, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A Markdown cell: "–" for a missing number.
std::string md_number(double x, const char* pattern = "%.3g") {
  return std::isfinite(x) ? format(pattern, x) : std::string("–");
}

std::string md_text(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string outcome_text(const ControllerRun& c) {
  if (c.completed) return "completed";
  return "stopped at t = " + (c.stopped_at ? format("%.3f", *c.stopped_at) : std::string("?")) +
         " s (" + c.stop_reason + ")";
}

}  // namespace

std::string comparison_json(const ControllerComparison& comparison) {
  using nlohmann::json;
  const ComparisonOptions& o = comparison.options;
  json j;
  j["scenario"] = comparison.scenario;
  j["source"] = comparison.source;
  j["duration"] = comparison.duration;
  j["dt"] = comparison.dt;
  j["error_threshold"] = o.error_threshold;
  j["leakage"] = {{"enabled", o.leakage.enabled},
                  {"offset", o.leakage.offset},
                  {"every", o.leakage.every},
                  {"units", "task acceleration (task units / s^2)"}};
  j["controllers"] = json::array();
  for (const ControllerRun& c : comparison.controllers) {
    json e;
    e["name"] = c.name;
    e["controller"] = c.controller;
    e["law"] = c.law;
    e["completed"] = c.completed;
    e["stop_reason"] = c.completed ? json(nullptr) : json(c.stop_reason);
    e["stopped_at"] = c.stopped_at ? json(*c.stopped_at) : json(nullptr);
    e["steps"] = c.steps;
    e["max_abs_tau"] = number_or_null(c.max_abs_tau);
    e["max_tau_step"] = number_or_null(c.max_tau_step);
    e["max_tau_step_time"] = number_or_null(c.max_tau_step_time);
    e["wall_seconds"] = c.wall_seconds;
    e["leakage_seconds"] = c.leakage_seconds;
    e["step_microseconds"] = number_or_null(c.step_microseconds);
    e["tasks"] = json::array();
    for (const TaskComparison& t : c.tasks) {
      const LevelLeakage& L = t.leakage;
      json tj;
      tj["level"] = t.level;
      tj["name"] = t.name;
      tj["type"] = t.type;
      tj["dim"] = t.dim;
      tj["max_error"] = number_or_null(t.max_error);
      tj["final_error"] = number_or_null(t.final_error);
      tj["time_above_threshold"] = t.time_above_threshold;
      if (!o.leakage.enabled || !L.measured) {
        tj["leakage"] = nullptr;
      } else {
        tj["leakage"] = {{"max", number_or_null(L.max)},
                         {"max_time", number_or_null(L.max_time)},
                         {"max_full_rank", number_or_null(L.max_full_rank)},
                         {"max_full_rank_time", number_or_null(L.max_full_rank_time)},
                         {"steps", L.steps},
                         {"full_rank_steps", L.full_rank_steps},
                         {"skipped_steps", L.skipped_steps}};
      }
      e["tasks"].push_back(tj);
    }
    j["controllers"].push_back(e);
  }
  return j.dump(2);
}

std::string comparison_csv(const ControllerComparison& comparison) {
  std::string s =
      "controller,law,completed,stop_reason,stopped_at,steps,max_abs_tau,max_tau_step,"
      "wall_seconds,step_microseconds,level,task,type,dim,max_error,final_error,"
      "time_above_threshold,leakage,leakage_full_rank,leakage_steps,full_rank_steps\n";
  for (const ControllerRun& c : comparison.controllers)
    for (const TaskComparison& t : c.tasks) {
      const LevelLeakage& L = t.leakage;
      const bool leak = comparison.options.leakage.enabled && L.measured;
      s += csv_field(c.name) + "," + csv_field(c.law) + "," + (c.completed ? "1" : "0") + "," +
           csv_field(c.stop_reason) + "," +
           (c.stopped_at ? format("%.10g", *c.stopped_at) : std::string()) + "," +
           std::to_string(c.steps) + "," + format("%.10g", c.max_abs_tau) + "," +
           format("%.10g", c.max_tau_step) + "," + format("%.6g", c.wall_seconds) + "," +
           format("%.6g", c.step_microseconds) + "," + std::to_string(t.level) + "," +
           csv_field(t.name) + "," + csv_field(t.type) + "," + std::to_string(t.dim) + "," +
           format("%.10g", t.max_error) + "," + format("%.10g", t.final_error) + "," +
           format("%.10g", t.time_above_threshold) + "," +
           (leak ? format("%.10g", L.max) : std::string()) + "," +
           (leak ? format("%.10g", L.max_full_rank) : std::string()) + "," +
           (leak ? std::to_string(L.steps) : std::string()) + "," +
           (leak ? std::to_string(L.full_rank_steps) : std::string()) + "\n";
    }
  return s;
}

std::string comparison_markdown(const ControllerComparison& comparison) {
  const ComparisonOptions& o = comparison.options;
  std::string s = "# " + md_text(comparison.scenario) + ": controllers compared\n\n";
  s += "Scenario `" + md_text(comparison.source) + "`, " + format("%g", comparison.duration) +
       " s at dt = " + format("%g", comparison.dt) + " s. docs/compare.md defines the columns.\n\n";
  s += "| controller | law | outcome | steps | max \\|τ\\| [N m] | max \\|Δτ\\| per step [N m] | "
       "wall time [s] | step [µs] |\n|---|---|---|---|---|---|---|---|\n";
  for (const ControllerRun& c : comparison.controllers)
    s += "| " + md_text(c.name) + " | " + md_text(c.law) + " | " + md_text(outcome_text(c)) +
         " | " + std::to_string(c.steps) + " | " + md_number(c.max_abs_tau) + " | " +
         md_number(c.max_tau_step) + " (t = " + md_number(c.max_tau_step_time, "%.3f") + " s) | " +
         md_number(c.wall_seconds, "%.2f") + " | " + md_number(c.step_microseconds, "%.1f") +
         " |\n";
  s += "\n";
  if (o.leakage.enabled)
    s += "Leakage: max over steps of ‖J_i M⁻¹(τ − τ′)‖, τ′ from a second instance whose "
         "references below task i are offset by " +
         format("%g", o.leakage.offset) +
         (o.leakage.every > 1 ? ", measured every " + std::to_string(o.leakage.every) + " steps"
                              : std::string()) +
         "; \"at full rank\": over the steps at which every level up to i has the rank it asks "
         "for (their number in brackets).\n\n";
  s += "| task | controller | max ‖x̃‖ | final ‖x̃‖ | time ‖x̃‖ > " + format("%g", o.error_threshold) +
       " [s] | leakage | leakage at full rank |\n";
  s += "|---|---|---|---|---|---|---|\n";
  const std::size_t tasks =
      comparison.controllers.empty() ? 0 : comparison.controllers.front().tasks.size();
  for (std::size_t i = 0; i < tasks; ++i)
    for (const ControllerRun& c : comparison.controllers) {
      if (i >= c.tasks.size()) continue;
      const TaskComparison& t = c.tasks[i];
      const LevelLeakage& L = t.leakage;
      const bool leak = o.leakage.enabled && L.measured;
      s += "| " + std::to_string(i + 1) + ". " + md_text(t.name) + " (" + md_text(t.type) + ", " +
           std::to_string(t.dim) + ") | " + md_text(c.name) + " | " + md_number(t.max_error) +
           " | " + md_number(t.final_error) + " | " + md_number(t.time_above_threshold, "%.3f") +
           " | " + (leak ? md_number(L.max) : std::string("–")) + " | " +
           (leak ? md_number(L.max_full_rank) + " (" + std::to_string(L.full_rank_steps) + ")"
                 : std::string("–")) +
           " |\n";
    }
  return s;
}

std::string leakage_csv(const ControllerRun& run) {
  const LeakageSeries& series = run.series;
  std::vector<std::size_t> measured;
  for (std::size_t i = 0; i < run.tasks.size() && i < series.value.size(); ++i)
    if (run.tasks[i].leakage.measured) measured.push_back(i);
  std::string s = "t";
  for (std::size_t i : measured)
    s += "," + csv_field(run.tasks[i].name + ".leakage") + "," +
         csv_field(run.tasks[i].name + ".full_rank");
  s += "\n";
  char buffer[32];
  for (std::size_t k = 0; k < series.t.size(); ++k) {
    std::snprintf(buffer, sizeof buffer, "%.10g", series.t[k]);
    s += buffer;
    for (std::size_t i : measured) {
      std::snprintf(buffer, sizeof buffer, ",%.6e", series.value[i][k]);
      s += buffer;
      s += series.full_rank[i][k] ? ",1" : ",0";
    }
    s += "\n";
  }
  return s;
}

namespace {
void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}
}  // namespace

void write_comparison(const std::string& directory, const ControllerComparison& comparison) {
  const std::filesystem::path dir(directory);
  write_file(dir / "comparison.json", comparison_json(comparison) + "\n");
  write_file(dir / "comparison.csv", comparison_csv(comparison));
  write_file(dir / "comparison.md", comparison_markdown(comparison));
  for (const ControllerRun& c : comparison.controllers) {
    if (c.series.t.empty()) continue;
    const std::filesystem::path folder = dir / c.name;
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) throw std::runtime_error("cannot create " + folder.string() + ": " + ec.message());
    write_file(folder / "leakage.csv", leakage_csv(c));
  }
}

}  // namespace hitrack
