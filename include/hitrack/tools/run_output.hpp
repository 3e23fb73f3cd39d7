#pragma once
// A run written to a folder, as `hitrack run` and `hitrack demo` do it:
// log.csv and summary.json (RunRecorder), replay.json (ReplayRecorder), then
// the PNG plots of scripts/plot_run.py and the 3D replay page replay.html. The folder appears
// complete or not at all (StagedDirectory). A plotting failure does not fail the run: log and
// summary are complete, and the result says why the plots are missing.

#include <filesystem>
#include <string>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

namespace hitrack {

struct RunOutputOptions {
  RunOptions run;
  /// Write every log_every-th step to log.csv (and always the last).
  int log_every = 1;
  /// Path of plot_run.py; empty for no plots.
  std::string plot_script;
  /// Interpreter for the plot script; empty: find_matplotlib_python().
  std::string python;
  /// Folder with the replay page's template and viewer (replay_page.hpp);
  /// empty for no replay.html (replay.json is always written).
  std::string web_directory;
};

struct RunOutputResult {
  RunOutcome outcome;
  std::filesystem::path directory;
  bool plots_written = false;
  /// Why plots are missing (empty if written or not requested).
  std::string plot_problem;
  bool replay_written = false;
  /// Why replay.html is missing (empty if written or not requested).
  std::string replay_problem;
};

/// Runs the scenario into `directory` (replacing an earlier result there).
/// @param scenario   a loaded scenario.
/// @param directory  the output folder; it must not exist, be empty or hold an
///                   earlier result (a summary.json).
/// @param options    controller override, observer, log_every, plot script.
/// @throws ScenarioError if the controller or plant cannot be built (the
///         controller is tried before anything is created); std::runtime_error
///         if the folder cannot be replaced or written.
/// @setup
RunOutputResult run_to_directory(const Scenario& scenario, const std::filesystem::path& directory,
                                 const RunOutputOptions& options);

}  // namespace hitrack
