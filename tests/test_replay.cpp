// The 3D replay's data and page (replay_recorder.hpp, replay_page.hpp): the
// planar arm's URDF renders the same arm, replay.json's events are the run's
// rank changes and gate switches, and the page inlines its parts safely.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hitrack/io/replay_recorder.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/tools/replay_page.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hitrack;

const std::string kSource = HITRACK_SOURCE_DIR;

// The URDF written for a planar arm, read back by the URDF backend, has the
// forward kinematics of the closed-form PlanarArm: the browser renders the arm
// that was simulated.
TEST(PlanarArmUrdf, HasTheKinematicsOfThePlanarArm) {
  std::mt19937 rng(11);
  for (int n : {2, 3, 5}) {
    const auto arm = test::random_planar_arm(rng, n);
    const NativeModel urdf =
        NativeModel::from_string(planar_arm_urdf(arm->parameters(), "arm"), "base", "ee");
    ASSERT_EQ(urdf.dof(), n);
    auto planar = arm->clone();
    auto native = urdf.clone();
    const int a = planar->find_frame("ee"), b = native->find_frame("ee");
    planar->request_frame(a);
    native->request_frame(b);
    for (int k = 0; k < 5; ++k) {
      const Eigen::VectorXd q = test::random_vector(rng, n, -3.0, 3.0);
      const Eigen::VectorXd qd = test::random_vector(rng, n, -1.0, 1.0);
      planar->update(q, qd);
      native->update(q, qd);
      EXPECT_LT((planar->frame(a).pose.matrix() - native->frame(b).pose.matrix()).norm(), 1e-12)
          << "n = " << n;
      // and the dynamics of the plane: the same masses and inertias about z
      EXPECT_LT((planar->inertia() - native->inertia()).norm(), 1e-12) << "n = " << n;
      EXPECT_LT((planar->coriolis() - native->coriolis()).norm(), 1e-12) << "n = " << n;
    }
    for (int j = 0; j < n; ++j) EXPECT_EQ(native->joint_names()[j], planar->joint_names()[j]);
  }
}

// The replay data of a run of scenarios/<name>.yaml (and the run's outcome),
// to hold against the run's own statistics.
nlohmann::json record(const std::string& name, RunOutcome& outcome) {
  const Scenario s = load_scenario(kSource + "/scenarios/" + name + ".yaml");
  const fs::path file =
      fs::temp_directory_path() / ("replay_" + name + "_" + std::to_string(::getpid()) + ".json");
  ReplayRecorder replay(s);
  RunOptions options;
  options.observer = [&replay](double t, const Eigen::VectorXd& q, const Eigen::VectorXd&,
                               const TrackingController& c) { replay.record(t, q, c); };
  outcome = run_scenario(s, options);
  replay.write(file, outcome);
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  fs::remove(file);
  return j;
}

TEST(ReplayRecorder, Fig4cEventsAreTheRunsRankChanges) {
  RunOutcome outcome;
  const nlohmann::json j = record("fig4c", outcome);
  EXPECT_EQ(j["format"], "hitrack-replay-1");
  EXPECT_EQ(j["tip"], "ee");
  const auto& t = j["t"];
  // decimated: at most kMaxSamples plus two samples around each event
  const int events = static_cast<int>(j["events"].size());
  EXPECT_LE(static_cast<int>(t.size()), ReplayRecorder::kMaxSamples + 1 + 2 * events);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back().get<double>(), 5.5);
  for (size_t k = 1; k < t.size(); ++k) ASSERT_GT(t[k].get<double>(), t[k - 1].get<double>());
  // one rank event per rank change the run counted, each at a sample time
  ASSERT_EQ(outcome.tasks.size(), 1u);
  EXPECT_EQ(events, outcome.tasks[0].rank_changes);
  EXPECT_GE(events, 2);  // the stretched instant: rank 2 -> 1 and back
  for (const auto& e : j["events"]) {
    EXPECT_EQ(e["kind"], "rank");
    EXPECT_NE(std::find(t.begin(), t.end(), e["t"]), t.end()) << e;
  }
  // q_d(t) from the mapped trajectory, and the desired tip on the ray
  ASSERT_FALSE(j["q_desired"].is_null());
  EXPECT_EQ(j["q_desired"].size(), t.size());
  // checks: the tip's pose at sample times, of the logged q
  ASSERT_EQ(j["checks"].size(), 5u);
  for (const auto& c : j["checks"]) {
    const auto at = std::find(t.begin(), t.end(), c["t"]);
    ASSERT_NE(at, t.end());
    EXPECT_EQ(c["q"], j["q"][at - t.begin()]);
    EXPECT_EQ(c["position"], j["ee"][at - t.begin()]);
  }
}

TEST(ReplayRecorder, Fig6EventsAreTheGateSwitchesAndRankChanges) {
  RunOutcome outcome;
  const nlohmann::json j = record("fig6", outcome);
  int gates = 0, ranks = 0;
  for (const auto& e : j["events"]) (e["kind"] == "gate" ? gates : ranks) += 1;
  int switches = 0, rank_changes = 0;
  for (const GateStatistics& g : outcome.metrics.gates) switches += g.switches;
  for (const TaskStatistics& task : outcome.tasks) rank_changes += task.rank_changes;
  EXPECT_EQ(gates, switches);
  EXPECT_EQ(gates, 6);  // β twice, b at the four quadrant boundaries (Section VII)
  EXPECT_EQ(ranks, rank_changes);
  // the gated tasks carry their coefficient, the others none
  EXPECT_FALSE(j["tasks"][0]["gate"].is_null());
  EXPECT_TRUE(j["tasks"][1]["gate"].is_null());
  EXPECT_FALSE(j["tasks"][3]["gate"].is_null());
  // the URDF is the file the run's model was read from
  EXPECT_EQ(j["urdf"], test::read_file(kSource + "/robots/iiwa14.urdf"));
}

TEST(ReplayPage, InlinesTheDataSoThatNothingClosesOrChangesItsScriptElement) {
  const std::string page = replay_page_text(
      "<script id=d type=application/json>@HITRACK_REPLAY_JSON@</script>"
      "<script>@HITRACK_VIEWER_JS@</script>",
      R"({"urdf": "<robot></robot>"})", "let a = '<\\/script>';");
  EXPECT_EQ(
      page,
      "<script id=d type=application/json>{\"urdf\": \"\\u003crobot>\\u003c/robot>\"}</script>"
      "<script>let a = '<\\/script>';</script>");
  // the placeholders are found in the template only, in either order
  EXPECT_EQ(replay_page_text("@HITRACK_VIEWER_JS@|@HITRACK_REPLAY_JSON@", "@HITRACK_VIEWER_JS@",
                             "@HITRACK_REPLAY_JSON@"),
            "@HITRACK_REPLAY_JSON@|@HITRACK_VIEWER_JS@");
  EXPECT_THROW(replay_page_text("@HITRACK_REPLAY_JSON@", "{}", ""), std::runtime_error);
  EXPECT_THROW(replay_page_text("@HITRACK_REPLAY_JSON@@HITRACK_VIEWER_JS@", "{}", "x</script>"),
               std::runtime_error);
}

}  // namespace
