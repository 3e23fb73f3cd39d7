// The `hitrack run` and `hitrack demo` commands, run as a user runs them:
// exit codes, the files they write, the fields of summary.json, and that a bad
// scenario or output folder leaves nothing behind.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using hitrack::test::CliResult;
using hitrack::test::shell_word;

const std::string kSource = HITRACK_SOURCE_DIR;

std::string read_text(const fs::path& p) { return hitrack::test::read_file(p.string()); }

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("hitrack_cli_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs the tool with `args` (shell words) and environment assignments `env`,
  // in the folder `cwd` (default: the test's own).
  CliResult run(const std::string& args, const std::string& env = "", const fs::path& cwd = {}) {
    return hitrack::test::run_cli(dir_, args, env, cwd);
  }

  // Runs the scenario file `scenario` into the folder `out` without plots,
  // with the further options `options`.
  CliResult run_into(const fs::path& scenario, const fs::path& out,
                     const std::string& options = "") {
    return run("run " + shell_word(scenario) + " --out " + shell_word(out) + " --no-plots" +
               options);
  }

  // Entries of the work folder (where outputs go), to see that nothing is left behind.
  std::vector<std::string> work_entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "work"))
      names.push_back(e.path().filename().string());
    return names;
  }

  fs::path dir_;
};

const std::string kShort = hitrack::test::fig4_arm_yaml() + R"(trajectories:
  qd: {times: [0, 0.5], waypoints: [[-0.1, 1.2], [0.1, 0.8]]}
stack:
  - {name: ee, type: position, frame: ee, components: [x, y], reference: {mapped: qd}}
  - {name: joints, type: joint, reference: {trajectory: qd}}
initial: {q: {trajectory: qd, offset: [0.05, -0.05]}}
simulation: {duration: 0.3}
)";

TEST_F(Cli, RunWritesLogAndSummary) {
  const fs::path out = dir_ / "work" / "fig4d";
  const CliResult r = run_into(kSource + "/scenarios/fig4d.yaml", out);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("fig4d"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("completed 5501 steps"), std::string::npos) << r.out;

  const nlohmann::json s = read_json(out / "summary.json");
  hitrack::test::expect_completed_run_summary(s, "fig4d");
  EXPECT_EQ(s["steps"], 5501);
  EXPECT_GT(s["max_abs_tau"].get<double>(), 0.0);
  ASSERT_EQ(s["tasks"].size(), 2u);
  for (const char* field : {"name", "type", "dim", "final_error", "max_error", "rank_changes",
                            "min_rank", "closest_singular_value_to_threshold"})
    EXPECT_TRUE(s["tasks"][0].contains(field)) << field;
  EXPECT_EQ(s["tasks"][0]["name"], "ee_position");
  EXPECT_EQ(s["tasks"][1]["type"], "joint");
  EXPECT_LE(s["tasks"][0]["final_error"].get<double>(), s["tasks"][0]["max_error"].get<double>());

  // one row per step, a header naming the columns
  const std::vector<std::string> log = lines_of(out / "log.csv");
  ASSERT_EQ(log.size(), 5502u);
  EXPECT_EQ(log[0].rfind("t,q1,q2,qd1,qd2,tau1,tau2,task1.x1,task1.x2,task1.xd1,task1.xd2,", 0), 0u)
      << log[0];
  EXPECT_NE(log[0].find("task2.rank,s_norm,status,finite"), std::string::npos) << log[0];
  // no plots were asked for; nothing but the result is left in the parent
  EXPECT_FALSE(fs::exists(out / "errors.png"));
  EXPECT_EQ(work_entries(), std::vector<std::string>{"fig4d"});
}

TEST_F(Cli, RunThatStopsEarlyExits1WithItsOutputs) {
  const fs::path out = dir_ / "work" / "fig4b";
  const CliResult r = run_into(kSource + "/scenarios/fig4b.yaml", out);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("stopped early"), std::string::npos) << r.out;
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_EQ(s["controller"], "dietrich_ott");
  EXPECT_EQ(s["completed"], false);
  EXPECT_EQ(s["stop_reason"], "singular");
  ASSERT_TRUE(s["diverged_at"].is_number());
  const double stopped = s["diverged_at"].get<double>();
  EXPECT_GT(stopped, 0.0);
  EXPECT_LT(stopped, 5.5);
  // the log ends at the step that stopped the run
  const std::vector<std::string> log = lines_of(out / "log.csv");
  ASSERT_GE(log.size(), 2u);
  EXPECT_NEAR(std::stod(log.back().substr(0, log.back().find(','))), stopped, 1e-9);
  EXPECT_EQ(static_cast<long>(log.size()) - 1, s["steps"].get<long>());
}

