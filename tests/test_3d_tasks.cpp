// The 3-D task library of Section VII on a closed-form spatial chain: Euler
// charts, the circle tasks, and gating (β, b) with its switch record.
//
// Derivatives are checked against central differences: J column by column in
// q, J̇ along (q̇, 1) at the same instant. Configurations closer than a margin
// to a chart singularity are skipped in those checks, not fudged.

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hitrack/math/euler_angles.hpp"
#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/circle_tasks.hpp"
#include "hitrack/tasks/euler_task.hpp"
#include "hitrack/tasks/gate_rules.hpp"
#include "hitrack/tasks/gated_task.hpp"
#include "spatial_chain_fixture.hpp"
#include "test_support.hpp"

namespace hitrack {
namespace {

using fixtures::SpatialChain;
using fixtures::SpatialJoint;
using test::random_rotation;
using test::vee;
constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd random_vector(int n, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

// x(q) through the task's own difference (so angles wrap), J and J̇ at (q, q̇).
struct TaskSample {
  Eigen::VectorXd x;
  Eigen::MatrixXd J, Jdot;
};

TaskSample sample(RobotModel& model, Task& task, const Eigen::VectorXd& q,
                  const Eigen::VectorXd& qd, double t = 0.0) {
  model.update(q, qd);
  task.update(model, t);
  return {task.value(), task.jacobian(), task.jacobian_dot()};
}

// Max deviation of J from central differences of x (columns) and of J̇ from
// central differences of J along q̇, relative to 1 + the size of the reference.
void expect_derivatives(RobotModel& model, Task& task, const Eigen::VectorXd& q,
                        const Eigen::VectorXd& qd, double tolerance, const std::string& what) {
  const int n = model.dof();
  const double h = 1e-6;
  const TaskSample at = sample(model, task, q, qd);
  Eigen::MatrixXd J_fd(task.dim(), n);
  Eigen::VectorXd diff(task.dim());
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
    dq(j) = h;
    const TaskSample plus = sample(model, task, q + dq, qd);
    const TaskSample minus = sample(model, task, q - dq, qd);
    task.difference(plus.x, minus.x, diff);
    J_fd.col(j) = diff / (2 * h);
  }
  const TaskSample plus = sample(model, task, q + h * qd, qd);
  const TaskSample minus = sample(model, task, q - h * qd, qd);
  const Eigen::MatrixXd Jdot_fd = (plus.J - minus.J) / (2 * h);
  EXPECT_LT((at.J - J_fd).norm(), tolerance * (1.0 + J_fd.norm()))
      << what << "\nJ =\n"
      << at.J << "\nfinite differences =\n"
      << J_fd;
  EXPECT_LT((at.Jdot - Jdot_fd).norm(), tolerance * (1.0 + Jdot_fd.norm()))
      << what << "\nJ̇ =\n"
      << at.Jdot << "\nfinite differences =\n"
      << Jdot_fd;
}

// A reference given by a function of time (x only; rates are not used by gates).
class FunctionReference final : public Reference {
 public:
  FunctionReference(int dim, std::function<void(double, Eigen::Ref<Eigen::VectorXd>)> f)
      : Reference(dim), f_(std::move(f)) {}
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override {
    f_(t, x);
    xd.setZero();
    xdd.setZero();
  }

