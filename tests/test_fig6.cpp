// The paper's second experiment (Section VII, Figs. 5-7) from its scenario
// files: the iiwa 14 with the 17-dimensional stack x1 = β φ_ZYZ, x2 = φ_XYZ,
// x3 = scaled circle radius, x4 = b (p_x − p_x0), x5 = p_y − p_y0, x6 = p_z,
// x7 = q, references mapped from one IK-generated q_d.
//
// For speed the runs are shortened to 6 s of the 10 s scenario (the full runs
// are `hitrack run scenarios/fig6*.yaml`): that still contains the β switch at
// φ_Y = 0.15 rad (t ≈ 1 s) and both b transitions, 0 → 1 at θ = π/4 (t ≈ 4.3 s)
// and 1 → 0 at θ = 3π/4 (t ≈ 5.6 s).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/math/orientation_error.hpp"
#include "hitrack/reference/frame_trajectory.hpp"
#include "hitrack/reference/hermite_joint_trajectory.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "test_support.hpp"

using namespace hitrack;

namespace {

const std::string kScenarios = std::string(HITRACK_SOURCE_DIR) + "/scenarios";

using test::replaced;

// The scenario file with a shorter simulated horizon.
Scenario shortened(const std::string& name, double duration, const std::string& from = "",
                   const std::string& to = "") {
  std::string text = test::read_file(kScenarios + "/" + name + ".yaml");
  text = replaced(text, "simulation:\n  duration: 10.0",
                  "simulation:\n  duration: " + std::to_string(duration));
  if (!from.empty()) text = replaced(text, from, to);
  return parse_scenario(text, name + ".yaml", kScenarios);
}

const GateStatistics& gate(const RunOutcome& out, const std::string& task) {
  for (const GateStatistics& g : out.metrics.gates)
    if (g.task == task) return g;
  ADD_FAILURE() << "no gated task " << task;
  static GateStatistics none;
  return none;
}

void expect_fig6_outcome(const RunOutcome& out) {
  ASSERT_TRUE(out.simulation.completed) << out.simulation.stop_reason;
  const RunMetrics& m = out.metrics;
  ASSERT_TRUE(m.enabled);
  // Fig. 7: every error norm below 1e-3 from t = 3 s on, through every switch
  for (const ErrorNormStatistics* e : {&m.e_O, &m.e_p, &m.e_q}) {
    EXPECT_LT(e->at_3s, 1e-3);
    EXPECT_LT(e->max_after_3s, 1e-3);
    EXPECT_LT(e->final, 1e-3);
  }
  // the initial error (0.05 rad per joint) has decayed by orders of magnitude
  EXPECT_LT(m.e_q.at_3s, 1e-2 * 0.05 * std::sqrt(7.0));
  // β switches φ_ZYZ on; b switches on at π/4 and off at 3π/4
  EXPECT_EQ(gate(out, "x1_beta_zyz").switches, 1);
  EXPECT_EQ(gate(out, "x4_b_px").switches, 2);
  // every switch is reported with its torque jump, which stays small: the
  // references are compatible, so the chart handed over has no error to correct
  // (a gross guard; TheTorqueStepAtASwitchIsProportionalToTheTrackingError
  // derives what the step may be)
  EXPECT_TRUE(std::isfinite(m.max_tau_jump_at_switch));
  EXPECT_LT(m.max_tau_jump_at_switch, 2.0);
  EXPECT_GT(m.min_joint_limit_margin, 0.1);
  // x3 is scaled by 1/(2r): its weighted singular values stay clear of ε = 0.05
  EXPECT_GT(out.tasks[2].closest_singular_value_to_threshold, 0.1);
  EXPECT_EQ(out.tasks[2].min_rank, 1);
}

}  // namespace

TEST(Fig6, PlantEqualsModelConvergesThroughEveryChartSwitch) {
  const Scenario s = shortened("fig6", 6.0);
  ASSERT_EQ(s.task_dimension(), 17);
  ASSERT_EQ(s.dof(), 7);
  // q_d lies on the Cartesian path (IK residual) and inside the joint limits
  const IkTrajectoryResult& ik = s.ik_trajectories.at("qd");
  EXPECT_LT(ik.max_position_error, 1e-8);
  EXPECT_LT(ik.max_orientation_error, 1e-8);
  EXPECT_GT(ik.min_joint_limit_margin, 0.1);
  expect_fig6_outcome(run_scenario(s));
}

TEST(Fig6, MujocoPlantConvergesThroughEveryChartSwitch) {
  expect_fig6_outcome(run_scenario(shortened("fig6_mujoco", 6.0)));
}

