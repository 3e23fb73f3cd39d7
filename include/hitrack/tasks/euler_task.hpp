#pragma once
// Orientation of a frame in Euler or Tait–Bryan angles: one chart of SO(3) as a
// task (x₁ = φ_ZYZ and x₂ = φ_XYZ of Section VII).
//
//   x = φ(R),  R = R₀ᵀ R_frame          (R₀: optional fixed reference orientation)
//   J = E(φ)⁻¹ R₀ᵀ J_ω                   (ω = E φ̇, world-frame ω, see euler_angles.hpp)
//   J̇ = d/dt(E⁻¹) R₀ᵀ J_ω + E⁻¹ R₀ᵀ J̇_ω,   d/dt(E⁻¹) evaluated at φ̇ = E⁻¹ R₀ᵀ ω
// with J_ω, J̇_ω the angular rows of the frame's Jacobian and its derivative.
// R₀ rotates the chart: its singularity sits where R₀ᵀ R_frame has the singular
// second angle, so a scenario can move it away from the region it works in.
// A tool rotation (x = φ(R_frame R_tool)) needs no parameter here: attach a
// frame with that offset (RobotModel::add_frame) and use it.
//
// Values. φ is the principal branch of euler_angles.hpp: a, c ∈ (−π, π] and
// b ∈ [0, π] (proper Euler) or [−π/2, π/2] (Tait–Bryan). A reference x_d must
// lie on the same branch (TaskMappedReference on this task gives that by
// construction; analytic references can pass their angles through
// euler_principal()). difference() wraps every component of x − x_d to (−π, π],
// so a and c may cross ±π freely.
//
// At and near the chart singularity (the second angle within `singular_band`,
// in σ = |det E|, of its singular value) the exact E⁻¹ does not exist or is
// huge; the task then uses the regularised inverse of euler_angles.hpp: exact
// outside the band, bounded by ≈1.09/band inside, C¹, and at the singular point
// itself the row that would need 1/σ is zero. So value, J and J̇ are always
// finite (J has rank 2 at the singular point: it keeps controlling the two
// angle combinations the chart still resolves and drops the third). Inside the
// band J is no longer the derivative of x (which does not exist at σ = 0), and
// a, c individually are ill-conditioned there; switch such a chart off with a
// GatedTask (EulerSingularityGate) rather than relying on this behaviour.
//
// Scenario parameters: frame (name), sequence (one of the twelve, e.g. "ZYZ"),
// reference_orientation (R₀, default identity), singular_band (δ, default
// kDefaultEulerSingularBand = 0.01).

#include "hitrack/math/euler_angles.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

/// Euler or Tait–Bryan angles of a frame's orientation, m_i = 3 (see the
/// header comment).
class EulerTask final : public Task {
 public:
  /// Requests `frame` from `model`.
  /// @param name                   the task's name.
  /// @param model                  the robot model (n joints); the frame is requested.
  /// @param frame                  the frame whose orientation is the task.
  /// @param sequence               the chart, e.g. EulerSequence::ZYZ.
  /// @param reference_orientation  R₀, a rotation matrix (default E).
  /// @param singular_band          δ of the regularised inverse, in (0, 1).
  /// @throws std::invalid_argument for an unknown frame, a reference
  ///         orientation that is not a rotation (orthonormal within 1e−9,
  ///         determinant +1), or a band outside (0, 1).
  /// @setup
  EulerTask(std::string name, RobotModel& model, const std::string& frame, EulerSequence sequence,
            const Eigen::Matrix3d& reference_orientation = Eigen::Matrix3d::Identity(),
            double singular_band = kDefaultEulerSingularBand);

  /// "euler".
  std::string type() const override { return "euler"; }
  std::unique_ptr<Task> clone() const override;
  void update(const RobotModel& model, double t) override;
  /// As Task::difference(), for angles (rad): out_k = wrap(x_k − x_d,k) to
  /// (−π, π] for each of the three. @realtime
  void difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& xd,
                  Eigen::Ref<Eigen::VectorXd> out) const override;

  int frame() const { return frame_; }
  EulerSequence sequence() const { return sequence_; }
  const Eigen::Matrix3d& reference_orientation() const { return reference_orientation_; }
  double singular_band() const { return singular_band_; }
  /// Distance (rad) of the current second angle from the chart's singularity,
  /// after update() (euler_singularity_distance of value()).
  /// @realtime
  double singularity_distance() const;

 private:
  EulerTask(const EulerTask&) = default;
  int frame_;
  EulerSequence sequence_;
  Eigen::Matrix3d reference_orientation_;
  double singular_band_;
};

}  // namespace hitrack
