#include "hitrack/tools/run_output.hpp"

#include "hitrack/io/replay_recorder.hpp"
#include "hitrack/io/run_recorder.hpp"
#include "hitrack/tools/plot_runner.hpp"
#include "hitrack/tools/replay_page.hpp"
#include "hitrack/tools/staged_directory.hpp"

namespace hitrack {

RunOutputResult run_to_directory(const Scenario& scenario, const std::filesystem::path& directory,
                                 const RunOutputOptions& options) {
  // everything that can be rejected is rejected before a folder exists
  make_controller(scenario, options.run.controller);
  StagedDirectory::check_replaceable(directory, "summary.json");

  StagedDirectory staged(directory, "summary.json");
  RunOutputResult result;
  RunRecorder recorder(staged.staging(), scenario, options.log_every);
  ReplayRecorder replay(scenario);
  RunOptions run = options.run;
  const StepObserver user = options.run.observer;
  run.observer = [&recorder, &replay, &user](double t, const Eigen::VectorXd& q,
                                             const Eigen::VectorXd& qd,
                                             const TrackingController& c) {
    recorder.record(t, q, qd, c);
    replay.record(t, q, c);
    if (user) user(t, q, qd, c);
  };
  result.outcome = run_scenario(scenario, run);
  recorder.finish(scenario, result.outcome);
  replay.write(staged.staging() / "replay.json", result.outcome);
  if (!options.web_directory.empty()) {
    try {
      write_replay_page(staged.staging(), options.web_directory);
      result.replay_written = true;
    } catch (const std::exception& e) {
      result.replay_problem = e.what();
    }
  }

  if (!options.plot_script.empty()) {
    std::string python = options.python;
    if (python.empty()) {
      if (auto found = find_matplotlib_python(&result.plot_problem)) python = *found;
    }
    if (!python.empty()) {
      const ProcessResult r = run_plot_script(python, options.plot_script, staged.staging());
      result.plots_written = r.exit_code == 0;
      if (!result.plots_written)
        result.plot_problem = "the plot script failed (" + python + " " + options.plot_script +
                              ", exit code " + std::to_string(r.exit_code) + "):\n" + r.output;
    }
  }
  staged.commit();
  result.directory = staged.target();
  return result;
}

}  // namespace hitrack
