// The control step allocates nothing after construction: every heap allocation
// of the process (operator new, and malloc, which Eigen uses) is counted while
// steps run, including steps through rank changes at the singular arm. The core
// sources are compiled into this test with EIGEN_RUNTIME_NO_MALLOC and
// assertions on (see tests/CMakeLists.txt), so Eigen also aborts on any
// allocation attempted while it is forbidden.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hitrack/control/hierarchy.hpp"
#include "hitrack/control/tracking_law.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/ik_joint_trajectory.hpp"
#include "hitrack/reference/mapped_joint_trajectory.hpp"
#include "hitrack/reference/streamed_reference.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/reference/waypoint_trajectory.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/tasks/bound_task.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "test_support.hpp"

#include "allocation_counter.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

struct Counting {
  Counting() {
    g_allocations = 0;
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
    g_counting = true;
  }
  ~Counting() {
    g_counting = false;
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(true);
#endif
  }
};

// The Fig. 4 (d) stack: tip position mapped from q_d, then q = q_d.
std::unique_ptr<TrackingController> fig4d(const std::string& controller, bool with_joint_task,
                                          ControlLaw law = ControlLaw::Decoupled) {
  auto arm = fig4_arm();
  auto qref = std::make_shared<WaypointTrajectory>(
      std::vector<double>{0, 2, 2.5, 4.5},
      std::vector<Eigen::VectorXd>{Eigen::Vector2d(-0.1, 1.2), Eigen::Vector2d(0.5, 0.0),
                                   Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d(-0.1, 1.2)});
  auto tip = std::make_shared<PositionTask>("tip", *arm, "ee", std::vector<int>{0, 1});
  std::vector<StackEntry> stack{
      {tip, std::make_shared<TaskMappedReference>(*arm, *tip, qref), TaskGains::defaults(2)}};
  if (with_joint_task)
    stack.push_back({std::make_shared<JointTask>("q", *arm), qref, TaskGains::defaults(2)});
  ControllerSettings settings;
  settings.law = law;
  return make_controller(controller, arm, std::move(stack), settings);
}

}  // namespace

TEST(Allocation, ProposedStepThroughTheSingularityAllocatesNothing) {
  for (ControlLaw law : {ControlLaw::Decoupled, ControlLaw::Feedforward}) {
    auto c = fig4d("hierarchical", true, law);
    ModelPlant plant(c->model(), Integrator::Euler);
    plant.reset(Eigen::Vector2d(-0.05, 1.15), Eigen::Vector2d::Zero());
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(2);
    std::vector<int> ranks_seen;
    long allocations = 0;
    for (int k = 0; k < 4500; ++k) {
      {
        Counting counting;
        c->step(k * 1e-3, plant.q(), plant.qd(), tau);
        plant.step(tau, 1e-3);
        allocations += g_allocations;
      }
      if (ranks_seen.empty() || ranks_seen.back() != c->diagnostics().ranks[0])
        ranks_seen.push_back(c->diagnostics().ranks[0]);
    }
    EXPECT_EQ(allocations, 0);
    // the run must have crossed the rank changes it is meant to cover
    EXPECT_EQ(ranks_seen, (std::vector<int>{2, 1, 2}));
  }
}

// The other baselines pass the singularity (damped or soft): their steps too.
TEST(Allocation, DampedAndSoftBaselinesThroughTheSingularityAllocateNothing) {
  for (const char* name : {"hierarchical_damped", "nullspace_dls", "soft_weighted"}) {
    auto c = fig4d(name, true);
    ModelPlant plant(c->model(), Integrator::Euler);
    plant.reset(Eigen::Vector2d(-0.05, 1.15), Eigen::Vector2d::Zero());
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(2);
    long allocations = 0;
    int usable_steps = 0;
    for (int k = 0; k < 4500; ++k) {
      Counting counting;
      usable_steps += usable(c->step(k * 1e-3, plant.q(), plant.qd(), tau));
      plant.step(tau, 1e-3);
      allocations += g_allocations;
    }
    EXPECT_EQ(allocations, 0) << name;
    EXPECT_EQ(usable_steps, 4500) << name;
  }
}

