#pragma once
// Damped inverse of a symmetric positive semi-definite k×k Gram matrix
// K = A Aᵀ, its "projector" Π = K K^#, and their exact time derivatives: the
// damped counterpart of TruncatedGramPinv, for damped least-squares inverses
// A^# = Aᵀ K^# near singularities.
//
// With K = U diag(μ) Uᵀ, K^# = U diag(f(μ)) Uᵀ and Π = U diag(μ f(μ)) Uᵀ for the
// spectral filter (variable damping only inside the band σ < ε, σ = √μ, as in
// the singularity-robust inverse of Nakamura and Hanafusa, "Inverse kinematic
// solutions with singularity robustness for robot manipulator control", ASME
// JDSMC 108, 1986, here applied per singular value):
//   f(μ) = 1/μ                                       μ ≥ ε²   (exact inverse)
//   f(μ) = 1/(μ + λ²(μ)),  λ²(μ) = λ_max²(1 − μ/ε²)    0 ≤ μ < ε²
// so that σ f(σ²) = σ/(σ² + λ²) falls to 0 at σ = 0 instead of growing like
// 1/σ: in the band K^# is (K + λ²E)⁻¹, smooth through a singular value that
// leaves or reaches zero (no cut-off: one would turn such a direction's
// appearance into a jump of d(K^#), and did, into 5e3 N m torque spikes on
// Fig. 4 (d)). f is continuous at μ = ε² (λ² = 0 there) but its slope is not
// (−(1 − λ_max²/ε²)/ε⁴ below, −1/ε⁴ above): d(K^#) jumps there, and with it
// the torque of a law that uses it ((20)/(22) on the damped hierarchy). A
// squared λ²(μ) = λ_max²(1 − μ/ε²)² would make f C¹, but damps so much less
// near the edge that the null-space baseline on Fig. 4 (d) peaked at 543 N m
// instead of 23 N m, and law (20) diverged: the classical linear form is
// kept. Negative round-off eigenvalues count as 0. rank() counts the eigenvalues above a
// round-off floor, 1e-12·max(tr K, a reference trace) (e.g. the trace of the
// task before a hierarchy's projection): directions the inverse really acts on.
// Derivatives (Daleckii–Krein): for a spectral function F(K) = U diag(F(μ)) Uᵀ,
//   Ḟ = U (D ∘ H) Uᵀ,  H = Uᵀ K̇ U,  D_ab = (F(μ_a) − F(μ_b))/(μ_a − μ_b), D_aa = F′(μ_a)
// (F′ at the mean for eigenvalues equal to round-off). With F = 1/μ on
// retained eigenvalues and 0 on the others this is TruncatedGramPinv's
// formula; it is exact wherever no eigenvalue sits on the band's edge.
// Sized once (k ≤ 8: a fixed-capacity eigensolver, no heap allocation); every
// call after the constructor allocates nothing.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace hitrack {

/// K^#, Π = K K^# and their derivatives (see the header comment).
class DampedGramInverse {
 public:
  /// @param dim          k (1 ≤ k ≤ 8), e.g. the rows m_i of a task.
  /// @param band         ε (> 0): singular values σ = √μ below it are damped.
  /// @param max_damping  λ_max (> 0): the damping λ at σ = 0.
  /// @param values_only  for a user of inverse() alone (no derivatives):
  ///                     eigenvalues below the floor get f = 0 instead of
  ///                     1/λ_max², which keeps the round-off of A ᵀu ≈ 0 on
  ///                     those directions out of Aᵀ K^# (derivatives() is then
  ///                     not that of a smooth function where one appears).
  /// @throws std::invalid_argument for k outside 1 … 8 or ε, λ_max not finite and > 0.
  /// @setup
  DampedGramInverse(int dim, double band, double max_damping, bool values_only = false);
  int dim() const { return dim_; }
  double band() const { return band_; }
  double max_damping() const { return max_damping_; }

  /// Eigen-decomposes K (k×k symmetric positive semi-definite; its lower
  /// triangle is read). A non-finite K has no direction (all f = 0).
  /// @param K                k×k.
  /// @param reference_trace  the floor is 1e-12·max(tr K, this) (≥ 0).
  /// @realtime
  void decompose(const Eigen::Ref<const Eigen::MatrixXd>& K, double reference_trace = 0.0);
  /// Eigenvalues above the round-off floor (directions K^# really acts on).
  int rank() const { return rank_; }
  /// Of those, how many are damped (σ < ε).
  int damped() const { return damped_; }
  /// Eigenvalues μ of the last decompose(), descending.
  Eigen::Ref<const Eigen::VectorXd> eigenvalues() const { return mu_.head(dim_); }

  /// K^# (k×k, symmetric).
  /// @realtime
  void inverse(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// Π = K K^# (k×k, symmetric; a projector only where nothing is damped).
  /// @realtime
  void projector(Eigen::Ref<Eigen::MatrixXd> out) const;
  /// d(K^#) and Π̇ for K̇ (k×k, symmetric).
  /// @realtime
  void derivatives(const Eigen::Ref<const Eigen::MatrixXd>& Kdot,
                   Eigen::Ref<Eigen::MatrixXd> inverse_dot,
                   Eigen::Ref<Eigen::MatrixXd> projector_dot);

  /// The filter f(μ) and its derivative, for tests and for the band edges.
  /// @realtime
  double filter(double mu) const;
  double filter_derivative(double mu) const;

 private:
  static constexpr int kCapacity = 8;
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kCapacity, kCapacity>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kCapacity, 1>;
  template <class F, class FPrime>
  void spectral_derivative(F&& f, FPrime&& f_prime, Eigen::Ref<Eigen::MatrixXd> out);

  int dim_;
  double band_, max_damping_;
  bool values_only_;
  bool finite_ = true;
  double floor_ = 0.0;
  int rank_ = 0, damped_ = 0;
  Small input_, U_, H_, X_;
  Eigen::SelfAdjointEigenSolver<Small> eig_;
  SmallVector mu_, f_, g_;
};

}  // namespace hitrack