TEST_F(Cli, BadScenarioExits2AndCreatesNothing) {
  write(dir_ / "bad.yaml",
        "robot: {planar: {links: [{length: 0.5, mass: 1, com: 0.25, inertia: 0.01}]}}\n"
        "stack: [{type: joint, reference: {constant: [0.1, 0.2]}}]\n"
        "initial: {q: [0]}\nsimulation: {duration: 0.1}\n");
  const fs::path out = dir_ / "work" / "result";
  const CliResult r = run("run " + shell_word(dir_ / "bad.yaml") + " --out " + shell_word(out));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.yaml: stack[0].reference.constant: expected a list of 1 numbers"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(work_entries().empty());
}

TEST_F(Cli, ControllerOverride) {
  const fs::path out = dir_ / "work" / "result";
  // the [13] baseline needs m = n; fig4d has m = 4
  CliResult r = run_into(kSource + "/scenarios/fig4d.yaml", out, " --controller dietrich_ott");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("cannot build controller 'dietrich_ott'"), std::string::npos) << r.err;
  EXPECT_TRUE(work_entries().empty());
  write(dir_ / "short.yaml", kShort);
  r = run_into(dir_ / "short.yaml", out, " --controller nonsense");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown controller 'nonsense'"), std::string::npos) << r.err;
  // the proposed controller on the baseline's scenario
  r = run_into(kSource + "/scenarios/fig4b.yaml", out, " --controller hierarchical");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_json(out / "summary.json")["controller"], "hierarchical");
}

TEST_F(Cli, AnUnrelatedOutputFolderIsLeftAlone) {
  write(dir_ / "short.yaml", kShort);
  write(dir_ / "work" / "mine" / "notes.txt", "keep");
  const CliResult r = run_into(dir_ / "short.yaml", dir_ / "work" / "mine");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("does not look like an earlier result"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(dir_ / "work" / "mine" / "notes.txt"), "keep");
  EXPECT_FALSE(fs::exists(dir_ / "work" / "mine" / "summary.json"));
}

TEST_F(Cli, ARerunReplacesTheEarlierResult) {
  write(dir_ / "short.yaml", kShort);
  const fs::path out = dir_ / "work" / "short";
  ASSERT_EQ(run_into(dir_ / "short.yaml", out).code, 0);
  write(out / "stale.txt", "from before");
  const CliResult r = run_into(dir_ / "short.yaml", out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_EQ(work_entries(), std::vector<std::string>{"short"});
}

TEST_F(Cli, MissingArgumentsExit2) {
  EXPECT_EQ(run("run --out " + shell_word(dir_ / "work" / "x")).code, 2);
  EXPECT_EQ(run("").code, 2);
  EXPECT_TRUE(work_entries().empty());
}

TEST_F(Cli, WithoutOutARunGoesToOutSlashItsName) {
  write(dir_ / "short.yaml", kShort);
  const CliResult r =
      run("run " + shell_word(dir_ / "short.yaml") + " --no-plots", "", dir_ / "work");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_json(dir_ / "work" / "out" / "short" / "summary.json")["scenario"], "short");
  EXPECT_EQ(work_entries(), std::vector<std::string>{"out"});
}

TEST_F(Cli, AMissingScenarioFileIsTheErrorReported) {
  const CliResult r = run("run " + shell_word(dir_ / "nowhere.yaml"), "", dir_ / "work");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nowhere.yaml: cannot"), std::string::npos) << r.err;
  EXPECT_TRUE(work_entries().empty());
}

TEST_F(Cli, VersionIsPrinted) {
  const CliResult r = run("--version");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "hitrack 0.1.0\n");
}

// replay.json comes with every run; `view` makes the page from it and the
// viewer folder (here a stand-in template and viewer, via HITRACK_WEB).
TEST_F(Cli, ViewWritesTheReplayPageFromTheRunsData) {
  write(dir_ / "short.yaml", kShort);
  const fs::path out = dir_ / "work" / "short";
  ASSERT_EQ(run_into(dir_ / "short.yaml", out).code, 0);
  const nlohmann::json replay = read_json(out / "replay.json");
  EXPECT_EQ(replay["format"], "hitrack-replay-1");
  EXPECT_EQ(replay["t"].size(), 301u);            // 0.3 s at 1 ms: every step (fewer than 1000)
  EXPECT_FALSE(fs::exists(out / "replay.html"));  // --no-plots
  write(dir_ / "web" / "replay.html.in",
        "<data>@HITRACK_REPLAY_JSON@</data><js>@HITRACK_VIEWER_JS@</js>");
  write(dir_ / "web" / "viewer.js", "viewer();");
  const std::string env = "HITRACK_WEB=" + shell_word(dir_ / "web");
  const CliResult r = run("view " + shell_word(out), env);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, (out / "replay.html").string() + "\n");
  const std::string page = read_text(out / "replay.html");
  EXPECT_EQ(page.rfind("<data>{", 0), 0u);
  EXPECT_NE(page.find("</data><js>viewer();</js>"), std::string::npos);
  EXPECT_NE(page.find("\\u003crobot"), std::string::npos);  // the URDF, escaped
  EXPECT_EQ(page.find("<robot"), std::string::npos);
  // a folder without replay data
  EXPECT_EQ(run("view " + shell_word(dir_ / "web"), env).code, 2);
}