 private:
  std::function<void(double, Eigen::Ref<Eigen::VectorXd>)> f_;
};

// One joint about the world y axis through the origin: the tool orientation is
// R_y(q), whose ZYZ and XYZ angles both have q (or π − q, −q on the other
// branch) as the second angle.
std::unique_ptr<SpatialChain> pitch_joint() {
  SpatialJoint joint;
  joint.axis = Eigen::Vector3d::UnitY();
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(0.0, 0.0, 0.3);
  return std::make_unique<SpatialChain>(std::vector<SpatialJoint>{joint},
                                        std::vector<Eigen::Isometry3d>{tool}, tool);
}

// A first joint about the vertical through the circle centre, carrying the tool
// on a horizontal arm of length `radius`, plus two more joints that move the
// tool out of the plane: θ on the circle is q₁ when q₂ = q₃ = 0.
std::unique_ptr<SpatialChain> circle_arm(const Eigen::Vector2d& centre, double radius) {
  std::vector<SpatialJoint> joints(3);
  joints[0].axis = Eigen::Vector3d::UnitZ();
  joints[0].point = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  joints[1].axis = Eigen::Vector3d::UnitY();
  joints[1].point = Eigen::Vector3d(centre.x() + 0.5 * radius, centre.y(), 0.2);
  joints[2].axis = Eigen::Vector3d(1.0, 0.3, 0.2).normalized();
  joints[2].point = Eigen::Vector3d(centre.x() + 0.8 * radius, centre.y(), 0.2);
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  tool.translation() = Eigen::Vector3d(centre.x() + radius, centre.y(), 0.2);
  return std::make_unique<SpatialChain>(joints, std::vector<Eigen::Isometry3d>(3, tool), tool);
}

// ------------------------------------------------------------------ the fixture itself

TEST(SpatialChainFixture, JacobianAndDerivativeMatchFiniteDifferences) {
  std::mt19937 rng(1);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    auto chain = SpatialChain::random(3 + trial % 5, rng);
    const int n = chain->dof();
    for (int f = 0; f < chain->frame_count(); ++f) chain->request_frame(f);
    const Eigen::VectorXd q = random_vector(n, kPi, rng), qd = random_vector(n, 1.5, rng);
    for (int f = 0; f < chain->frame_count(); ++f) {
      chain->update(q, qd);
      const FrameKinematics at = chain->frame(f);
      Matrix6Xd J_fd(6, n);
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
        dq(j) = h;
        chain->update(q + dq, qd);
        const Eigen::Isometry3d plus = chain->frame(f).pose;
        chain->update(q - dq, qd);
        const Eigen::Isometry3d minus = chain->frame(f).pose;
        J_fd.col(j).head<3>() = (plus.translation() - minus.translation()) / (2 * h);
        J_fd.col(j).tail<3>() =
            vee((plus.linear() - minus.linear()) / (2 * h) * at.pose.linear().transpose());
      }
      chain->update(q + h * qd, qd);
      const Matrix6Xd J_plus = chain->frame(f).jacobian;
      chain->update(q - h * qd, qd);
      const Matrix6Xd J_minus = chain->frame(f).jacobian;
      EXPECT_LT((at.jacobian - J_fd).norm(), 1e-8) << chain->frame_name(f);
      EXPECT_LT((at.jacobian_dot - (J_plus - J_minus) / (2 * h)).norm(), 1e-8)
          << chain->frame_name(f);
    }
  }
}

