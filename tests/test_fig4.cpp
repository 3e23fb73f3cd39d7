// The paper's first experiment (Section VII, Fig. 4) from its scenario files:
// a planar 2-DoF arm driven into the fully stretched configuration and then
// asked to move along the direction its Jacobian loses there.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/SVD>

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

Scenario scenario(const std::string& name) {
  return load_scenario(std::string(HITRACK_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

Fig4Run run(const Scenario& s) {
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

Fig4Run run(const std::string& name) { return run(scenario(name)); }

// (d)'s outcome, whichever law: the run completes, both tasks converge, and
// the Cartesian task did pass through the singularity (rank 1) and back.
void expect_tracks_the_whole_trajectory(const Fig4Run& r) {
  const SimulationResult& sim = r.outcome.simulation;
  EXPECT_TRUE(sim.completed) << sim.stop_reason;
  ASSERT_EQ(r.outcome.tasks.size(), 2u);
  EXPECT_LT(r.outcome.tasks[0].final_error, 1e-3);
  EXPECT_LT(r.max_error_after_1s, 1e-3);
  EXPECT_LT(r.max_joint_error_after_1s, 1e-2);
  EXPECT_LT((r.q_final - r.q_desired_final).norm(), 1e-3);
  EXPECT_EQ(r.min_rank_task1, 1);
  EXPECT_GE(r.outcome.tasks[0].rank_changes, 2);
}

// The torque of exact tracking, the inverse dynamics of q_d: with the tasks'
// references mapped from q_d (compatible, footnote 3) and rank(J̄) = n, both
// laws reduce to it when x̃ = 0 and s = 0, whatever the ranks of the tasks.
Eigen::VectorXd inverse_dynamics(const Scenario& s, RobotModel& model, double t) {
  Eigen::VectorXd q(2), qd(2), qdd(2);
  s.joint_trajectories.at("qd")->evaluate(t, q, qd, qdd);
  model.update(q, qd);
  return model.inertia() * qdd + model.coriolis() * qd + model.gravity();
}

// Around the singular instant: the largest ‖τ − τ_id(q_d)‖ from
// `margin` before the Cartesian task's rank drops to `margin` after it returns.
struct Window {
  double max_deviation = 0.0;
  double drop = NAN, back = NAN;  // times of the rank changes
  int rank_changes = 0;
};

Window torque_window(Scenario s, Integrator integrator, double dt, double margin) {
  s.integrator = integrator;
  s.simulation.dt = dt;
  auto model = s.model->clone();
  std::vector<double> times, deviation;
  Window w;
  int last_rank = -1;
  RunOptions options;
  options.observer = [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&,
                         const TrackingController& c) {
    const Eigen::VectorXd& tau = c.diagnostics().tau;
    const Eigen::VectorXd tau_id = inverse_dynamics(s, *model, t);
    times.push_back(t);
    deviation.push_back((tau - tau_id).norm());
    const int rank = c.diagnostics().ranks[0];
    if (last_rank >= 0 && rank != last_rank) {
      ++w.rank_changes;
      (rank < last_rank ? w.drop : w.back) = t;
    }
    last_rank = rank;
  };
  EXPECT_TRUE(run_scenario(s, options).simulation.completed);
  for (std::size_t k = 0; k < times.size(); ++k)
    if (times[k] >= w.drop - margin && times[k] <= w.back + margin)
      w.max_deviation = std::max(w.max_deviation, deviation[k]);
  return w;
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
  expect_tracks_the_whole_trajectory(r);
  EXPECT_LT(sim.max_abs_tau, 100.0);  // no torque spike (compare (c))
}

// (d) again with the controller's model from the URDF (the default, native
// backend) and MuJoCo as the plant: an independent physics engine gives the
// same outcome.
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

// (d) with law (22) (feedforward instead of cancellation): the same outcome as
// with (20), the bounds of CartesianThenJointTracksTheWholeTrajectory.
TEST(Fig4, CartesianThenJointTracksTheWholeTrajectoryWithLaw22) {
  Scenario s = scenario("fig4d");
  s.controller_settings.law = ControlLaw::Feedforward;
  const Fig4Run r = run(s);
  EXPECT_EQ(r.outcome.law, "feedforward");
  expect_tracks_the_whole_trajectory(r);
}

// (d), no torque spike at the singular instant, measured where it would be:
// from 0.1 s before the Cartesian task's rank drops (as the arm stretches
// towards t = 2 s) to 0.1 s after it is back. The torque there is that of exact
// tracking, τ_id = M(q_d) q̈_d + C(q_d, q̇_d) q̇_d (g = 0 in this plane), up to
// the tracking error; the initial error has decayed by then (e^{−10t}, the
// rank drops after 1 s), what is left is the sampling error, O(dt). So
// ‖τ − τ_id‖ must halve with dt (ratio 1/2; at most 0.6 allowed): a spike
// caused by the rank change itself would not shrink. RK4, so that the
// integration adds no error of its own.
TEST(Fig4, NoTorqueSpikeAtTheSingularInstant) {
  const Scenario s = scenario("fig4d");
  const Window coarse = torque_window(s, Integrator::RK4, 1e-3, 0.1);
  const Window fine = torque_window(s, Integrator::RK4, 5e-4, 0.1);
  for (const Window* w : {&coarse, &fine}) {
    ASSERT_EQ(w->rank_changes, 2) << "the run must pass the singular instant";
    EXPECT_LT(w->drop, 2.0);
    EXPECT_GT(w->back, 2.5);
    EXPECT_GT(w->drop - 0.1, 1.0) << "the window must start after the initial transient";
  }
  EXPECT_LT(fine.max_deviation, 0.6 * coarse.max_deviation)
      << "coarse " << coarse.max_deviation << ", fine " << fine.max_deviation << " (window "
      << fine.drop << " … " << fine.back << " s)";
}

// (c): while the stretched arm's Cartesian task has rank 1, the dropped
// direction receives no torque at all. τ = g + J̄ᵀ f with the truncated J̄ of
// rank 1 and g = 0, so τ is orthogonal to ker J̄; this is why the arm coasts
// along that direction (and may leave the elbow branch). Checked at every step
// of rank 1, to round-off (1e-9 relative).
TEST(Fig4, CartesianOnlyAppliesNoTorqueAlongTheDroppedDirection) {
  Scenario s = scenario("fig4c");
  int rank1_steps = 0;
  double worst = 0.0;
  RunOptions options;
  options.observer = [&](double, const Eigen::VectorXd&, const Eigen::VectorXd&,
                         const TrackingController& c) {
    if (c.diagnostics().ranks[0] != 1) return;
    ++rank1_steps;
    const Eigen::MatrixXd& jbar = c.decomposition().result().jbar;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(jbar, Eigen::ComputeFullV);
    const Eigen::Vector2d k = svd.matrixV().col(1);  // ker J̄ (J̄ has rank 1)
    ASSERT_LT((jbar * k).norm(), 1e-12 * std::max(1.0, jbar.norm()));
    const Eigen::VectorXd& tau = c.diagnostics().tau;
    worst = std::max(worst, std::abs(tau.dot(k)) / std::max(tau.norm(), 1e-300));
  };
  const RunOutcome out = run_scenario(s, options);
  EXPECT_TRUE(out.simulation.completed);
  EXPECT_GT(rank1_steps, 10);
  EXPECT_LT(worst, 1e-9);
}
