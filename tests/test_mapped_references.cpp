// References mapped from a joint trajectory: the kinematics-only model update
// they run (RobotModel::update_kinematics gives the frames of update(), on every
// backend), and the shared evaluation of one q_d(t) for all of them
// (MappedJointTrajectory: the same values as independent references, a cache
// keyed by t that never returns another time's values, no allocation).
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "hitrack/io/scenario.hpp"
#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/mapped_joint_trajectory.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/reference/waypoint_trajectory.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/gate_rules.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "robot_test_support.hpp"
#include "spatial_chain_fixture.hpp"
#include "test_support.hpp"

#include "allocation_counter.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

double max_abs_difference(const FrameKinematics& a, const FrameKinematics& b) {
  return std::max({max_abs(a.pose.matrix() - b.pose.matrix()), max_abs(a.jacobian - b.jacobian),
                   max_abs(a.jacobian_dot - b.jacobian_dot)});
}

// A frame fixed on `parent` with a rotation and an offset (a derived frame,
// computed by RobotModel rather than by the backend); then every frame requested.
void add_tool_and_request_all(RobotModel& model, const std::string& parent) {
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  offset.translation() = Eigen::Vector3d(0.03, -0.05, 0.11);
  model.add_frame("test_tool", parent, offset);
  for (int i = 0; i < model.frame_count(); ++i) model.request_frame(i);
}

// update_kinematics on one copy, update on another, at random states; the
// kinematics copy is first moved to another state by a full update, so nothing
// it returns can be left over from there.
void expect_kinematics_equal_full_update(const RobotModel& model, unsigned seed) {
  std::mt19937 rng(seed);
  const int n = model.dof();
  std::unique_ptr<RobotModel> full = model.clone();
  std::unique_ptr<RobotModel> kinematics = model.clone();
  ASSERT_GT(model.frame_count(), 2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, n, -2.0, 2.0);
    const Eigen::VectorXd qd = random_vector(rng, n, -1.5, 1.5);
    kinematics->update(random_vector(rng, n, -2.0, 2.0), random_vector(rng, n, -1.5, 1.5));
    full->update(q, qd);
    kinematics->update_kinematics(q, qd);
    EXPECT_EQ(kinematics->q(), q);
    EXPECT_EQ(kinematics->qd(), qd);
    for (int i = 0; i < model.frame_count(); ++i)
      EXPECT_LE(max_abs_difference(kinematics->frame(i), full->frame(i)), 1e-14)
          << model.backend() << " frame '" << model.frame_name(i) << "', trial " << trial;
  }
}

// q_d through three waypoints of the iiwa 14 (quintic timing), far from its
// singular configurations.
std::shared_ptr<Reference> iiwa_joint_trajectory() {
  Eigen::VectorXd a(7), b(7), c(7);
  a << 0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0;
  b << 0.4, 0.9, -0.3, -1.1, 0.5, 0.6, -0.4;
  c << -0.3, 0.5, 0.2, -1.7, -0.4, 1.3, 0.6;
  return std::make_shared<WaypointTrajectory>(std::vector<double>{0.0, 1.0, 2.0},
                                              std::vector<Eigen::VectorXd>{a, b, c});
}

// The Fig. 6 charts on the iiwa 14: orientation (ZYZ, XYZ), circle radius,
// circle coordinates, height, posture. All built on `model`, which keeps their
// frame requests.
struct Fig6Tasks {
  std::vector<std::unique_ptr<Task>> tasks;
  std::unique_ptr<Task> circle_xy;  // the quadrant gate's signal chart
  explicit Fig6Tasks(RobotModel& model) {
    const Eigen::Vector2d centre(0.6, 0.0);
    Eigen::Matrix3d r0;
    r0 << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    tasks.push_back(std::make_unique<EulerTask>("zyz", model, "ee", EulerSequence::ZYZ, r0));
    tasks.push_back(std::make_unique<EulerTask>("xyz", model, "ee", EulerSequence::XYZ, r0));
    tasks.push_back(std::make_unique<CircleRadiusTask>("radius", model, "ee", centre,
                                                       CircleRadiusTask::unit_gradient_scale(0.1)));
    tasks.push_back(
        std::make_unique<CircleCoordinateTask>("px", model, "ee", centre, std::vector<int>{0}));
    tasks.push_back(
        std::make_unique<CircleCoordinateTask>("py", model, "ee", centre, std::vector<int>{1}));
    tasks.push_back(std::make_unique<PositionTask>("pz", model, "ee", std::vector<int>{2}));
    tasks.push_back(std::make_unique<JointTask>("q", model));
    circle_xy =
        std::make_unique<CircleCoordinateTask>("xy", model, "ee", centre, std::vector<int>{0, 1});
  }
};

