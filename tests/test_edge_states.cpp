// Exact singularities and non-finite input (the robustness envelope's edge
// states): the paper's controllers stepped exactly at singular
// configurations, with gates exactly at their thresholds, and with NaN or ±inf
// in every entry of the step's input. The contract: the status says what
// happened and τ is never non-finite.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hitrack/io/scenario.hpp"
#include "hitrack/math/euler_angles.hpp"
#include "hitrack/tasks/gate_rules.hpp"

namespace {

using namespace hitrack;

const std::string kSource = HITRACK_SOURCE_DIR;

Scenario scenario(const std::string& name) {
  return load_scenario(kSource + "/scenarios/" + name + ".yaml");
}

// Fig. 4: the arm exactly stretched (q2 = 0: the radial direction is lost),
// at rest and moving, for the proposed controller (b, c, d) — the [13]
// baseline reports singular there, tested in test_controller.cpp.
TEST(EdgeStates, ExactlyStretchedPlanarArm) {
  for (const char* name : {"fig4c", "fig4d"}) {
    const Scenario s = scenario(name);
    auto c = make_controller(s);
    Eigen::VectorXd tau(2);
    for (const Eigen::Vector2d& qd : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.3, -0.6)}) {
      const StepStatus status = c->step(2.0, Eigen::Vector2d(0.5, 0.0), qd, tau);
      EXPECT_TRUE(usable(status)) << name << ": " << to_string(status);
      EXPECT_TRUE(tau.allFinite()) << name;
      // the Cartesian task keeps the tangential direction only
      EXPECT_EQ(c->diagnostics().ranks[0], 1) << name;
    }
  }
}

// The iiwa 14 at q = 0: joints 1, 3, 5, 7 share one axis (a 3-fold
// singularity of the arm), and the ZYZ chart of Fig. 6 is at its singular angle.
TEST(EdgeStates, Iiwa14AtZeroWithTheFig6Stack) {
  const Scenario s = scenario("fig6");
  auto c = make_controller(s);
  Eigen::VectorXd tau(7);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (double t : {0.0, 1.5, 5.0}) {
    const StepStatus status = c->step(t, zero, zero, tau);
    EXPECT_TRUE(usable(status)) << "t = " << t << ": " << to_string(status);
    EXPECT_TRUE(tau.allFinite()) << "t = " << t;
  }
}

// The Euler gate's convention exactly at its threshold: β = 0 for a distance
// ≤ margin (the closed interval of Section VII: φ_Y ∈ [−0.15, 0.15]), 1 beyond.
TEST(EdgeStates, EulerGateExactlyAtItsMargin) {
  const double margin = 0.15;
  const EulerSingularityGate gate(EulerSequence::ZYZ, margin);
  // ZYZ is singular at φ₂ = 0 (and π): the distance is |φ₂|
  const Eigen::Vector3d at(0.2, margin, -0.1);
  ASSERT_EQ(euler_singularity_distance(EulerSequence::ZYZ, at), margin);
  EXPECT_EQ(gate.evaluate(at), 0.0);
  const Eigen::Vector3d beyond(0.2, std::nextafter(margin, 1.0), -0.1);
  EXPECT_EQ(gate.evaluate(beyond), 1.0);
  // exactly singular
  EXPECT_EQ(gate.evaluate(Eigen::Vector3d(0.2, 0.0, -0.1)), 0.0);
}

// The quadrant gate exactly at its boundaries: b = 1 on [θ₁, θ₂) ∪ [θ₃, θ₄).
TEST(EdgeStates, QuadrantGateExactlyAtItsBoundaries) {
  const CircleQuadrantGate gate;
  const auto th = CircleQuadrantGate::default_thetas();
  for (int k = 0; k < 4; ++k) {
    const double on_at_boundary = (k % 2 == 0) ? 1.0 : 0.0;  // closed at θ₁, θ₃; open at θ₂, θ₄
    EXPECT_EQ(gate.evaluate(Eigen::VectorXd::Constant(1, th[k])), on_at_boundary) << "θ" << k + 1;
  }
}

// NaN, +inf and −inf in each entry of q, of q̇ and in t: non_finite_input and
// the last command, for the proposed controller and the [13] baseline.
TEST(EdgeStates, NonFiniteInAnyEntryOfTheInput) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (const char* name : {"fig6", "fig4b"}) {
    const Scenario s = scenario(name);
    auto c = make_controller(s);
    const int n = s.dof();
    Eigen::VectorXd tau(n);
    ASSERT_TRUE(usable(c->step(0.0, s.q0, s.qd0, tau))) << name;
    const Eigen::VectorXd good = tau;
    for (double x : bad) {
      for (int j = 0; j < n; ++j)
        for (int which = 0; which < 2; ++which) {
          Eigen::VectorXd q = s.q0, qd = s.qd0;
          (which == 0 ? q : qd)(j) = x;
          EXPECT_EQ(c->step(0.001, q, qd, tau), StepStatus::non_finite_input)
              << name << (which == 0 ? " q" : " qd") << "[" << j << "] = " << x;
          EXPECT_EQ(tau, good);
        }
      EXPECT_EQ(c->step(x, s.q0, s.qd0, tau), StepStatus::non_finite_input) << name << " t = " << x;
      EXPECT_EQ(tau, good);
    }
    // and back to a finite state: a usable command again
    EXPECT_TRUE(usable(c->step(0.002, s.q0, s.qd0, tau))) << name;
    EXPECT_TRUE(tau.allFinite());
  }
}

}  // namespace
