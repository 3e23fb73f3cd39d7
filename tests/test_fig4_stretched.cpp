// Fig. 4, second set (scenarios/fig4{b,c,d}_stretched.yaml): the arm starts at
// rest exactly stretched and the reference leaves along the lost (radial)
// direction, the situation of the paper's statement that the trajectory
// cannot be completed when the robot is asked to move in a direction in the
// null space of the Jacobian.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

namespace {

using namespace hitrack;

const std::string kSource = HITRACK_SOURCE_DIR;

struct StretchedRun {
  RunOutcome outcome;
  double max_q_departure = 0.0;  // max over the run of max_j |q_j − q_stretched,j|
};

StretchedRun run(const std::string& name) {
  const Scenario s = load_scenario(kSource + "/scenarios/" + name + ".yaml");
  StretchedRun r;
  const Eigen::Vector2d stretched(0.5, 0.0);
  RunOptions options;
  options.observer = [&r, &stretched](double, const Eigen::VectorXd& q, const Eigen::VectorXd&,
                                      const TrackingController&) {
    r.max_q_departure = std::max(r.max_q_departure, (q - stretched).cwiseAbs().maxCoeff());
  };
  r.outcome = run_scenario(s, options);
  return r;
}

// The radial displacement the reference asks for: the tip's distance from the
// base is 2 l cos(q2/2) for two links of length l, from q2 = 0 to q2 = 1.2.
const double kRadialDisplacement = 2 * 0.5 * (1.0 - std::cos(0.6));

TEST(Fig4Stretched, BaselineCannotStart) {
  const StretchedRun r = run("fig4b_stretched");
  EXPECT_FALSE(r.outcome.simulation.completed);
  EXPECT_EQ(r.outcome.simulation.stop_reason, "singular");
  ASSERT_TRUE(r.outcome.simulation.stopped_at.has_value());
  EXPECT_EQ(*r.outcome.simulation.stopped_at, 0.0);
  EXPECT_EQ(r.outcome.simulation.steps, 1);
}

TEST(Fig4Stretched, CartesianTaskAloneStaysStuck) {
  const StretchedRun r = run("fig4c_stretched");
  EXPECT_TRUE(r.outcome.simulation.completed);
  // no torque acts along the dropped (radial) direction, the only one asked for
  EXPECT_LT(r.max_q_departure, 0.01);
  ASSERT_EQ(r.outcome.tasks.size(), 1u);
  EXPECT_GE(r.outcome.tasks[0].final_error, 0.5 * kRadialDisplacement);
  EXPECT_EQ(r.outcome.tasks[0].final_rank, 1);
}

TEST(Fig4Stretched, JointBackupTaskTracks) {
  const StretchedRun r = run("fig4d_stretched");
  EXPECT_TRUE(r.outcome.simulation.completed);
  ASSERT_EQ(r.outcome.tasks.size(), 2u);
  EXPECT_LT(r.outcome.tasks[0].final_error, 1e-4);
  EXPECT_EQ(r.outcome.tasks[0].final_rank, 2);  // off the singularity at the end
  // the elbow folded as q_d asks (q2 from 0 to 1.2 rad)
  EXPECT_GT(r.max_q_departure, 1.0);
}

}  // namespace
