// The robustness studies (docs/robustness.md) at CI size, with the studies'
// own sampler and fixed seeds: 200 starts of fig4d at ±0.5 rad all converge,
// 20 starts of fig6 at ±0.1 rad converge, fig4d on MuJoCo with 20 % inertial
// errors stays within a stated multiple of the nominal run's errors; and the
// pieces: the sampler's box, the channels at the true state, a kept failure
// file that reproduces its run, the tables' counts.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "hitrack/study/error_channels.hpp"
#include "hitrack/study/robustness_study.hpp"
#include "hitrack/study/scenario_overrides.hpp"
#include "hitrack/study/start_sampler.hpp"
#include "hitrack/study/trial_pool.hpp"
#include "robot_test_support.hpp"

using namespace hitrack;

namespace {

std::string scenario_path(const std::string& name) {
  return std::string(HITRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

std::vector<TrialSpec> basin_specs(const std::string& scenario, double amplitude, int count,
                                   std::uint64_t seed) {
  RobustnessOptions o;
  o.studies = {"basin"};
  o.fig4d_starts_per_cell = 0;
  o.fig4d_rk4_starts_per_cell = 0;
  o.fig6_starts_per_cell = 0;
  const Scenario s = load_scenario(scenario_path(scenario));
  Eigen::VectorXd x(s.dof()), xd(s.dof()), xdd(s.dof());
  s.joint_trajectories.at("qd")->evaluate(s.joint_trajectory_start.at("qd"), x, xd, xdd);
  StartBox box;
  box.amplitude = amplitude;
  const auto starts =
      sample_starts(x, s.model->position_lower(), s.model->position_upper(), box, count, seed);
  std::vector<TrialSpec> specs;
  for (int i = 0; i < count; ++i) {
    TrialSpec t;
    t.study = "basin";
    t.cell = "A";
    t.index = i;
    t.q0 = starts[i].q;
    t.qd0 = starts[i].qd;
    specs.push_back(t);
  }
  return specs;
}

TEST(StartSampler, DrawsInsideTheBoxAndTheLimitsReproducibly) {
  const Eigen::Vector3d ref(0.0, 1.0, 2.5);
  const Eigen::Vector3d lower(-3, -3, -3), upper(3, 3, 2.8);
  StartBox box;
  box.amplitude = 0.5;
  box.velocity = 2.0;
  const auto a = sample_starts(ref, lower, upper, box, 500, 11);
  const auto b = sample_starts(ref, lower, upper, box, 500, 11);
  double spread = 0;
  int clipped = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].q, b[i].q);
    EXPECT_EQ(a[i].qd, b[i].qd);
    EXPECT_LE((a[i].q - ref).cwiseAbs().maxCoeff(), 0.5);
    EXPECT_LE(a[i].qd.cwiseAbs().maxCoeff(), 2.0);
    EXPECT_LE(a[i].q(2), 2.8 - 0.01 + 1e-15);
    clipped += a[i].q(2) == 2.8 - 0.01;
    spread = std::max(spread, std::abs(a[i].q(0) - ref(0)));
  }
  EXPECT_GT(spread, 0.45) << "the box is filled, not a smaller one";
  EXPECT_GT(clipped, 100) << "q3 > 2.79 happens for 58 % of the draws";
  box.amplitude = 10;  // the whole circle
  for (const auto& s : sample_starts(Eigen::Vector3d::Zero(), -Eigen::Vector3d::Constant(INFINITY),
                                     Eigen::Vector3d::Constant(INFINITY), box, 200, 3))
    EXPECT_LE(s.q.cwiseAbs().maxCoeff(), M_PI);
  EXPECT_THROW(sample_starts(ref, lower.head(2), upper, box, 1, 1), std::invalid_argument);
}

// The CI case: every one of 200 random starts ±0.5 rad of fig4d
// (Euler, 1 ms) converges below 1e-3 within the run.
TEST(RobustnessBasin, Fig4dFrom200StartsWithinHalfARadianAllConverge) {
  const auto specs = basin_specs("fig4d", 0.5, 200, 2026);
  const auto results = run_trials(scenario_path("fig4d"), {}, specs, TrialCriteria{}, 2);
  int converged = 0;
  double slowest = 0;
  for (const TrialResult& r : results) {
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.converged) << "start " << r.spec.index << ": " << r.simulation.stop_reason;
    converged += r.converged;
    slowest = std::max(slowest, r.time_to_converge);
  }
  EXPECT_EQ(converged, 200);
  // K' = 100, D' = 5: errors of ~0.5 rad decay below 1e-3 in about 1.4 s
  EXPECT_LT(slowest, 2.0);
  EXPECT_GT(slowest, 0.5);
}

