// Scenario files: loading the paper's Fig. 4 scenarios, every error path with
// its message (file, key path, expected vs given), run statistics, the log and
// summary files, staged output folders and the demo manifest.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hitrack/io/demo_manifest.hpp"
#include "hitrack/io/run_recorder.hpp"
#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"
#include "hitrack/tasks/joint_task.hpp"
#include "hitrack/tasks/position_task.hpp"
#include "hitrack/tools/staged_directory.hpp"
#include "test_support.hpp"

namespace hitrack {
namespace {

namespace fs = std::filesystem;

const std::string kScenarios = std::string(HITRACK_SOURCE_DIR) + "/scenarios/";

// The end-effector of the Fig. 4 arm (two links of 0.5 m), independently of the model.
Eigen::Vector2d fig4_tip(const Eigen::Vector2d& q) {
  return 0.5 * Eigen::Vector2d(std::cos(q[0]), std::sin(q[0])) +
         0.5 * Eigen::Vector2d(std::cos(q[0] + q[1]), std::sin(q[0] + q[1]));
}

// A small valid scenario, edited by each error test.
const std::string kBase = "\n" + test::fig4_arm_yaml() + R"(trajectories:
  qd:
    times: [0.0, 1.0]
    waypoints: [[-0.1, 1.2], [0.2, 0.6]]
stack:
  - name: ee
    type: position
    frame: ee
    components: [x, y]
    reference: {mapped: qd}
  - name: joints
    type: joint
    reference: {trajectory: qd}
initial:
  q: [-0.05, 1.15]
simulation:
  duration: 0.2
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the base scenario";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Parses `text` and returns the ScenarioError it must raise.
ScenarioError error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.yaml");
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "the scenario loaded, but an error was expected:\n" << text;
  return ScenarioError("", "", "");
}

void expect_error(const std::string& text, const std::string& key_path,
                  const std::string& message_part) {
  const ScenarioError e = error_of(text);
  EXPECT_EQ(e.file(), "bad.yaml");
  EXPECT_EQ(e.key_path(), key_path) << e.what();
  EXPECT_NE(e.message().find(message_part), std::string::npos)
      << "message: " << e.what() << "\nexpected to contain: " << message_part;
  EXPECT_EQ(std::string(e.what()).rfind("bad.yaml: " + key_path, 0), 0u) << e.what();
}

// ------------------------------------------------------------------ loading

TEST(Scenario, LoadsFig4dWithEverySetting) {
  const Scenario s = load_scenario(kScenarios + "fig4d.yaml");
  EXPECT_EQ(s.name, "fig4d");
  EXPECT_EQ(s.dof(), 2);
  ASSERT_EQ(s.stack.size(), 2u);
  EXPECT_EQ(s.stack[0].task->type(), "position");
  EXPECT_EQ(s.stack[0].task->dim(), 2);
  EXPECT_EQ(s.stack[1].task->type(), "joint");
  EXPECT_EQ(s.stack[1].task->dim(), 2);
  EXPECT_EQ(s.task_dimension(), 4);
  EXPECT_EQ(s.controller, "hierarchical");
  EXPECT_EQ(s.controller_settings.law, ControlLaw::Decoupled);
  EXPECT_DOUBLE_EQ(s.controller_settings.svd_threshold, 0.05);
  EXPECT_DOUBLE_EQ(s.simulation.dt, 0.001);
  EXPECT_DOUBLE_EQ(s.simulation.duration, 5.5);
  EXPECT_EQ(s.integrator, Integrator::Euler);
  EXPECT_EQ(s.plant, PlantKind::Model);
  // q0 = q_d(0) + (0.05, -0.05)
  EXPECT_NEAR(s.q0[0], -0.05, 1e-15);
  EXPECT_NEAR(s.q0[1], 1.15, 1e-15);
  EXPECT_EQ(s.qd0, Eigen::Vector2d::Zero());
  // footnote 7 gains: K' = 100 E, D' = 5 Lambda
  EXPECT_TRUE(s.stack[0].gains.stiffness.isApprox(100.0 * Eigen::Matrix2d::Identity()));
  EXPECT_EQ(s.stack[0].gains.damping.size(), 0);
  EXPECT_DOUBLE_EQ(s.stack[0].gains.damping_factor, 5.0);
  EXPECT_TRUE(s.warnings.empty());
  // the robot: link data as in the paper
  ASSERT_EQ(s.robot.kind, RobotDescription::Kind::Planar);
  ASSERT_EQ(s.robot.planar.links.size(), 2u);
  EXPECT_DOUBLE_EQ(s.robot.planar.links[0].mass, 3.0);
  EXPECT_DOUBLE_EQ(s.robot.planar.links[1].inertia_zz, 0.041666666666666664);
  EXPECT_DOUBLE_EQ(s.robot.planar.gravity, 0.0);
}

TEST(Scenario, MappedReferenceIsTheTaskMapOfTheJointTrajectory) {
  const Scenario s = load_scenario(kScenarios + "fig4d.yaml");
  const auto& qd = s.trajectories.at("qd");
  Eigen::VectorXd x(2), xd(2), xdd(2), q(2), dq(2), ddq(2);
  for (double t : {0.0, 0.7, 2.0, 2.2, 3.9}) {
    qd->evaluate(t, q, dq, ddq);
    s.stack[0].reference->evaluate(t, x, xd, xdd);
    EXPECT_LT((x - fig4_tip(q)).norm(), 1e-12) << "t = " << t;
    // the ray from the base: direction q1 + q2/2 = 0.5 rad
    EXPECT_NEAR(std::atan2(x[1], x[0]), 0.5, 1e-12) << "t = " << t;
    s.stack[1].reference->evaluate(t, x, xd, xdd);
    EXPECT_LT((x - q).norm(), 1e-15) << "t = " << t;
  }
  // fully stretched at t = 2 s
  s.stack[0].reference->evaluate(2.0, x, xd, xdd);
  EXPECT_NEAR(x.norm(), 1.0, 1e-12);
}

TEST(Scenario, Fig4bUsesTheBaselineAndFig4cOnlyTheCartesianTask) {
  const Scenario b = load_scenario(kScenarios + "fig4b.yaml");
  EXPECT_EQ(b.controller, "dietrich_ott");
  EXPECT_EQ(b.task_dimension(), 2);
  const Scenario c = load_scenario(kScenarios + "fig4c.yaml");
  EXPECT_EQ(c.controller, "hierarchical");
  ASSERT_EQ(c.stack.size(), 1u);
  EXPECT_EQ(c.stack[0].task->type(), "position");
}

TEST(Scenario, ReadsGainsJointSubsetsAndControllerOptions) {
  std::string text = replace(kBase, "    reference: {mapped: qd}\n  - name: joints",
                             "    reference: {mapped: qd}\n"
                             "    gains: {stiffness: [10, 20], damping_factor: 2}\n"
                             "  - name: joints");
  text = replace(text, "    reference: {trajectory: qd}\n",
                 "    joints: [1]\n    reference: {mapped: qd}\n    gains: GAINS\n");
  text += "controller: {name: hierarchical, law: feedforward, svd_threshold: 0.1}\n";
  // a joint task on joint 2 only has dimension 1: its gains must be 1x1
  expect_error(replace(text, "GAINS", "{stiffness: [[50, 1], [1, 40]]}"),
               "stack[1].gains.stiffness", "expected a 1x1 matrix");
  text = replace(text, "GAINS", "{stiffness: 7, damping: [[3]]}");
  const Scenario s = parse_scenario(text);
  const auto* joint = dynamic_cast<const JointTask*>(s.stack[1].task.get());
  ASSERT_NE(joint, nullptr);
  EXPECT_EQ(joint->joints(), std::vector<int>{1});
  EXPECT_EQ(s.stack[1].task->dim(), 1);
  const Eigen::Matrix2d diagonal = Eigen::Vector2d(10, 20).asDiagonal();
  EXPECT_TRUE(s.stack[0].gains.stiffness.isApprox(diagonal));
  EXPECT_EQ(s.stack[0].gains.damping.size(), 0);
  EXPECT_DOUBLE_EQ(s.stack[0].gains.damping_factor, 2.0);
  EXPECT_DOUBLE_EQ(s.stack[1].gains.stiffness(0, 0), 7.0);
  EXPECT_DOUBLE_EQ(s.stack[1].gains.damping(0, 0), 3.0);
  EXPECT_EQ(s.controller_settings.law, ControlLaw::Feedforward);
  EXPECT_DOUBLE_EQ(s.controller_settings.svd_threshold, 0.1);
  // a joint name selects the same joint; a wrong one is reported with the names
  const Scenario by_name = parse_scenario(replace(text, "joints: [1]", "joints: [joint2]"));
  EXPECT_EQ(dynamic_cast<const JointTask*>(by_name.stack[1].task.get())->joints(),
            std::vector<int>{1});
  expect_error(replace(text, "joints: [1]", "joints: [elbow]"), "stack[1].joints[0]",
               "or a joint name ('joint1' or 'joint2'), got 'elbow'");
  expect_error(replace(text, "joints: [1]", "joints: [1, 1]"), "stack[1].joints[1]",
               "listed twice");
}

TEST(Scenario, FewerTaskCoordinatesThanJointsIsAWarningNotAnError) {
  std::string text = replace(kBase, "components: [x, y]\n    reference: {mapped: qd}",
                             "components: [x]\n    reference: {constant: [0.6]}");
  text = replace(text, "  - name: joints\n    type: joint\n    reference: {trajectory: qd}\n", "");
  const Scenario s = parse_scenario(text);
  EXPECT_EQ(s.task_dimension(), 1);
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("m = 1 < n = 2"), std::string::npos) << s.warnings[0];
}

