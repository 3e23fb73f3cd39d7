#pragma once
// Validity rules of charts: when may a chart be used as a task? (β and b of
// Section VII). A rule maps a signal, a chart value such as the Euler angles or
// the position on the circle, to a coefficient in {0, 1}; GatedTask multiplies
// a task by it. Rules are stateless and const, so one rule object may be shared
// by any number of tasks and their clones.
//
// Built-ins:
//
// EulerSingularityGate ("euler_singularity"), signal φ (3 angles of the chart):
//   coefficient 0 when the second angle is within `margin` of a singular value
//   of the chart, euler_singularity_distance(φ) ≤ margin, and 1 otherwise.
//   For ZYZ (singular at b ∈ {0, π}) with the paper's margin 0.15 rad this is
//   β = 0 for φ_Y ∈ [−0.15, 0.15] (and, on the principal branch b ∈ [0, π],
//   also for b ≥ π − 0.15, where the chart is just as singular; Fig. 6 never
//   gets there since its φ_Y stays in [0, π/2]). The closed interval is the
//   paper's.
//
// CircleQuadrantGate ("circle_quadrant"), signal d = (p_x − p_x0, p_y − p_y0)
//   (2 values: θ = atan2(d_y, d_x)) or θ itself (1 value), θ the angle of the
//   point on the circle, counter-clockwise from +x about +z:
//     b = 1 when θ₁ ≤ θ < θ₂ or θ₃ ≤ θ < θ₄,   b = 0 otherwise,
//   θ taken modulo 2π into [θ₁, θ₁ + 2π). Default θ_k = π/4, 3π/4, 5π/4, 7π/4:
//   b = 1 on the top and bottom quadrants, centred on θ = ±π/2, where the chart
//   x₄ = p_x − p_x0 = r cos θ is steepest (|dx₄/dθ| = r |sin θ| ≥ r/√2), and
//   b = 0 on the left and right ones, where x₅ = p_y − p_y0 = r sin θ takes over
//   (|dx₅/dθ| = r |cos θ| ≥ r/√2). The switching points are the diagonals, where
//   both charts are equally good, so neither is ever used with less than r/√2
//   of sensitivity along the circle: the largest bound any choice can give.
//   x₄ would become singular at θ ∈ {0, π}, x₅ at θ = ±π/2; with this b each
//   chart is switched off a quarter turn before its singularity.
//
// Scenario parameters: euler_singularity: sequence (must be the inner chart's),
// margin (rad, default 0.15). circle_quadrant: thetas ([θ₁, θ₂, θ₃, θ₄] rad,
// default above; θ₁ ≤ θ₂ ≤ θ₃ ≤ θ₄ ≤ θ₁ + 2π).

#include <array>
#include <string>

#include <Eigen/Core>

#include "hitrack/math/euler_angles.hpp"

namespace hitrack {

/// A chart's validity rule: signal ↦ coefficient in {0, 1} (stateless, const).
class GateRule {
 public:
  virtual ~GateRule();
  /// Short type name as in scenario files, e.g. "euler_singularity".
  /// @setup Returns a new string.
  virtual std::string type() const = 0;
  /// True if the rule can read a signal of this size.
  /// @param signal_dim  the signal's size.
  /// @realtime
  virtual bool accepts(int signal_dim) const = 0;
  /// What signal the rule expects, for setup error messages.
  /// @setup Returns a new string.
  virtual std::string expected_signal() const = 0;
  /// The coefficient, 0 or 1, for `signal`.
  /// @param signal  the chart value (3 angles, or 1 or 2 circle values).
  /// @pre accepts(signal.size()).
  /// @realtime
  virtual double evaluate(const Eigen::Ref<const Eigen::VectorXd>& signal) const = 0;
};

/// β = 0 within `margin` of the chart's singularity, 1 elsewhere (header comment).
class EulerSingularityGate final : public GateRule {
 public:
  /// Default margin of Section VII.
  static constexpr double kDefaultMargin = 0.15;
  /// @param sequence  the chart whose angles the signal is.
  /// @param margin    rad, in [0, π/2).
  /// @throws std::invalid_argument for a margin outside [0, π/2).
  /// @setup
  explicit EulerSingularityGate(EulerSequence sequence, double margin = kDefaultMargin);

  std::string type() const override { return "euler_singularity"; }
  bool accepts(int signal_dim) const override { return signal_dim == 3; }
  std::string expected_signal() const override;
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& signal) const override;

  EulerSequence sequence() const { return sequence_; }
  double margin() const { return margin_; }

 private:
  EulerSequence sequence_;
  double margin_;
};

/// b = 1 on [θ₁, θ₂) ∪ [θ₃, θ₄), 0 elsewhere (see the header comment).
class CircleQuadrantGate final : public GateRule {
 public:
  /// θ₁ … θ₄ = π/4, 3π/4, 5π/4, 7π/4 (see the header comment).
  /// @realtime
  static std::array<double, 4> default_thetas();
  /// @param thetas  θ₁ … θ₄, rad.
  /// @throws std::invalid_argument unless the θ_k are finite and
  ///         θ₁ ≤ θ₂ ≤ θ₃ ≤ θ₄ ≤ θ₁ + 2π.
  /// @setup
  explicit CircleQuadrantGate(const std::array<double, 4>& thetas = default_thetas());

  std::string type() const override { return "circle_quadrant"; }
  bool accepts(int signal_dim) const override { return signal_dim == 1 || signal_dim == 2; }
  std::string expected_signal() const override;
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& signal) const override;

  const std::array<double, 4>& thetas() const { return thetas_; }
  /// θ of a signal: signal(0) for size 1, atan2(signal(1), signal(0)) for size 2.
  /// @param signal  θ (size 1) or (p_x − p_x0, p_y − p_y0) (size 2).
  /// @pre signal.size() is 1 or 2.
  /// @realtime
  static double angle(const Eigen::Ref<const Eigen::VectorXd>& signal);

 private:
  std::array<double, 4> thetas_;
};

}  // namespace hitrack
