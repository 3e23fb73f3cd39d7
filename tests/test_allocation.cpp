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
#include "hitrack/reference/mapped_joint_trajectory.hpp"
#include "hitrack/control/tracking_law.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/reference/waypoint_trajectory.hpp"
#include "hitrack/sim/model_plant.hpp"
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

// The hierarchy and the law on random matrices, for both laws: n = 12 and 20
// (sizes the robot stacks do not reach: the Jacobi-SVD path of a 12-row task
// with 20 DoF free, Eigen's GEMM branch of the products) and n = 7, 6 (the
// hierarchy kernels compiled for those n); the factor path of the joint task
// in each.
TEST(Allocation, StacksOfEverySizeClassAllocateNothing) {
  std::mt19937 rng(31);
  for (const auto& [n, dims] :
       std::vector<std::pair<int, std::vector<int>>>{
           {12, {3, 4, 12}}, {20, {12, 20}}, {7, {3, 2, 7}}, {6, {3, 2, 6}}}) {
    const StackLayout layout(dims);
    const int m = layout.total;
    const Eigen::MatrixXd G = random_matrix(rng, n, n), S = random_matrix(rng, n, n);
    const Eigen::MatrixXd M = G * G.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd C = S, Mdot = S + S.transpose();
    Eigen::MatrixXd J = random_matrix(rng, m, n), Jdot = random_matrix(rng, m, n);
    J.bottomRows(n).setIdentity();
    Jdot.bottomRows(n).setZero();
    const Eigen::VectorXd g = random_vector(rng, n, -1, 1), qd = random_vector(rng, n, -1, 1);
    const Eigen::VectorXd xd = random_vector(rng, m, -1, 1), xdd = random_vector(rng, m, -1, 1),
                          err = random_vector(rng, m, -0.1, 0.1);
    std::vector<LawGains> gains;
    for (int d : dims) gains.push_back({100.0 * Eigen::MatrixXd::Identity(d, d), {}, 5.0});
    Hierarchy h(n, layout, 0.05);
    TrackingLaw decoupled(n, layout, gains, ControlLaw::Decoupled),
        feedforward(n, layout, gains, ControlLaw::Feedforward);
    Eigen::VectorXd v(m), v_r(m), s(m), tau(n);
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
        decoupled.evaluate(h.result(), in, {&v, &v_r, &s, &tau});
        feedforward.evaluate(h.result(), in, {&v, &v_r, &s, &tau});
      }
    }
    EXPECT_EQ(g_allocations, 0) << "n = " << n;
    EXPECT_TRUE(tau.allFinite());
    EXPECT_EQ(h.factored_tasks(), 1) << "the joint task takes the factor path";
    EXPECT_EQ(h.compiled_dof(), n <= 7 ? n : -1) << "n = 6, 7 run the kernels compiled for them";
  }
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
