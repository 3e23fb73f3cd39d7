// Clones outlive their originals: a clone of a model (every backend), made
// after frames were added and requested, and of a task, computes exactly what a
// freshly built object computes once the original (and its model) are
// destroyed. Exact equality: the clone and the fresh object run the same code
// on the same data, so any difference means shared or dangling state.
#include <gtest/gtest.h>

#include <random>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/model/planar_arm.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/position_task.hpp"
#include "robot_test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

const Eigen::Isometry3d kToolOffset = [] {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(0.02, -0.01, 0.1));
  T.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  return T;
}();

// A model with a frame "tool" added below "ee" and requested.
std::unique_ptr<RobotModel> make(const std::string& backend, const std::string& robot) {
  std::unique_ptr<RobotModel> m;
  if (backend == "native")
    m = std::make_unique<NativeModel>(robot_path(robot), "base", "ee");
  else if (backend == "kdl")
    m = std::make_unique<KdlModel>(robot_path(robot), "base", "ee");
  else
    m = fig4_arm()->clone();
  m->request_frame(m->add_frame("tool", "ee", kToolOffset));
  return m;
}

void expect_identical(const RobotModel& a, const RobotModel& b, const std::string& where) {
  EXPECT_EQ(max_abs(a.inertia() - b.inertia()), 0.0) << where;
  EXPECT_EQ(max_abs(a.coriolis() - b.coriolis()), 0.0) << where;
  EXPECT_EQ(max_abs(a.gravity() - b.gravity()), 0.0) << where;
  for (const std::string frame : {"ee", "tool"}) {
    const FrameKinematics& fa = a.frame(a.find_frame(frame));
    const FrameKinematics& fb = b.frame(b.find_frame(frame));
    EXPECT_EQ(max_abs(fa.pose.matrix() - fb.pose.matrix()), 0.0) << where << ", " << frame;
    EXPECT_EQ(max_abs(fa.jacobian - fb.jacobian), 0.0) << where << ", " << frame;
    EXPECT_EQ(max_abs(fa.jacobian_dot - fb.jacobian_dot), 0.0) << where << ", " << frame;
  }
}

}  // namespace

class ModelClone : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(ModelClone, ComputesWhatAFreshModelComputesAfterTheOriginalIsGone) {
  const auto& [backend, robot] = GetParam();
  auto original = make(backend, robot);
  std::mt19937 rng(71);
  const Eigen::VectorXd q0 = random_joint_positions(rng, *original),
                        qd0 = random_vector(rng, original->dof(), -2.0, 2.0);
  original->update(q0, qd0);  // the clone starts from an evaluated model
  auto copy = original->clone();
  original.reset();
  auto fresh = make(backend, robot);
  ASSERT_EQ(copy->backend(), fresh->backend());
  ASSERT_EQ(copy->frame_count(), fresh->frame_count());
  EXPECT_TRUE(copy->frame_requested(copy->find_frame("tool")));
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_joint_positions(rng, *fresh),
                          qd = random_vector(rng, fresh->dof(), -2.0, 2.0);
    copy->update(q, qd);
    fresh->update(q, qd);
    expect_identical(*copy, *fresh, backend + " " + robot + ", trial " + std::to_string(trial));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Backends, ModelClone,
    ::testing::Values(std::make_pair(std::string("native"), std::string("iiwa14")),
                      std::make_pair(std::string("native"), std::string("panda")),
                      std::make_pair(std::string("kdl"), std::string("iiwa14")),
                      std::make_pair(std::string("kdl"), std::string("panda")),
                      std::make_pair(std::string("planar"), std::string("fig4"))),
    [](const auto& info) { return info.param.first + "_" + info.param.second; });

// A task's clone, updated on a clone of the model after the original task and
// model are destroyed, gives the original's values, Jacobians and J̇.
TEST(TaskClone, ComputesWhatTheOriginalComputedAfterTheOriginalIsGone) {
  auto model = make("native", "iiwa14");
  std::vector<std::unique_ptr<Task>> originals;
  originals.push_back(std::make_unique<PositionTask>("p", *model, "tool"));
  originals.push_back(std::make_unique<EulerTask>("o", *model, "ee", EulerSequence::XYZ));
  std::mt19937 rng(72);
  const Eigen::VectorXd q = random_joint_positions(rng, *model),
                        qd = random_vector(rng, model->dof(), -2.0, 2.0);
  model->update(q, qd);
  std::vector<Eigen::VectorXd> x;
  std::vector<Eigen::MatrixXd> J, Jdot;
  std::vector<std::unique_ptr<Task>> copies;
  for (auto& t : originals) {
    t->update(*model, 0.3);
    x.push_back(t->value());
    J.push_back(t->jacobian());
    Jdot.push_back(t->jacobian_dot());
    copies.push_back(t->clone());
  }
  auto other = model->clone();
  originals.clear();
  model.reset();
  other->update(q, qd);
  for (std::size_t k = 0; k < copies.size(); ++k) {
    copies[k]->update(*other, 0.3);
    EXPECT_EQ(max_abs(copies[k]->value() - x[k]), 0.0) << copies[k]->name();
    EXPECT_EQ(max_abs(copies[k]->jacobian() - J[k]), 0.0) << copies[k]->name();
    EXPECT_EQ(max_abs(copies[k]->jacobian_dot() - Jdot[k]), 0.0) << copies[k]->name();
  }
}