TEST_F(Cli, RunDrawsThePlots) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no /usr/bin/python3 with matplotlib on this machine";
  write(dir_ / "short.yaml", kShort);
  const fs::path out = dir_ / "work" / "short";
  const CliResult r = run("run " + shell_word(dir_ / "short.yaml") + " --out " + shell_word(out),
                          "HITRACK_PYTHON=/usr/bin/python3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  for (const char* png : {"errors.png", "torques.png", "ranks.png", "motion.png"}) {
    ASSERT_TRUE(fs::exists(out / png)) << png;
    EXPECT_GT(fs::file_size(out / png), 1000u) << png;
  }
}

TEST_F(Cli, APlotFailureIsAWarningAndTheResultIsComplete) {
  write(dir_ / "short.yaml", kShort);
  write(dir_ / "data" / "scripts" / "plot_run.py", "raise SystemExit('cannot draw today')\n");
  const fs::path out = dir_ / "work" / "short";
  const CliResult r = run("run " + shell_word(dir_ / "short.yaml") + " --out " + shell_word(out),
                          "HITRACK_DATA=" + shell_word(dir_ / "data"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: plots not written"), std::string::npos) << r.err;
  EXPECT_EQ(read_json(out / "summary.json")["completed"], true);
  EXPECT_EQ(lines_of(out / "log.csv").size(), 302u);
}

// A data folder with a manifest of two short runs: the [13] baseline of
// Fig. 4 (b), which stops at the singularity, and a short tracking run.
void write_demo_data(const fs::path& data, const std::string& fig4b_expectation) {
  write(data / "scenarios" / "short.yaml", kShort);
  write(data / "scenarios" / "fig4b.yaml", read_text(kSource + "/scenarios/fig4b.yaml"));
  write(data / "scenarios" / "demo.yaml",
        "runs:\n"
        "  - {file: fig4b.yaml, title: 'Baseline', figure: '4', panel: b, expect_completed: " +
            fig4b_expectation +
            "}\n"
            "  - {file: short.yaml, name: tracking, title: 'Short run', figure: '4', panel: d, "
            "expect_completed: true}\n");
}

using CliDemo = Cli;

TEST_F(CliDemo, WritesEveryRunAndTheIndex) {
  write_demo_data(dir_ / "data", "false");
  const fs::path out = dir_ / "work" / "demo";
  const CliResult r =
      run("demo --no-plots --out " + shell_word(out), "HITRACK_DATA=" + shell_word(dir_ / "data"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(read_json(out / "fig4b" / "summary.json")["completed"], false);
  EXPECT_EQ(read_json(out / "tracking" / "summary.json")["completed"], true);
  const std::string index = read_text(out / "index.html");
  EXPECT_NE(index.find("<h2>Fig. 4</h2>"), std::string::npos);
  EXPECT_NE(index.find("(b) Baseline"), std::string::npos);
  EXPECT_NE(index.find("(d) Short run"), std::string::npos);
  // the outcome table is read from the summaries
  EXPECT_NE(index.find("singular"), std::string::npos);
  EXPECT_NE(index.find("dietrich_ott"), std::string::npos);
  EXPECT_EQ(index.find(">NO<"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / ".index.html.partial"));
}

TEST_F(CliDemo, AnUnexpectedOutcomeExits1) {
  write_demo_data(dir_ / "data", "true");
  const fs::path out = dir_ / "work" / "demo";
  const CliResult r =
      run("demo --no-plots --out " + shell_word(out), "HITRACK_DATA=" + shell_word(dir_ / "data"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("fig4b: expected the run to complete, but it stopped early"),
            std::string::npos)
      << r.err;
  EXPECT_NE(read_text(out / "index.html").find(">NO<"), std::string::npos);
}

TEST_F(CliDemo, ABadScenarioStopsTheDemoBeforeAnyRun) {
  write_demo_data(dir_ / "data", "false");
  write(dir_ / "data" / "scenarios" / "short.yaml", kShort + std::string("extra: 1\n"));
  const fs::path out = dir_ / "work" / "demo";
  const CliResult r =
      run("demo --no-plots --out " + shell_word(out), "HITRACK_DATA=" + shell_word(dir_ / "data"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("short.yaml: extra: unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