TEST(Scenario, EveryControllerBuildsAnIndependentController) {
  const Scenario s = parse_scenario(kBase);
  auto a = make_controller(s);
  auto b = make_controller(s);
  EXPECT_NE(&a->model(), &b->model());
  EXPECT_NE(a->stack()[0].task.get(), s.stack[0].task.get());
  EXPECT_EQ(a->name(), "hierarchical");
  try {
    make_controller(s, "dietrich_ott");  // m = 4 ≠ n = 2
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "controller");
    EXPECT_NE(e.message().find("dietrich_ott"), std::string::npos) << e.what();
  }
  try {
    make_controller(s, "pid");
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_NE(e.message().find("unknown controller 'pid'"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ error paths

TEST(ScenarioErrors, MalformedYaml) {
  const ScenarioError e = error_of("robot: {planar: [\nstack: 3\n");
  EXPECT_EQ(e.key_path(), "");
  EXPECT_NE(e.message().find("malformed YAML at line"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, EmptyDocument) { expect_error("", "", "expected a map of scenario settings"); }

TEST(ScenarioErrors, MissingKey) {
  expect_error(replace(kBase, "simulation:\n  duration: 0.2\n", ""), "simulation", "missing");
  expect_error(replace(kBase, "    type: position\n", ""), "stack[0].type", "missing");
}

TEST(ScenarioErrors, WrongType) {
  expect_error(replace(kBase, "duration: 0.2", "duration: soon"), "simulation.duration",
               "expected a positive number, got 'soon'");
  expect_error(replace(kBase, "duration: 0.2", "duration: -1"), "simulation.duration",
               "expected a positive number, got '-1'");
  const std::string text(kBase);
  expect_error(text.substr(0, text.find("stack:")) +
                   "stack: 3\ninitial: {q: [0, 1]}\nsimulation: {duration: 1}\n",
               "stack", "expected a list of tasks (highest priority first), got '3'");
}

TEST(ScenarioErrors, UnknownKeysAreRejected) {
  expect_error(replace(kBase, "    frame: ee\n", "    frame: ee\n    frme: ee\n"), "stack[0].frme",
               "unknown key (allowed here: ");
  expect_error(kBase + std::string("simulaton: {dt: 0.01}\n"), "simulaton", "unknown key");
  expect_error(replace(kBase, "duration: 0.2", "duration: 0.2\n  dt: 0.001\n  dt: 0.002"),
               "simulation.dt", "appears twice");
}

TEST(ScenarioErrors, UnknownTaskTypeListsTheKnownOnes) {
  expect_error(replace(kBase, "type: position", "type: quaternion"), "stack[0].type",
               "unknown task type 'quaternion' (known types: ");
  const ScenarioError e = error_of(replace(kBase, "type: position", "type: quaternion"));
  EXPECT_NE(e.message().find("'joint'"), std::string::npos);
  EXPECT_NE(e.message().find("'position'"), std::string::npos);
}

TEST(ScenarioErrors, UnknownFrameListsTheModelsFrames) {
  expect_error(replace(kBase, "frame: ee", "frame: tool"), "stack[0].frame",
               "unknown frame 'tool' (the model has ");
}

TEST(ScenarioErrors, WrongSizes) {
  expect_error(replace(kBase, "[0.2, 0.6]]", "[0.2, 0.6, 0.1]]"), "trajectories.qd.waypoints[1]",
               "expected a list of 2 numbers (one per joint), got a list of 3 items");
  expect_error(replace(kBase, "times: [0.0, 1.0]", "times: [0.0, 1.0, 2.0]"),
               "trajectories.qd.waypoints", "expected a list of waypoints (one per time) of 3");
  expect_error(replace(kBase, "q: [-0.05, 1.15]", "q: [-0.05, 1.15, 0.0]"), "initial.q",
               "expected a list of 2 numbers (one per joint), got a list of 3 items");
  // a Cartesian waypoint reference of the wrong dimension, at the waypoint
  expect_error(replace(kBase, "reference: {mapped: qd}",
                       "reference: {times: [0, 1, 2], waypoints: [[0.6, 0.4], [0.7, 0.4], [0.8]]}"),
               "stack[0].reference.waypoints[2]",
               "expected a list of 2 numbers (the task dimension of 'ee'), got a list of 1 item");
  // a joint trajectory used directly by a task of another dimension
  expect_error(replace(kBase, "components: [x, y]\n    reference: {mapped: qd}",
                       "components: [x]\n    reference: {trajectory: qd}"),
               "stack[0].reference.trajectory",
               "trajectory 'qd' has dimension 2 but task 'ee' has dimension 1 (use 'mapped'");
}

TEST(ScenarioErrors, NonFiniteInitialState) {
  expect_error(replace(kBase, "q: [-0.05, 1.15]", "q: [.nan, 1.15]"), "initial.q[0]",
               "expected a finite number, got '.nan'");
  expect_error(replace(kBase, "q: [-0.05, 1.15]", "q: [-0.05, 1.15]\n  qd: [0, .inf]"),
               "initial.qd[1]", "expected a finite number");
}

TEST(ScenarioErrors, TrajectoryTimesMustIncrease) {
  expect_error(replace(kBase, "times: [0.0, 1.0]", "times: [1.0, 1.0]"), "trajectories.qd.times[1]",
               "strictly increase");
}

TEST(ScenarioErrors, UnknownTrajectoryAndReferenceKinds) {
  expect_error(replace(kBase, "{mapped: qd}", "{mapped: q_des}"), "stack[0].reference.mapped",
               "unknown trajectory 'q_des' (declared under 'trajectories': 'qd')");
  expect_error(replace(kBase, "{mapped: qd}", "{spline: qd}"), "stack[0].reference",
               "expected exactly one of 'constant', 'waypoints', 'mapped' or 'trajectory'");
  expect_error(replace(kBase, "{mapped: qd}", "{mapped: qd, constant: [1, 2]}"),
               "stack[0].reference", "got 'constant' and 'mapped'");
}

TEST(ScenarioErrors, GainsMustBeSymmetricPositiveDefinite) {
  const std::string with_gains = replace(kBase, "    reference: {trajectory: qd}\n",
                                         "    reference: {trajectory: qd}\n    gains: GAINS\n");
  expect_error(replace(with_gains, "GAINS", "{stiffness: [[1, 2], [2, 1]]}"),
               "stack[1].gains.stiffness", "expected a positive definite matrix");
  expect_error(replace(with_gains, "GAINS", "{stiffness: [[1, 0.5], [0, 1]]}"),
               "stack[1].gains.stiffness", "expected a symmetric matrix");
  expect_error(replace(with_gains, "GAINS", "{damping: [[1, 0], [0, 1]], damping_factor: 3}"),
               "stack[1].gains", "got both");
  expect_error(replace(with_gains, "GAINS", "{stiffness: [1, 2, 3]}"), "stack[1].gains.stiffness",
               "a list of 2 diagonal entries");
}

TEST(ScenarioErrors, ControllerAndSimulationChoices) {
  expect_error(
      kBase + std::string("controller: {name: pid}\n"), "controller.name",
      "unknown controller 'pid' (expected 'hierarchical', 'dietrich_ott', 'hierarchical_damped', "
      "'nullspace_dls' or 'soft_weighted')");
  expect_error(kBase + std::string("controller: {law: fast}\n"), "controller.law",
               "expected 'decoupled' (law (20)) or 'feedforward' (law (22)), got 'fast'");
  // the baseline of [13] needs m = n: checked at load time
  expect_error(kBase + std::string("controller: dietrich_ott\n"), "controller",
               "cannot build controller 'dietrich_ott'");
  expect_error(replace(kBase, "duration: 0.2", "duration: 0.2\n  integrator: midpoint"),
               "simulation.integrator", "expected 'euler' or 'rk4', got 'midpoint'");
  expect_error(replace(kBase, "duration: 0.2", "duration: 0.2\n  dt: 0.5"), "simulation.dt",
               "no longer than the duration");
  expect_error(replace(kBase, "duration: 0.2", "duration: 0.2\n  plant: mujoco"),
               "simulation.plant", "needs a robot given by 'robot.urdf'");
  expect_error(replace(kBase, "duration: 0.2", "duration: 0.2\n  mujoco: {contacts: true}"),
               "simulation.mujoco", "MuJoCo options need 'plant: mujoco'");
}

TEST(ScenarioErrors, RobotDescription) {
  expect_error(replace(kBase, "mass: 3.0", "mass: 0"), "robot.planar.links[0].mass",
               "expected a positive number, got '0'");
  expect_error(replace(kBase, "  planar:\n", "  urdf: nowhere.urdf\n  planar:\n"), "robot",
               "expected exactly one of 'planar' or 'urdf', got 'planar' and 'urdf'");
  const std::string urdf = R"(robot: {urdf: no/such/arm.urdf, base: base, tip: ee}
stack: [{type: joint, reference: {constant: [0, 0]}}]
initial: {q: [0, 0]}
simulation: {duration: 0.1}
)";
  expect_error(urdf, "robot.urdf", "does not exist");
}

TEST(ScenarioErrors, UnreadableFile) {
  try {
    load_scenario("/nonexistent/scenario.yaml");
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/scenario.yaml");
    EXPECT_NE(e.message().find("cannot read the file"), std::string::npos) << e.what();
  }
}

TEST(Scenario, LoadsAUrdfRobotRelativeToTheFile) {
  const fs::path dir =
      fs::temp_directory_path() / ("hitrack_scenario_urdf_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct RemovedAtEnd {
    fs::path dir;
    ~RemovedAtEnd() { fs::remove_all(dir); }
  } removed_at_end{dir};
  fs::copy_file(std::string(HITRACK_SOURCE_DIR) + "/robots/planar2r.urdf", dir / "arm.urdf",
                fs::copy_options::overwrite_existing);
  std::ofstream(dir / "s.yaml") << R"(robot: {urdf: arm.urdf, base: base, tip: ee}
stack: [{type: position, frame: ee, components: [x, y], reference: {constant: [0.6, 0.4]}}]
initial: {q: [0.1, 1.0]}
simulation: {duration: 0.1}
)";
  const Scenario s = load_scenario((dir / "s.yaml").string());
  EXPECT_EQ(s.robot.kind, RobotDescription::Kind::Urdf);
  EXPECT_EQ(s.model->backend(), "native");  // the default URDF backend
  EXPECT_EQ(s.dof(), 2);
  // KDL stays selectable as the reference backend; anything else is an error
  std::ofstream(dir / "k.yaml") << R"(robot: {urdf: arm.urdf, base: base, tip: ee, backend: kdl}
stack: [{type: position, frame: ee, components: [x, y], reference: {constant: [0.6, 0.4]}}]
initial: {q: [0.1, 1.0]}
simulation: {duration: 0.1}
)";
  EXPECT_EQ(load_scenario((dir / "k.yaml").string()).model->backend(), "kdl");
  std::ofstream(dir / "b.yaml") << R"(robot: {urdf: arm.urdf, base: base, tip: ee, backend: rbdl}
stack: [{type: position, frame: ee, components: [x, y], reference: {constant: [0.6, 0.4]}}]
initial: {q: [0.1, 1.0]}
)";
  try {
    load_scenario((dir / "b.yaml").string());
    ADD_FAILURE() << "an unknown backend was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "robot.backend");
    EXPECT_EQ(e.message(), "expected 'native' or 'kdl', got 'rbdl' (line 1)");
  }
  EXPECT_EQ(make_plant(s)->name(), "model");
  // the same robot simulated by MuJoCo from the same file
  std::ofstream(dir / "m.yaml") << R"(robot: {urdf: arm.urdf, base: base, tip: ee}
stack: [{type: joint, reference: {constant: [0.1, 1.0]}}]
initial: {q: [0.1, 1.0]}
simulation: {duration: 0.1, plant: mujoco, integrator: rk4, mujoco: {joint_limits: true}}
)";
  const Scenario m = load_scenario((dir / "m.yaml").string());
  EXPECT_EQ(m.plant, PlantKind::Mujoco);
  EXPECT_TRUE(m.mujoco_options.joint_limits);
  auto plant = make_plant(m);
  EXPECT_EQ(plant->name(), "mujoco");
  EXPECT_NEAR(plant->q()[1], 1.0, 1e-12);
  fs::remove_all(dir);
}