// b (p_x − p_x0) reading the desired quadrant from `signal` (a reference of
// circle_xy), as x₄ of Fig. 6.
std::unique_ptr<Task> gated_px(RobotModel& model, std::shared_ptr<Reference> signal) {
  return std::make_unique<GatedTask>(
      "b_px",
      std::make_unique<CircleCoordinateTask>("px_inner", model, "ee", Eigen::Vector2d(0.6, 0.0),
                                             std::vector<int>{0}),
      std::make_shared<CircleQuadrantGate>(), GateSource::desired, std::move(signal));
}

struct Mapped {
  Eigen::VectorXd x, xd, xdd;
};

Mapped evaluate(Reference& r, double t) {
  Mapped m{Eigen::VectorXd::Constant(r.dim(), -7.0), Eigen::VectorXd::Constant(r.dim(), -7.0),
           Eigen::VectorXd::Constant(r.dim(), -7.0)};
  r.evaluate(t, m.x, m.xd, m.xdd);
  return m;
}

// The definition, with a full model update of a fresh copy: what every mapped
// reference gave before the kinematics-only, shared evaluation.
Mapped by_definition(const RobotModel& model, const Task& task, Reference& joint_reference,
                     double t) {
  const int n = model.dof();
  Eigen::VectorXd q(n), qd(n), qdd(n);
  joint_reference.evaluate(t, q, qd, qdd);
  std::unique_ptr<RobotModel> m = model.clone();
  m->update(q, qd);
  std::unique_ptr<Task> copy = task.clone();
  copy->update(*m, t);
  return {copy->value(), copy->jacobian() * qd, copy->jacobian() * qdd + copy->jacobian_dot() * qd};
}

void expect_equal(const Mapped& a, const Mapped& b, const std::string& what) {
  EXPECT_EQ(a.x, b.x) << what;
  EXPECT_EQ(a.xd, b.xd) << what;
  EXPECT_EQ(a.xdd, b.xdd) << what;
}

double max_abs_difference(const Mapped& a, const Mapped& b) {
  return std::max({max_abs(a.x - b.x), max_abs(a.xd - b.xd), max_abs(a.xdd - b.xdd)});
}

const std::vector<double> kTimes{0.0, 0.013, 0.37, 0.5, 0.99, 1.0, 1.41, 1.8, 2.0, 2.5};

}  // namespace

// ------------------------------------------------------------ RobotModel::update_kinematics

TEST(KinematicsOnlyUpdate, NativeFramesEqualThoseOfTheFullUpdate) {
  NativeModel model(robot_path("iiwa14"), "base", "ee");
  add_tool_and_request_all(model, "link5");
  expect_kinematics_equal_full_update(model, 11);
}

TEST(KinematicsOnlyUpdate, KdlFramesEqualThoseOfTheFullUpdate) {
  KdlModel model(robot_path("iiwa14"), "base", "ee");
  add_tool_and_request_all(model, "link5");
  expect_kinematics_equal_full_update(model, 12);
}

TEST(KinematicsOnlyUpdate, PlanarFramesEqualThoseOfTheFullUpdate) {
  std::mt19937 rng(5);
  auto arm = random_planar_arm(rng, 4);
  add_tool_and_request_all(*arm, "link3");
  expect_kinematics_equal_full_update(*arm, 13);
}