TEST(RobustnessBasin, Fig6From20StartsWithinATenthOfARadianConverge) {
  const auto specs = basin_specs("fig6_mujoco", 0.1, 20, 2026);
  const auto results = run_trials(scenario_path("fig6_mujoco"), {}, specs, TrialCriteria{}, 2);
  for (const TrialResult& r : results) {
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.converged) << "start " << r.spec.index << ": " << r.simulation.stop_reason;
    ASSERT_EQ(r.channels.size(), 10u);  // e_O, e_p, e_q and the seven tasks
    EXPECT_EQ(r.channels[0], "e_O");
    EXPECT_LT(r.figures[1].max_after_settle, 1e-4) << "e_p during the circle";
  }
}

// fig4d on MuJoCo with every link's mass and inertia off by up to 20 % and its
// centre of mass by up to 1 cm: the errors after 3 s grow, but stay within 5
// times those of the nominal plant (the full study: 1.9 times in the median,
// 4.3 times at worst, over 20 seeds).
TEST(RobustnessMismatch, Fig4dAt20PercentStaysWithinFiveTimesTheNominalErrors) {
  TrialSpec nominal;
  nominal.study = "mismatch";
  TrialSpec perturbed = nominal;
  perturbed.inertial_error = InertialPerturbation{0.2, 0.01, 1};
  const auto results =
      run_trials(scenario_path("fig4d_mujoco"), {}, {nominal, perturbed}, TrialCriteria{}, 2);
  ASSERT_TRUE(results[0].converged && results[1].converged);
  for (std::size_t k = 0; k < results[0].figures.size(); ++k) {
    const double base = results[0].figures[k].max_after_settle;
    const double with_error = results[1].figures[k].max_after_settle;
    EXPECT_GT(with_error, 1.2 * base) << results[0].channels[k] << ": the error has an effect";
    EXPECT_LT(with_error, 5.0 * base) << results[0].channels[k];
  }
}

// Without noise the channels read the controller's own x̃; on an own model
// copy at the same (true) state they must be the same numbers.
TEST(ErrorChannels, TrueStateCopyAgreesWithTheControllerWithoutNoise) {
  const Scenario s = load_scenario(scenario_path("fig6"));
  auto controller = make_controller(s);
  ErrorChannels own(s, *controller, true), read(s, *controller, false);
  Eigen::VectorXd tau(7);
  for (double t : {0.0, 1.3, 4.0}) {
    Eigen::VectorXd x(7), xd(7), xdd(7);
    s.joint_trajectories.at("qd")->evaluate(t, x, xd, xdd);
    const Eigen::VectorXd q = x + Eigen::VectorXd::Constant(7, 0.02);
    ASSERT_TRUE(usable(controller->step(t, q, xd, tau)));
    own.evaluate(t, q, xd, *controller);
    read.evaluate(t, q, xd, *controller);
    ASSERT_EQ(own.values().size(), 10);
    for (Eigen::Index c = 0; c < own.values().size(); ++c)
      EXPECT_NEAR(own.values()(c), read.values()(c), 1e-12 + 1e-9 * read.values()(c))
          << own.names()[static_cast<std::size_t>(c)] << " at t = " << t;
    EXPECT_GT(own.values()(2), 0.01) << "e_q sees the 0.02 rad offsets";
  }
}

