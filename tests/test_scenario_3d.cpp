// Scenario keys of the 3-D experiment (Section VII, Fig. 6): Euler, circle and
// gated task types, frame trajectories, IK-generated joint trajectories and
// the metrics section, with their error messages (file, key path, expectation).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "hitrack/io/scenario.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "test_support.hpp"

using namespace hitrack;

namespace {

const std::string kScenarios = std::string(HITRACK_SOURCE_DIR) + "/scenarios";

std::string fig6_text() { return test::read_file(kScenarios + "/fig6.yaml"); }

using test::replaced;

void expect_error(const std::string& text, const std::string& key_path,
                  const std::string& message_part) {
  try {
    parse_scenario(text, "fig6.yaml", kScenarios);
    ADD_FAILURE() << "no error for " << key_path;
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "fig6.yaml");
    EXPECT_EQ(e.key_path(), key_path) << e.what();
    EXPECT_NE(e.message().find(message_part), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Scenario3d, Fig6LoadsWithItsTasksGatesAndMetrics) {
  const Scenario s = load_scenario(kScenarios + "/fig6.yaml");
  ASSERT_EQ(s.stack.size(), 7u);
  EXPECT_EQ(s.task_dimension(), 17);
  const auto* beta = dynamic_cast<const GatedTask*>(s.stack[0].task.get());
  ASSERT_NE(beta, nullptr);
  EXPECT_EQ(beta->rule().type(), "euler_singularity");
  EXPECT_EQ(beta->source(), GateSource::desired);
  EXPECT_EQ(beta->inner().type(), "euler");
  const auto* b = dynamic_cast<const GatedTask*>(s.stack[3].task.get());
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->rule().type(), "circle_quadrant");
  EXPECT_EQ(b->inner().type(), "circle_x");
  // β reads its own chart mapped from q_d, as its reference: one object; b
  // reads another chart (circle_xy): its own
  EXPECT_EQ(beta->desired_signal_reference(), s.stack[0].reference);
  ASSERT_NE(b->desired_signal_reference(), nullptr);
  EXPECT_NE(b->desired_signal_reference(), s.stack[3].reference);
  const auto* radius = dynamic_cast<const CircleRadiusTask*>(s.stack[2].task.get());
  ASSERT_NE(radius, nullptr);
  EXPECT_DOUBLE_EQ(radius->scale(), 5.0);  // 1/(2 · 0.1 m)
  EXPECT_TRUE(s.metrics.enabled);
  EXPECT_EQ(s.metrics.posture_task, 6);
  // q_d starts on the path's start pose
  EXPECT_LT(s.ik_trajectories.at("qd").initial_position_error, 1e-10);
  // initial q = q_d(0) + 0.05 rad offsets
  Eigen::VectorXd q(7), v(7), a(7);
  s.joint_trajectories.at("qd")->evaluate(0.0, q, v, a);
  EXPECT_NEAR((s.q0 - q).cwiseAbs().maxCoeff(), 0.05, 1e-12);
}

TEST(Scenario3d, ErrorsNameTheKeyAndTheExpectation) {
  // q_d over 0.1 s instead of 10.5: a document with one bad key otherwise
  // runs the whole inverse kinematics before the loader reaches the key
  const std::string base = replaced(fig6_text(), "duration: 10.5", "duration: 0.1");
  expect_error(replaced(base, "path: ee_path\n      frame", "path: ee_pth\n      frame"),
               "trajectories.qd.ik.path", "unknown frame trajectory 'ee_pth'");
  expect_error(replaced(base, "seed: [0.0, 0.67, 0.0, -1.46, 0.0, 1.0, 0.0]", "seed: [0.0, 0.67]"),
               "trajectories.qd.ik.seed", "expected a list of 7 numbers");
  expect_error(replaced(base, "sequence: ZYZ", "sequence: ZYQ"), "stack[0].inner.sequence", "ZYQ");
  expect_error(replaced(base, "rule: {type: circle_quadrant}", "rule: {type: quadrant}"),
               "stack[3].rule.type", "unknown gate rule 'quadrant'");
  expect_error(replaced(base,
                        "    source: desired\n    signal_reference: {mapped: qd}\n    reference: "
                        "{mapped: qd}\n  - name: x2_xyz",
                        "    source: desired\n    reference: {mapped: qd}\n  - name: x2_xyz"),
               "stack[0]", "expected 'signal_reference'");
  expect_error(replaced(base, "    unit_gradient_radius: 0.1\n",
                        "    unit_gradient_radius: 0.1\n    scale: 5\n"),
               "stack[2]", "got both");
  expect_error(replaced(base, "angle: -1.5707963267948966, start: 0.5, end: 2.5",
                        "angle: -1.5707963267948966, start: 0.5, end: 0.5"),
               "frame_trajectories.ee_path.orientation.rotations[0].end",
               "expected an end time after the start");
  expect_error(replaced(base, "posture_task: x7_q", "posture_task: x6_pz"), "metrics.posture_task",
               "expected a joint task over all 7 joints");
  expect_error(replaced(base, "radius: 0.1, start_angle", "radius: -0.1, start_angle"),
               "frame_trajectories.ee_path.position.circle.radius", "positive");
}