// A backend without a kinematics pass of its own gets the full computation.
TEST(KinematicsOnlyUpdate, ABackendWithoutItsOwnPassFallsBackToTheFullUpdate) {
  std::mt19937 rng(7);
  auto chain = fixtures::SpatialChain::random(5, rng);
  add_tool_and_request_all(*chain, "link4");
  expect_kinematics_equal_full_update(*chain, 14);
}

// update_kinematics() does not compute M, C, g: they stay those of the last
// update() (which is why the header calls them stale afterwards).
TEST(KinematicsOnlyUpdate, LeavesTheDynamicsOfTheLastFullUpdate) {
  NativeModel native(robot_path("iiwa14"), "base", "ee");
  KdlModel kdl(robot_path("iiwa14"), "base", "ee");
  std::mt19937 rng(3);
  auto arm = random_planar_arm(rng, 3);
  for (RobotModel* model : std::vector<RobotModel*>{&native, &kdl, arm.get()}) {
    const int n = model->dof();
    model->update(Eigen::VectorXd::Constant(n, 0.3), Eigen::VectorXd::Constant(n, 0.2));
    const Eigen::MatrixXd M = model->inertia(), C = model->coriolis();
    const Eigen::VectorXd g = model->gravity();
    model->update_kinematics(Eigen::VectorXd::Constant(n, -0.8), Eigen::VectorXd::Constant(n, 1.1));
    EXPECT_EQ(model->inertia(), M) << model->backend();
    EXPECT_EQ(model->coriolis(), C) << model->backend();
    EXPECT_EQ(model->gravity(), g) << model->backend();
    EXPECT_GT(max_abs(C), 0.0) << model->backend();  // not trivially equal
  }
}

// ------------------------------------------------------------ MappedJointTrajectory

// The Fig. 6 references (the stack's and the gate's signal), all on one shared
// evaluation, against independent references and the definition.
TEST(MappedJointTrajectory, SharedReferencesGiveExactlyTheValuesOfIndependentOnes) {
  NativeModel model(robot_path("iiwa14"), "base", "ee");
  Fig6Tasks fig6(model);
  const std::shared_ptr<Reference> q_d = iiwa_joint_trajectory();
  auto shared = std::make_shared<MappedJointTrajectory>(model, q_d);

  std::vector<std::shared_ptr<Reference>> shared_refs, independent_refs;
  for (const auto& task : fig6.tasks) {
    shared_refs.push_back(std::make_shared<TaskMappedReference>(shared, model, *task));
    independent_refs.push_back(std::make_shared<TaskMappedReference>(model, *task, q_d));
  }
  // the gated chart itself mapped: its copy evaluates its signal reference
  // (on the shared evaluation too) inside the mapped reference's update
  auto gated_shared =
      gated_px(model, std::make_shared<TaskMappedReference>(shared, model, *fig6.circle_xy));
  auto gated_independent =
      gated_px(model, std::make_shared<TaskMappedReference>(model, *fig6.circle_xy, q_d));
  shared_refs.push_back(std::make_shared<TaskMappedReference>(shared, model, *gated_shared));
  independent_refs.push_back(std::make_shared<TaskMappedReference>(model, *gated_independent, q_d));

  std::vector<const Task*> tasks;
  for (const auto& task : fig6.tasks) tasks.push_back(task.get());
  tasks.push_back(gated_independent.get());

  for (double t : kTimes) {
    for (std::size_t i = 0; i < shared_refs.size(); ++i) {
      const std::string what = tasks[i]->name() + " at t = " + std::to_string(t);
      const Mapped s = evaluate(*shared_refs[i], t);
      expect_equal(s, evaluate(*independent_refs[i], t), what);
      EXPECT_LE(max_abs_difference(s, by_definition(model, *tasks[i], *q_d, t)), 1e-14) << what;
    }
  }
  // one q_d and one kinematics update per t for all eight references and the
  // gate's signal evaluated inside the gated one
  EXPECT_EQ(shared->computed_evaluations(), static_cast<long>(kTimes.size()));
}

