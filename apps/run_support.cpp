#include "run_support.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <vector>

#include "hitrack/tools/replay_page.hpp"

namespace hitrack::cli {

namespace fs = std::filesystem;

std::optional<fs::path> find_data_directory(const std::string& relative_file, std::string* tried) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("HITRACK_DATA"); env && *env) candidates.push_back(env);
  candidates.push_back(HITRACK_SOURCE_DIR);
  candidates.push_back(HITRACK_DATA_DIR);
  std::string list;
  for (const std::string& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(fs::path(c) / relative_file, ec)) return fs::path(c);
    list += (list.empty() ? "" : ", ") + c;
  }
  if (tried) *tried = list;
  return std::nullopt;
}

std::optional<fs::path> find_web_directory(std::string* problem) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("HITRACK_WEB"); env && *env) candidates.push_back(env);
  candidates.push_back(HITRACK_WEB_BUILD_DIR);
  candidates.push_back(std::string(HITRACK_DATA_DIR) + "/web");
  std::string list;
  for (const std::string& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(fs::path(c) / kReplayTemplate, ec) &&
        fs::is_regular_file(fs::path(c) / kReplayViewer, ec))
      return fs::path(c);
    list += (list.empty() ? "" : ", ") + c;
  }
  if (problem)
    *problem = std::string("the replay viewer (") + kReplayTemplate + ", " + kReplayViewer +
               ") was not found in " + list +
               "; build it with `npm ci` in web/ and a rebuild, or set HITRACK_WEB";
  return std::nullopt;
}

ProgressCallback progress_printer(const std::string& label, double duration) {
  const auto start = std::chrono::steady_clock::now();
  return [label, duration, start](double fraction) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // short runs stay quiet; long ones say they are alive
    if (elapsed < 3.0) return;
    std::fprintf(stderr, "%s: %3.0f%% (t = %.2f s of %.2f s, %.0f s elapsed)\n", label.c_str(),
                 100.0 * fraction, fraction * duration, duration, elapsed);
  };
}

namespace {
std::string format(const char* pattern, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, x);
  return buffer;
}
std::string number(double x) { return std::isfinite(x) ? format("%.3g", x) : "n/a"; }
}  // namespace

std::string describe_result(const RunOutputResult& result) {
  const RunOutcome& o = result.outcome;
  const SimulationResult& r = o.simulation;
  std::string s = o.scenario + " (controller " + o.controller + ", law " + o.law + ", plant " +
                  o.plant + ", " + o.integrator + "): ";
  if (r.completed) {
    s += "completed " + std::to_string(r.steps) + " steps";
  } else {
    s += "stopped early at t = " + (r.stopped_at ? format("%.3f", *r.stopped_at) : "?") + " s (" +
         r.stop_reason + ") after " + std::to_string(r.steps) + " steps";
  }
  s +=
      " in " + format("%.1f", o.wall_seconds) + " s; max |tau| = " + number(r.max_abs_tau) + " Nm.";
  for (const TaskStatistics& t : o.tasks) {
    s += " Task '" + t.name + "' (" + t.type + ", dim " + std::to_string(t.dim) +
         "): final error " + number(t.final_error) + ", max " + number(t.max_error) +
         ", rank >= " + std::to_string(t.min_rank) + " (" + std::to_string(t.rank_changes) +
         " changes).";
  }
  s += " Output: " + result.directory.string() + " (log.csv, summary.json, replay.json" +
       (result.plots_written ? ", plots" : "") + (result.replay_written ? ", replay.html" : "") +
       ").";
  return s;
}

}  // namespace hitrack::cli
