// Comparing controllers on one scenario (hitrack/study/controller_comparison.hpp
// and `hitrack compare`): the priority leakage is round-off for the strict
// hierarchy at full rank and clearly not for a probe that offsets the wrong
// level; the table's numbers are those of a plain run; the command's exit
// codes, files, and that bad input leaves nothing behind.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_support.hpp"
#include "hitrack/io/demo_manifest.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/study/controller_comparison.hpp"
#include "hitrack/tools/plot_runner.hpp"
#include "test_support.hpp"

namespace hitrack {
namespace {

namespace fs = std::filesystem;

const std::string kSource = HITRACK_SOURCE_DIR;
const std::string kFig4d = kSource + "/scenarios/fig4d.yaml";

bool listed(const std::string& name) {
  const auto& names = controller_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// m = n = 2 with two levels (x of the tool, then q2), so that the [13]
// baseline can be built too; a short run.
const std::string kSquareStack = test::fig4_arm_yaml() + R"(trajectories:
  qd: {times: [0, 0.4], waypoints: [[-0.1, 1.2], [0.1, 0.8]]}
stack:
  - {name: ee_x, type: position, frame: ee, components: [x], reference: {mapped: qd}}
  - {name: q2, type: joint, joints: [1], reference: {mapped: qd}}
initial: {q: {trajectory: qd, offset: [0.05, -0.05]}}
simulation: {duration: 0.3}
)";

// ------------------------------------------------------------------ OffsetReference

TEST(OffsetReference, OffsetsTheValueOnly) {
  Eigen::VectorXd value(2);
  value << 0.3, -0.2;
  auto inner = std::make_shared<ConstantReference>(value);
  OffsetReference r(inner, 0.1);
  Eigen::VectorXd x(2), xd(2), xdd(2);
  r.evaluate(1.0, x, xd, xdd);
  EXPECT_DOUBLE_EQ(x(0), 0.4);
  EXPECT_DOUBLE_EQ(x(1), -0.1);
  EXPECT_EQ(xd, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(xdd, Eigen::VectorXd::Zero(2));
  EXPECT_THROW(OffsetReference(inner, Eigen::VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(OffsetReference(nullptr, 0.1), std::invalid_argument);
}

TEST(OffsetReference, KeepsTheDerivativesOfATrajectory) {
  const Scenario s = load_scenario(kFig4d);
  const std::shared_ptr<Reference> inner = s.stack[1].reference;
  OffsetReference r(inner, 0.1);
  Eigen::VectorXd x(2), xd(2), xdd(2), x0(2), xd0(2), xdd0(2);
  r.evaluate(1.0, x, xd, xdd);
  inner->evaluate(1.0, x0, xd0, xdd0);
  EXPECT_EQ(x, (x0.array() + 0.1).matrix());
  EXPECT_EQ(xd, xd0);
  EXPECT_EQ(xdd, xdd0);
  EXPECT_GT(xd0.norm(), 0.1);  // the trajectory moves at t = 1 s
}

// ------------------------------------------------------------------ leakage

TEST(PriorityLeakage, HierarchicalOnFig4dIsRoundOffAtFullRank) {
  const Scenario s = load_scenario(kFig4d);
  const ControllerComparison c = compare_controllers(s, {"hierarchical"});
  ASSERT_EQ(c.controllers.size(), 1u);
  const ControllerRun& run = c.controllers[0];
  ASSERT_TRUE(run.completed);
  ASSERT_EQ(run.tasks.size(), 2u);
  const LevelLeakage& L = run.tasks[0].leakage;
  ASSERT_TRUE(L.measured);
  EXPECT_FALSE(run.tasks[1].leakage.measured);  // nothing below the last level
  EXPECT_EQ(L.steps, 5501);
  EXPECT_EQ(L.skipped_steps, 0);
  // the dwell at the stretched configuration is the only rank loss
  EXPECT_GT(L.full_rank_steps, 4000);
  EXPECT_LT(L.full_rank_steps, L.steps);
  // every full-rank step, one by one
  ASSERT_EQ(run.series.t.size(), 5501u);
  long checked = 0;
  for (std::size_t k = 0; k < run.series.t.size(); ++k) {
    if (!run.series.full_rank[0][k]) continue;
    ++checked;
    ASSERT_LE(run.series.value[0][k], 1e-9) << "t = " << run.series.t[k];
  }
  EXPECT_EQ(checked, L.full_rank_steps);
  EXPECT_LE(L.max_full_rank, 1e-9);
  // where the Cartesian task is truncated, the joint task's reference does
  // move the tool: the measurement is not blind
  EXPECT_GT(L.max, 1e-3);
  EXPECT_GT(L.max_time, 1.5);
  EXPECT_LT(L.max_time, 3.0);
}

TEST(PriorityLeakage, TheTableHasThePlainRunsNumbers) {
  Scenario s = load_scenario(kFig4d);
  const ControllerComparison c = compare_controllers(s, {"hierarchical"});
  RunOptions options;
  options.controller = "hierarchical";
  const RunOutcome plain = run_scenario(s, options);
  const ControllerRun& run = c.controllers[0];
  ASSERT_EQ(run.tasks.size(), plain.tasks.size());
  for (std::size_t i = 0; i < plain.tasks.size(); ++i) {
    // the same numbers: stepping the second instances does not disturb the run
    EXPECT_EQ(run.tasks[i].max_error, plain.tasks[i].max_error) << i;
    EXPECT_EQ(run.tasks[i].final_error, plain.tasks[i].final_error) << i;
    EXPECT_EQ(run.tasks[i].name, plain.tasks[i].name);
  }
  EXPECT_EQ(run.max_abs_tau, plain.simulation.max_abs_tau);
  EXPECT_EQ(run.steps, plain.simulation.steps);
  EXPECT_EQ(run.completed, plain.simulation.completed);
  // fig4d: the Cartesian error stays above 1e-3 for a while after the start
  // (0.05 rad offsets) and around the singular dwell, the backup task longer
  EXPECT_GT(run.tasks[0].time_above_threshold, 0.05);
  EXPECT_LT(run.tasks[0].time_above_threshold, 5.5);
  EXPECT_GT(run.max_tau_step, 0.0);
  EXPECT_LE(run.max_tau_step, 2.0 * run.max_abs_tau);
}

TEST(PriorityLeakage, TimeAboveThresholdCountsSteps) {
  Scenario s = load_scenario(kFig4d);
  s.simulation.duration = 0.2;
  ComparisonOptions o;
  o.error_threshold = 0.0;  // every step counts (the error is never exactly 0 here)
  const ControllerComparison c = compare_controllers(s, {"hierarchical"}, o);
  EXPECT_NEAR(c.controllers[0].tasks[0].time_above_threshold, 201 * 0.001, 1e-12);
  o.error_threshold = 1e6;
  const ControllerComparison d = compare_controllers(s, {"hierarchical"}, o);
  EXPECT_EQ(d.controllers[0].tasks[0].time_above_threshold, 0.0);
}

// A probe whose instances have their OWN level's reference offset too
// measures the response of task i to its own reference, which is large: the
// test above can fail.
TEST(PriorityLeakage, AProbeOffsettingTheTaskItselfShowsLeakage) {
  Scenario s = load_scenario(kFig4d);
  s.simulation.duration = 1.0;
  auto primary = make_controller(s, "hierarchical");
  auto plant = make_plant(s);
  PriorityLeakageProbe right(s.stack, [&](int) { return make_controller(s, "hierarchical"); });
  PriorityLeakageProbe wrong(s.stack, [&](int level) {
    auto c = make_controller(s, "hierarchical");
    const UpdateStatus status = c->set_reference(
        level, std::make_shared<OffsetReference>(c->stack()[level].reference, 0.1));
    EXPECT_EQ(status, UpdateStatus::ok);
    return c;
  });
  long k = 0;
  const SimulationResult r = simulate(
      *primary, *plant, s.simulation,
      [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&, const TrackingController& c) {
        right.observe(t, c, k);
        wrong.observe(t, c, k);
        ++k;
      });
  ASSERT_TRUE(r.completed);
  // no rank loss in the first second
  EXPECT_EQ(right.levels()[0].full_rank_steps, 1001);
  EXPECT_EQ(wrong.levels()[0].full_rank_steps, 1001);
  EXPECT_LE(right.levels()[0].max_full_rank, 1e-9);
  // K' δ = 10 m/s of reference velocity, damped by D' = 5Λ: tens of m/s²
  EXPECT_GT(wrong.levels()[0].max_full_rank, 1.0);
  EXPECT_EQ(right.instances(), 1);
  EXPECT_GT(right.seconds(), 0.0);
  EXPECT_EQ(right.instance_steps(), 1001);
}

// A three-link arm, tool position then joints (m = 5 > n = 3): the joint
// task keeps one degree of freedom (rank 1 of J̄_1), so that its reference
// reaches τ.
std::string three_link(const std::string& law) {
  return R"(robot:
  planar:
    gravity: 9.81
    links:
      - {length: 0.4, mass: 3.0, com: 0.2, inertia: 0.04}
      - {length: 0.4, mass: 2.0, com: 0.2, inertia: 0.03}
      - {length: 0.3, mass: 1.0, com: 0.15, inertia: 0.01}
trajectories:
  qd: {times: [0, 1.0], waypoints: [[0.2, 0.9, 0.6], [0.9, 0.3, -0.4]]}
stack:
  - {name: ee, type: position, frame: ee, components: [x, y], reference: {mapped: qd}}
  - {name: joints, type: joint, reference: {trajectory: qd}}
controller: {name: hierarchical, law: )" +
         law + R"(}
initial: {q: {trajectory: qd, offset: [0.05, -0.05, 0.05]}}
simulation: {duration: 1.0}
)";
}

// Law (22) feeds Γ_s v_r forward instead of cancelling Γ_s v (Remark 1 of the
// paper: "if a strict decoupling between the tasks is not a requirement"):
// v_r of the joint task depends on its reference, and Γ_s couples it into the
// Cartesian task's acceleration, at full rank. Law (20) on the same stack
// does not leak. A controller built in the test whose lower task does leak.
TEST(PriorityLeakage, TheFeedforwardLawLeaksTheDecoupledOneDoesNot) {
  const Scenario decoupled = parse_scenario(three_link("decoupled"), "three_link");
  const Scenario feedforward = parse_scenario(three_link("feedforward"), "three_link");
  const ControllerComparison a = compare_controllers(decoupled, {"hierarchical"});
  const ControllerComparison b = compare_controllers(feedforward, {"hierarchical"});
  const LevelLeakage& La = a.controllers[0].tasks[0].leakage;
  const LevelLeakage& Lb = b.controllers[0].tasks[0].leakage;
  ASSERT_TRUE(a.controllers[0].completed);
  ASSERT_TRUE(b.controllers[0].completed);
  EXPECT_EQ(La.full_rank_steps, 1001);
  EXPECT_EQ(Lb.full_rank_steps, 1001);
  EXPECT_LE(La.max_full_rank, 1e-9);
  EXPECT_GT(Lb.max_full_rank, 1e-3);
}

// A controller mixing the levels (soft priorities) leaks at full rank.
TEST(PriorityLeakage, SoftWeightedLeaksAtFullRank) {
  if (!listed("soft_weighted")) GTEST_SKIP() << "no soft_weighted controller in this build";
  Scenario s = load_scenario(kFig4d);
  s.simulation.duration = 1.0;
  const ControllerComparison c = compare_controllers(s, {"hierarchical", "soft_weighted"});
  EXPECT_LE(c.controllers[0].tasks[0].leakage.max_full_rank, 1e-9);
  EXPECT_GT(c.controllers[1].tasks[0].leakage.max_full_rank, 1e-6);
}

TEST(PriorityLeakage, SubsampledStepsOnly) {
  Scenario s = load_scenario(kFig4d);
  s.simulation.duration = 0.5;
  ComparisonOptions o;
  o.leakage.every = 10;
  const ControllerComparison c = compare_controllers(s, {"hierarchical"}, o);
  const ControllerRun& run = c.controllers[0];
  EXPECT_EQ(run.tasks[0].leakage.steps, 51);  // steps 0, 10, …, 500
  EXPECT_EQ(run.series.t.size(), 51u);
  EXPECT_DOUBLE_EQ(run.series.t[1], 0.01);
  EXPECT_LE(run.tasks[0].leakage.max_full_rank, 1e-9);
}

TEST(PriorityLeakage, WithoutLeakageNoInstances) {
  Scenario s = load_scenario(kFig4d);
  s.simulation.duration = 0.1;
  ComparisonOptions o;
  o.leakage.enabled = false;
  const ControllerComparison c = compare_controllers(s, {"hierarchical"}, o);
  EXPECT_EQ(c.controllers[0].leakage_seconds, 0.0);
  EXPECT_TRUE(std::isnan(c.controllers[0].tasks[0].leakage.max));
  EXPECT_TRUE(c.controllers[0].series.t.empty());
  const nlohmann::json j = nlohmann::json::parse(comparison_json(c));
  EXPECT_TRUE(j["controllers"][0]["tasks"][0]["leakage"].is_null());
}

TEST(PriorityLeakage, AnInstanceOfAnotherStackIsRejected) {
  const Scenario s = load_scenario(kFig4d);
  const Scenario other = parse_scenario(kSquareStack);
  try {
    PriorityLeakageProbe probe(s.stack,
                               [&](int) { return make_controller(other, "hierarchical"); });
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another stack"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ checks and tables

TEST(Comparison, UnknownDuplicateAndUnbuildableControllersAreNamed) {
  const Scenario s = load_scenario(kFig4d);
  auto message = [&](const std::vector<std::string>& names) {
    try {
      check_comparison(s, names);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"hierarchical", "nonesuch"}).find("unknown controller 'nonesuch'"),
            std::string::npos);
  EXPECT_NE(message({"hierarchical", "hierarchical"}).find("listed twice"), std::string::npos);
  EXPECT_NE(message({}).find("no controller"), std::string::npos);
  EXPECT_NE(message({"hierarchical", ""}).find("empty controller name"), std::string::npos);
  const std::string m = message({"hierarchical", "dietrich_ott"});
  EXPECT_NE(m.find("dietrich_ott"), std::string::npos) << m;
  EXPECT_NO_THROW(check_comparison(s, {"hierarchical"}));
}

TEST(Comparison, EveryListedControllerThatBuildsCanBeCompared) {
  // the list is not hard-coded: whatever controller_names() has that fits the stack
  Scenario s = parse_scenario(kSquareStack);
  std::vector<std::string> names;
  for (const std::string& n : controller_names()) {
    try {
      make_controller(s, n);
      names.push_back(n);
    } catch (const ScenarioError&) {
    }
  }
  ASSERT_GE(names.size(), 2u);  // hierarchical and dietrich_ott at least
  const ControllerComparison c = compare_controllers(s, names);
  ASSERT_EQ(c.controllers.size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    EXPECT_EQ(c.controllers[k].name, names[k]);
    ASSERT_EQ(c.controllers[k].tasks.size(), 2u);
    EXPECT_TRUE(c.controllers[k].tasks[0].leakage.measured);
    EXPECT_GT(c.controllers[k].tasks[0].leakage.steps, 0) << names[k];
  }
  // the strict ones: round-off at full rank (the damped ones are strict
  // wherever nothing is damped, which is what "at full rank" counts)
  for (const ControllerRun& run : c.controllers) {
    if (run.name == "hierarchical" || run.name == "dietrich_ott" ||
        run.name == "hierarchical_damped" || run.name == "nullspace_dls") {
      EXPECT_GT(run.tasks[0].leakage.full_rank_steps, 0) << run.name;
      EXPECT_LE(run.tasks[0].leakage.max_full_rank, 1e-9) << run.name;
    }
  }

  const nlohmann::json j = nlohmann::json::parse(comparison_json(c));
  ASSERT_EQ(j["controllers"].size(), names.size());
  for (const auto& r : j["controllers"]) {
    ASSERT_EQ(r["tasks"].size(), 2u);
    EXPECT_TRUE(r["tasks"][0]["leakage"].is_object());
    EXPECT_TRUE(r["tasks"][1]["leakage"].is_null());
    for (const char* key :
         {"completed", "stop_reason", "max_abs_tau", "max_tau_step", "wall_seconds", "steps"})
      EXPECT_TRUE(r.contains(key)) << key;
  }
  std::istringstream csv(comparison_csv(c));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 1 + 2 * names.size());
  EXPECT_EQ(lines[0].rfind("controller,law,completed,stop_reason,", 0), 0u);
  const std::string md = comparison_markdown(c);
  EXPECT_NE(md.find("| 1. ee_x (position, 1) | hierarchical |"), std::string::npos) << md;
  const std::string leak = leakage_csv(c.controllers[0]);
  EXPECT_EQ(leak.rfind("t,ee_x.leakage,ee_x.full_rank\n", 0), 0u) << leak.substr(0, 80);
}

// ------------------------------------------------------------------ demo manifest

class CompareTemp : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("hitrack_compare_") + info->test_suite_name() +
                                        "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

using DemoCompare = CompareTemp;

TEST(DemoCompareManifest, TheDemoListsOnlyKnownControllers) {
  const DemoManifest m = load_demo(kSource + "/scenarios/demo.yaml");
  ASSERT_GE(m.comparisons.size(), 2u);
  EXPECT_EQ(m.comparisons[0].name, "fig4d");
  for (const DemoComparison& c : m.comparisons) {
    EXPECT_GE(c.controllers.size(), 1u);
    for (const std::string& n : c.controllers) EXPECT_TRUE(listed(n)) << n;
    EXPECT_NO_THROW(check_comparison(load_scenario(c.file), c.controllers)) << c.name;
  }
}

TEST_F(DemoCompare, AnUnknownControllerIsRejectedAtItsKey) {
  std::ofstream(dir_ / "fig4d.yaml") << test::read_file(kFig4d);
  std::ofstream(dir_ / "demo.yaml")
      << "runs: []\ncompare:\n  - {file: fig4d.yaml, controllers: [hierarchical, nonesuch], "
         "title: X}\n";
  try {
    load_demo((dir_ / "demo.yaml").string());
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "compare[0].controllers[1]");
    EXPECT_NE(e.message().find("unknown controller 'nonesuch'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("'hierarchical'"), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / "demo.yaml")
      << "runs: []\ncompare:\n  - {file: fig4d.yaml, controllers: [hierarchical], title: X, "
         "leakage_every: 0}\n";
  EXPECT_THROW(load_demo((dir_ / "demo.yaml").string()), ScenarioError);
  std::ofstream(dir_ / "demo.yaml")
      << "runs: []\ncompare:\n  - {file: fig4d.yaml, controllers: [hierarchical], title: X, "
         "leakage: false, leakage_every: 5, note: N}\n";
  const DemoManifest m = load_demo((dir_ / "demo.yaml").string());
  ASSERT_EQ(m.comparisons.size(), 1u);
  EXPECT_FALSE(m.comparisons[0].leakage);
  EXPECT_EQ(m.comparisons[0].leakage_every, 5);
  EXPECT_EQ(m.comparisons[0].note, "N");
}

// ------------------------------------------------------------------ command line

using test::CliResult;
using test::shell_word;

class CompareCli : public CompareTemp {
 protected:
  // Runs the tool with `args` in `cwd` (default: here), with the environment
  // assignments `env` (e.g. HITRACK_DATA=...).
  CliResult run(const std::string& args, const fs::path& cwd = {}, const std::string& env = "") {
    return test::run_cli(dir_, args, env, cwd);
  }
  std::vector<std::string> work_entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "work"))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path square() {
    const fs::path p = dir_ / "square.yaml";
    std::ofstream(p) << kSquareStack;
    return p;
  }
};

TEST_F(CompareCli, AnUnknownControllerExits2AndCreatesNothing) {
  const CliResult r = run("compare " + shell_word(kFig4d) +
                          " --controllers hierarchical,nonesuch --no-plots --out " +
                          shell_word(dir_ / "work" / "cmp"));
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("unknown controller 'nonesuch'"), std::string::npos) << r.err;
  EXPECT_TRUE(work_entries().empty());
}

TEST_F(CompareCli, AControllerThatCannotBeBuiltExits2NamingIt) {
  // [13] inverts the extended Jacobian: fig4d has m = 4, n = 2
  const CliResult r = run(
      "compare " + shell_word(kFig4d) + " --controllers hierarchical," + "dietrich_ott --no-plots",
      dir_ / "work");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("dietrich_ott"), std::string::npos) << r.err;
  EXPECT_TRUE(work_entries().empty());
}

TEST_F(CompareCli, WritesOneEntryPerControllerAndTask) {
  // without --out: out/compare/<scenario name>
  const CliResult r =
      run("compare " + shell_word(square()) + " --controllers hierarchical,dietrich_ott --no-plots",
          dir_ / "work");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const fs::path out = dir_ / "work" / "out" / "compare" / "square";
  std::ifstream in(out / "comparison.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scenario"], "square");
  ASSERT_EQ(j["controllers"].size(), 2u);
  EXPECT_EQ(j["controllers"][0]["name"], "hierarchical");
  EXPECT_EQ(j["controllers"][1]["name"], "dietrich_ott");
  for (const auto& c : j["controllers"]) {
    ASSERT_EQ(c["tasks"].size(), 2u);
    EXPECT_EQ(c["tasks"][0]["name"], "ee_x");
    EXPECT_EQ(c["tasks"][1]["name"], "q2");
    EXPECT_LE(c["tasks"][0]["leakage"]["max_full_rank"].get<double>(), 1e-9);
    const std::string name = c["name"];
    // each controller's ordinary run folder, with its leakage over time
    EXPECT_TRUE(fs::is_regular_file(out / name / "summary.json")) << name;
    EXPECT_TRUE(fs::is_regular_file(out / name / "log.csv")) << name;
    EXPECT_TRUE(fs::is_regular_file(out / name / "leakage.csv")) << name;
  }
  for (const char* f : {"comparison.csv", "comparison.md"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "errors.png"));
  EXPECT_NE(r.out.find("hierarchical: completed"), std::string::npos) << r.out;
  // nothing else left behind (no staging folders)
  EXPECT_EQ(work_entries(), std::vector<std::string>{"out"});
  std::vector<std::string> parent;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    parent.push_back(e.path().filename().string());
  EXPECT_EQ(parent, std::vector<std::string>{"square"});