// A trial written as a scenario file reproduces the run exactly.
TEST(Trial, WrittenScenarioReproducesTheRun) {
  TrialSpec t;
  t.study = "mismatch";
  t.cell = "x";
  t.q0 = Eigen::Vector2d(0.0123456789012345, 1.1);
  t.qd0 = Eigen::Vector2d(0.3, -0.7);
  t.disturbances = LoopDisturbances{};
  t.disturbances->actuation_delay = 1;
  t.disturbances->q_noise = 1e-4;
  t.disturbances->noise_seed = 4;
  t.disturbances->torque_limit = Eigen::Vector2d(30, 30);
  t.inertial_error = InertialPerturbation{0.1, 0.005, 9};
  t.joint_friction = Eigen::Vector2d(0.05, 0.1);
  const Scenario base = load_scenario(scenario_path("fig4d_mujoco"));
  const TrialResult direct = run_trial(base, t, TrialCriteria{});
  ASSERT_TRUE(direct.error.empty()) << direct.error;
  const std::string text = test::read_file(scenario_path("fig4d_mujoco"));
  const std::string written = trial_yaml(text, t, "kept", "line one\nline two");
  EXPECT_EQ(written.rfind("# line one\n# line two\n", 0), 0u) << written;
  const Scenario reloaded =
      parse_scenario(written, "kept.yaml", std::string(HITRACK_SOURCE_DIR) + "/scenarios");
  EXPECT_EQ(reloaded.name, "kept");
  const TrialResult again = run_trial(reloaded, TrialSpec{}, TrialCriteria{});
  ASSERT_TRUE(again.error.empty()) << again.error;
  EXPECT_EQ(again.simulation.max_abs_tau, direct.simulation.max_abs_tau);
  EXPECT_EQ(again.simulation.saturated_steps, direct.simulation.saturated_steps);
  ASSERT_EQ(again.figures.size(), direct.figures.size());
  for (std::size_t k = 0; k < direct.figures.size(); ++k)
    EXPECT_EQ(again.figures[k].final, direct.figures[k].final) << direct.channels[k];
}