// A fixed posture is incompatible with the circle: e_O and e_p are unaffected
// (x7 has the lowest priority), e_q cannot vanish.
TEST(Fig6, FixedPostureLeavesOnlyTheConfigurationErrorLarge) {
  const Scenario s = shortened("fig6", 5.0, "    reference: {trajectory: qd}",
                               "    reference: {constant: [0, 0.82, 0, -0.93, 0, 1.39, 0]}");
  const RunOutcome out = run_scenario(s);
  ASSERT_TRUE(out.simulation.completed);
  EXPECT_LT(out.metrics.e_O.max_after_3s, 1e-3);
  EXPECT_LT(out.metrics.e_p.max_after_3s, 1e-3);
  EXPECT_GT(out.metrics.e_q.final, 0.05);
}

// The joint trajectory's rates are the exact derivatives of its positions.
TEST(Fig6, HermiteTrajectoryDerivativesMatchCentralDifferences) {
  const Scenario s = shortened("fig6", 1.0);
  auto qd = s.joint_trajectories.at("qd");
  Eigen::VectorXd q(7), v(7), a(7), qp(7), vp(7), ap(7), qm(7), vm(7), am(7);
  const double h = 1e-6;
  for (double t : {0.013, 1.2345, 3.4567, 5.005, 7.77}) {
    qd->evaluate(t, q, v, a);
    qd->evaluate(t + h, qp, vp, ap);
    qd->evaluate(t - h, qm, vm, am);
    EXPECT_LT(((qp - qm) / (2 * h) - v).norm(), 1e-6) << t;
    EXPECT_LT(((vp - vm) / (2 * h) - a).norm(), 1e-5) << t;
  }
  // it passes through its samples, approached from either neighbouring interval
  const auto& hermite = static_cast<const HermiteJointTrajectory&>(*qd);
  for (std::size_t k : {1u, 250u, 777u}) {
    const double tk = hermite.times()[k];
    qd->evaluate(tk - 1e-9, qm, vm, am);
    qd->evaluate(tk + 1e-9, qp, vp, ap);
    EXPECT_LT((qm - hermite.positions()[k]).norm(), 1e-8) << k;
    EXPECT_LT((qp - hermite.positions()[k]).norm(), 1e-8) << k;
    EXPECT_LT((vp - vm).norm(), 1e-6) << k;
  }
}

// ω and ω̇ of the frame path against differences of R(t) and ω(t).
TEST(Fig6, FramePathAngularRatesMatchDifferences) {
  const Scenario s = shortened("fig6", 1.0);
  const FrameTrajectory& path = *s.frame_trajectories.at("ee_path");
  FrameSample x, xp, xm;
  const double h = 1e-6;
  for (double t : {0.7, 1.5, 3.2, 4.0, 7.3}) {
    path.evaluate(t, x);
    path.evaluate(t + h, xp);
    path.evaluate(t - h, xm);
    const Eigen::AngleAxisd d(xp.rotation * xm.rotation.transpose());
    EXPECT_LT((d.angle() * d.axis() / (2 * h) - x.angular_velocity).norm(), 1e-6) << t;
    EXPECT_LT(
        ((xp.angular_velocity - xm.angular_velocity) / (2 * h) - x.angular_acceleration).norm(),
        1e-5)
        << t;
    EXPECT_LT(((xp.position - xm.position) / (2 * h) - x.velocity).norm(), 1e-7) << t;
    EXPECT_LT(((xp.velocity - xm.velocity) / (2 * h) - x.acceleration).norm(), 1e-6) << t;
  }
  // the chart angle φ_Y of the path: 0 → π/2 and back
  path.evaluate(3.0, x);
  EXPECT_NEAR(
      orientation_error_angle(x.rotation, Eigen::Matrix3d(Eigen::Vector3d(-1, 1, -1).asDiagonal())),
      M_PI / 2, 1e-9);
}