TEST(Allocation, BaselineStepAllocatesNothingUpToTheSingularity) {
  auto c = fig4d("dietrich_ott", false);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(2);
  ModelPlant plant(c->model(), Integrator::Euler);
  plant.reset(Eigen::Vector2d(-0.05, 1.15), Eigen::Vector2d::Zero());
  long allocations = 0;
  StepStatus status = StepStatus::ok;
  for (int k = 0; k < 2500 && usable(status); ++k) {
    Counting counting;
    status = c->step(k * 1e-3, plant.q(), plant.qd(), tau);
    plant.step(tau, 1e-3);
    allocations += g_allocations;
  }
  EXPECT_EQ(status, StepStatus::singular);
  EXPECT_EQ(allocations, 0);
}

// Inputs of the wrong size are refused by a size check: no resize of the
// model's copy of q, no allocation, τ untouched.
TEST(Allocation, InputsOfTheWrongSizeAreRefusedWithoutAllocating) {
  for (const char* controller : {"hierarchical", "dietrich_ott"}) {
    auto c = fig4d(controller, std::string(controller) == "hierarchical");
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(2), tau3 = Eigen::VectorXd::Zero(3);
    const Eigen::VectorXd q2 = Eigen::Vector2d(-0.05, 1.15), qd2 = Eigen::Vector2d::Zero();
    const Eigen::VectorXd q3 = Eigen::VectorXd::Ones(3), q1 = Eigen::VectorXd::Ones(1);
    long allocations = 0;
    std::vector<StepStatus> statuses;
    statuses.reserve(4);
    {
      Counting counting;
      statuses.push_back(c->step(0.0, q3, qd2, tau));
      statuses.push_back(c->step(0.0, q1, qd2, tau));
      statuses.push_back(c->step(0.0, q2, q3, tau));
      statuses.push_back(c->step(0.0, q2, qd2, tau3));
      allocations += g_allocations;
    }
    EXPECT_EQ(allocations, 0) << controller;
    EXPECT_EQ(statuses, std::vector<StepStatus>(4, StepStatus::invalid_input)) << controller;
    EXPECT_EQ(tau, Eigen::Vector2d::Zero());
    EXPECT_EQ(tau3, Eigen::Vector3d::Zero());
  }
}

