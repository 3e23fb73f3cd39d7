// The closed loop (21) on a URDF robot whose simulated physics is independent
// of the controller's model: the controller runs on the native backend of the
// iiwa 14, the plant integrates the KDL model of the same URDF (RK4). Any error
// in the controller's C (e.g. a missing gyroscopic part, which Ṁ = C + Cᵀ does
// not see) or in the law's terms then shows up as a departure from the
// predicted energy decay.
//
// Prediction. With D′_i = c Λ_i and Λ̇ = Γ + Γᵀ (Ṁ = C + Cᵀ):
//   (20): Λ_i ṡ_i = −(Γ_d,i + D_i) s_i per task (Λ, Γ_d, D block-diagonal), so
//         V_i = ½ s_iᵀ Λ_i s_i has V̇_i = −s_iᵀ D_i s_i = −2c V_i  (24, per task);
//   (22): Λ ṡ = −(Γ + D) s, the same for the sum: V̇ = −2c V.
// The simulated loop holds τ over each sampling period, so the measured V
// departs from V(0) e^{−2ct} by O(dt): halving dt must halve the departure.
// A wrong term leaves an O(1) departure that does not shrink with dt.
#include <gtest/gtest.h>

#include <cmath>

#include "hitrack/model/kdl_model.hpp"
#include "hitrack/model/native_model.hpp"
#include "hitrack/reference/task_mapped_reference.hpp"
#include "hitrack/sim/model_plant.hpp"
#include "hitrack/sim/simulator.hpp"
#include "robot_test_support.hpp"

using namespace hitrack;
using namespace hitrack::test;

namespace {

constexpr double kDampingFactor = 5.0;  // footnote 7: D′ = 5Λ

// q_d(t) = q_c + a ⊙ sin(ω t + φ): fast enough (|q̇_d| up to 2 rad/s) that the
// velocity-dependent terms C q̇ and Γ are far from negligible.
class SineJointReference final : public Reference {
 public:
  SineJointReference(Eigen::VectorXd centre, Eigen::VectorXd amplitude, double omega)
      : Reference(static_cast<int>(centre.size())),
        c_(std::move(centre)),
        a_(std::move(amplitude)),
        w_(omega) {}
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                Eigen::Ref<Eigen::VectorXd> xdd) override {
    for (int i = 0; i < dim(); ++i) {
      const double ph = w_ * t + 0.7 * i;
      x(i) = c_(i) + a_(i) * std::sin(ph);
      xd(i) = a_(i) * w_ * std::cos(ph);
      xdd(i) = -a_(i) * w_ * w_ * std::sin(ph);
    }
  }

 private:
  Eigen::VectorXd c_, a_;
  double w_;
};

struct Decay {
  double max_departure = 0.0;  // max_t |V(t) / (V(0) e^{−2ct}) − 1| over the tasks checked
  bool completed = false;
  double v0 = 0.0;
};

