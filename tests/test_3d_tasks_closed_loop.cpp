// The 3-D tasks in the controller: a stack shaped like Section VII's second
// example (m = 17, n = 7) on the closed-form iiwa-like chain (M = E, C = 0,
// g = 0), with every reference mapped from one joint trajectory q_d(t) so that
// they are compatible (footnote 3):
//
//   x₁ = β φ_ZYZ  (gated on the desired angles)     x₂ = φ_XYZ
//   x₃ = s ((p_x − p_x0)² + (p_y − p_y0)²)           x₄ = b (p_x − p_x0)  (quadrants, desired)
//   x₅ = p_y − p_y0     x₆ = p_z     x₇ = q
//
// The chart rotations R₀ place the ZYZ singularity on the desired path (at
// t = 1 s, so β switches off and on again) and the XYZ singularity at its end
// (t ≥ 2 s, as Fig. 6 ends at φ_Y = π/2). Checked: the gated-off tasks have
// rank 0 in the hierarchy at every step, the stack keeps rank n, the
// orientation, position and configuration errors (Fig. 7's e_O, e_p, e_q)
// converge, and the tasks and references allocate nothing in a step.

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "hitrack/control/controller.hpp"
#include "hitrack/math/orientation_error.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/reference/waypoint_trajectory.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"
#include "spatial_chain_fixture.hpp"

#include "allocation_counter.hpp"