// The cache is keyed by t: t, t', t gives the values of t again (and of t' in
// between), for the first reference evaluated and for the later ones.
TEST(MappedJointTrajectory, CacheGivesTheValuesOfTheRequestedTimeForTThenTPrimeThenT) {
  NativeModel model(robot_path("iiwa14"), "base", "ee");
  Fig6Tasks fig6(model);
  const std::shared_ptr<Reference> q_d = iiwa_joint_trajectory();
  auto shared = std::make_shared<MappedJointTrajectory>(model, q_d);
  std::vector<std::shared_ptr<Reference>> refs;
  for (const auto& task : fig6.tasks)
    refs.push_back(std::make_shared<TaskMappedReference>(shared, model, *task));

  const double t = 0.37, t_prime = 1.41;
  std::vector<Mapped> at_t, at_t_prime;
  for (std::size_t i = 0; i < refs.size(); ++i) {
    at_t.push_back(by_definition(model, *fig6.tasks[i], *q_d, t));
    at_t_prime.push_back(by_definition(model, *fig6.tasks[i], *q_d, t_prime));
    // the two times are told apart (so equality below means something)
    EXPECT_GT(max_abs_difference(at_t[i], at_t_prime[i]), 1e-3) << fig6.tasks[i]->name();
  }
  long expected_evaluations = 0;
  for (double time : {t, t_prime, t, t}) {
    // the last repetition of t is a cache hit
    if (!shared->evaluated() || shared->time() != time) ++expected_evaluations;
    const std::vector<Mapped>& expected = time == t ? at_t : at_t_prime;
    // a different reference first each round
    for (std::size_t k = 0; k < refs.size(); ++k) {
      const std::size_t i = (k + static_cast<std::size_t>(expected_evaluations)) % refs.size();
      EXPECT_LE(max_abs_difference(evaluate(*refs[i], time), expected[i]), 1e-14)
          << fig6.tasks[i]->name() << " at t = " << time;
    }
    EXPECT_EQ(shared->computed_evaluations(), expected_evaluations);
    EXPECT_EQ(shared->time(), time);
    Eigen::VectorXd q(7), qd(7), qdd(7);
    q_d->evaluate(time, q, qd, qdd);
    EXPECT_EQ(shared->q(), q);
    EXPECT_EQ(shared->qdd(), qdd);
  }
  EXPECT_EQ(expected_evaluations, 3);
}

// The iiwa 14 on the joint trajectory q_d, a tip position task and its
// reference mapped from q_d through one shared evaluation.
struct IiwaTipReference {
  NativeModel model{robot_path("iiwa14"), "base", "ee"};
  const std::shared_ptr<Reference> q_d = iiwa_joint_trajectory();
  PositionTask tip{"tip", model, "ee"};
  std::shared_ptr<MappedJointTrajectory> shared =
      std::make_shared<MappedJointTrajectory>(model, q_d);
  TaskMappedReference tip_reference{shared, model, tip};
};

// A frame first requested by a task added after an evaluation is computed at
// that same t (adding a task invalidates the cache).
TEST(MappedJointTrajectory, AFrameRequestedAfterAnEvaluationIsComputedAtTheCachedTime) {
  IiwaTipReference setup;
  auto& [model, q_d, tip, shared, tip_reference] = setup;
  const double t = 0.5;
  evaluate(tip_reference, t);
  ASSERT_FALSE(shared->model().frame_requested(model.find_frame("link4")));

  PositionTask elbow("elbow", model, "link4");  // requests link4 in `model`
  TaskMappedReference elbow_reference(shared, model, elbow);
  EXPECT_TRUE(shared->model().frame_requested(model.find_frame("link4")));
  EXPECT_FALSE(shared->evaluated());
  const Mapped m = evaluate(elbow_reference, t);
  EXPECT_LE(max_abs_difference(m, by_definition(model, elbow, *q_d, t)), 1e-14);
  EXPECT_GT(m.x.norm(), 0.1);  // the elbow is not at the base
  expect_equal(evaluate(tip_reference, t), by_definition(model, tip, *q_d, t), "tip");
}

