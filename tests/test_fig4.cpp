// The paper's first experiment (Section VII, Fig. 4) from its scenario files:
// a planar 2-DoF arm driven into the fully stretched configuration and then
// asked to move along the direction its Jacobian loses there.
#include <gtest/gtest.h>

#include <cmath>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

using namespace hitrack;

namespace {

struct Fig4Run {
  RunOutcome outcome;
  double max_error_after_1s = 0.0;        // ‖x̃₁‖ once the initial error has decayed
  double max_error_after_singular = 0.0;  // ‖x̃₁‖ from t = 2 s (the stretched pose) on
  double max_joint_error_after_1s = 0.0;  // ‖q − q_d‖
  Eigen::VectorXd q_final, q_desired_final;
  int min_rank_task1 = 99;
};

Fig4Run run(const std::string& name) {
  const Scenario s =
      load_scenario(std::string(HITRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  Fig4Run r;
  RunOptions options;
  options.observer = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd&,
                         const TrackingController& c) {
    const auto& d = c.diagnostics();
    const double e = d.error.head(2).norm();
    if (t >= 1.0) r.max_error_after_1s = std::max(r.max_error_after_1s, e);
    if (t >= 2.0) r.max_error_after_singular = std::max(r.max_error_after_singular, e);
    if (d.x.size() == 4 && t >= 1.0)
      r.max_joint_error_after_1s = std::max(r.max_joint_error_after_1s, d.error.tail(2).norm());
    r.min_rank_task1 = std::min(r.min_rank_task1, d.ranks[0]);
    r.q_final = q;
    if (d.x.size() == 4) r.q_desired_final = d.x_desired.tail(2);
  };
  r.outcome = run_scenario(s, options);
  return r;
}

}  // namespace

// (b) [13]: the inverse of the extended Jacobian stops existing at the
// stretched configuration, which the reference reaches at t = 2 s.
TEST(Fig4, BaselineStopsAtTheSingularConfiguration) {
  const Fig4Run r = run("fig4b");
  const SimulationResult& sim = r.outcome.simulation;
  EXPECT_FALSE(sim.completed);
  EXPECT_EQ(sim.stop_reason, "singular");
  ASSERT_TRUE(sim.stopped_at.has_value());
  EXPECT_GT(*sim.stopped_at, 1.8);
  EXPECT_LE(*sim.stopped_at, 2.0);
  EXPECT_TRUE(std::isfinite(sim.max_abs_tau));
  // up to the stop it tracks like the proposed controller
  EXPECT_LT(r.max_error_after_1s, 1e-3);
}

// (c) proposed, Cartesian task only (m = n = 2): passes the singular instant
// with bounded torque, but while stretched the radial direction is dropped and
// undamped, the arm coasts through the stretched pose onto the other elbow
// branch and the Cartesian path is left (the error grows by orders of magnitude
// over (d)); the configuration ends far from q_d.
TEST(Fig4, CartesianOnlyPassesTheSingularityButLeavesThePath) {
  const Fig4Run c = run("fig4c");
  const Fig4Run d = run("fig4d");
  const SimulationResult& sim = c.outcome.simulation;
  EXPECT_TRUE(sim.completed) << sim.stop_reason;
  EXPECT_TRUE(std::isfinite(sim.max_abs_tau));
  EXPECT_LT(sim.max_abs_tau, 1e4);
  EXPECT_EQ(c.min_rank_task1, 1);  // the singular direction was dropped
  EXPECT_GT(c.max_error_after_singular, 1e-2);
  EXPECT_GT(c.max_error_after_singular, 100.0 * d.max_error_after_singular);
  // the elbow ends flipped: q2 has the opposite sign of q2,d = 1.2
  EXPECT_LT(c.q_final(1), -1.0);
}

// (d) proposed, Cartesian task then q = q_d (m = 4): the joint task takes over
// the lost direction and the whole trajectory is tracked.
TEST(Fig4, CartesianThenJointTracksTheWholeTrajectory) {
  const Fig4Run r = run("fig4d");
  const SimulationResult& sim = r.outcome.simulation;
  EXPECT_TRUE(sim.completed) << sim.stop_reason;
  ASSERT_EQ(r.outcome.tasks.size(), 2u);
  EXPECT_LT(r.outcome.tasks[0].final_error, 1e-3);
  EXPECT_LT(r.max_error_after_1s, 1e-3);
  EXPECT_LT(r.max_joint_error_after_1s, 1e-2);
  EXPECT_LT((r.q_final - r.q_desired_final).norm(), 1e-3);
  EXPECT_EQ(r.min_rank_task1, 1);  // it did pass through the singularity
  EXPECT_GE(r.outcome.tasks[0].rank_changes, 2);
  EXPECT_LT(sim.max_abs_tau, 100.0);  // no torque spike (compare (c))
}

// (d) again with the controller's model from the URDF (KDL) and MuJoCo as the
// plant: an independent physics engine gives the same outcome.
TEST(Fig4, CartesianThenJointTracksOnTheMujocoPlant) {
  const Fig4Run r = run("fig4d_mujoco");
  const SimulationResult& sim = r.outcome.simulation;
  EXPECT_EQ(r.outcome.plant, "mujoco");
  EXPECT_TRUE(sim.completed) << sim.stop_reason;
  EXPECT_LT(r.outcome.tasks[0].final_error, 1e-3);
  EXPECT_LT(r.max_error_after_1s, 1e-3);
  EXPECT_LT((r.q_final - r.q_desired_final).norm(), 1e-3);
  EXPECT_EQ(r.min_rank_task1, 1);
}