// References sharing one evaluation of q_d (the first evaluation at each t
// computes, the second hits the cache) allocate nothing either.
TEST(Allocation, ReferencesSharingOneJointTrajectoryAllocateNothing) {
  auto arm = fig4_arm();
  auto qref = std::make_shared<WaypointTrajectory>(
      std::vector<double>{0, 2, 2.5, 4.5},
      std::vector<Eigen::VectorXd>{Eigen::Vector2d(-0.1, 1.2), Eigen::Vector2d(0.5, 0.0),
                                   Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d(-0.1, 1.2)});
  PositionTask tip("tip", *arm, "ee", std::vector<int>{0, 1});
  PositionTask elbow("elbow", *arm, "link2", std::vector<int>{0, 1});
  auto shared = std::make_shared<MappedJointTrajectory>(*arm, qref);
  TaskMappedReference tip_reference(shared, *arm, tip), elbow_reference(shared, *arm, elbow);
  Eigen::VectorXd x(2), xd(2), xdd(2);
  long allocations = 0;
  for (int k = 0; k < 4500; ++k) {
    Counting counting;
    tip_reference.evaluate(k * 1e-3, x, xd, xdd);
    elbow_reference.evaluate(k * 1e-3, x, xd, xdd);
    allocations += g_allocations;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(shared->computed_evaluations(), 4500);
}

// The hierarchy and the law on random matrices, for both laws: n = 12, 20, 24
// (sizes the robot stacks do not reach: the Jacobi-SVD path of a 12-row task
// with 20 DoF free, the factor path's Jacobi rotations with 21 DoF left,
// Eigen's GEMM branch of the products) and n = 7, 6 (the hierarchy kernels
// compiled for those n); the factor path of the joint task in each. With one
// DoF left below a task of a run-time m_i (4): the joint task at n = 7, and a
// 2-row task in the run-time-size kernel (n = 8), whose ż reads the Q̇ updates
// of the tasks above without forming Q̇.
TEST(Allocation, StacksOfEverySizeClassAllocateNothing) {
  std::mt19937 rng(31);
  for (const auto& [n, dims] : std::vector<std::pair<int, std::vector<int>>>{{12, {3, 4, 12}},
                                                                             {20, {12, 20}},
                                                                             {24, {3, 24}},
                                                                             {7, {3, 2, 7}},
                                                                             {6, {3, 2, 6}},
                                                                             {7, {4, 2, 7}},
                                                                             {8, {3, 4, 2}}}) {
    const StackLayout layout(dims);
    const int m = layout.total;
    const Eigen::MatrixXd G = random_matrix(rng, n, n), S = random_matrix(rng, n, n);
    const Eigen::MatrixXd M = G * G.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd C = S, Mdot = S + S.transpose();
    Eigen::MatrixXd J = random_matrix(rng, m, n), Jdot = random_matrix(rng, m, n);
    if (dims.back() == n) {  // a joint task last
      J.bottomRows(n).setIdentity();
      Jdot.bottomRows(n).setZero();
    }
    const Eigen::VectorXd g = random_vector(rng, n, -1, 1), qd = random_vector(rng, n, -1, 1);
    const Eigen::VectorXd xd = random_vector(rng, m, -1, 1), xdd = random_vector(rng, m, -1, 1),
                          err = random_vector(rng, m, -0.1, 0.1);
    std::vector<LawGains> gains;
    for (int d : dims) gains.push_back({100.0 * Eigen::MatrixXd::Identity(d, d), {}, 5.0});
    Hierarchy h(n, layout, 0.05);
    TrackingLaw decoupled(n, layout, gains, ControlLaw::Decoupled),
        feedforward(n, layout, gains, ControlLaw::Feedforward);
    // the bounded feedback (TaskGains::max_feedback_velocity) at a bound that
    // every task's K′Πx̃ (about 100 · 0.05 · √m_i) exceeds
    std::vector<LawGains> bounded_gains = gains;
    for (LawGains& b : bounded_gains) b.max_feedback_velocity = 0.5;
    TrackingLaw bounded(n, layout, bounded_gains, ControlLaw::Decoupled);
    Eigen::VectorXd v(m), v_r(m), s(m), tau(n), v_r_bounded(m);
    LawInputs in;
    in.M = &M;
    in.C = &C;
    in.g = &g;
    in.qd = &qd;
    in.J = &J;
    in.Jdot = &Jdot;
    in.xd_d = &xd;
    in.xdd_d = &xdd;
    in.error = &err;
    {
      Counting counting;
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(h.compute(M, Mdot, J, Jdot));
        bounded.evaluate(h.result(), in, {&v, &v_r_bounded, &s, &tau});
        decoupled.evaluate(h.result(), in, {&v, &v_r, &s, &tau});
        feedforward.evaluate(h.result(), in, {&v, &v_r, &s, &tau});
      }
    }
    EXPECT_EQ(g_allocations, 0) << "n = " << n;
    EXPECT_GT((v_r - v_r_bounded).cwiseAbs().maxCoeff(), 1e-3) << "the bound was active";
    EXPECT_TRUE(tau.allFinite());
    EXPECT_EQ(h.factored_tasks(), 1) << "the last task takes the factor path, n = " << n;
    EXPECT_EQ(h.compiled_dof(), n <= 7 ? n : -1) << "n = 6, 7 run the kernels compiled for them";
  }
}

