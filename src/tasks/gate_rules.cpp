#include "hitrack/tasks/gate_rules.hpp"

#include <cmath>
#include <stdexcept>

namespace hitrack {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
}  // namespace

GateRule::~GateRule() = default;

// ------------------------------------------------------------------ Euler singularity

EulerSingularityGate::EulerSingularityGate(EulerSequence sequence, double margin)
    : sequence_(sequence), margin_(margin) {
  if (!(margin >= 0.0 && margin < 0.5 * kPi))
    throw std::invalid_argument(
        std::string("euler_singularity gate: margin must be in [0, π/2) rad, got ") +
        std::to_string(margin));
}

std::string EulerSingularityGate::expected_signal() const {
  return std::string("the 3 angles of the ") + to_string(sequence_) + " chart";
}

double EulerSingularityGate::evaluate(const Eigen::Ref<const Eigen::VectorXd>& signal) const {
  // closed interval: β = 0 for a distance ≤ margin, as φ_Y ∈ [−0.15, 0.15] in the paper
  const Eigen::Vector3d phi(signal(0), signal(1), signal(2));
  return euler_singularity_distance(sequence_, phi) <= margin_ ? 0.0 : 1.0;
}

// ------------------------------------------------------------------ circle quadrants

std::array<double, 4> CircleQuadrantGate::default_thetas() {
  return {0.25 * kPi, 0.75 * kPi, 1.25 * kPi, 1.75 * kPi};
}

CircleQuadrantGate::CircleQuadrantGate(const std::array<double, 4>& thetas) : thetas_(thetas) {
  bool ok = true;
  for (double t : thetas) ok = ok && std::isfinite(t);
  ok = ok && thetas[0] <= thetas[1] && thetas[1] <= thetas[2] && thetas[2] <= thetas[3] &&
       thetas[3] <= thetas[0] + kTwoPi;
  if (!ok)
    throw std::invalid_argument(
        "circle_quadrant gate: thetas must be finite with θ1 ≤ θ2 ≤ θ3 ≤ θ4 ≤ θ1 + 2π, got [" +
        std::to_string(thetas[0]) + ", " + std::to_string(thetas[1]) + ", " +
        std::to_string(thetas[2]) + ", " + std::to_string(thetas[3]) + "]");
}

std::string CircleQuadrantGate::expected_signal() const {
  return "the angle θ on the circle (1 value) or the offset from its centre "
         "(p_x − p_x0, p_y − p_y0) (2 values)";
}

double CircleQuadrantGate::angle(const Eigen::Ref<const Eigen::VectorXd>& signal) {
  return signal.size() == 1 ? signal(0) : std::atan2(signal(1), signal(0));
}

double CircleQuadrantGate::evaluate(const Eigen::Ref<const Eigen::VectorXd>& signal) const {
  // u = θ − θ₁ taken into [0, 2π)
  double u = std::fmod(angle(signal) - thetas_[0], kTwoPi);
  if (u < 0.0) u += kTwoPi;
  if (u >= kTwoPi) u = 0.0;  // u was a tiny negative number
  const bool first = u < thetas_[1] - thetas_[0];
  const bool second = u >= thetas_[2] - thetas_[0] && u < thetas_[3] - thetas_[0];
  return (first || second) ? 1.0 : 0.0;
}

}  // namespace hitrack