namespace hitrack {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Fig6LikeSetup {
  std::shared_ptr<fixtures::SpatialChain> arm;
  std::shared_ptr<Reference> q_ref;
  std::shared_ptr<GatedTask> beta_zyz, b_circle_x;
  std::unique_ptr<TrackingController> controller;
  int tool = -1;
};

Eigen::VectorXd vec7(std::initializer_list<double> v) {
  Eigen::VectorXd out(7);
  int i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

Fig6LikeSetup make_setup() {
  Fig6LikeSetup s;
  s.arm = std::shared_ptr<fixtures::SpatialChain>(fixtures::SpatialChain::iiwa_like());
  fixtures::SpatialChain& arm = *s.arm;
  s.tool = arm.find_frame("tool");
  arm.request_frame(s.tool);

  // q_d: rest at q_a, quintic move to q_b over [0.2, 2] s, rest
  const Eigen::VectorXd q_a = vec7({0.0, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0});
  const Eigen::VectorXd q_b = vec7({0.9, 0.8, 0.3, -1.0, -0.4, 1.2, 0.5});
  auto q_ref = std::make_shared<WaypointTrajectory>(std::vector<double>{0.0, 0.2, 2.0},
                                                    std::vector<Eigen::VectorXd>{q_a, q_a, q_b});
  s.q_ref = q_ref;
  auto desired_pose = [&](double t) {
    Eigen::VectorXd q(7), qd(7), qdd(7);
    q_ref->evaluate(t, q, qd, qdd);
    auto model = arm.clone();
    model->update(q, qd);
    return model->frame(s.tool).pose;
  };
  const Eigen::Isometry3d T1 = desired_pose(1.0), T2 = desired_pose(2.0);
  const Eigen::Matrix3d Ry =
      Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // ZYZ singular at t = 1 (R₀ᵀR = E there), XYZ singular from t = 2 on (R₀ᵀR = R_y(π/2))
  const Eigen::Matrix3d R0_zyz = T1.linear();
  const Eigen::Matrix3d R0_xyz = T2.linear() * Ry.transpose();
  // circle centre 6 cm beside the desired path at t = 1, in the horizontal plane
  Eigen::Vector2d velocity_dir =
      (desired_pose(1.01).translation() - desired_pose(0.99).translation()).head<2>().normalized();
  const Eigen::Vector2d centre =
      T1.translation().head<2>() + 0.06 * Eigen::Vector2d(-velocity_dir.y(), velocity_dir.x());
  const double radius_scale = CircleRadiusTask::unit_gradient_scale(0.06);

  auto mapped = [&](const Task& task) {
    return std::make_shared<TaskMappedReference>(arm, task, q_ref);
  };
  std::vector<StackEntry> stack;
  // x₁ = β φ_ZYZ, gated on the desired ZYZ angles; its stack reference is the
  // ungated chart reference, the same object the gate reads
  {
    auto inner = std::make_unique<EulerTask>("zyz", arm, "tool", EulerSequence::ZYZ, R0_zyz);
    auto ref = mapped(*inner);
    s.beta_zyz = std::make_shared<GatedTask>(
        "x1", std::move(inner), std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ),
        GateSource::desired, ref);
    stack.push_back({s.beta_zyz, ref, TaskGains::defaults(3)});
  }
  {
    auto x2 = std::make_shared<EulerTask>("x2", arm, "tool", EulerSequence::XYZ, R0_xyz);
    stack.push_back({x2, mapped(*x2), TaskGains::defaults(3)});
  }
  {
    auto x3 = std::make_shared<CircleRadiusTask>("x3", arm, "tool", centre, radius_scale);
    stack.push_back({x3, mapped(*x3), TaskGains::defaults(1)});
  }
  // x₄ = b (p_x − p_x0), gated on the desired position on the circle
  {
    auto inner =
        std::make_unique<CircleCoordinateTask>("dx", arm, "tool", centre, std::vector<int>{0});
    auto ref = mapped(*inner);
    const CircleCoordinateTask signal("dxy", arm, "tool", centre, std::vector<int>{0, 1});
    s.b_circle_x =
        std::make_shared<GatedTask>("x4", std::move(inner), std::make_shared<CircleQuadrantGate>(),
                                    GateSource::desired, mapped(signal));
    stack.push_back({s.b_circle_x, ref, TaskGains::defaults(1)});
  }
  {
    auto x5 =
        std::make_shared<CircleCoordinateTask>("x5", arm, "tool", centre, std::vector<int>{1});
    stack.push_back({x5, mapped(*x5), TaskGains::defaults(1)});
  }
  {
    auto x6 = std::make_shared<PositionTask>("x6", arm, "tool", std::vector<int>{2});
    stack.push_back({x6, mapped(*x6), TaskGains::defaults(1)});
  }
  {
    auto x7 = std::make_shared<JointTask>("x7", arm);
    stack.push_back({x7, q_ref, TaskGains::defaults(7)});
  }
  s.controller = make_hierarchical_tracker(s.arm, std::move(stack));
  return s;
}

TEST(Fig6LikeStack, GatedChartsDropOutAndTheErrorsConverge) {
  Fig6LikeSetup s = make_setup();
  ASSERT_EQ(s.controller->layout().total, 17);
  ModelPlant plant(*s.arm, Integrator::Euler);
  Eigen::VectorXd q0(7), qd0(7), qdd0(7);
  s.q_ref->evaluate(0.0, q0, qd0, qdd0);
  const Eigen::VectorXd dq0 = vec7({0.05, -0.04, 0.03, 0.05, -0.03, 0.04, -0.05});
  plant.reset(q0 + dq0, Eigen::VectorXd::Zero(7));
  auto desired_model = s.arm->clone();

  const double dt = 1e-3, duration = 3.0;
  Eigen::VectorXd tau(7), q_d(7), qd_d(7), qdd_d(7);
  long degraded = 0;
  int off_steps_x1 = 0, off_steps_x4 = 0;
  double e_O = 0, e_p = 0, e_q = 0, max_e_O_late = 0, max_e_p_late = 0;
  double e_O_at_2_5 = 0, e_q_at_2_5 = 0;
  std::vector<double> beta_switches;
  for (long k = 0; k * dt <= duration + 1e-12; ++k) {
    const double t = k * dt;
    const int switches_before = s.beta_zyz->switch_count();
    const StepStatus status = s.controller->step(t, plant.q(), plant.qd(), tau);
    ASSERT_TRUE(usable(status)) << to_string(status) << " at t = " << t;
    if (status == StepStatus::degraded) ++degraded;
    if (s.beta_zyz->switch_count() != switches_before) beta_switches.push_back(t);
    // a gated-off chart is absent from the hierarchy (J̄ = 0, Proposition 3)
    const std::vector<int>& ranks = s.controller->diagnostics().ranks;
    if (s.beta_zyz->coefficient() == 0.0) {
      ++off_steps_x1;
      EXPECT_EQ(ranks[0], 0) << "t = " << t;
    } else {
      EXPECT_EQ(ranks[0], 3) << "t = " << t;
    }
    if (s.b_circle_x->coefficient() == 0.0) {
      ++off_steps_x4;
      EXPECT_EQ(ranks[3], 0) << "t = " << t;
    }
    // the charts that replace each other: x₂ only where x₁ is off, x₅ only
    // where x₄ is off; the other levels keep their full rank
    const bool beta_on = s.beta_zyz->coefficient() != 0.0;
    const bool b_on = s.b_circle_x->coefficient() != 0.0;
    EXPECT_EQ(ranks[1], beta_on ? 0 : 3) << "t = " << t;
    EXPECT_EQ(ranks[2], 1) << "t = " << t;
    EXPECT_EQ(ranks[3], b_on ? 1 : 0) << "t = " << t;
    EXPECT_EQ(ranks[4], b_on ? 0 : 1) << "t = " << t;
    EXPECT_EQ(ranks[5], 1) << "t = " << t;
    EXPECT_EQ(ranks[6], 1) << "t = " << t;
    // and its error is zero
    if (s.beta_zyz->coefficient() == 0.0) {
      EXPECT_EQ(s.controller->diagnostics().error.head<3>().norm(), 0.0);
    }
    EXPECT_EQ(s.controller->diagnostics().total_rank, 7) << "t = " << t;

    // Fig. 7's error norms, from the actual and the desired tool pose
    s.q_ref->evaluate(t, q_d, qd_d, qdd_d);
    desired_model->update(q_d, qd_d);
    const Eigen::Isometry3d& T = s.controller->model().frame(s.tool).pose;
    const Eigen::Isometry3d& Td = desired_model->frame(s.tool).pose;
    e_O = orientation_error(T.linear(), Td.linear()).norm();
    e_p = (T.translation() - Td.translation()).norm();
    e_q = (plant.q() - q_d).norm();
    if (t >= 1.2) {  // after both switches of β and b
      max_e_O_late = std::max(max_e_O_late, e_O);
      max_e_p_late = std::max(max_e_p_late, e_p);
    }
    if (k == 2500) {
      e_O_at_2_5 = e_O;
      e_q_at_2_5 = e_q;
    }
    plant.step(tau, dt);
  }
  // β: the ZYZ chart is singular only around t = 1, so β goes off before and on after it
  EXPECT_EQ(beta_switches.size(), 2u);
  if (beta_switches.size() == 2u) {
    EXPECT_LT(beta_switches[0], 1.0);
    EXPECT_GT(beta_switches[1], 1.0);
  }
  EXPECT_GT(off_steps_x1, 10);
  EXPECT_GT(s.b_circle_x->switch_count(), 0);
  EXPECT_GT(off_steps_x4, 10);
  EXPECT_EQ(degraded, 0);
  // the run ended on the XYZ chart's singularity (where x₂ had rank 0 above)
  const auto& x2 = dynamic_cast<const EulerTask&>(*s.controller->stack()[1].task);
  EXPECT_LT(x2.singularity_distance(), 1e-4);
  // the switches leave no visible transient: while q_d moves (until 2 s) the
  // errors stay at the level of the 1 ms Euler discretisation
  EXPECT_LT(max_e_O_late, 3e-4);
  EXPECT_LT(max_e_p_late, 2e-4);
  // once q_d rests, the errors decay as the sliding variable does: (24) with
  // D′ = 5Λ gives ½ sᵀΛs ∝ e^{−10t}, |s| ∝ e^{−5t}, and with K′ = 100 ≫ 5 the
  // errors follow s: a factor e^{−2.5} from 2.5 s to 3 s
  EXPECT_NEAR(e_O / e_O_at_2_5, std::exp(-2.5), 0.2 * std::exp(-2.5));
  EXPECT_NEAR(e_q / e_q_at_2_5, std::exp(-2.5), 0.2 * std::exp(-2.5));
  EXPECT_LT(e_O, 1e-5);
  EXPECT_LT(e_p, 1e-5);
  EXPECT_LT(e_q, 1e-5);
  std::printf(
      "β switches at t = %.3f, %.3f s; b switches %d times, last at t = %.3f s; max e_O, e_p "
      "after 1.2 s: %.3g, %.3g m; final e_O = %.3g, e_p = %.3g m, e_q = %.3g rad\n",
      beta_switches.size() > 0 ? beta_switches[0] : NAN,
      beta_switches.size() > 1 ? beta_switches[1] : NAN, s.b_circle_x->switch_count(),
      s.b_circle_x->last_switch_time(), max_e_O_late, max_e_p_late, e_O, e_p, e_q);
}

}  // namespace
}  // namespace hitrack

namespace hitrack {
namespace {

// The same, per component: each task's update() and each reference's
// evaluate() allocate nothing.
TEST(Fig6LikeStack, TaskUpdatesAndReferencesAllocateNothing) {
  Fig6LikeSetup s = make_setup();
  Eigen::VectorXd q(7), qd(7), qdd(7);
  for (double t : {0.0, 0.9, 1.0, 1.1, 2.5}) {
    s.q_ref->evaluate(t, q, qd, qdd);
    s.arm->update(q, qd);
    for (const StackEntry& entry : s.controller->stack()) {
      Eigen::VectorXd x(entry.task->dim()), xd(entry.task->dim()), xdd(entry.task->dim());
      g_allocations = 0;
      g_counting = true;
      entry.task->update(*s.arm, t);
      g_counting = false;
      EXPECT_EQ(g_allocations, 0) << entry.task->name() << " update at t = " << t;
      g_allocations = 0;
      g_counting = true;
      entry.reference->evaluate(t, x, xd, xdd);
      g_counting = false;
      EXPECT_EQ(g_allocations, 0) << entry.task->name() << " reference at t = " << t;
    }
  }
}

}  // namespace
}  // namespace hitrack