// The Fig. 6 stack of fig6.yaml built by hand (the scenario reader is not part
// of the real-time core compiled here): the iiwa 14 from its URDF on the native
// backend, x1 = β φ_ZYZ (gated by the Euler singularity rule), x2 = φ_XYZ,
// x3 = the scaled circle radius, x4 = b (p_x − p_x0) (gated by the circle
// quadrant rule), x5 = p_y − p_y0, x6 = p_z, x7 = q, every reference mapped from
// one IK-generated q_d through a shared evaluation. Both laws, 5 s of closed
// loop: the β switch (t ≈ 1 s), b's switch on at θ = π/4 (t ≈ 4.3 s), the rank
// changes they cause and the joint task's factor path, without one allocation.
TEST(Allocation, Fig6StackOnAUrdfModelAllocatesNothingThroughEveryChartSwitch) {
  const std::string urdf = std::string(HITRACK_SOURCE_DIR) + "/robots/iiwa14.urdf";
  auto model = std::make_shared<NativeModel>(urdf, "base", "ee");
  Eigen::Matrix3d start, chart_reference;
  start << -1, 0, 0, 0, 1, 0, 0, 0, -1;
  chart_reference << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  CirclePath circle;
  circle.centre = Eigen::Vector3d(0.6, 0.0, 0.45);
  circle.radius = 0.1;
  circle.start = 3.0;
  circle.angular_speed = 1.0;
  circle.ramp = 0.5;
  const FrameTrajectory path(start, {{Eigen::Vector3d::UnitX(), -M_PI / 2, 0.5, 2.5}}, circle);
  Eigen::VectorXd seed(7);
  seed << 0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0;
  IkTrajectorySettings ik;
  ik.duration = 5.5;
  const IkTrajectoryResult qd_result = generate_ik_trajectory(*model, "ee", path, seed, seed, ik);
  ASSERT_LT(qd_result.max_position_error, 1e-6);
  std::shared_ptr<Reference> qd = qd_result.trajectory;

  struct Case {
    const char* controller;
    ControlLaw law;
  };
  for (const Case& run :
       {Case{"hierarchical", ControlLaw::Decoupled}, Case{"hierarchical", ControlLaw::Feedforward},
        Case{"hierarchical_damped", ControlLaw::Decoupled},
        Case{"nullspace_dls", ControlLaw::Decoupled},
        Case{"soft_weighted", ControlLaw::Decoupled}}) {
    const ControlLaw law = run.law;
    const bool proposed = std::string(run.controller) == "hierarchical";
    auto shared = std::make_shared<MappedJointTrajectory>(*model, qd);
    auto mapped = [&](const Task& task) {
      return std::make_shared<TaskMappedReference>(shared, *model, task);
    };
    const Eigen::Vector2d centre(0.6, 0.0);
    auto zyz =
        std::make_unique<EulerTask>("zyz", *model, "ee", EulerSequence::ZYZ, chart_reference);
    auto zyz_signal = mapped(*zyz);
    auto x1 = std::make_shared<GatedTask>(
        "x1", std::move(zyz), std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ, 0.15),
        GateSource::desired, zyz_signal);
    auto x2 = std::make_shared<EulerTask>("x2", *model, "ee", EulerSequence::XYZ, chart_reference);
    auto x3 = std::make_shared<CircleRadiusTask>("x3", *model, "ee", centre,
                                                 CircleRadiusTask::unit_gradient_scale(0.1));
    const CircleCoordinateTask xy("xy", *model, "ee", centre, {0, 1});
    auto x4 = std::make_shared<GatedTask>(
        "x4",
        std::make_unique<CircleCoordinateTask>("px", *model, "ee", centre, std::vector<int>{0}),
        std::make_shared<CircleQuadrantGate>(), GateSource::desired, mapped(xy));
    auto x5 =
        std::make_shared<CircleCoordinateTask>("x5", *model, "ee", centre, std::vector<int>{1});
    auto x6 = std::make_shared<PositionTask>("x6", *model, "ee", std::vector<int>{2});
    auto x7 = std::make_shared<JointTask>("x7", *model);
    std::vector<StackEntry> stack;
    for (const std::shared_ptr<Task>& t :
         std::vector<std::shared_ptr<Task>>{x1, x2, x3, x4, x5, x6})
      stack.push_back({t, mapped(*t), TaskGains::defaults(t->dim())});
    stack.push_back({x7, qd, TaskGains::defaults(7)});
    ControllerSettings settings;
    settings.law = law;
    auto c = make_controller(run.controller, model, std::move(stack), settings);
    ASSERT_EQ(c->layout().total, 17);

    ModelPlant plant(*model, Integrator::Euler);
    Eigen::VectorXd q0(7), v0(7), a0(7), offset(7), tau = Eigen::VectorXd::Zero(7);
    qd->evaluate(0.0, q0, v0, a0);
    offset << 0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05;
    plant.reset(q0 + offset, Eigen::VectorXd::Zero(7));
    const auto& g1 = static_cast<const GatedTask&>(*c->stack()[0].task);
    const auto& g4 = static_cast<const GatedTask&>(*c->stack()[3].task);
    long allocations = 0;
    int usable_steps = 0, factored_steps = 0;
    std::vector<int> x1_ranks;
    for (int k = 0; k < 5000; ++k) {
      {
        Counting counting;
        usable_steps += usable(c->step(k * 1e-3, plant.q(), plant.qd(), tau));
        plant.step(tau, 1e-3);
        allocations += g_allocations;
      }
      if (proposed)
        factored_steps += static_cast<const Hierarchy&>(c->decomposition()).factored_tasks() > 0;
      if (x1_ranks.empty() || x1_ranks.back() != c->diagnostics().ranks[0])
        x1_ranks.push_back(c->diagnostics().ranks[0]);
    }
    EXPECT_EQ(allocations, 0) << run.controller << ' ' << to_string(law);
    EXPECT_EQ(usable_steps, 5000) << run.controller;
    if (!proposed) continue;  // the rest pins the proposed controller's run
    // the run covered what it is meant to: both gates switched, φ_ZYZ went from
    // rank 0 (gated off) to 3, the joint task took the factor path
    EXPECT_EQ(g1.switch_count(), 1);
    EXPECT_EQ(g4.switch_count(), 1);
    EXPECT_EQ(x1_ranks.front(), 0);
    EXPECT_EQ(x1_ranks.back(), 3);
    EXPECT_GT(factored_steps, 0);
    EXPECT_LT(c->diagnostics().error.tail(7).norm(), 1e-3) << "the loop converged";
  }
}