// ------------------------------------------------------------------ running

TEST(ScenarioRun, StatisticsOfAShortRun) {
  const Scenario s = parse_scenario(kBase, "short.yaml");
  const RunOutcome out = run_scenario(s);
  EXPECT_TRUE(out.simulation.completed);
  EXPECT_EQ(out.controller, "hierarchical");
  EXPECT_EQ(out.plant, "model");
  EXPECT_DOUBLE_EQ(out.svd_threshold, 0.05);
  ASSERT_EQ(out.tasks.size(), 2u);
  EXPECT_EQ(out.tasks[0].name, "ee");
  EXPECT_EQ(out.tasks[0].type, "position");
  EXPECT_EQ(out.tasks[1].dim, 2);
  // the error is largest at the start (q0 = q_d(0) + (0.05, -0.05)) and decays
  const double initial_cartesian =
      (fig4_tip(Eigen::Vector2d(-0.05, 1.15)) - fig4_tip(Eigen::Vector2d(-0.1, 1.2))).norm();
  EXPECT_NEAR(out.tasks[0].max_error, initial_cartesian, 1e-9);
  EXPECT_NEAR(out.tasks[1].max_error, std::sqrt(2.0) * 0.05, 1e-9);
  EXPECT_LT(out.tasks[0].final_error, 0.5 * out.tasks[0].max_error);
  // far from singular: the position task keeps both DoF, the joint task none (Prop. 3)
  EXPECT_EQ(out.tasks[0].min_rank, 2);
  EXPECT_EQ(out.tasks[0].rank_changes, 0);
  EXPECT_EQ(out.tasks[1].final_rank, 0);
  EXPECT_TRUE(std::isfinite(out.tasks[0].closest_singular_value_to_threshold));
  EXPECT_GT(out.tasks[0].closest_singular_value_to_threshold, 0.05);
}

