#pragma once
// A comparison written to a folder, as `hitrack compare` and `hitrack demo`
// do it: DIR/<controller>/ is each controller's ordinary run folder
// (run_to_directory: log.csv, summary.json, plots, replay), then
// DIR/comparison.{json,csv,md}, DIR/<controller>/leakage.csv and the overlaid
// plots of scripts/plot_compare.py. The folder appears complete or not at all.

#include <filesystem>
#include <string>
#include <vector>

#include "hitrack/io/scenario.hpp"
#include "hitrack/study/controller_comparison.hpp"
#include "hitrack/tools/run_output.hpp"

namespace hitrack::cli {

struct CompareOutputOptions {
  ComparisonOptions comparison;
  /// plot_run.py for each run (empty: none), and the interpreter.
  std::string run_plot_script, python;
  /// plot_compare.py (empty: no overlaid plots).
  std::string compare_plot_script;
  /// The replay viewer's folder (empty: replay.json only).
  std::string web_directory;
  /// Progress lines on stderr are labelled "<label>/<controller>".
  std::string label;
};

struct CompareOutputResult {
  ControllerComparison comparison;
  std::filesystem::path directory;
  /// Each controller's run, in the comparison's order.
  std::vector<RunOutputResult> runs;
  bool plots_written = false;
  /// Why the overlaid plots are missing (empty if written or not requested).
  std::string plot_problem;
};

/// The marker file of a comparison folder (an earlier result may be replaced).
inline constexpr const char* kComparisonMarker = "comparison.json";

/// Runs the comparison into `directory` (replacing an earlier comparison).
/// @throws ScenarioError as check_comparison() (before anything is created);
///         std::runtime_error if the folder cannot be replaced or written.
CompareOutputResult compare_to_directory(const Scenario& scenario,
                                         const std::vector<std::string>& controllers,
                                         const std::filesystem::path& directory,
                                         const CompareOutputOptions& options);

/// "fig4d: hierarchical completed, max |tau| 12.3 Nm, task 'ee' leakage at full rank 1e-15; ..."
std::string describe_comparison(const CompareOutputResult& result);

}  // namespace hitrack::cli
