// `hitrack demo --out DIR [--no-plots]`: runs every scenario listed in
// scenarios/demo.yaml into DIR/<name>/, then its comparisons (`compare:`, as
// `hitrack compare` does) into DIR/compare/<name>/, and writes DIR/index.html,
// which lays out the plots of each paper figure side by side, tabulates the
// outcomes read back from the summaries and shows each comparison's table
// (read back from comparison.json) with its overlaid plots.
//
// Every scenario is loaded (validated), and every comparison's controllers
// built, before the first one runs: a bad file exits 2 with nothing written.
// Exit code 1 if a run or comparison could not be written or a run's outcome
// differs from the manifest's expect_completed; otherwise 0 (an expected early
// stop, as [13] at the singularity in Fig. 4 (b), is a success; so is a
// controller stopping early in a comparison, which is in its table).

#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "compare_support.hpp"
#include "hitrack/io/demo_manifest.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/tools/plot_runner.hpp"
#include "hitrack/tools/staged_directory.hpp"
#include "run_support.hpp"

namespace hitrack::cli {

namespace {

namespace fs = std::filesystem;

struct DemoArguments {
  std::string out;
  bool no_plots = false;
};

// The plots plot_run.py writes, in the order they are stacked on the page.
const std::vector<std::pair<std::string, std::string>>& plot_files() {
  static const std::vector<std::pair<std::string, std::string>> files{
      {"motion.png", "motion"},
      {"errors.png", "task errors"},
      {"torques.png", "joint torques"},
      {"ranks.png", "ranks"},
      {"bounds.png", "bound rows against their bounds"},
      {"fig6_charts.png", "charts and gates (Fig. 6)"},
      {"fig7_errors.png", "e_O, e_p, e_q (Fig. 7)"},
      {"path3d.png", "end-effector path"}};
  return files;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number_cell(const nlohmann::json& j, const char* pattern = "%.3g") {
  if (!j.is_number()) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, j.get<double>());
  return buffer;
}

// The summary of one run, or an empty object if it is missing or unreadable.
nlohmann::json read_summary(const fs::path& directory) {
  std::ifstream in(directory / "summary.json");
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json::object();
  }
}

// true/false if the manifest states an expectation, null otherwise.
nlohmann::json matches_expectation(const DemoEntry& e, const nlohmann::json& summary) {
  if (!e.expect_completed || !summary.contains("completed")) return nullptr;
  return summary["completed"].get<bool>() == *e.expect_completed;
}

std::string panel_label(const DemoEntry& e) {
  return "Fig. " + e.figure + (e.panel.empty() ? "" : " (" + e.panel + ")");
}

// "3D replay · " linking the run's replay.html where it was written
std::string replay_link(const DemoEntry& e, const fs::path& out) {
  std::error_code ec;
  if (!fs::is_regular_file(out / e.name / "replay.html", ec)) return "";
  return "<a href=\"" + html_escape(e.name) + "/replay.html\"><b>3D replay</b></a> &middot; ";
}

// DIR/compare/<name>/comparison.json, or an empty object.
nlohmann::json read_comparison(const fs::path& directory) {
  std::ifstream in(directory / "comparison.json");
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json::object();
  }
}

