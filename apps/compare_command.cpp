// `hitrack compare SCENARIO --controllers NAME[,NAME...] [--out DIR] [--no-plots]
//                  [--no-leakage] [--leakage-every N]`
// (without --out: out/compare/<scenario name>)
//
// Runs the scenario once per controller into DIR/<controller>/ (as `hitrack
// run` does) and writes DIR/comparison.{json,csv,md} and the overlaid plots
// (docs/compare.md).
//
// Exit codes: 0 the comparison was written (a controller stopping early is an
// outcome in the table, not a failure); 1 it could not be written; 2 bad input
// (the scenario, an unknown controller, one that cannot be built for this
// stack, the output folder), in which case nothing is created.

#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "compare_support.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/tools/plot_runner.hpp"
#include "hitrack/tools/staged_directory.hpp"
#include "run_support.hpp"

namespace hitrack::cli {

namespace {

struct CompareArguments {
  std::string scenario, out;
  /// "a,b,c": one word, so that the scenario may follow the option.
  std::string controllers;
  bool no_plots = false, no_leakage = false;
  int leakage_every = 1;
};

// "a,b" → {"a", "b"}; empty names are kept (and rejected as unknown).
std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> names;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) names.push_back(name);
  if (!list.empty() && list.back() == ',') names.push_back("");
  return names;
}

int execute_compare(const CompareArguments& args) {
  const std::vector<std::string> controllers = split_names(args.controllers);
  Scenario scenario;
  std::string out = args.out;
  CompareOutputOptions options;
  options.comparison.leakage.enabled = !args.no_leakage;
  options.comparison.leakage.every = args.leakage_every;
  try {
    scenario = load_scenario(args.scenario);
    if (out.empty()) out = "out/compare/" + scenario.name;
    // every controller (and its leakage instances) and --out are checked
    // before anything is created
    check_comparison(scenario, controllers, options.comparison);
    StagedDirectory::check_replaceable(out, kComparisonMarker);
  } catch (const std::exception& e) {
    std::cerr << "hitrack compare: " << e.what() << '\n';
    return 2;
  }
  for (const std::string& w : scenario.warnings) std::cerr << "warning: " << w << '\n';

  std::string plot_problem, replay_problem;
  if (!args.no_plots) {
    if (auto web = find_web_directory(&replay_problem)) options.web_directory = web->string();
    std::string tried;
    if (auto data = find_data_directory("scripts/plot_compare.py", &tried)) {
      options.run_plot_script = (*data / "scripts" / "plot_run.py").string();
      options.compare_plot_script = (*data / "scripts" / "plot_compare.py").string();
      if (auto python = find_matplotlib_python(&plot_problem))
        options.python = *python;
      else
        options.run_plot_script = options.compare_plot_script = "";
    } else {
      plot_problem = "scripts/plot_compare.py not found (looked in " + tried +
                     "; set HITRACK_DATA to the folder holding scripts/)";
    }
  }

  CompareOutputResult result;
  try {
    result = compare_to_directory(scenario, controllers, out, options);
  } catch (const ScenarioError& e) {
    std::cerr << "hitrack compare: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hitrack compare: " << e.what() << '\n';
    return 1;
  }
  if (plot_problem.empty()) plot_problem = result.plot_problem;
  if (!args.no_plots && !result.plots_written)
    std::cerr << "warning: comparison plots not written (the tables are complete): " << plot_problem
              << '\n';
  for (const RunOutputResult& r : result.runs) {
    if (!args.no_plots && !options.run_plot_script.empty() && !r.plots_written)
      std::cerr << "warning: " << r.outcome.controller << ": plots not written: " << r.plot_problem
                << '\n';
    if (!args.no_plots && !options.web_directory.empty() && !r.replay_written)
      std::cerr << "warning: " << r.outcome.controller
                << ": replay.html not written: " << r.replay_problem << '\n';
  }
  if (!args.no_plots && options.web_directory.empty())
    std::cerr << "warning: replay.html not written (replay.json is complete): " << replay_problem
              << '\n';
  std::cout << describe_comparison(result) << '\n';
  return 0;
}

}  // namespace

void register_compare_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<CompareArguments>();
  CLI::App* compare = app.add_subcommand(
      "compare",
      "Run a scenario once per controller; write each run, comparison.{json,csv,md} and "
      "overlaid plots into --out");
  compare->add_option("scenario", args->scenario, "scenario file (YAML, see docs/scenarios.md)")
      ->required();
  std::string names;
  for (const std::string& n : controller_names()) names += (names.empty() ? "" : ", ") + n;
  compare
      ->add_option("--controllers,-c", args->controllers,
                   "the controllers, comma-separated (" + names + ")")
      ->required();
  compare->add_option("--out,-o", args->out,
                      "output folder (replaced if it holds an earlier comparison; default "
                      "out/compare/<scenario name>)");
  compare->add_flag("--no-plots", args->no_plots,
                    "write the tables, logs, summaries and replay.json only");
  compare->add_flag("--no-leakage", args->no_leakage,
                    "skip the priority leakage (no second controller instances)");
  compare
      ->add_option("--leakage-every", args->leakage_every,
                   "measure the leakage at every N-th step only (default 1)")
      ->check(CLI::PositiveNumber);
  compare->callback([args, &exit_code] { exit_code = execute_compare(*args); });
}

}  // namespace hitrack::cli