namespace {

// The torque step ‖τ_k − τ_{k−1}‖ at every step where a gate switched, as a vector.
struct SwitchStep {
  double t = 0.0;
  Eigen::VectorXd delta;
};

std::vector<SwitchStep> switch_steps(Scenario s, double dt) {
  s.simulation.dt = dt;
  std::vector<SwitchStep> out;
  std::vector<int> counts;
  Eigen::VectorXd tau_previous;
  RunOptions options;
  options.observer = [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd&,
                         const TrackingController& c) {
    bool switched = false;
    std::size_t g = 0;
    for (const StackEntry& e : c.stack()) {
      const auto* gated = dynamic_cast<const GatedTask*>(e.task.get());
      if (!gated) continue;
      if (counts.size() == g) counts.push_back(gated->switch_count());
      switched = switched || counts[g] != gated->switch_count();
      counts[g++] = gated->switch_count();
    }
    const Eigen::VectorXd& tau = c.diagnostics().tau;
    if (switched && tau_previous.size() == tau.size()) out.push_back({t, tau - tau_previous});
    tau_previous = tau;
  };
  EXPECT_TRUE(run_scenario(s, options).simulation.completed);
  return out;
}

// The part of a switch's torque step that does not shrink with dt: with
// Δτ(dt) = D + O(dt) (the step of a smooth motion is first order in dt),
// D ≈ 2Δτ(dt/2) − Δτ(dt). The switches of both runs are matched in order.
std::vector<double> switch_discontinuities(const std::vector<SwitchStep>& at_dt,
                                           const std::vector<SwitchStep>& at_half_dt) {
  EXPECT_EQ(at_dt.size(), at_half_dt.size());
  std::vector<double> d;
  for (std::size_t k = 0; k < std::min(at_dt.size(), at_half_dt.size()); ++k)
    d.push_back((2.0 * at_half_dt[k].delta - at_dt[k].delta).cwiseAbs().maxCoeff());
  return d;
}

Scenario with_initial_offset(double offset, double duration) {
  const double o = offset;
  std::ostringstream to;
  to << "initial:\n  q: {trajectory: qd, offset: [" << o << ", " << -o << ", " << o << ", " << -o
     << ", " << o << ", " << -o << ", " << o << "]}";
  return shortened(
      "fig6", duration,
      "initial:\n  q: {trajectory: qd, offset: [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05]}",
      to.str());
}

}  // namespace

// What a chart switch does to the torque. With compatible references (every
// chart's reference mapped from one q_d) a gate switch changes which chart
// feeds back which error, and all of them describe the same physical error:
// the torque can change at the switch only in proportion to the tracking error
// there, and not at all on q_d. So:
// - started on q_d (the error is the integrator's alone), every switch's step
//   is the step of the smooth motion: halving dt halves it (first order
//   predicts 0.5, < 0.6 asserted), and its dt-independent part D is below 1 %
//   of it;
// - from an initial offset, D at the β switch is first order in the error:
//   halving the offset halves D (within [0.4, 0.6]); a part independent of the
//   error would push the ratio to 1, a second-order one to 0.25;
// - a chart whose reference is incompatible (a constant φ_ZYZ) jumps: its step
//   does not shrink with dt. This shows the measure sees a discontinuity.
TEST(Fig6, TheTorqueStepAtASwitchIsProportionalToTheTrackingError) {
  const double dt = 1e-3;
  const Scenario on_qd = with_initial_offset(0.0, 6.0);
  const std::vector<SwitchStep> a = switch_steps(on_qd, dt), b = switch_steps(on_qd, dt / 2);
  ASSERT_EQ(a.size(), 3u);  // β at ≈ 1 s, b at π/4 and 3π/4
  ASSERT_EQ(b.size(), a.size());
  const std::vector<double> d0 = switch_discontinuities(a, b);
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double step = a[k].delta.cwiseAbs().maxCoeff();
    EXPECT_LT(b[k].delta.cwiseAbs().maxCoeff(), 0.6 * step) << a[k].t;
    EXPECT_LT(d0[k], 1e-2 * step) << a[k].t;
  }

  std::vector<double> beta;  // D at the β switch for offsets 0.025 and 0.0125 rad
  for (double offset : {0.025, 0.0125}) {
    const Scenario s = with_initial_offset(offset, 1.5);
    const std::vector<double> d =
        switch_discontinuities(switch_steps(s, dt), switch_steps(s, dt / 2));
    ASSERT_EQ(d.size(), 1u);
    beta.push_back(d[0]);
  }
  EXPECT_GT(beta[0], 10 * d0[0]);  // the offset's error dominates at the switch
  EXPECT_GT(beta[1] / beta[0], 0.4);
  EXPECT_LT(beta[1] / beta[0], 0.6);

  const std::string zyz =
      "    signal_reference: {mapped: qd}\n    reference: {mapped: qd}\n  - name: x2_xyz";
  const Scenario incompatible = shortened("fig6", 1.5, zyz,
                                          "    signal_reference: {mapped: qd}\n    reference: "
                                          "{constant: [0.01, 0.2, 0.0]}\n  - name: x2_xyz");
  const std::vector<SwitchStep> ia = switch_steps(incompatible, dt),
                                ib = switch_steps(incompatible, dt / 2);
  ASSERT_EQ(ia.size(), 1u);
  ASSERT_EQ(ib.size(), 1u);
  EXPECT_GT(ib[0].delta.cwiseAbs().maxCoeff(), 0.9 * ia[0].delta.cwiseAbs().maxCoeff());
}