// One comparison: its note, the controllers' table, the tasks' table, the plots.
std::string comparison_html(const DemoComparison& c, const fs::path& out) {
  const std::string folder = "compare/" + c.name;
  std::string h = "<h3>" + html_escape(c.title) + "</h3>\n";
  if (!c.note.empty()) h += "<p>" + html_escape(c.note) + "</p>\n";
  nlohmann::json j = read_comparison(out / "compare" / c.name);
  if (!j.contains("controllers")) {
    return h + "<p class=\"missing\">no comparison.json</p>\n";
  }
  h += "<table>\n<tr><th>controller</th><th>law</th><th>outcome</th><th>max |&tau;| [Nm]</th>"
       "<th>max |&Delta;&tau;| per step [Nm]</th><th>wall time [s]</th><th>step [&micro;s]</th>"
       "</tr>\n";
  for (auto& r : j["controllers"]) {
    const bool completed = r.value("completed", false);
    h += std::string("<tr class=\"") + (completed ? "" : "bad") + "\"><td><a href=\"" +
         html_escape(folder + "/" + r.value("name", "?")) + "/\">" +
         html_escape(r.value("name", "?")) + "</a></td><td>" + html_escape(r.value("law", "?")) +
         "</td><td>" +
         (completed
              ? std::string("completed")
              : "stopped at " + number_cell(r["stopped_at"], "%.3f") + " s (" +
                    html_escape(r["stop_reason"].is_string() ? r["stop_reason"].get<std::string>()
                                                             : "?") +
                    ")") +
         "</td><td>" + number_cell(r["max_abs_tau"]) + "</td><td>" +
         number_cell(r["max_tau_step"]) + "</td><td>" + number_cell(r["wall_seconds"], "%.2g") +
         "</td><td>" + number_cell(r["step_microseconds"], "%.0f") + "</td></tr>\n";
  }
  h += "</table>\n";
  const bool leakage = j["leakage"].is_object() && j["leakage"].value("enabled", false);
  h += "<p>Per task: max / final &#8214;x&#771;&#8214;, the time it spends above " +
       number_cell(j["error_threshold"]) + " (s)" +
       (leakage ? ", and the priority leakage max &#8214;J<sub>i</sub> M<sup>-1</sup>"
                  "(&tau; &minus; &tau;&prime;)&#8214; with the references below offset by " +
                      number_cell(j["leakage"]["offset"]) +
                      ": over all steps / at full rank (steps at full rank)"
                : std::string()) +
       " (docs/compare.md).</p>\n";
  h += "<table>\n<tr><th>task</th>";
  for (auto& r : j["controllers"]) h += "<th>" + html_escape(r.value("name", "?")) + "</th>";
  h += "</tr>\n";
  const std::size_t tasks = j["controllers"].empty() ? 0 : j["controllers"][0]["tasks"].size();
  for (std::size_t i = 0; i < tasks; ++i) {
    auto& first = j["controllers"][0]["tasks"][i];
    h += "<tr><td>" + std::to_string(i + 1) + ". " + html_escape(first.value("name", "?")) + " (" +
         html_escape(first.value("type", "?")) + ")</td>";
    for (auto& r : j["controllers"]) {
      auto& t = r["tasks"][i];
      h += "<td>" + number_cell(t["max_error"]) + " / " + number_cell(t["final_error"]) + "; " +
           number_cell(t["time_above_threshold"], "%.2f") + " s";
      if (t["leakage"].is_object())
        h += "<br>leakage " + number_cell(t["leakage"]["max"]) + " / " +
             number_cell(t["leakage"]["max_full_rank"]) + " (" +
             std::to_string(t["leakage"].value("full_rank_steps", 0)) + ")";
      h += "</td>";
    }
    h += "</tr>\n";
  }
  h += "</table>\n<div class=\"figure\">\n";
  for (const char* file : {"errors.png", "torques.png", "leakage.png"}) {
    std::error_code ec;
    if (fs::exists(out / "compare" / c.name / file, ec))
      h += "<div class=\"panel\"><img src=\"" + html_escape(folder + "/" + file) + "\" alt=\"" +
           html_escape(c.name + ": " + file) + "\"></div>\n";
  }
  h += "</div>\n<p><a href=\"" + html_escape(folder) +
       "/comparison.md\">comparison.md</a> &middot; " + "<a href=\"" + html_escape(folder) +
       "/comparison.json\">comparison.json</a> &middot; " + "<a href=\"" + html_escape(folder) +
       "/comparison.csv\">comparison.csv</a></p>\n";
  return h;
}

