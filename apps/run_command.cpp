// `hitrack run SCENARIO [--out DIR] [--controller NAME] [--no-plots] [--log-every N]`
// (without --out: out/<scenario name>)
//
// Exit codes: 0 the run completed; 1 it stopped early (singular, diverged,
// wall-clock budget; the outputs are written all the same) or could not be
// written; 2 bad input (the scenario, the controller name, the output folder),
// in which case nothing is created. Missing plots are a warning, not a failure:
// log.csv and summary.json are complete without them.

#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/tools/staged_directory.hpp"
#include "run_support.hpp"

namespace hitrack::cli {

namespace {

struct RunArguments {
  std::string scenario, out, controller;
  bool no_plots = false;
  int log_every = 1;
};

int execute_run(const RunArguments& args) {
  Scenario scenario;
  std::string out = args.out;
  try {
    scenario = load_scenario(args.scenario);
    if (out.empty()) out = "out/" + scenario.name;
    // a bad --controller or --out is also rejected before anything is created
    make_controller(scenario, args.controller);
    StagedDirectory::check_replaceable(out, "summary.json");
  } catch (const std::exception& e) {
    std::cerr << "hitrack run: " << e.what() << '\n';
    return 2;
  }
  for (const std::string& w : scenario.warnings) std::cerr << "warning: " << w << '\n';

  RunOutputOptions options;
  options.run.controller = args.controller;
  options.run.progress = progress_printer(scenario.name, scenario.simulation.duration);
  options.log_every = args.log_every;
  std::string plot_problem, replay_problem;
  if (!args.no_plots) {
    if (auto web = find_web_directory(&replay_problem)) options.web_directory = web->string();
    std::string tried;
    if (auto data = find_data_directory("scripts/plot_run.py", &tried))
      options.plot_script = (*data / "scripts" / "plot_run.py").string();
    else
      plot_problem = "scripts/plot_run.py not found (looked in " + tried +
                     "; set HITRACK_DATA to the folder holding scripts/)";
  }

  RunOutputResult result;
  try {
    result = run_to_directory(scenario, out, options);
  } catch (const ScenarioError& e) {
    std::cerr << "hitrack run: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hitrack run: " << e.what() << '\n';
    return 1;
  }
  if (plot_problem.empty()) plot_problem = result.plot_problem;
  if (!args.no_plots && !result.plots_written)
    std::cerr << "warning: plots not written (log.csv and summary.json are complete): "
              << plot_problem << '\n';
  if (replay_problem.empty()) replay_problem = result.replay_problem;
  if (!args.no_plots && !result.replay_written)
    std::cerr << "warning: replay.html not written (replay.json is complete): " << replay_problem
              << '\n';
  std::cout << describe_result(result) << '\n';
  return result.outcome.simulation.completed ? 0 : 1;
}

}  // namespace

void register_run_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArguments>();
  CLI::App* run = app.add_subcommand(
      "run",
      "Run a scenario file; write log.csv, summary.json, plots and the 3D replay into --out");
  run->add_option("scenario", args->scenario, "scenario file (YAML, see docs/scenarios.md)")
      ->required();
  run->add_option("--out,-o", args->out,
                  "output folder (replaced if it holds an earlier result; default "
                  "out/<scenario name>)");
  run->add_option("--controller", args->controller,
                  "override the scenario's controller: hierarchical or dietrich_ott");
  run->add_flag("--no-plots", args->no_plots, "write log, summary and replay.json only");
  run->add_option("--log-every", args->log_every, "write every N-th step to log.csv (default 1)")
      ->check(CLI::PositiveNumber);
  run->callback([args, &exit_code] { exit_code = execute_run(*args); });
}

}  // namespace hitrack::cli