  // a rerun replaces it (the scenario may also follow the option); an
  // unrelated folder is not replaced
  const CliResult again = run("compare -c hierarchical " + shell_word(square()) +
                                  " --no-plots --no-leakage --out " + shell_word(out),
                              dir_ / "work");
  ASSERT_EQ(again.code, 0) << again.err;
  std::ifstream in2(out / "comparison.json");
  EXPECT_EQ(nlohmann::json::parse(in2)["controllers"].size(), 1u);
  EXPECT_FALSE(fs::exists(out / "dietrich_ott"));
  std::ofstream(dir_ / "work" / "notes.txt") << "keep";
  const CliResult refused =
      run("compare " + shell_word(square()) + " --controllers hierarchical --no-plots --out " +
              shell_word(dir_ / "work"),
          dir_ / "work");
  EXPECT_EQ(refused.code, 2);
  EXPECT_TRUE(fs::exists(dir_ / "work" / "notes.txt"));
}

TEST_F(CompareCli, WritesTheOverlaidPlots) {
  if (!find_matplotlib_python()) GTEST_SKIP() << "no Python with matplotlib";
  const fs::path out = dir_ / "work" / "cmp";
  const CliResult r = run("compare " + shell_word(square()) +
                          " --controllers hierarchical,dietrich_ott --out " + shell_word(out));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* f : {"errors.png", "torques.png", "leakage.png"})
    EXPECT_GT(fs::file_size(out / f), 1000u) << f << "\n" << r.err;
  EXPECT_TRUE(fs::is_regular_file(out / "hierarchical" / "errors.png")) << r.err;
  EXPECT_EQ(r.err.find("plots not written"), std::string::npos) << r.err;
}