TEST(RobustnessSummary, CountsPerCellAndStops) {
  StudyGroup g{"g", "basin", "title", "scenarios/x.yaml", {}};
  std::vector<TrialResult> results(5);
  for (int i = 0; i < 5; ++i) {
    results[i].spec.cell = i < 3 ? "a" : "b";
    results[i].channels = {"e"};
    results[i].deciding = {true};
    results[i].figures.resize(1);
    results[i].figures[0].max_after_settle = 1e-4 * (i + 1);
    results[i].dt = 1e-3;
    results[i].simulation.completed = i != 1;
    results[i].simulation.max_abs_tau = 10.0 * (i + 1);
    results[i].converged = i != 1 && i != 4;
    results[i].time_to_converge = results[i].converged ? 0.5 * (i + 1) : INFINITY;
  }
  results[1].simulation.stop_reason = "torque_bound";
  const nlohmann::json s = summarise_group(g, results);
  ASSERT_EQ(s["cells"].size(), 2u);
  const auto& a = s["cells"][0];
  EXPECT_EQ(a["cell"], "a");
  EXPECT_EQ(a["trials"], 3);
  EXPECT_EQ(a["converged"], 2);
  EXPECT_DOUBLE_EQ(a["fraction"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(a["stops"]["torque_bound"], 1);
  EXPECT_DOUBLE_EQ(a["time_to_converge"]["median"].get<double>(), 1.0);  // 0.5 and 1.5
  EXPECT_DOUBLE_EQ(a["max_abs_tau"]["max"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(a["channels"]["e"]["max_after_settle"]["max"].get<double>(), 3e-4);
  const auto& b = s["cells"][1];
  EXPECT_EQ(b["converged"], 1);
  EXPECT_EQ(b["stops"]["not_converged"], 1);
  EXPECT_EQ(b["only_posture_off"], 1) << "one channel: the posture is all there is";
  EXPECT_EQ(a["only_posture_off"], 0) << "a stop is not a posture winding";
  const std::string md = robustness_markdown({{"groups", {s}}});
  EXPECT_NE(md.find("| a | 3 | 2 (66.7 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("torque_bound 1"), std::string::npos) << md;
  const std::string csv = trials_csv(results);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
}

TEST(RobustnessGroups, UnknownStudyIsRejectedByName) {
  RobustnessOptions o;
  o.studies = {"basin", "earthquake"};
  test::expect_message<std::invalid_argument>([&] { robustness_groups(HITRACK_SOURCE_DIR, o); },
                                              {"unknown study 'earthquake'", "pushes"});
}

TEST(ScenarioOverrides, SetKeysByPathAndNameBadPaths) {
  const std::string text = "a: {b: 1}\nlist:\n  - {x: 1}\n  - {x: 2}\nscalar: 3\n";
  const std::string out = apply_overrides(
      text, {{"a.b", "5"}, {"list[1].x", "[1, 2]"}, {"a.new.deep", "yes"}, {"list[0]", "{y: 0}"}});
  EXPECT_NE(out.find("b: 5"), std::string::npos) << out;
  EXPECT_NE(out.find("deep: yes"), std::string::npos) << out;
  EXPECT_NE(out.find("y: 0"), std::string::npos) << out;
  EXPECT_EQ(out.find("x: 1"), std::string::npos) << "list[0] replaced whole: " << out;
  EXPECT_EQ(apply_overrides(text, {}), text);
  test::expect_message<std::invalid_argument>(
      [&] {
        apply_overrides(text, {{"list[5].x", "1"}});
      },
      {"list[5].x", "no list element [5]"});
  test::expect_message<std::invalid_argument>(
      [&] {
        apply_overrides(text, {{"scalar.x", "1"}});
      },
      {"scalar.x", "under a scalar"});
  test::expect_message<std::invalid_argument>(
      [&] {
        apply_overrides(text, {{"a..b", "1"}});
      },
      {"malformed key path 'a..b'"});
  test::expect_message<std::invalid_argument>(
      [&] {
        apply_overrides(text, {{"list[x]", "1"}});
      },
      {"malformed"});
}

// A group variant through overrides: fig4d with the feedback bounded, loaded
// as the study loads it, has the bound in its gains.
TEST(ScenarioOverrides, LoadWithOverridesSetsTheGainBound) {
  const Scenario s = load_with_overrides(scenario_path("fig4d"),
                                         {{"stack[0].gains.max_feedback_velocity", "1.0"}});
  EXPECT_EQ(s.stack[0].gains.max_feedback_velocity, 1.0);
  EXPECT_TRUE(std::isinf(s.stack[1].gains.max_feedback_velocity));
  EXPECT_EQ(s.stack[0].gains.stiffness(0, 0), 100.0) << "the rest of the file is kept";
}

// `hitrack robustness` end to end at a small size: the files, and figures
// that come from the runs (the push moves the tool, the delay costs accuracy).
TEST(RobustnessCommand, WritesTheReportTablesAndFailureFiles) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hitrack_robustness_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string command = std::string(HITRACK_CLI) +
                              " robustness --only pushes,delay_noise --noise-seeds 1 --no-plots"
                              " --out " +
                              (dir / "out").string() + " > " + (dir.string() + ".log") + " 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << test::read_file(dir.string() + ".log");
  for (const char* f : {"summary.json", "report.md", "pushes_fig6.csv", "delay_noise_fig6.csv",
                        "delay_noise_fig4d.csv"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out" / f)) << f;
  const nlohmann::json summary =
      nlohmann::json::parse(test::read_file((dir / "out" / "summary.json").string()));
  EXPECT_EQ(summary["command"], "hitrack robustness --only pushes,delay_noise --noise-seeds 1");
  EXPECT_NE(summary["commit"], "");
  ASSERT_EQ(summary["groups"].size(), 3u);
  const auto& pushes = summary["groups"][2];
  ASSERT_EQ(pushes["id"], "pushes_fig6");
  ASSERT_EQ(pushes["cells"].size(), 4u);
  const double quiet = pushes["cells"][0]["channels"]["e_p"]["push_peak"].is_null()
                           ? 0.0
                           : pushes["cells"][0]["channels"]["e_p"]["push_peak"].get<double>();
  EXPECT_EQ(quiet, 0.0) << "no push, no push figures";
  for (int c = 1; c < 4; ++c) {
    const double peak = pushes["cells"][c]["channels"]["e_p"]["push_peak"].get<double>();
    EXPECT_GT(peak, 1e-3) << pushes["cells"][c]["cell"];  // 20 N moves the tool by millimetres
    EXPECT_LT(peak, 0.1) << pushes["cells"][c]["cell"];
  }
  const auto& delay = summary["groups"][0];
  ASSERT_EQ(delay["id"], "delay_noise_fig6");
  const double none = delay["cells"][0]["channels"]["e_p"]["max_after_settle"]["max"];
  const double two = delay["cells"][2]["channels"]["e_p"]["max_after_settle"]["max"];
  EXPECT_GT(two, none) << "two periods of delay cost accuracy";
  const std::string report = test::read_file((dir / "out" / "report.md").string());
  EXPECT_NE(report.find("### pushes_fig6"), std::string::npos);
  EXPECT_NE(report.find("20 N along +z"), std::string::npos);
  std::filesystem::remove_all(dir);
  std::filesystem::remove(dir.string() + ".log");
}

}  // namespace
