// `hitrack robustness [--out DIR] [--only STUDIES] [--quick] [sizes] [--jobs N]`
// (without --out: out/robustness)
//
// Runs the robustness studies of docs/robustness.md (robustness_study.hpp)
// on the local cores and writes into DIR:
//   summary.json   per group and cell: convergence count and fraction, times,
//                  torques, stop reasons, per channel figures; the commit and
//                  the command line it was measured with;
//   report.md      the same as Markdown tables;
//   <group>.csv    one row per trial (its start, outcome and figures);
//   failures/      the scenario file of every run kept as a failure (up to
//                  --keep-failures per cell), which reproduces it;
//   *.png          plots (scripts/plot_robustness.py, matplotlib).
// Exit codes: 0 written (whatever the runs did: failures are results);
// 1 the output could not be written; 2 bad input.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "hitrack/study/robustness_study.hpp"
#include "hitrack/study/trial_pool.hpp"
#include "hitrack/tools/plot_runner.hpp"
#include "hitrack/tools/staged_directory.hpp"
#include "run_support.hpp"

namespace hitrack::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct RobustnessArguments {
  std::string out = "out/robustness";
  std::vector<std::string> only;
  bool quick = false, no_plots = false;
  int fig4d_starts = -1, fig4d_rk4_starts = -1, fig6_starts = -1, mismatch_samples = -1,
      noise_seeds = -1, torque_limit_starts = -1;
  int jobs = 0;
  int keep_failures = 10;
  unsigned seed = 1;
  std::string command_line;
};

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f.flush()) throw std::runtime_error("cannot write " + path.string());
}

std::string source_commit() {
  const ProcessResult r =
      run_process({"git", "-C", HITRACK_SOURCE_DIR, "describe", "--always", "--dirty"});
  std::string text = r.exit_code == 0 ? r.output : "unknown";
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text.empty() ? "unknown" : text;
}

// "basin_fig4d_euler: 1234/10008 (12 %), 42 s, about 5 min left", at most every 5 s
TrialProgress progress_for(const std::string& id) {
  const auto start = std::chrono::steady_clock::now();
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(start);
  return [id, start, last](std::size_t done, std::size_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (done != total && now - *last < std::chrono::seconds(5)) return;
    *last = now;
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double left = done ? elapsed * static_cast<double>(total - done) / done : 0.0;
    std::fprintf(stderr, "%s: %zu/%zu (%.0f %%), %.0f s, about %.0f s left\n", id.c_str(), done,
                 total, 100.0 * done / total, elapsed, left);
  };
}

// The options that change the figures, as a command that reproduces them.
std::string command_line_of(const RobustnessArguments& a) {
  std::string c = "hitrack robustness";
  if (!a.only.empty()) {
    c += " --only ";
    for (std::size_t i = 0; i < a.only.size(); ++i) c += (i ? "," : "") + a.only[i];
  }
  if (a.quick) c += " --quick";
  const std::pair<const char*, int> sizes[] = {
      {"--fig4d-starts", a.fig4d_starts}, {"--fig4d-rk4-starts", a.fig4d_rk4_starts},
      {"--fig6-starts", a.fig6_starts},   {"--mismatch-samples", a.mismatch_samples},
      {"--noise-seeds", a.noise_seeds},   {"--torque-limit-starts", a.torque_limit_starts}};
  for (const auto& [flag, value] : sizes)
    if (value >= 0) c += std::string(" ") + flag + " " + std::to_string(value);
  if (a.seed != 1) c += " --seed " + std::to_string(a.seed);
  return c;
}

RobustnessOptions options_of(const RobustnessArguments& a) {
  RobustnessOptions o;
  if (!a.only.empty()) o.studies = a.only;
  if (a.quick) {
    o.fig4d_starts_per_cell = 20;
    o.fig4d_rk4_starts_per_cell = 4;
    o.fig6_starts_per_cell = 4;
    o.mismatch_samples = 3;
    o.noise_seeds = 2;
    o.torque_limit_starts = 2;
  }
  auto set = [](int value, int& target) {
    if (value >= 0) target = value;
  };
  set(a.fig4d_starts, o.fig4d_starts_per_cell);
  set(a.fig4d_rk4_starts, o.fig4d_rk4_starts_per_cell);
  set(a.fig6_starts, o.fig6_starts_per_cell);
  set(a.mismatch_samples, o.mismatch_samples);
  set(a.noise_seeds, o.noise_seeds);
  set(a.torque_limit_starts, o.torque_limit_starts);
  o.seed = a.seed;
  return o;
}

// The first `keep` runs of each cell that did not converge, as scenario files.
int keep_failures(const StudyGroup& g, const std::vector<TrialResult>& results,
                  const fs::path& data, const fs::path& folder, int keep) {
  if (keep <= 0) return 0;
  const std::string base = scenario_text((data / g.scenario).string(), g.overrides);
  const Scenario scenario = load_scenario((data / g.scenario).string());
  std::map<std::string, int> kept;
  int written = 0;
  for (const TrialResult& r : results) {
    if (r.converged || !r.error.empty() || kept[r.spec.cell] >= keep) continue;
    ++kept[r.spec.cell];
    fs::create_directories(folder);
    const std::string name = g.id + "_" + std::to_string(&r - results.data());
    const std::string why = r.simulation.completed
                                ? "completed without converging"
                                : "stopped (" + r.simulation.stop_reason + ") at t = " +
                                      std::to_string(r.simulation.stopped_at.value_or(0.0)) + " s";
    const std::string urdf =
        scenario.robot.kind == RobotDescription::Kind::Urdf
            ? fs::relative(scenario.robot.urdf_path, fs::absolute(folder)).string()
            : "";
    write_file(
        folder / (name + ".yaml"),
        trial_yaml(base, r.spec, name,
                   "A run of `hitrack robustness` (" + g.id + ", cell \"" + r.spec.cell +
                       "\", trial " + std::to_string(r.spec.index) + ") kept as a failure: " + why +
                       ".\nRun it with `hitrack run` to see it.",
                   urdf));
    ++written;
  }
  return written;
}