TEST(ScenarioRun, ObserverSeesEveryStep) {
  const Scenario s = parse_scenario(kBase);
  RunOptions options;
  long calls = 0;
  options.observer = [&calls](double, const Eigen::VectorXd&, const Eigen::VectorXd&,
                              const TrackingController&) { ++calls; };
  const RunOutcome out = run_scenario(s, options);
  EXPECT_EQ(calls, out.simulation.steps);
  EXPECT_GE(out.simulation.steps, 200);
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("hitrack_") + info->test_suite_name() + "_" +
                                        info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

using RunRecorderTest = TempDir;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

TEST_F(RunRecorderTest, WritesTheLogAndTheSummary) {
  const Scenario s = parse_scenario(kBase, "short.yaml");
  RunRecorder recorder(dir_, s, 10);
  RunOptions options;
  options.observer = recorder.observer();
  const RunOutcome out = run_scenario(s, options);
  recorder.finish(s, out);

  std::ifstream log(dir_ / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header,
            "t,q1,q2,qd1,qd2,tau1,tau2,task1.x1,task1.x2,task1.xd1,task1.xd2,task1.error,"
            "task1.rank,task2.x1,task2.x2,task2.xd1,task2.xd2,task2.error,task2.rank,s_norm,"
            "status,finite");
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(log, line);) rows.push_back(split(line));
  // every 10th step and always the last one
  const long expected_rows =
      (out.simulation.steps + 9) / 10 + ((out.simulation.steps - 1) % 10 != 0);
  EXPECT_EQ(static_cast<long>(rows.size()), expected_rows);
  const size_t columns = split(header).size();
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), columns);
    EXPECT_EQ(row.back(), "1");
    EXPECT_EQ(row[row.size() - 2], "ok");
  }
  // the first row: t = 0, q = q0, x_d of the joint task = q_d(0)
  EXPECT_DOUBLE_EQ(std::stod(rows[0][0]), 0.0);
  EXPECT_DOUBLE_EQ(std::stod(rows[0][1]), -0.05);
  EXPECT_DOUBLE_EQ(std::stod(rows[0][15]), -0.1);
  EXPECT_NEAR(std::stod(rows.back()[0]), 0.2, 1e-12);

  std::ifstream summary_file(dir_ / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(summary_file);
  test::expect_completed_run_summary(j, "short");
  EXPECT_EQ(j["steps"].get<long>(), out.simulation.steps);
  EXPECT_DOUBLE_EQ(j["max_abs_tau"].get<double>(), out.simulation.max_abs_tau);
  ASSERT_EQ(j["tasks"].size(), 2u);
  EXPECT_EQ(j["tasks"][0]["name"], "ee");
  EXPECT_EQ(j["tasks"][0]["frame"], "ee");
  EXPECT_DOUBLE_EQ(j["tasks"][0]["final_error"].get<double>(), out.tasks[0].final_error);
  EXPECT_DOUBLE_EQ(j["tasks"][1]["max_error"].get<double>(), out.tasks[1].max_error);
  EXPECT_EQ(j["tasks"][1]["min_rank"], 0);
  EXPECT_EQ(j["robot"]["link_lengths"], nlohmann::json::array({0.5, 0.5}));
}