std::string index_html(const std::vector<DemoEntry>& entries,
                       const std::vector<DemoComparison>& comparisons, const fs::path& out) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<title>hitrack: the paper's experiments</title>\n<style>\n";
  h += "body{font-family:sans-serif;margin:1.5em;max-width:110em}\n";
  h += ".figure{display:grid;grid-auto-flow:column;grid-auto-columns:1fr;gap:1em}\n";
  h += ".panel{border:1px solid #ccc;padding:.5em}\n.panel img{width:100%}\n";
  h += ".missing{color:#a00;font-style:italic}\n";
  h += "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:.3em .6em;"
       "text-align:left;vertical-align:top}\n.bad{background:#fdd}.good{background:#dfd}\n";
  h += "</style>\n</head>\n<body>\n<h1>hitrack: the paper's experiments</h1>\n";
  h += "<p>Each panel is one run (its folder holds log.csv, summary.json, the plots and "
       "replay.html, the run in 3D in the browser). "
       "Runs of one figure are laid out side by side, as in the paper.</p>\n";

  // one section per figure, in the order the manifest first names it
  std::vector<std::string> figures;
  for (const DemoEntry& e : entries) {
    bool seen = false;
    for (const std::string& f : figures) seen = seen || f == e.figure;
    if (!seen) figures.push_back(e.figure);
  }
  for (const std::string& figure : figures) {
    h += "<h2>Fig. " + html_escape(figure) + "</h2>\n<div class=\"figure\">\n";
    for (const DemoEntry& e : entries) {
      if (e.figure != figure) continue;
      h += "<div class=\"panel\">\n<h3>" +
           html_escape((e.panel.empty() ? "" : "(" + e.panel + ") ") + e.title) + "</h3>\n";
      if (!e.note.empty()) h += "<p>" + html_escape(e.note) + "</p>\n";
      for (const auto& [file, label] : plot_files()) {
        const fs::path png = out / e.name / file;
        std::error_code ec;
        if (fs::exists(png, ec))
          h += "<img src=\"" + html_escape(e.name + "/" + file) + "\" alt=\"" +
               html_escape(e.name + ": " + label) + "\">\n";
        else if (file == "errors.png" || file == "torques.png" || file == "ranks.png")
          // the others exist only for planar arms (motion) or runs with metrics
          h += "<p class=\"missing\">" + html_escape(label) + ": plot not written</p>\n";
      }
      h += "<p>" + replay_link(e, out) + "<a href=\"" + html_escape(e.name) +
           "/summary.json\">summary.json</a> &middot; " + "<a href=\"" + html_escape(e.name) +
           "/log.csv\">log.csv</a></p>\n</div>\n";
    }
    h += "</div>\n";
  }

  h += "<h2>Outcomes</h2>\n<table>\n<tr><th>run</th><th>figure</th><th>controller</th>"
       "<th>plant</th><th>completed</th><th>stopped at</th><th>max |&tau;| [Nm]</th>"
       "<th>task errors: final / max</th><th>as expected</th></tr>\n";
  for (const DemoEntry& e : entries) {
    nlohmann::json s = read_summary(out / e.name);  // non-const: [] yields null for missing keys
    const nlohmann::json match = matches_expectation(e, s);
    h += std::string("<tr class=\"") +
         (match.is_null() ? "" : (match.get<bool>() ? "good" : "bad")) + "\">";
    h += "<td><a href=\"" + html_escape(e.name) + "/\">" + html_escape(e.name) + "</a></td>";
    h += "<td>" + html_escape(panel_label(e)) + "</td>";
    if (s.empty()) {
      h += "<td colspan=\"7\" class=\"missing\">no summary.json</td></tr>\n";
      continue;
    }
    h += "<td>" + html_escape(s.value("controller", "?") + " (" + s.value("law", "?") + ")") +
         "</td>";
    h += "<td>" + html_escape(s.value("plant", "?")) + "</td>";
    h += std::string("<td>") + (s.value("completed", false) ? "yes" : "no") + "</td>";
    h += "<td>" +
         (s["stopped_at"].is_number()
              ? number_cell(s["stopped_at"], "%.3f") + " s (" +
                    html_escape(s["stop_reason"].is_string() ? s["stop_reason"].get<std::string>()
                                                             : "?") +
                    ")"
              : std::string("&ndash;")) +
         "</td>";
    h += "<td>" + number_cell(s["max_abs_tau"]) + "</td><td>";
    if (s.contains("tasks"))
      for (const auto& t : s["tasks"])
        h += html_escape(t.value("name", "?")) + " (" + html_escape(t.value("type", "?")) +
             "): " + number_cell(t["final_error"]) + " / " + number_cell(t["max_error"]) + "<br>";
    h += "</td><td>" +
         std::string(match.is_null() ? "&ndash;" : (match.get<bool>() ? "yes" : "NO")) +
         "</td></tr>\n";
  }
  h += "</table>\n";
  if (!comparisons.empty()) {
    h += "<h2>Controllers compared</h2>\n<p>Each scenario run once per controller "
         "(<code>hitrack compare</code>); the runs' own folders are linked from the tables.</p>\n";
    for (const DemoComparison& c : comparisons) h += comparison_html(c, out);
  }
  h += "</body>\n</html>\n";
  return h;
}