int execute_robustness(const RobustnessArguments& args) {
  std::string tried;
  const auto data = find_data_directory("scenarios/fig4d.yaml", &tried);
  if (!data) {
    std::cerr << "hitrack robustness: scenarios/fig4d.yaml not found (looked in " << tried
              << "; set HITRACK_DATA)\n";
    return 2;
  }
  std::vector<StudyGroup> groups;
  const RobustnessOptions options = options_of(args);
  try {
    StagedDirectory::check_replaceable(args.out, "summary.json");
    groups = robustness_groups(data->string(), options);
  } catch (const std::exception& e) {
    std::cerr << "hitrack robustness: " << e.what() << '\n';
    return 2;
  }
  const int jobs = args.jobs > 0
                       ? args.jobs
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::size_t total = 0;
  for (const StudyGroup& g : groups) total += g.specs.size();
  std::cerr << "hitrack robustness: " << groups.size() << " groups, " << total << " runs on "
            << jobs << " threads\n";
  try {
    StagedDirectory staged(args.out, "summary.json");
    json summary;
    summary["commit"] = source_commit();
    summary["command"] = args.command_line;
    summary["threads"] = jobs;
    summary["tolerance"] = options.criteria.tolerance;
    summary["final_window"] = options.criteria.final_window;
    summary["settle_time"] = options.criteria.settle_time;
    summary["groups"] = json::array();
    const auto start = std::chrono::steady_clock::now();
    int failures = 0;
    for (const StudyGroup& g : groups) {
      const std::vector<TrialResult> results =
          run_trials((*data / g.scenario).string(), g.overrides, g.specs, options.criteria, jobs,
                     progress_for(g.id));
      write_file(staged.staging() / (g.id + ".csv"), trials_csv(results));
      failures +=
          keep_failures(g, results, *data, staged.staging() / "failures", args.keep_failures);
      summary["groups"].push_back(summarise_group(g, results));
    }
    summary["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_file(staged.staging() / "summary.json", summary.dump(2) + "\n");
    std::ostringstream report;
    report << "# Robustness envelope\n\nMeasured at commit `"
           << summary["commit"].get<std::string>() << "` with `" << args.command_line << "` ("
           << jobs << " threads, " << static_cast<int>(summary["wall_seconds"].get<double>())
           << " s). A run converged "
           << "if it completed and every deciding error (e_O, e_p, e_q where the scenario has "
              "metrics, every task's ‖x̃_i‖ otherwise) stayed below "
           << options.criteria.tolerance << " over the last " << options.criteria.final_window
           << " s; the time to converge is when they last exceeded it.\n\n"
           << robustness_markdown(summary);
    write_file(staged.staging() / "report.md", report.str());
    if (!args.no_plots) {
      std::string problem;
      const auto python = find_matplotlib_python(&problem);
      const fs::path script = *data / "scripts" / "plot_robustness.py";
      if (!python) {
        std::cerr << "warning: no plots: " << problem << '\n';
      } else {
        const ProcessResult r =
            run_plot_script(*python, script.string(), staged.staging().string());
        if (r.exit_code != 0) std::cerr << "warning: the plots failed:\n" << r.output;
      }
    }
    staged.commit();
    std::cerr << "hitrack robustness: wrote " << staged.target().string() << " (" << failures
              << " failure scenarios kept)\n";
  } catch (const ScenarioError& e) {
    std::cerr << "hitrack robustness: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hitrack robustness: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

}  // namespace

void register_robustness_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RobustnessArguments>();
  CLI::App* cmd = app.add_subcommand(
      "robustness",
      "Measure the robustness envelope (random starts, model mismatch, delay and noise, torque "
      "limits, pushes) into --out: report.md, summary.json, CSVs, plots, failure scenarios");
  cmd->add_option("--out", args->out, "Output folder (replaced if it holds an earlier result)");
  cmd->add_option(
         "--only", args->only,
         "Studies to run: basin, mismatch, delay_noise, torque_limits, pushes (default all)")
      ->delimiter(',');
  cmd->add_flag("--quick", args->quick,
                "Small sizes (a smoke test, under a minute), not the full study");
  cmd->add_option("--fig4d-starts", args->fig4d_starts,
                  "Basin starts per fig4d cell (Euler 1 ms, and the bounded-feedback table)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--fig4d-rk4-starts", args->fig4d_rk4_starts,
                  "Basin starts per fig4d cell (RK4 0.1 ms)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--fig6-starts", args->fig6_starts, "Basin starts per fig6 cell")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--mismatch-samples", args->mismatch_samples, "Samples per mismatch level p > 0")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--noise-seeds", args->noise_seeds, "Seeds per noise cell")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--torque-limit-starts", args->torque_limit_starts,
                  "Random 0.5 rad starts of the torque-limit study")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--jobs,-j", args->jobs, "Worker threads (default: the number of cores)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--keep-failures", args->keep_failures,
                  "Failure scenario files kept per cell (default 10)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args->seed, "Seed of every random draw (default 1)");
  cmd->add_flag("--no-plots", args->no_plots, "Skip the PNG plots");
  cmd->callback([args, &exit_code] {
    args->command_line = command_line_of(*args);
    exit_code = execute_robustness(*args);
  });
}

}  // namespace hitrack::cli
