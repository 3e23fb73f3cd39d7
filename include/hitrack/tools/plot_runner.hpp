#pragma once
// Plots are made by scripts/plot_run.py (matplotlib). The interpreter that
// runs it must be able to import matplotlib, which the first `python3` on PATH
// (e.g. a pyenv one) may not; candidates are tried in order: $HITRACK_PYTHON,
// /usr/bin/python3 (Debian's, with python3-matplotlib), python3.

#include <optional>
#include <string>
#include <vector>

namespace hitrack {

struct ProcessResult {
  /// The exit status, or -1 if the program could not be started or was killed.
  int exit_code = -1;
  /// stdout and stderr together.
  std::string output;
};

/// Runs argv[0] (looked up on PATH) with the arguments, waits, captures output.
/// @param argv  the program and its arguments; empty gives exit code −1.
/// @return the exit status and the output; failures to start are reported in
///         it, not thrown.
/// @setup
ProcessResult run_process(const std::vector<std::string>& argv);

/// The first candidate interpreter that can import matplotlib, or nullopt; in
/// that case `report` (if given) says what was tried and how to fix it.
/// @param report  output for the explanation, or nullptr.
/// @setup
std::optional<std::string> find_matplotlib_python(std::string* report = nullptr);

/// Runs `python script run_directory`; the script writes PNG files into
/// run_directory from its log.csv and summary.json.
/// @param python         the interpreter (e.g. from find_matplotlib_python()).
/// @param script         the path of plot_run.py.
/// @param run_directory  a folder with log.csv and summary.json.
/// @setup
ProcessResult run_plot_script(const std::string& python, const std::string& script,
                              const std::string& run_directory);

}  // namespace hitrack