TEST(SpatialChainFixture, IiwaLikeToolIsUprightAtZero) {
  auto arm = SpatialChain::iiwa_like();
  const int tool = arm->find_frame("tool");
  arm->request_frame(tool);
  arm->update(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
  EXPECT_LT((arm->frame(tool).pose.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(arm->frame(tool).pose.translation().z(), 1.306, 1e-15);
}

// ------------------------------------------------------------------ Euler task

class EulerTaskAllSequences : public ::testing::TestWithParam<EulerSequence> {};

TEST_P(EulerTaskAllSequences, ValueJacobianAndDerivativeOnRandomConfigurations) {
  const EulerSequence s = GetParam();
  std::mt19937 rng(100 + static_cast<int>(s));
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    auto chain = SpatialChain::random(6, rng);
    const Eigen::Matrix3d R0 =
        trial % 2 ? random_rotation(rng) : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
    EulerTask task("orientation", *chain, "tool", s, R0);
    const Eigen::VectorXd q = random_vector(6, kPi, rng), qd = random_vector(6, 1.5, rng);
    chain->update(q, qd);
    task.update(*chain, 0.0);
    if (task.singularity_distance() < 0.02) continue;  // in the regularisation band
    // the value is the chart of R₀ᵀ R_frame
    const Eigen::Matrix3d R = R0.transpose() * chain->frame(task.frame()).pose.linear();
    EXPECT_LT((rotation_from_euler(s, task.value()) - R).norm(), 1e-13);
    // J maps q̇ to φ̇ with ω = E φ̇: E J = R₀ᵀ J_ω
    const Eigen::MatrixXd EJ = euler_rate_matrix(s, task.value()) * task.jacobian();
    const Eigen::MatrixXd RJw =
        R0.transpose() * chain->frame(task.frame()).jacobian.bottomRows<3>();
    EXPECT_LT((EJ - RJw).norm(), 1e-12 * (1.0 + RJw.norm()));
    if (task.singularity_distance() < 0.2) continue;  // a, c too sensitive for the differences
    expect_derivatives(*chain, task, q, qd, 1e-6, std::string(to_string(s)));
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

INSTANTIATE_TEST_SUITE_P(AllTwelve, EulerTaskAllSequences, ::testing::ValuesIn(kAllEulerSequences),
                         [](const ::testing::TestParamInfo<EulerSequence>& info) {
                           return std::string(to_string(info.param));
                         });

TEST(EulerTask, DifferenceWrapsEveryAngle) {
  auto chain = pitch_joint();
  EulerTask task("o", *chain, "tool", EulerSequence::ZYZ);
  Eigen::VectorXd out(3);
  task.difference(Eigen::Vector3d(kPi - 0.1, 0.5, -kPi + 0.1),
                  Eigen::Vector3d(-kPi + 0.1, 0.2, kPi - 0.1), out);
  EXPECT_NEAR(out(0), -0.2, 1e-14);
  EXPECT_NEAR(out(1), 0.3, 1e-14);
  EXPECT_NEAR(out(2), 0.2, 1e-14);
}

TEST(EulerTask, FiniteAtTheExactSingularity) {
  // R₀ chosen from the tool orientation at a random configuration puts the ZYZ
  // chart at b = 0 and the XYZ chart at b = −π/2 exactly there
  auto arm = SpatialChain::iiwa_like();
  const int tool = arm->find_frame("tool");
  arm->request_frame(tool);
  std::mt19937 rng(7);
  const Eigen::VectorXd q = random_vector(7, 2.0, rng), qd = random_vector(7, 1.0, rng);
  arm->update(q, qd);
  const Eigen::Matrix3d R = arm->frame(tool).pose.linear();
  const Eigen::Matrix3d Ry =
      Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EulerTask zyz("zyz", *arm, "tool", EulerSequence::ZYZ, R);
  EulerTask xyz("xyz", *arm, "tool", EulerSequence::XYZ, R * Ry);
  // the angular rows alone have rank 3 here, so a rank drop is the chart's
  Eigen::JacobiSVD<Eigen::MatrixXd> angular(arm->frame(tool).jacobian.bottomRows<3>());
  ASSERT_GT(angular.singularValues()(2), 0.1);
  for (EulerTask* task : {&zyz, &xyz}) {
    task->update(*arm, 0.0);
    EXPECT_NEAR(task->singularity_distance(), 0.0, 1e-12) << task->name();
    ASSERT_TRUE(task->value().allFinite()) << task->name();
    ASSERT_TRUE(task->jacobian().allFinite()) << task->name();
    ASSERT_TRUE(task->jacobian_dot().allFinite()) << task->name();
    // rank 2: the chart still resolves two of the three rotation directions
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(task->jacobian());
    EXPECT_GT(svd.singularValues()(1), 0.1) << task->name();
    EXPECT_LT(svd.singularValues()(2), 1e-9) << task->name();  // h_δ(σ ~ 1e−16) ~ 1e−12
    // bounded inside the band (|h_δ| ≤ 1.09/δ)
    EXPECT_LT(task->jacobian().norm(), 10.0 * (1.09 / task->singular_band())) << task->name();
  }
  // a hair away from the singularity (inside the band) it stays bounded
  Eigen::VectorXd q_near = q;
  q_near(3) += 1e-7;
  arm->update(q_near, qd);
  for (EulerTask* task : {&zyz, &xyz}) {
    task->update(*arm, 0.0);
    EXPECT_GT(task->singularity_distance(), 0.0) << task->name();
    EXPECT_LT(task->singularity_distance(), 1e-5) << task->name();
    EXPECT_TRUE(task->jacobian_dot().allFinite()) << task->name();
    EXPECT_LT(task->jacobian().norm(), 10.0 * (1.09 / task->singular_band())) << task->name();
  }
}

TEST(EulerTask, SetupErrors) {
  auto chain = pitch_joint();
  try {
    EulerTask("o", *chain, "flange", EulerSequence::ZYZ);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("flange"), std::string::npos) << e.what();
  }
  Eigen::Matrix3d not_rotation = Eigen::Matrix3d::Identity();
  not_rotation(0, 0) = -1.0;  // a reflection
  try {
    EulerTask("o", *chain, "tool", EulerSequence::ZYZ, not_rotation);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("reference_orientation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("det = -1"), std::string::npos) << e.what();
  }
  try {
    EulerTask("o", *chain, "tool", EulerSequence::ZYZ, Eigen::Matrix3d::Identity(), 0.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("singular_band must be in (0, 1), got 0"),
              std::string::npos)
        << e.what();
  }
}

TEST(EulerTask, CloneIsIndependent) {
  auto chain = pitch_joint();
  EulerTask task("o", *chain, "tool", EulerSequence::XYZ);
  auto copy = task.clone();
  EXPECT_EQ(copy->type(), "euler");
  EXPECT_EQ(copy->name(), "o");
  auto other = chain->clone();
  other->update(Eigen::VectorXd::Constant(1, 0.4), Eigen::VectorXd::Constant(1, 1.0));
  copy->update(*other, 0.0);
  EXPECT_NEAR(copy->value()(1), 0.4, 1e-14);
  EXPECT_EQ(task.value().norm(), 0.0);  // the original was never updated
}

// ------------------------------------------------------------------ circle tasks

TEST(CircleTasks, JacobiansAndDerivativesOnRandomConfigurations) {
  std::mt19937 rng(200);
  for (int trial = 0; trial < 30; ++trial) {
    auto chain = SpatialChain::random(5, rng);
    const Eigen::Vector2d centre = random_vector(2, 0.3, rng);
    const Eigen::Vector3d offset = random_vector(3, 0.2, rng);
    CircleRadiusTask radius("r", *chain, "tool", centre, 3.7, offset);
    CircleCoordinateTask x("x", *chain, "link4", centre, {0}, offset);
    CircleCoordinateTask y("y", *chain, "tool", centre, {1});
    CircleCoordinateTask xy("xy", *chain, "tool", centre, {0, 1}, offset);
    const Eigen::VectorXd q = random_vector(5, kPi, rng), qd = random_vector(5, 1.5, rng);
    for (Task* task : std::vector<Task*>{&radius, &x, &y, &xy})
      expect_derivatives(*chain, *task, q, qd, 1e-6, task->type());
    // the values against the frame's point directly
    chain->update(q, qd);
    for (Task* task : std::vector<Task*>{&radius, &x, &y, &xy}) task->update(*chain, 0.0);
    const Eigen::Isometry3d& T = chain->frame(chain->find_frame("tool")).pose;
    const Eigen::Vector3d p = T * offset;
    const Eigen::Vector2d d = p.head<2>() - centre;
    EXPECT_NEAR(radius.value()(0), 3.7 * d.squaredNorm(), 1e-13);
    EXPECT_NEAR(xy.value()(0), d.x(), 1e-14);
    EXPECT_NEAR(xy.value()(1), d.y(), 1e-14);
    EXPECT_NEAR(y.value()(0), T.translation().y() - centre.y(), 1e-14);
  }
}

TEST(CircleTasks, UnitGradientScaleGivesTheRadialRow) {
  const Eigen::Vector2d centre(0.4, -0.1);
  auto arm = circle_arm(centre, 0.1);
  const double r = 0.1;
  CircleRadiusTask radius("r", *arm, "tool", centre, CircleRadiusTask::unit_gradient_scale(r));
  CircleCoordinateTask xy("xy", *arm, "tool", centre, {0, 1});
  const Eigen::Vector3d q(0.9, 0.0, 0.0);
  arm->update(q, Eigen::Vector3d::Zero());
  radius.update(*arm, 0.0);
  xy.update(*arm, 0.0);
  EXPECT_NEAR(radius.value()(0), 0.5 * r, 1e-14);  // s r² = r/2
  const Eigen::Vector2d n_r(std::cos(0.9), std::sin(0.9));
  const Eigen::MatrixXd radial = n_r.transpose() * xy.jacobian();
  EXPECT_LT((radius.jacobian() - radial).norm(), 1e-14);
  // the first joint moves the tool along the circle: no radial component
  EXPECT_NEAR(radius.jacobian()(0, 0), 0.0, 1e-14);
  EXPECT_NEAR(xy.jacobian().col(0).norm(), r, 1e-14);
}

TEST(CircleTasks, SetupErrors) {
  auto arm = circle_arm(Eigen::Vector2d::Zero(), 0.1);
  try {
    CircleRadiusTask("r", *arm, "tool", Eigen::Vector2d::Zero(), -1.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scale must be positive"), std::string::npos) << e.what();
  }
  try {
    CircleCoordinateTask("c", *arm, "tool", Eigen::Vector2d::Zero(), {2});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got {2}"), std::string::npos) << e.what();
  }
  try {
    CircleCoordinateTask("c", *arm, "tool", Eigen::Vector2d(std::nan(""), 0.0), {0});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("centre must be finite"), std::string::npos) << e.what();
  }
  CircleCoordinateTask x("x", *arm, "tool", Eigen::Vector2d::Zero(), {0});
  CircleCoordinateTask y("y", *arm, "tool", Eigen::Vector2d::Zero(), {1});
  EXPECT_EQ(x.type(), "circle_x");
  EXPECT_EQ(y.type(), "circle_y");
}

// ------------------------------------------------------------------ gate rules

TEST(GateRules, EulerSingularityMarginIsClosed) {
  const EulerSingularityGate zyz(EulerSequence::ZYZ);
  EXPECT_EQ(zyz.margin(), 0.15);
  EXPECT_EQ(zyz.evaluate(Eigen::Vector3d(0.3, 0.0, 1.0)), 0.0);
  EXPECT_EQ(zyz.evaluate(Eigen::Vector3d(0.3, 0.15, 1.0)), 0.0);
  EXPECT_EQ(zyz.evaluate(Eigen::Vector3d(0.3, -0.15, 1.0)), 0.0);
  EXPECT_EQ(zyz.evaluate(Eigen::Vector3d(0.3, 0.1500001, 1.0)), 1.0);
  EXPECT_EQ(zyz.evaluate(Eigen::Vector3d(0.3, 0.5 * kPi, 1.0)), 1.0);
  EXPECT_EQ(zyz.evaluate(Eigen::Vector3d(0.3, kPi - 0.1, 1.0)), 0.0);
  const EulerSingularityGate xyz(EulerSequence::XYZ, 0.2);
  EXPECT_EQ(xyz.evaluate(Eigen::Vector3d(0.0, 0.0, 0.0)), 1.0);
  EXPECT_EQ(xyz.evaluate(Eigen::Vector3d(0.0, 0.5 * kPi - 0.19, 0.0)), 0.0);
  EXPECT_EQ(xyz.evaluate(Eigen::Vector3d(0.0, -0.5 * kPi + 0.21, 0.0)), 1.0);
  EXPECT_THROW(EulerSingularityGate(EulerSequence::ZYZ, -0.1), std::invalid_argument);
  EXPECT_THROW(EulerSingularityGate(EulerSequence::ZYZ, 2.0), std::invalid_argument);
}

TEST(GateRules, CircleQuadrantsAsInFig5) {
  const CircleQuadrantGate gate;
  const auto th = gate.thetas();
  EXPECT_NEAR(th[0], 0.25 * kPi, 1e-15);
  EXPECT_NEAR(th[3], 1.75 * kPi, 1e-15);
  // b = 1 on [θ₁, θ₂) ∪ [θ₃, θ₄), also for θ given outside [0, 2π)
  for (double offset : {0.0, 2 * kPi, -4 * kPi}) {
    auto b = [&](double theta) {
      return gate.evaluate(Eigen::VectorXd::Constant(1, theta + offset));
    };
    EXPECT_EQ(b(0.0), 0.0);
    EXPECT_EQ(b(0.5 * kPi), 1.0);
    EXPECT_EQ(b(kPi), 0.0);
    EXPECT_EQ(b(1.5 * kPi), 1.0);
    EXPECT_EQ(b(-0.5 * kPi), 1.0);
    EXPECT_EQ(b(0.25 * kPi - 1e-9), 0.0);
    EXPECT_EQ(b(0.25 * kPi + 1e-9), 1.0);
    EXPECT_EQ(b(0.75 * kPi + 1e-9), 0.0);
    EXPECT_EQ(b(1.25 * kPi + 1e-9), 1.0);
    EXPECT_EQ(b(1.75 * kPi + 1e-9), 0.0);
  }
  // exact boundaries: θ₁ belongs to the b = 1 set, θ₂ does not
  EXPECT_EQ(gate.evaluate(Eigen::VectorXd::Constant(1, th[0])), 1.0);
  EXPECT_EQ(gate.evaluate(Eigen::VectorXd::Constant(1, th[1])), 0.0);
  EXPECT_EQ(gate.evaluate(Eigen::VectorXd::Constant(1, th[2])), 1.0);
  EXPECT_EQ(gate.evaluate(Eigen::VectorXd::Constant(1, th[3])), 0.0);
  // the 2-D signal is the offset from the centre
  EXPECT_EQ(gate.evaluate(Eigen::Vector2d(0.0, 0.1)), 1.0);
  EXPECT_EQ(gate.evaluate(Eigen::Vector2d(-0.1, 0.01)), 0.0);
  EXPECT_EQ(gate.evaluate(Eigen::Vector2d(0.01, -0.1)), 1.0);
  EXPECT_EQ(gate.evaluate(Eigen::Vector2d(0.1, -0.01)), 0.0);
  EXPECT_TRUE(gate.accepts(1));
  EXPECT_TRUE(gate.accepts(2));
  EXPECT_FALSE(gate.accepts(3));
  try {
    CircleQuadrantGate({1.0, 0.5, 2.0, 3.0});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("θ1 ≤ θ2 ≤ θ3 ≤ θ4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CircleQuadrantGate({0.0, 1.0, 2.0, 7.0}), std::invalid_argument);
}

// ------------------------------------------------------------------ gated task

// Checks the gated task against its inner task after an update.
void expect_gated(const GatedTask& gated, bool on) {
  const Task& inner = gated.inner();
  EXPECT_EQ(gated.coefficient(), on ? 1.0 : 0.0);
  if (on) {
    EXPECT_EQ((gated.value() - inner.value()).norm(), 0.0);
    EXPECT_EQ((gated.jacobian() - inner.jacobian()).norm(), 0.0);
    EXPECT_EQ((gated.jacobian_dot() - inner.jacobian_dot()).norm(), 0.0);
  } else {
    EXPECT_EQ(gated.value().norm(), 0.0);
    EXPECT_EQ(gated.jacobian().norm(), 0.0);
    EXPECT_EQ(gated.jacobian_dot().norm(), 0.0);
  }
  // x̃ = x ⊖ x_d: zero while off for any x_d, the inner chart's difference while on
  const Eigen::VectorXd xd = Eigen::VectorXd::LinSpaced(gated.dim(), 0.3, 2.9);
  Eigen::VectorXd error(gated.dim()), inner_error(gated.dim());
  gated.difference(gated.value(), xd, error);
  inner.difference(inner.value(), xd, inner_error);
  if (on)
    EXPECT_EQ((error - inner_error).norm(), 0.0);
  else
    EXPECT_EQ(error.norm(), 0.0);
}

TEST(GatedTask, EulerChartOnItsCurrentValueSwitchesAroundTheSingularity) {
  // R = R_y(q): the ZYZ second angle is |q|, singular at q = 0
  auto chain = pitch_joint();
  GatedTask beta_zyz("x1", std::make_unique<EulerTask>("zyz", *chain, "tool", EulerSequence::ZYZ),
                     std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ),
                     GateSource::current);
  EXPECT_EQ(beta_zyz.type(), "gated");
  EXPECT_EQ(beta_zyz.dim(), 3);
  const double dt = 1e-3;
  std::vector<double> switch_q;
  for (int k = 0; k <= 1500; ++k) {
    const double q = -0.5 + 0.0003 + k * 1e-3;
    chain->update(Eigen::VectorXd::Constant(1, q), Eigen::VectorXd::Constant(1, 1.0));
    const int before = beta_zyz.switch_count();
    beta_zyz.update(*chain, k * dt);
    if (beta_zyz.switch_count() != before) switch_q.push_back(q);
    expect_gated(beta_zyz, std::abs(q) > 0.15);
  }
  ASSERT_EQ(beta_zyz.switch_count(), 2);
  ASSERT_EQ(switch_q.size(), 2u);
  EXPECT_NEAR(switch_q[0], -0.15, 1e-3);  // off when |q| drops to the margin
  EXPECT_NEAR(switch_q[1], 0.15, 1e-3);   // on again past it
  EXPECT_EQ(beta_zyz.last_switch_coefficient(), 1.0);
  EXPECT_NEAR(beta_zyz.last_switch_time(), (switch_q[1] + 0.5 - 0.0003) / 1e-3 * dt, 1e-9);
  EXPECT_NEAR(beta_zyz.last_switch_signal()(1), 0.15, 1e-3);
  EXPECT_GT(beta_zyz.last_switch_signal()(1), 0.15);
  beta_zyz.reset_switch_record();
  EXPECT_EQ(beta_zyz.switch_count(), 0);
  EXPECT_TRUE(std::isnan(beta_zyz.last_switch_time()));
}

TEST(GatedTask, TaitBryanChartSwitchesAroundHalfPi) {
  auto chain = pitch_joint();
  GatedTask gated("x2", std::make_unique<EulerTask>("xyz", *chain, "tool", EulerSequence::XYZ),
                  std::make_shared<EulerSingularityGate>(EulerSequence::XYZ, 0.1),
                  GateSource::current);
  for (int k = 0; k <= 700; ++k) {
    const double q = 1.2 + 0.0003 + k * 1e-3;  // across π/2
    chain->update(Eigen::VectorXd::Constant(1, q), Eigen::VectorXd::Constant(1, 1.0));
    gated.update(*chain, k * 1e-3);
    expect_gated(gated, std::abs(q - 0.5 * kPi) > 0.1);
  }
  EXPECT_EQ(gated.switch_count(), 2);
  EXPECT_EQ(gated.last_switch_coefficient(), 1.0);
}

TEST(GatedTask, EulerChartOnItsDesiredValueIgnoresTheRobot) {
  // φ_Y,d(t) = t from the singular 0 up to π/2, as in Fig. 6; the robot sits at
  // the exact ZYZ singularity all the time (q = 0), and the gate still switches
  // at the time the reference leaves the margin
  auto chain = pitch_joint();
  auto reference = std::make_shared<FunctionReference>(
      3, [](double t, Eigen::Ref<Eigen::VectorXd> x) { x << 0.2, t, -0.2; });
  GatedTask gated("x1", std::make_unique<EulerTask>("zyz", *chain, "tool", EulerSequence::ZYZ),
                  std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ), GateSource::desired,
                  reference);
  const double dt = 1e-3;
  for (int k = 0; k <= 1570; ++k) {
    const double t = k * dt + 3e-4;
    chain->update(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.5));
    gated.update(*chain, t);
    ASSERT_TRUE(gated.jacobian().allFinite());
    ASSERT_TRUE(gated.jacobian_dot().allFinite());
    expect_gated(gated, t > 0.15);
    EXPECT_EQ(gated.desired_signal()(1), t);
  }
  EXPECT_EQ(gated.switch_count(), 1);
  EXPECT_NEAR(gated.last_switch_time(), 0.15, dt);
  EXPECT_NEAR(gated.last_switch_signal()(1), 0.15, dt);
}

TEST(GatedTask, CircleQuadrantsOnTheDesiredAngleAllFourTransitions) {
  // θ_d(t) = ω t, one full turn: b switches at θ = π/4 (on), 3π/4 (off),
  // 5π/4 (on), 7π/4 (off)
  const Eigen::Vector2d centre(0.5, 0.0);
  auto arm = circle_arm(centre, 0.1);
  const double omega = 2.0;
  auto theta_d = std::make_shared<FunctionReference>(
      1, [omega](double t, Eigen::Ref<Eigen::VectorXd> x) { x(0) = omega * t; });
  GatedTask x4(
      "x4", std::make_unique<CircleCoordinateTask>("dx", *arm, "tool", centre, std::vector<int>{0}),
      std::make_shared<CircleQuadrantGate>(), GateSource::desired, theta_d);
  const double dt = 1e-3;
  std::vector<double> times, coefficients;
  for (int k = 0; k * dt * omega <= 2 * kPi; ++k) {
    const double t = k * dt;
    arm->update(Eigen::Vector3d(omega * t, 0.1, -0.2), Eigen::Vector3d(omega, 0.0, 0.0));
    const int before = x4.switch_count();
    x4.update(*arm, t);
    if (x4.switch_count() != before) {
      times.push_back(t);
      coefficients.push_back(x4.coefficient());
    }
  }
  ASSERT_EQ(x4.switch_count(), 4);
  const double expected_theta[4] = {0.25 * kPi, 0.75 * kPi, 1.25 * kPi, 1.75 * kPi};
  const double expected_b[4] = {1.0, 0.0, 1.0, 0.0};
  for (int i = 0; i < 4; ++i) {
    EXPECT_GE(omega * times[i], expected_theta[i]);
    EXPECT_LT(omega * times[i], expected_theta[i] + omega * dt);
    EXPECT_EQ(coefficients[i], expected_b[i]);
  }
  EXPECT_NEAR(x4.last_switch_time(), 1.75 * kPi / omega, dt);
  EXPECT_EQ(x4.last_switch_coefficient(), 0.0);
}

TEST(GatedTask, CircleQuadrantsOnTheCurrentPositionWithASignalTask) {
  // the arm's first joint turns the tool about the circle centre: θ = q₁
  const Eigen::Vector2d centre(-0.2, 0.3);
  auto arm = circle_arm(centre, 0.12);
  GatedTask x4(
      "x4", std::make_unique<CircleCoordinateTask>("dx", *arm, "tool", centre, std::vector<int>{0}),
      std::make_shared<CircleQuadrantGate>(), GateSource::current, nullptr,
      std::make_unique<CircleCoordinateTask>("dxy", *arm, "tool", centre, std::vector<int>{0, 1}));
  int steps = 0;
  for (double theta = -kPi + 0.0004; theta < kPi; theta += 0.001, ++steps) {
    arm->update(Eigen::Vector3d(theta, 0.0, 0.0), Eigen::Vector3d(1.0, 0.3, -0.2));
    x4.update(*arm, steps * 1e-3);
    const bool on = std::abs(std::abs(theta) - 0.5 * kPi) < 0.25 * kPi;  // top or bottom
    expect_gated(x4, on);
    EXPECT_NEAR(CircleQuadrantGate::angle(x4.current_signal()), theta, 1e-12);
  }
  EXPECT_EQ(x4.switch_count(), 4);
}

TEST(GatedTask, BothSourcesMustBeValid) {
  auto chain = pitch_joint();
  double desired_b = 0.5;
  auto reference = std::make_shared<FunctionReference>(
      3, [&desired_b](double, Eigen::Ref<Eigen::VectorXd> x) { x << 0.0, desired_b, 0.0; });
  GatedTask gated("x1", std::make_unique<EulerTask>("zyz", *chain, "tool", EulerSequence::ZYZ),
                  std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ), GateSource::both,
                  reference);
  auto run = [&](double q, double b) {
    desired_b = b;
    chain->update(Eigen::VectorXd::Constant(1, q), Eigen::VectorXd::Zero(1));
    gated.update(*chain, 0.0);
    return gated.coefficient();
  };
  EXPECT_EQ(run(0.5, 0.5), 1.0);
  EXPECT_EQ(run(0.05, 0.5), 0.0);  // robot in the margin
  EXPECT_EQ(run(0.5, 0.05), 0.0);  // reference in the margin
  EXPECT_EQ(run(0.05, 0.05), 0.0);
  EXPECT_EQ(run(0.6, 0.6), 1.0);
  EXPECT_EQ(gated.switch_count(), 2);
}

TEST(GatedTask, ZeroBeforeTheFirstUpdateAndCloneIsIndependent) {
  auto chain = pitch_joint();
  GatedTask gated("x1", std::make_unique<EulerTask>("zyz", *chain, "tool", EulerSequence::ZYZ),
                  std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ), GateSource::current);
  EXPECT_FALSE(gated.initialised());
  EXPECT_EQ(gated.coefficient(), 0.0);
  Eigen::VectorXd error(3);
  gated.difference(gated.value(), Eigen::Vector3d(1, 2, 3), error);
  EXPECT_EQ(error.norm(), 0.0);

  chain->update(Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Zero(1));
  gated.update(*chain, 0.0);
  EXPECT_TRUE(gated.initialised());
  EXPECT_EQ(gated.switch_count(), 0);  // the first update only sets β
  auto copy = gated.clone();
  auto& copied = dynamic_cast<GatedTask&>(*copy);
  chain->update(Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Zero(1));
  copied.update(*chain, 1.0);
  EXPECT_EQ(copied.switch_count(), 1);
  EXPECT_EQ(gated.switch_count(), 0);
  EXPECT_EQ(gated.coefficient(), 1.0);
  EXPECT_NEAR(gated.inner().value()(1), 0.5, 1e-14);  // the inner task was deep-copied
  EXPECT_NEAR(copied.inner().value()(1), 0.0, 1e-14);
}

TEST(GatedTask, GatedOnTaskHasTheInnerDerivatives) {
  std::mt19937 rng(300);
  auto chain = SpatialChain::random(6, rng);
  GatedTask gated("x1", std::make_unique<EulerTask>("zyz", *chain, "tool", EulerSequence::ZYZ),
                  std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ, 0.0),
                  GateSource::current);
  int checked = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_vector(6, kPi, rng), qd = random_vector(6, 1.5, rng);
    chain->update(q, qd);
    gated.update(*chain, 0.0);
    if (euler_singularity_distance(EulerSequence::ZYZ, gated.inner().value().head<3>()) < 0.2)
      continue;
    expect_derivatives(*chain, gated, q, qd, 1e-6, "gated zyz");
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(GatedTask, SetupErrors) {
  auto chain = pitch_joint();
  auto zyz = [&] { return std::make_unique<EulerTask>("zyz", *chain, "tool", EulerSequence::ZYZ); };
  auto rule = std::make_shared<EulerSingularityGate>(EulerSequence::ZYZ);
  auto expect_message = [](const std::function<void()>& f, const std::string& fragment) {
    try {
      f();
      ADD_FAILURE() << "no throw, expected: " << fragment;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_message([&] { GatedTask("g", nullptr, rule); }, "no inner task");
  expect_message([&] { GatedTask("g", zyz(), nullptr); }, "no gate rule");
  expect_message([&] { GatedTask("g", zyz(), rule, GateSource::desired); },
                 "source 'desired' needs a reference of the signal chart");
  auto ref3 = std::make_shared<FunctionReference>(
      3, [](double, Eigen::Ref<Eigen::VectorXd> x) { x.setZero(); });
  auto ref2 = std::make_shared<FunctionReference>(
      2, [](double, Eigen::Ref<Eigen::VectorXd> x) { x.setZero(); });
  expect_message([&] { GatedTask("g", zyz(), rule, GateSource::current, ref3); },
                 "a desired-signal reference was given but the source is 'current'");
  expect_message([&] { GatedTask("g", zyz(), rule, GateSource::desired, ref2); },
                 "the euler_singularity rule expects the 3 angles of the ZYZ chart, the "
                 "desired-signal reference has dimension 2");
  expect_message(
      [&] {
        GatedTask("g", std::make_unique<EulerTask>("xyz", *chain, "tool", EulerSequence::XYZ), rule,
                  GateSource::current);
      },
      "the euler_singularity gate is for ZYZ angles, the task 'xyz' it reads is a XYZ chart");
  expect_message(
      [&] {
        GatedTask("g",
                  std::make_unique<CircleCoordinateTask>(
                      "dx", *chain, "tool", Eigen::Vector2d::Zero(), std::vector<int>{0}),
                  std::make_shared<CircleQuadrantGate>(), GateSource::current, nullptr, zyz());
      },
      "the signal task 'zyz' has dimension 3");
  expect_message([&] { GatedTask("g", zyz(), rule, GateSource::desired, ref3, zyz()); },
                 "a current-signal task 'zyz' was given but the source is 'desired'");
  EXPECT_EQ(gate_source_from_string("both"), GateSource::both);
  expect_message([] { gate_source_from_string("actual"); },
                 "unknown gate source 'actual' (expected current, desired or both)");
}

}  // namespace
}  // namespace hitrack