// Frames added to the model after the shared copy was taken: the copy is
// retaken, earlier tasks keep their frames.
TEST(MappedJointTrajectory, TakesFramesAddedToTheModelAfterItWasMade) {
  IiwaTipReference setup;
  auto& [model, q_d, tip, shared, tip_reference] = setup;

  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0.0, 0.1, 0.05);
  model.add_frame("test_marker", "link6", offset);
  PositionTask marker("marker", model, "test_marker");
  TaskMappedReference marker_reference(shared, model, marker);
  EXPECT_EQ(shared->model().frame_count(), model.frame_count());

  for (double t : {0.2, 1.3}) {
    EXPECT_LE(
        max_abs_difference(evaluate(marker_reference, t), by_definition(model, marker, *q_d, t)),
        1e-14);
    EXPECT_LE(max_abs_difference(evaluate(tip_reference, t), by_definition(model, tip, *q_d, t)),
              1e-14);
  }
}

TEST(MappedJointTrajectory, RejectsModelsAndTasksThatDoNotFit) {
  NativeModel model(robot_path("iiwa14"), "base", "ee");
  const std::shared_ptr<Reference> q_d = iiwa_joint_trajectory();
  auto shared = std::make_shared<MappedJointTrajectory>(model, q_d);

  // another robot
  auto arm = fig4_arm();
  PositionTask planar_tip("planar_tip", *arm, "ee");
  expect_message<std::invalid_argument>(
      [&] {
        TaskMappedReference{shared, *arm, planar_tip};
      },
      {"'planar_tip'", "2 joints", "the shared model has 7"});
  // the same number of joints on another backend
  KdlModel kdl(robot_path("iiwa14"), "base", "ee");
  PositionTask kdl_tip("kdl_tip", kdl, "ee");
  expect_message<std::invalid_argument>(
      [&] {
        TaskMappedReference{shared, kdl, kdl_tip};
      },
      {"'kdl_tip'", "kdl model", "shared model is native"});
  // clones that grew different frames at the same index
  std::unique_ptr<RobotModel> a = model.clone(), b = model.clone();
  a->add_frame("marker_a", "link3", Eigen::Isometry3d::Identity());
  b->add_frame("marker_b", "link3", Eigen::Isometry3d::Identity());
  auto shared_a = std::make_shared<MappedJointTrajectory>(*a, q_d);
  PositionTask on_b("on_b", *b, "marker_b");
  expect_message<std::invalid_argument>(
      [&] {
        TaskMappedReference{shared_a, *b, on_b};
      },
      {"'on_b'", "'marker_b'", "'marker_a'", "not the model"});
  // a model with fewer frames than the shared copy
  PositionTask on_model("on_model", model, "ee");
  expect_message<std::invalid_argument>(
      [&] {
        TaskMappedReference{shared_a, model, on_model};
      },
      {"'on_model'", "frames", "not the model"});
  // no shared evaluation, a joint reference of the wrong size
  expect_message<std::invalid_argument>(
      [&] {
        TaskMappedReference{std::shared_ptr<MappedJointTrajectory>(), model, on_model};
      },
      {"no joint trajectory", "'on_model'"});
  expect_message<std::invalid_argument>(
      [&] {
        MappedJointTrajectory{model, std::make_shared<ConstantReference>(Eigen::Vector2d(1, 2))};
      },
      {"dimension 2", "7 joints"});
  expect_message<std::invalid_argument>(
      [&] {
        MappedJointTrajectory{model, nullptr};
      },
      {"no joint reference"});
}

