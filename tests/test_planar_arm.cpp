// The closed-form planar arm: passivity Ṁ = C + Cᵀ, C q̇ against the Lagrangian,
// frame Jacobians and their derivatives against finite differences.
#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

TEST(PlanarArm, PassivityAndCoriolisVector) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 4;
    auto arm = random_planar_arm(rng, n);
    const Eigen::VectorXd q = random_vector(rng, n, -3, 3), qd = random_vector(rng, n, -2, 2);
    auto M = [&](const Eigen::VectorXd& qq, double) {
      arm->update(qq, qd);
      return Eigen::MatrixXd(arm->inertia());
    };
    const Eigen::MatrixXd Mdot = central_difference(M, q, qd, 0.0);
    arm->update(q, qd);
    const Eigen::MatrixXd C = arm->coriolis();
    EXPECT_LT(max_abs(Mdot - C - C.transpose()), 1e-7);
    // C q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q (Lagrange's equations)
    Eigen::VectorXd dT(n);
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd e = Eigen::VectorXd::Unit(n, j) * 1e-6;
      arm->update(q + e, qd);
      const double tp = qd.dot(arm->inertia() * qd);
      arm->update(q - e, qd);
      const double tm = qd.dot(arm->inertia() * qd);
      dT(j) = 0.5 * (tp - tm) / 2e-6;
    }
    EXPECT_LT(max_abs(C * qd - (Mdot * qd - dT)), 1e-6);
    // M symmetric positive definite
    arm->update(q, qd);
    EXPECT_LT(max_abs(arm->inertia() - arm->inertia().transpose()), 1e-14);
    EXPECT_GT(
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(arm->inertia()).eigenvalues().minCoeff(), 0);
  }
}

TEST(PlanarArm, GravityIsGradientOfPotential) {
  std::mt19937 rng(11);
  auto arm = random_planar_arm(rng, 3, 9.81);
  const auto& p = arm->parameters();
  auto potential = [&](const Eigen::VectorXd& q) {
    double U = 0, th = 0, y = 0;
    for (int k = 0; k < 3; ++k) {
      th += q(k);
      const auto& l = p.links[k];
      U += l.mass * 9.81 * (y + std::sin(th) * l.com_x + std::cos(th) * l.com_y);
      y += l.length * std::sin(th);
    }
    return U;
  };
  const Eigen::VectorXd q = random_vector(rng, 3, -3, 3);
  arm->update(q, Eigen::VectorXd::Zero(3));
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Unit(3, j) * 1e-6;
    EXPECT_NEAR(arm->gravity()(j), (potential(q + e) - potential(q - e)) / 2e-6, 1e-6);
  }
}

TEST(PlanarArm, FrameJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(12);
  auto arm = random_planar_arm(rng, 3);
  const int ee = arm->find_frame("ee");
  const int mid =
      arm->add_frame("tool", "link2", Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.05, 0.0)));
  arm->request_frame(ee);
  arm->request_frame(mid);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, 3, -3, 3), qd = random_vector(rng, 3, -2, 2);
    for (int f : {ee, mid, arm->find_frame("link3")}) {
      arm->request_frame(f);
      auto pos = [&](const Eigen::VectorXd& qq, double) {
        arm->update(qq, qd);
        return Eigen::MatrixXd(arm->frame(f).pose.translation());
      };
      auto jac = [&](const Eigen::VectorXd& qq, double) {
        arm->update(qq, qd);
        return Eigen::MatrixXd(arm->frame(f).jacobian);
      };
      arm->update(q, qd);
      const Eigen::MatrixXd J = arm->frame(f).jacobian, Jd = arm->frame(f).jacobian_dot;
      EXPECT_LT(max_abs(J.topRows(3) * qd - central_difference(pos, q, qd, 0)), 1e-8);
      EXPECT_LT(max_abs(Jd - central_difference(jac, q, qd, 0)), 1e-7);
    }
  }
  // tip of a known arm: fully stretched along x
  arm->update(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3));
  double L = 0;
  for (const auto& l : arm->parameters().links) L += l.length;
  EXPECT_NEAR(arm->frame(ee).pose.translation().x(), L, 1e-14);
}

TEST(PlanarArm, RejectsBadParameters) {
  PlanarArmParameters p;
  EXPECT_THROW({ PlanarArm a(p); }, std::invalid_argument);
  p.links.resize(2);
  p.links[1].mass = -1;
  try {
    PlanarArm a(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("link 2: mass must be > 0"), std::string::npos);
  }
  p.links[1].mass = 1;
  p.position_lower = Eigen::VectorXd::Zero(3);
  EXPECT_THROW({ PlanarArm a(p); }, std::invalid_argument);
}

TEST(RobotModel, UnknownFrameNamesTheKnownOnes) {
  auto arm = fig4_arm();
  try {
    arm->find_frame("tool0");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown frame 'tool0' (the model has: base, link1, link2, ee)");
  }
}