// Tip position (3) above the full joint task (7): m = 10 > n = 7, the joint
// task on the factor path with 4 DoF left.
Decay run(ControlLaw law, double dt, double duration) {
  const std::string urdf = robot_path("iiwa14");
  auto model = std::make_shared<NativeModel>(urdf, "base", "ee");
  const KdlModel physics(urdf, "base", "ee");
  Eigen::VectorXd centre(7), amplitude(7);
  centre << 0.2, 0.7, -0.1, -1.4, 0.2, 1.0, 0.1;
  amplitude << 0.6, 0.4, 0.6, 0.5, 0.8, 0.6, 0.8;
  auto qref = std::make_shared<SineJointReference>(centre, amplitude, 2.5);
  auto tip = std::make_shared<PositionTask>("tip", *model, "ee");
  TaskGains gains3 = TaskGains::defaults(3), gains7 = TaskGains::defaults(7);
  gains3.damping_factor = gains7.damping_factor = kDampingFactor;
  std::vector<StackEntry> stack{
      {tip, std::make_shared<TaskMappedReference>(*model, *tip, qref), gains3},
      {std::make_shared<JointTask>("q", *model), qref, gains7}};
  ControllerSettings cs;
  cs.law = law;
  auto controller = make_hierarchical_tracker(model, std::move(stack), cs);

  ModelPlant plant(physics, Integrator::RK4);
  Eigen::VectorXd q0(7), qd0(7);
  q0 << 0.25, 0.65, -0.05, -1.45, 0.25, 0.95, 0.15;  // off q_d(0) and at rest: s(0) ≠ 0
  qd0.setZero();
  plant.reset(q0, qd0);
  SimulationSettings st;
  st.dt = dt;
  st.duration = duration;
  const StackLayout& layout = controller->layout();
  Decay out;
  std::vector<double> V0;
  auto energies = [&](const TrackingController& c) {
    const StackDecomposition& d = c.decomposition().result();
    const Eigen::MatrixXd& M = c.model().inertia();
    std::vector<double> V;
    double total = 0.0;
    for (int i = 0; i < layout.count(); ++i) {
      const int o = layout.offsets[i], mi = layout.dims[i];
      const Eigen::MatrixXd Jp = d.jbar_pinv.middleCols(o, mi);
      const Eigen::VectorXd s = c.diagnostics().s.segment(o, mi);
      V.push_back(0.5 * s.dot(Jp.transpose() * M * Jp * s));
      total += V.back();
    }
    // (20) decouples the tasks; (22) only the sum obeys the prediction
    if (law == ControlLaw::Feedforward) V = {total};
    return V;
  };
  const SimulationResult res =
      simulate(*controller, plant, st, [&](double t, const auto&, const auto&, const auto& c) {
        EXPECT_EQ(c.diagnostics().total_rank, 7) << "t = " << t;
        const std::vector<double> V = energies(c);
        if (t == 0.0) {
          V0 = V;
          out.v0 = *std::min_element(V.begin(), V.end());
          return;
        }
        for (std::size_t i = 0; i < V.size(); ++i) {
          const double predicted = V0[i] * std::exp(-2.0 * kDampingFactor * t);
          out.max_departure = std::max(out.max_departure, std::abs(V[i] / predicted - 1.0));
        }
      });
  out.completed = res.completed;
  return out;
}

}  // namespace

class ClosedLoopUrdf : public ::testing::TestWithParam<ControlLaw> {};

// V̇_s = −2c V_s (24): the departure from V(0) e^{−2ct} is the sampling error
// alone, first order in dt (ratio 1/2 when dt is halved; a ratio ≥ 0.6 means
// a part that does not vanish with dt), and small: the bound 1 % at dt = 1e-4
// is the size of the O(dt) departure the closed-loop test on the planar arm
// (test_closed_loop.cpp) allows for 4 e-folds of V, not a measured value.
TEST_P(ClosedLoopUrdf, SlidingEnergyDecaysAtTwiceTheDampingFactorOnAnIndependentPlant) {
  const double duration = 0.4;  // V falls by e^{−4}
  const Decay coarse = run(GetParam(), 2e-4, duration);
  const Decay fine = run(GetParam(), 1e-4, duration);
  ASSERT_TRUE(coarse.completed && fine.completed);
  ASSERT_GT(fine.v0, 1e-3) << "s(0) must be far from 0 in every task";
  EXPECT_LT(fine.max_departure, 1e-2);
  EXPECT_LT(fine.max_departure, 0.6 * coarse.max_departure)
      << "coarse " << coarse.max_departure << ", fine " << fine.max_departure;
}

INSTANTIATE_TEST_SUITE_P(Laws, ClosedLoopUrdf,
                         ::testing::Values(ControlLaw::Decoupled, ControlLaw::Feedforward),
                         [](const auto& info) { return std::string(to_string(info.param)); });
