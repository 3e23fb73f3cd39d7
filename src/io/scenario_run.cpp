#include "hitrack/io/scenario_run.hpp"

#include <chrono>
#include <cmath>

#include "hitrack/hierarchy.hpp"

namespace hitrack {

double decomposition_threshold(const TrackingController& controller) {
  if (const auto* h = dynamic_cast<const Hierarchy*>(&controller.decomposition()))
    return h->threshold();
  return 0.0;
}

TaskStatisticsTracker::TaskStatisticsTracker(const TrackingController& controller, double threshold)
    : threshold_(threshold) {
  for (const StackEntry& e : controller.stack()) {
    TaskStatistics s;
    s.name = e.task->name();
    s.type = e.task->type();
    s.dim = e.task->dim();
    stats_.push_back(s);
    closest_distance_.push_back(std::numeric_limits<double>::infinity());
  }
}

void TaskStatisticsTracker::observe(const TrackingController& controller) {
  const ControllerDiagnostics& d = controller.diagnostics();
  const StackLayout& layout = controller.layout();
  for (int i = 0; i < layout.count(); ++i) {
    TaskStatistics& s = stats_[i];
    if (d.error.size() == layout.total) {
      const double e = d.error.segment(layout.offsets[i], layout.dims[i]).norm();
      if (std::isfinite(e)) {
        s.final_error = e;
        if (!(s.max_error >= e)) s.max_error = e;  // also replaces the initial NaN
      }
    }
    if (i < static_cast<int>(d.ranks.size())) {
      const int r = d.ranks[i];
      if (observed_ > 0 && r != s.final_rank) ++s.rank_changes;
      if (observed_ == 0 || r < s.min_rank) s.min_rank = r;
      s.final_rank = r;
    }
    // the singular values nearest to ε on either side of it
    auto consider = [&](const std::vector<double>& values) {
      if (i >= static_cast<int>(values.size())) return;
      const double sigma = values[i];
      if (!std::isfinite(sigma)) return;
      const double distance = std::abs(sigma - threshold_);
      if (distance < closest_distance_[i]) {
        closest_distance_[i] = distance;
        s.closest_singular_value_to_threshold = sigma;
      }
    };
    consider(d.smallest_retained);
    // a discarded value of exactly 0 means "nothing discarded" (or a rank-
    // deficient task far from the threshold), not a value near it
    if (i < static_cast<int>(d.largest_discarded.size()) && d.largest_discarded[i] > 0)
      consider(d.largest_discarded);
  }
  ++observed_;
}

RunOutcome run_scenario(const Scenario& scenario, const RunOptions& options) {
  std::unique_ptr<TrackingController> controller = make_controller(scenario, options.controller);
  std::unique_ptr<Plant> plant = make_plant(scenario);

  RunOutcome out;
  out.scenario = scenario.name;
  out.controller = controller->name();
  out.law = to_string(controller->law());
  out.plant = plant->name();
  out.integrator = to_string(scenario.integrator);
  out.svd_threshold = decomposition_threshold(*controller);
  out.warnings = scenario.warnings;
  for (const std::string& w : controller->warnings()) {
    bool seen = false;
    for (const std::string& existing : out.warnings) seen = seen || existing == w;
    if (!seen) out.warnings.push_back(w);
  }

  TaskStatisticsTracker tracker(*controller, out.svd_threshold);
  const StepObserver& user = options.observer;
  StepObserver observer = [&tracker, &user](double t, const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& qd,
                                            const TrackingController& c) {
    tracker.observe(c);
    if (user) user(t, q, qd, c);
  };
  const auto start = std::chrono::steady_clock::now();
  out.simulation = simulate(*controller, *plant, scenario.simulation, observer, options.progress);
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.tasks = tracker.statistics();
  return out;
}

}  // namespace hitrack
