#include "compare_support.hpp"

#include <cmath>
#include <cstdio>

#include "hitrack/tools/plot_runner.hpp"
#include "hitrack/tools/staged_directory.hpp"
#include "run_support.hpp"

namespace hitrack::cli {

namespace fs = std::filesystem;

CompareOutputResult compare_to_directory(const Scenario& scenario,
                                         const std::vector<std::string>& controllers,
                                         const fs::path& directory,
                                         const CompareOutputOptions& options) {
  // everything that can be rejected is rejected before a folder exists
  check_comparison(scenario, controllers, options.comparison);
  StagedDirectory::check_replaceable(directory, kComparisonMarker);

  StagedDirectory staged(directory, kComparisonMarker);
  CompareOutputResult result;
  RunOutputOptions run;
  run.plot_script = options.run_plot_script;
  run.python = options.python;
  run.web_directory = options.web_directory;
  const std::string label = options.label.empty() ? scenario.name : options.label;
  // each controller's run is an ordinary run folder inside the staged one
  const ComparisonRunner runner = [&](const Scenario& s, const RunOptions& r) {
    RunOutputOptions o = run;
    o.run = r;
    o.run.progress = progress_printer(label + "/" + r.controller, s.simulation.duration);
    result.runs.push_back(run_to_directory(s, staged.staging() / r.controller, o));
    return result.runs.back().outcome;
  };
  result.comparison = compare_controllers(scenario, controllers, options.comparison, runner);
  write_comparison(staged.staging().string(), result.comparison);

  if (!options.compare_plot_script.empty()) {
    std::string python = options.python;
    if (python.empty()) {
      if (auto found = find_matplotlib_python(&result.plot_problem)) python = *found;
    }
    if (!python.empty()) {
      const ProcessResult r =
          run_plot_script(python, options.compare_plot_script, staged.staging().string());
      result.plots_written = r.exit_code == 0;
      if (!result.plots_written)
        result.plot_problem = "the plot script failed (" + python + " " +
                              options.compare_plot_script + ", exit code " +
                              std::to_string(r.exit_code) + "):\n" + r.output;
    }
  }
  staged.commit();
  result.directory = staged.target();
  for (RunOutputResult& r : result.runs) r.directory = result.directory / r.directory.filename();
  return result;
}

namespace {
std::string number(double x) {
  if (!std::isfinite(x)) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}
}  // namespace

std::string describe_comparison(const CompareOutputResult& result) {
  const ControllerComparison& c = result.comparison;
  std::string s = c.scenario + ":";
  for (const ControllerRun& run : c.controllers) {
    s += "\n  " + run.name + ": " +
         (run.completed ? std::string("completed")
                        : "stopped early (" + run.stop_reason +
                              ") at t = " + number(run.stopped_at ? *run.stopped_at : NAN) + " s") +
         ", max |tau| " + number(run.max_abs_tau) + " Nm, max |dtau| per step " +
         number(run.max_tau_step) + " Nm, " + number(run.wall_seconds) + " s";
    for (const TaskComparison& t : run.tasks) {
      s += "\n    " + t.name + ": max error " + number(t.max_error) + ", final " +
           number(t.final_error) + ", " + number(t.time_above_threshold) + " s above " +
           number(c.options.error_threshold);
      if (c.options.leakage.enabled && t.leakage.measured)
        s += ", leakage " + number(t.leakage.max) + " (at full rank " +
             number(t.leakage.max_full_rank) + ", " + std::to_string(t.leakage.full_rank_steps) +
             " of " + std::to_string(t.leakage.steps) + " steps)";
    }
  }
  std::string plots;
  for (const char* f : {"errors.png", "torques.png", "leakage.png"}) {
    std::error_code ec;
    if (fs::exists(result.directory / f, ec)) plots += std::string(", ") + f;
  }
  s += "\nOutput: " + result.directory.string() +
       " (comparison.json, comparison.csv, comparison.md" + plots +
       "; one run folder per controller)";
  return s;
}

}  // namespace hitrack::cli