// Joint limits (a bound row switching on and off), priority-preserving torque
// limits (scaling active), and the between-steps changes: gains, a task
// switched off and on, on the iiwa.
TEST(Allocation, BoundsTorqueScalingAndBetweenStepChangesAllocateNothing) {
  const std::string urdf = std::string(HITRACK_SOURCE_DIR) + "/robots/iiwa14.urdf";
  auto model = std::make_shared<NativeModel>(urdf, "base", "ee");
  Eigen::VectorXd q0(7), q1(7);
  q0 << 0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0;
  q1 = q0;
  q1(2) = 0.8;  // the posture drives A3 past its bound at 0.3 rad, and back
  auto qref = std::make_shared<WaypointTrajectory>(std::vector<double>{0, 1.5, 3.0},
                                                   std::vector<Eigen::VectorXd>{q0, q1, q0});
  auto limit = std::make_shared<BoundTask>(
      "a3", std::make_unique<JointTask>("q3", *model, std::vector<int>{2}),
      Eigen::VectorXd::Constant(1, -2.9), Eigen::VectorXd::Constant(1, 0.3));
  auto tip = std::make_shared<PositionTask>("tip", *model, "ee", std::vector<int>{0, 1, 2});
  auto posture = std::make_shared<JointTask>("q", *model);
  std::vector<StackEntry> stack{
      {limit, nullptr, TaskGains::defaults(1)},
      {tip, std::make_shared<TaskMappedReference>(*model, *tip, qref), TaskGains::defaults(3)},
      {posture, qref, TaskGains::defaults(7)}};
  ControllerSettings settings;
  settings.torque_limit_mode = TorqueLimitMode::scale;
  settings.torque_limits = Eigen::VectorXd::Constant(7, 60.0);  // below what the start asks for
  auto c = make_hierarchical_tracker(model, std::move(stack), settings);
  ModelPlant plant(*model, Integrator::Euler);
  Eigen::VectorXd start = q0;
  start(0) += 0.3;  // a large initial error: the first steps are beyond 60 N m
  plant.reset(start, Eigen::VectorXd::Zero(7));
  TaskGains soft = TaskGains::defaults(7), stiff = TaskGains::defaults(7);
  soft.stiffness *= 0.5;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  long allocations = 0;
  int usable_steps = 0, scaled_steps = 0, free_steps = 0;
  for (int k = 0; k < 4000; ++k) {
    {
      Counting counting;
      if (k == 500) c->set_gains(2, soft);
      if (k == 900) c->set_gains(2, stiff);
      if (k == 1000) c->set_enabled(1, false);
      if (k == 1200) c->set_enabled(1, true);
      usable_steps += usable(c->step(k * 1e-3, plant.q(), plant.qd(), tau));
      plant.step(tau, 1e-3);
      allocations += g_allocations;
    }
    scaled_steps += c->diagnostics().torque_limit.first_scaled_level >= 0;
    free_steps += c->diagnostics().free_motion_evaluated;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(usable_steps, 4000);
  // the run covered what it is meant to
  EXPECT_GT(scaled_steps, 0);
  EXPECT_GT(free_steps, 0);
  EXPECT_GE(limit->activations(), 1);
  EXPECT_GE(limit->releases(), 1);
  EXPECT_GE(limit->min_margin(), 0.0);
}

// A payload set and cleared between steps, on both URDF backends.
TEST(Allocation, PayloadChangesBetweenStepsAllocateNothing) {
  const std::string urdf = std::string(HITRACK_SOURCE_DIR) + "/robots/iiwa14.urdf";
  std::vector<std::shared_ptr<RobotModel>> models{std::make_shared<NativeModel>(urdf, "base", "ee"),
                                                  std::make_shared<KdlModel>(urdf, "base", "ee")};
  for (const auto& model : models) {
    const int ee = model->find_frame("ee");
    Payload p;
    p.mass = 1.5;
    p.com << 0.01, 0.0, 0.05;
    p.inertia_com = Eigen::Vector3d(0.002, 0.003, 0.004).asDiagonal();
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
    const Eigen::VectorXd qd = Eigen::VectorXd::Constant(7, 0.5);
    model->update(q, qd);
    const Eigen::MatrixXd nominal = model->inertia();
    long allocations = 0;
    double change = 0.0;
    {
      Counting counting;
      EXPECT_EQ(model->set_payload(ee, p), PayloadStatus::ok);
      model->update(q, qd);
      change = (model->inertia() - nominal).cwiseAbs().maxCoeff();
      model->clear_payload();
      EXPECT_EQ(model->set_payload(-1, p), PayloadStatus::unknown_frame);
      model->update(q, qd);
      allocations += g_allocations;
    }
    EXPECT_EQ(allocations, 0) << model->backend();
    EXPECT_GT(change, 1e-3) << "the payload took effect";
    EXPECT_EQ(model->inertia(), nominal) << "and was cleared";
  }
}

// Targets set at run time: a StreamedReference fed through its mailbox (in
// this thread: the hand-over is the same code) and one set by the loop, with
// the controller stepping on them, through fresh, extrapolated and stale samples.
TEST(Allocation, StreamedReferencesAllocateNothing) {
  const std::string urdf = std::string(HITRACK_SOURCE_DIR) + "/robots/iiwa14.urdf";
  auto model = std::make_shared<NativeModel>(urdf, "base", "ee");
  Eigen::VectorXd q0(7);
  q0 << 0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0;
  auto tip = std::make_shared<PositionTask>("tip", *model, "ee", std::vector<int>{0, 1, 2});
  model->update(q0, Eigen::VectorXd::Zero(7));
  tip->update(*model, 0.0);
  const Eigen::Vector3d p0 = tip->value();
  auto mailbox = std::make_shared<ReferenceMailbox>(3);
  auto streamed = std::make_shared<StreamedReference>(mailbox, p0);
  auto posture_target = std::make_shared<StreamedReference>(q0);
  std::vector<StackEntry> stack{
      {tip, streamed, TaskGains::defaults(3)},
      {std::make_shared<JointTask>("q", *model), posture_target, TaskGains::defaults(7)}};
  auto c = make_hierarchical_tracker(model, std::move(stack));
  ModelPlant plant(*model, Integrator::Euler);
  plant.reset(q0, Eigen::VectorXd::Zero(7));
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7), posture = q0;
  Eigen::Vector3d x, xd, xdd;
  long allocations = 0;
  int usable_steps = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 1e-3;
    {
      Counting counting;
      // a 100 Hz stream that stops after 1 s (then the reference goes stale)
      if (k % 10 == 0 && k < 1000) {
        x = p0 + 0.05 * Eigen::Vector3d(std::sin(t), 1.0 - std::cos(t), 0.0);
        xd = 0.05 * Eigen::Vector3d(std::cos(t), std::sin(t), 0.0);
        xdd = 0.05 * Eigen::Vector3d(-std::sin(t), std::cos(t), 0.0);
        if (k % 20 == 0)
          mailbox->publish(t, x, xd, xdd);
        else
          mailbox->publish(t, x);
      }
      posture(6) = q0(6) + 0.1 * std::sin(t);
      posture_target->set(posture);
      usable_steps += usable(c->step(t, plant.q(), plant.qd(), tau));
      plant.step(tau, 1e-3);
      allocations += g_allocations;
    }
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(usable_steps, 1500);
  EXPECT_EQ(streamed->samples_received(), 100u);
  EXPECT_TRUE(streamed->stale());
  EXPECT_GT(streamed->stale_evaluations(), 400u);
}

TEST(Allocation, TheCounterSeesAllocations) {
  long seen;
  {
    g_allocations = 0;
    g_counting = true;
    std::vector<double>* v = new std::vector<double>(100);
    void* p = std::malloc(64);
    g_counting = false;
    seen = g_allocations;
    std::free(p);
    delete v;
  }
  EXPECT_GE(seen, 3);
}