TEST_F(CompareCli, TheDemoRunsItsComparisonsIntoCompareSlashName) {
  const fs::path data = dir_ / "data";
  fs::create_directories(data / "scenarios");
  std::ofstream(data / "scenarios" / "square.yaml") << kSquareStack;
  std::ofstream(data / "scenarios" / "demo.yaml")
      << "runs:\n  - {file: square.yaml, title: S, figure: '1'}\ncompare:\n"
         "  - {file: square.yaml, name: sq, controllers: [hierarchical, dietrich_ott], "
         "title: Square, note: Both}\n";
  const fs::path out = dir_ / "work" / "demo";
  const std::string env = "HITRACK_DATA=" + shell_word(data);
  const CliResult r = run("demo --no-plots --out " + shell_word(out), {}, env);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::ifstream in(out / "compare" / "sq" / "comparison.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["controllers"].size(), 2u);
  EXPECT_TRUE(fs::is_regular_file(out / "compare" / "sq" / "dietrich_ott" / "summary.json"));
  EXPECT_TRUE(fs::is_regular_file(out / "square" / "summary.json"));
  const std::string index = test::read_file((out / "index.html").string());
  EXPECT_NE(index.find("Controllers compared"), std::string::npos);
  EXPECT_NE(index.find("compare/sq/hierarchical/"), std::string::npos);
  EXPECT_NE(index.find("<h3>Square</h3>"), std::string::npos);

  // a comparison whose controller cannot be built: exit 2, nothing written
  fs::remove_all(out);
  std::ofstream(data / "scenarios" / "fig4d.yaml") << test::read_file(kFig4d);
  std::ofstream(data / "scenarios" / "demo.yaml")
      << "runs:\n  - {file: square.yaml, title: S, figure: '1'}\ncompare:\n"
         "  - {file: fig4d.yaml, controllers: [hierarchical, dietrich_ott], title: X}\n";
  const CliResult bad = run("demo --no-plots --out " + shell_word(out), {}, env);
  EXPECT_EQ(bad.code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("comparison 'fig4d'"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("dietrich_ott"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CompareCli, ThePlotScriptReportsAnUnreadableFolder) {
  const auto python = find_matplotlib_python();
  if (!python) GTEST_SKIP() << "no Python with matplotlib";
  const std::string command = shell_word(*python) + " " +
                              shell_word(kSource + "/scripts/plot_compare.py") + " " +
                              shell_word(dir_ / "work") + " >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1);
}

}  // namespace
}  // namespace hitrack