// evaluate() of references on a shared evaluation allocates nothing, at new
// times and at cached ones, the gated chart's nested signal included.
TEST(MappedJointTrajectory, EvaluationAllocatesNothing) {
  NativeModel native(robot_path("iiwa14"), "base", "ee");
  KdlModel kdl(robot_path("iiwa14"), "base", "ee");
  for (RobotModel* model : std::vector<RobotModel*>{&native, &kdl}) {
    Fig6Tasks fig6(*model);
    auto shared = std::make_shared<MappedJointTrajectory>(*model, iiwa_joint_trajectory());
    std::vector<std::shared_ptr<Reference>> refs;
    for (const auto& task : fig6.tasks)
      refs.push_back(std::make_shared<TaskMappedReference>(shared, *model, *task));
    auto gated =
        gated_px(*model, std::make_shared<TaskMappedReference>(shared, *model, *fig6.circle_xy));
    refs.push_back(std::make_shared<TaskMappedReference>(shared, *model, *gated));
    Eigen::VectorXd x(7), xd(7), xdd(7);
    long allocations = 0;
    for (int k = 0; k < 300; ++k) {
      const double t = k * 0.01;
      g_allocations = 0;
      g_counting = true;
      for (int repeat = 0; repeat < 2; ++repeat)
        for (const auto& r : refs)
          r->evaluate(t, x.head(r->dim()), xd.head(r->dim()), xdd.head(r->dim()));
      g_counting = false;
      allocations += g_allocations;
    }
    EXPECT_EQ(allocations, 0) << model->backend();
    EXPECT_EQ(shared->computed_evaluations(), 300) << model->backend();
    // the counter sees what the library allocates (so the 0 above means something)
    g_allocations = 0;
    g_counting = true;
    std::unique_ptr<RobotModel> copy = model->clone();
    g_counting = false;
    EXPECT_GT(g_allocations, 0) << model->backend();
  }
}

// ------------------------------------------------------------ scenario loader

// References mapped from one named trajectory share one evaluation of it; an
// inline joint trajectory has its own.
TEST(MappedJointTrajectory, ScenarioReferencesMappedFromOneTrajectoryShareItsEvaluation) {
  const std::string yaml = "\n" + fig4_arm_yaml() + R"(trajectories:
  qd:
    times: [0.0, 2.0]
    waypoints: [[-0.1, 1.2], [0.5, 0.3]]
stack:
  - name: px
    type: position
    frame: ee
    components: [x]
    reference: {mapped: qd}
  - name: py
    type: position
    frame: link2
    components: [y]
    reference: {mapped: qd}
  - name: inline
    type: position
    frame: ee
    components: [y]
    reference: {mapped: {times: [0.0, 1.0], waypoints: [[0.0, 1.0], [0.2, 0.8]]}}
initial:
  q: {trajectory: qd}
simulation: {duration: 0.01, dt: 0.001}
)";
  const Scenario s = parse_scenario(yaml);
  ASSERT_EQ(s.stack.size(), 3u);
  std::vector<const TaskMappedReference*> refs;
  for (const StackEntry& level : s.stack) {
    refs.push_back(dynamic_cast<const TaskMappedReference*>(level.reference.get()));
    ASSERT_NE(refs.back(), nullptr);
  }
  EXPECT_EQ(&refs[0]->joint_trajectory(), &refs[1]->joint_trajectory());
  EXPECT_NE(&refs[0]->joint_trajectory(), &refs[2]->joint_trajectory());
  EXPECT_EQ(refs[0]->joint_trajectory().joint_reference(), s.joint_trajectories.at("qd"));
  // both frames the two tasks read are computed by the shared copy
  const RobotModel& shared_model = refs[0]->joint_trajectory().model();
  EXPECT_TRUE(shared_model.frame_requested(shared_model.find_frame("ee")));
  EXPECT_TRUE(shared_model.frame_requested(shared_model.find_frame("link2")));
  for (double t : {0.3, 1.7, 0.3}) {
    for (int i = 0; i < 2; ++i) {
      const Mapped m = evaluate(*s.stack[i].reference, t);
      EXPECT_LE(max_abs_difference(m, by_definition(*s.model, *s.stack[i].task,
                                                    *s.joint_trajectories.at("qd"), t)),
                1e-14)
          << s.stack[i].task->name() << " at t = " << t;
    }
  }
}