TEST_F(RunRecorderTest, FlagsRowsWithNonFiniteNumbers) {
  const Scenario s = parse_scenario(kBase);
  auto controller = make_controller(s);
  Eigen::VectorXd tau(2);
  controller->step(0.0, s.q0, s.qd0, tau);
  RunRecorder recorder(dir_, s);
  recorder.record(0.0, s.q0, s.qd0, *controller);
  Eigen::VectorXd bad = s.q0;
  bad[1] = std::nan("");
  recorder.record(0.001, bad, s.qd0, *controller);
  RunOutcome out;
  out.scenario = s.name;
  recorder.finish(s, out);
  std::ifstream log(dir_ / "log.csv");
  std::string header, first, second;
  std::getline(log, header);
  std::getline(log, first);
  std::getline(log, second);
  EXPECT_EQ(split(first).back(), "1");
  EXPECT_EQ(split(second).back(), "0");
  EXPECT_EQ(split(second)[2], "nan");
}

using StagedDirectoryTest = TempDir;

TEST_F(StagedDirectoryTest, AppearsOnlyOnCommitAndReplacesAnEarlierResult) {
  const fs::path target = dir_ / "run";
  {
    StagedDirectory staged(target, "summary.json");
    std::ofstream(staged.staging() / "summary.json") << "{}";
    EXPECT_FALSE(fs::exists(target));
    // not committed: nothing is left behind
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir_));
  {
    StagedDirectory staged(target, "summary.json");
    std::ofstream(staged.staging() / "summary.json") << "{\"n\": 1}";
    staged.commit();
  }
  {
    StagedDirectory staged(target, "summary.json");
    std::ofstream(staged.staging() / "summary.json") << "{\"n\": 2}";
    staged.commit();
  }
  std::ifstream in(target / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(in)["n"], 2);
  // only the result itself remains in the parent
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) entries += e.exists();
  EXPECT_EQ(entries, 1);
}