int execute_demo(const DemoArguments& args) {
  std::string tried;
  const auto data = find_data_directory("scenarios/demo.yaml", &tried);
  if (!data) {
    std::cerr << "hitrack demo: scenarios/demo.yaml not found (looked in " << tried
              << "); set HITRACK_DATA to the folder holding scenarios/ and scripts/\n";
    return 2;
  }
  const fs::path out = args.out;
  std::vector<DemoEntry> entries;
  std::vector<DemoComparison> comparisons;
  std::vector<Scenario> scenarios, compared;
  std::vector<ComparisonOptions> compare_options;
  try {
    DemoManifest manifest = load_demo((*data / "scenarios" / "demo.yaml").string());
    entries = manifest.runs;
    comparisons = manifest.comparisons;
    for (const DemoEntry& e : entries) {
      scenarios.push_back(load_scenario(e.file));
      StagedDirectory::check_replaceable(out / e.name, "summary.json");
    }
    for (const DemoComparison& c : comparisons) {
      compared.push_back(load_scenario(c.file));
      ComparisonOptions o;
      o.leakage.enabled = c.leakage;
      o.leakage.every = c.leakage_every;
      try {
        check_comparison(compared.back(), c.controllers, o);
      } catch (const ScenarioError& e) {
        throw std::runtime_error("comparison '" + c.name + "': " + e.what());
      }
      compare_options.push_back(o);
      StagedDirectory::check_replaceable(out / "compare" / c.name, kComparisonMarker);
    }
  } catch (const std::exception& e) {
    std::cerr << "hitrack demo: " << e.what() << '\n';
    return 2;
  }

  RunOutputOptions options;
  if (!args.no_plots) {
    const fs::path script = *data / "scripts" / "plot_run.py";
    std::string problem;
    std::error_code ec;
    if (!fs::is_regular_file(script, ec)) {
      std::cerr << "warning: no plots: " << script.string() << " not found\n";
    } else if (auto python = find_matplotlib_python(&problem)) {
      options.plot_script = script.string();
      options.python = *python;
    } else {
      std::cerr << "warning: no plots (logs and summaries are complete): " << problem << '\n';
    }
  }

  if (!args.no_plots) {
    std::string problem;
    if (auto web = find_web_directory(&problem))
      options.web_directory = web->string();
    else
      std::cerr << "warning: no replay pages: " << problem << '\n';
  }

  int exit_code = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const DemoEntry& e = entries[i];
    for (const std::string& w : scenarios[i].warnings)
      std::cerr << "warning: " << e.name << ": " << w << '\n';
    options.run.progress = progress_printer(e.name, scenarios[i].simulation.duration);
    try {
      const RunOutputResult r = run_to_directory(scenarios[i], out / e.name, options);
      std::cout << "[" << panel_label(e) << "] " << describe_result(r) << '\n';
      if (!options.plot_script.empty() && !r.plots_written)
        std::cerr << "warning: " << e.name << ": plots not written: " << r.plot_problem << '\n';
      if (!options.web_directory.empty() && !r.replay_written)
        std::cerr << "warning: " << e.name << ": replay.html not written: " << r.replay_problem
                  << '\n';
      if (e.expect_completed && r.outcome.simulation.completed != *e.expect_completed) {
        std::cerr << "hitrack demo: " << e.name << ": expected the run to "
                  << (*e.expect_completed ? "complete" : "stop early") << ", but it "
                  << (r.outcome.simulation.completed ? "completed" : "stopped early") << '\n';
        exit_code = 1;
      }
    } catch (const std::exception& ex) {
      std::cerr << "hitrack demo: " << e.name << ": " << ex.what() << '\n';
      exit_code = 1;
    }
  }

  CompareOutputOptions compare;
  compare.run_plot_script = options.plot_script;
  compare.python = options.python;
  compare.web_directory = options.web_directory;
  if (!options.plot_script.empty()) {
    const fs::path script = *data / "scripts" / "plot_compare.py";
    std::error_code ec;
    if (fs::is_regular_file(script, ec))
      compare.compare_plot_script = script.string();
    else
      std::cerr << "warning: no comparison plots: " << script.string() << " not found\n";
  }
  for (size_t i = 0; i < comparisons.size(); ++i) {
    const DemoComparison& c = comparisons[i];
    compare.comparison = compare_options[i];
    compare.label = "compare/" + c.name;
    try {
      const CompareOutputResult r =
          compare_to_directory(compared[i], c.controllers, out / "compare" / c.name, compare);
      std::cout << "[compare " << c.name << "] " << describe_comparison(r) << '\n';
      if (!compare.compare_plot_script.empty() && !r.plots_written)
        std::cerr << "warning: compare/" << c.name << ": plots not written: " << r.plot_problem
                  << '\n';
    } catch (const std::exception& ex) {
      std::cerr << "hitrack demo: compare/" << c.name << ": " << ex.what() << '\n';
      exit_code = 1;
    }
  }

  // index.html appears complete or not at all
  std::error_code mkdir_error;
  fs::create_directories(out, mkdir_error);
  const fs::path index = out / "index.html";
  const fs::path partial = out / ".index.html.partial";
  {
    std::ofstream f(partial);
    f << index_html(entries, comparisons, out);
    if (!f) {
      std::cerr << "hitrack demo: cannot write " << partial.string() << '\n';
      return 1;
    }
  }
  std::error_code ec;
  fs::rename(partial, index, ec);
  if (ec) {
    std::cerr << "hitrack demo: cannot write " << index.string() << ": " << ec.message() << '\n';
    return 1;
  }
  std::cout << "index: " << index.string() << '\n';
  return exit_code;
}

}  // namespace

void register_demo_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<DemoArguments>();
  CLI::App* demo = app.add_subcommand(
      "demo", "Run the paper's experiments (scenarios/demo.yaml) into --out, with index.html");
  demo->add_option("--out,-o", args->out, "output folder (one sub-folder per run)")->required();
  demo->add_flag("--no-plots", args->no_plots, "write logs and summaries only");
  demo->callback([args, &exit_code] { exit_code = execute_demo(*args); });
}

}  // namespace hitrack::cli