TEST_F(StagedDirectoryTest, RefusesToReplaceAnUnrelatedFolder) {
  const fs::path target = dir_ / "mine";
  fs::create_directories(target);
  std::ofstream(target / "notes.txt") << "keep me";
  try {
    StagedDirectory staged(target, "summary.json");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does not look like an earlier result"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists(target / "notes.txt"));
}

// ------------------------------------------------------------------ demo manifest

TEST(DemoManifest, ListsTheFig4Runs) {
  const std::vector<DemoEntry> entries = load_demo_manifest(kScenarios + "demo.yaml");
  ASSERT_GE(entries.size(), 3u);
  EXPECT_EQ(entries[0].name, "fig4b");
  EXPECT_EQ(entries[0].figure, "4");
  EXPECT_EQ(entries[0].panel, "b");
  ASSERT_TRUE(entries[0].expect_completed.has_value());
  EXPECT_FALSE(*entries[0].expect_completed);
  EXPECT_TRUE(fs::is_regular_file(entries[0].file));
  // every listed scenario loads
  for (const DemoEntry& e : entries) EXPECT_NO_THROW(load_scenario(e.file)) << e.file;
}

using DemoManifestTest = TempDir;

TEST_F(DemoManifestTest, ReportsAMissingScenarioFileAtItsKey) {
  std::ofstream(dir_ / "demo.yaml") << "runs:\n  - {file: fig4x.yaml, title: X, figure: '4'}\n";
  try {
    load_demo_manifest((dir_ / "demo.yaml").string());
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "runs[0].file");
    EXPECT_NE(e.message().find("no such scenario file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hitrack
