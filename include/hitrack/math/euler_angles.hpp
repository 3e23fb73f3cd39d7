#pragma once
// Euler and Tait–Bryan angles: the twelve intrinsic sequences as charts of SO(3).
//
// Sequence "ijk" (axes e_i, e_j, e_k of the rotating frame, i ≠ j, j ≠ k) and
// angles φ = (a, b, c) describe
//   R(φ) = R_i(a) R_j(b) R_k(c)                     (intrinsic; = extrinsic "kji")
// Proper Euler sequences have k = i (ZYZ, ...), Tait–Bryan sequences have three
// distinct axes (XYZ, ...). Section VII of the paper uses φ_ZYZ and φ_XYZ.
//
// Angular velocity. With R_i(a) e_i = e_i, differentiating R gives the world-frame
// angular velocity ([ω]× = Ṙ Rᵀ, the same ω as FrameKinematics' angular rows):
//   ω = E(φ) φ̇,   E(φ) = [ e_i,  R_i(a) e_j,  R_i(a) R_j(b) e_k ]
//   Ė(φ, φ̇) = [ 0,  ȧ e_i × E₂,  (ȧ e_i + ḃ E₂) × E₃ ]     (E₂, E₃ its columns)
// Writing E = R_i(a) E′(b), E′ = [e_i, e_j, γ(b) e_i + σ(b) n] with a unit
// vector n ⊥ e_i, e_j:
//   proper Euler:  σ = sin b,  γ = cos b,    n = e_j × e_i
//   Tait–Bryan:    σ = cos b,  γ = ε sin b,  n = e_k,   ε = e_i·(e_j × e_k) = ±1
// so det E = ±σ(b): the chart is singular where σ(b) = 0, i.e. b ∈ {0, π} for
// proper Euler sequences and b = ±π/2 for Tait–Bryan ones, whatever a and c.
// The inverse has a closed form, w = R_i(a)ᵀ ω:
//   φ̇ = E⁻¹ ω = ( w·e_i − γ h w·n,   w·e_j,   h w·n ),   h = 1/σ(b).
//
// Regularised inverse (finite at the singularity). Near σ = 0 only the 1/σ
// factor blows up; the rate of b (w·e_j) stays well defined. The functions
// below that take a `band` δ > 0 replace h = 1/σ by
//   h_δ(σ) = 1/σ                     for |σ| ≥ δ     (exact)
//   h_δ(σ) = (2 − σ²/δ²) σ/δ²        for |σ| < δ     (odd cubic, C¹ at |σ| = δ)
// so E⁻¹ is exact outside the band, bounded (|h_δ| ≤ 1.09/δ) and continuously
// differentiable everywhere. At σ = 0 exactly h_δ = 0: the direction n that the
// chart cannot represent gets no angle rate, all of the rotation about e_i goes
// to a (matching euler_from_rotation's choice c = 0 at the singularity), and
// the task built on it keeps controlling the two angle combinations the chart
// still resolves. δ ≤ 0 selects the exact inverse (infinite at the singularity).
//
// Principal branch returned by euler_from_rotation (every R has exactly one
// such φ away from the singularity):
//   a, c ∈ (−π, π];  b ∈ [0, π] (proper Euler),  b ∈ [−π/2, π/2] (Tait–Bryan).
// The other branch, (a + π, −b, c + π) resp. (a + π, π − b, c + π), describes the
// same rotation and is never returned. At the singularity (|σ(b)| below 1e−12)
// c = 0 and a carries the whole rotation about the (then aligned) first/third axis.
//
// Everything here is allocation-free and never throws, except the string parser.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hitrack {

enum class EulerSequence {
  // Tait–Bryan (three distinct axes), singular at b = ±π/2
  XYZ,
  XZY,
  YXZ,
  YZX,
  ZXY,
  ZYX,
  // proper Euler (first axis = third axis), singular at b ∈ {0, π}
  XYX,
  XZX,
  YXY,
  YZY,
  ZXZ,
  ZYZ,
};

/// All twelve sequences, in the order of the enumeration.
inline constexpr EulerSequence kAllEulerSequences[] = {
    EulerSequence::XYZ, EulerSequence::XZY, EulerSequence::YXZ, EulerSequence::YZX,
    EulerSequence::ZXY, EulerSequence::ZYX, EulerSequence::XYX, EulerSequence::XZX,
    EulerSequence::YXY, EulerSequence::YZY, EulerSequence::ZXZ, EulerSequence::ZYZ};

/// Default width δ of the regularisation band of the inverse rate map (in σ,
/// i.e. about 0.01 rad = 0.57° of the second angle around its singular value).
inline constexpr double kDefaultEulerSingularBand = 0.01;

/// "XYZ", "ZYZ", ... (a static string).
/// @realtime
const char* to_string(EulerSequence sequence);
/// Parses "ZYZ", "zyz", ... (case-insensitive).
/// @param name  the sequence's name.
/// @throws std::invalid_argument listing the twelve valid names if `name` is
///         none of them.
/// @setup
EulerSequence euler_sequence_from_string(const std::string& name);
/// True for the six proper Euler sequences (first axis = third axis).
/// @realtime
bool is_proper_euler(EulerSequence sequence);
/// The axis indices (0 = x, 1 = y, 2 = z) of the sequence, in order.
/// @realtime
Eigen::Vector3i euler_axes(EulerSequence sequence);

/// An angle wrapped to (−π, π]. Non-finite input is returned unchanged.
/// @param angle  rad.
/// @realtime
double wrap_angle(double angle);

/// R(φ) = R_i(a) R_j(b) R_k(c).
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @realtime
Eigen::Matrix3d rotation_from_euler(EulerSequence sequence, const Eigen::Vector3d& phi);

/// The principal-branch angles of a rotation matrix (see the header comment).
/// @param sequence  the chart.
/// @param rotation  a rotation matrix.
/// @pre `rotation` is orthonormal with determinant +1 (not checked).
/// @realtime
Eigen::Vector3d euler_from_rotation(EulerSequence sequence, const Eigen::Matrix3d& rotation);

/// The principal-branch representative of φ: euler_from_rotation(R(φ)).
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @realtime
Eigen::Vector3d euler_principal(EulerSequence sequence, const Eigen::Vector3d& phi);

/// E(φ) with ω = E(φ) φ̇, ω in world coordinates.
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @realtime
Eigen::Matrix3d euler_rate_matrix(EulerSequence sequence, const Eigen::Vector3d& phi);
/// Ė(φ, φ̇), the time derivative of E along φ(t).
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @param phi_dot   φ̇, rad/s.
/// @realtime
Eigen::Matrix3d euler_rate_matrix_dot(EulerSequence sequence, const Eigen::Vector3d& phi,
                                      const Eigen::Vector3d& phi_dot);

/// E(φ)⁻¹, regularised inside |σ(b)| < band (exact for band ≤ 0).
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @param band      δ (≤ 0: exact, infinite at the singularity).
/// @realtime
Eigen::Matrix3d euler_rate_matrix_inverse(EulerSequence sequence, const Eigen::Vector3d& phi,
                                          double band = kDefaultEulerSingularBand);
/// d/dt of euler_rate_matrix_inverse along φ(t) with rate φ̇ (same band).
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @param phi_dot   φ̇, rad/s.
/// @param band      δ (≤ 0: exact).
/// @realtime
Eigen::Matrix3d euler_rate_matrix_inverse_dot(EulerSequence sequence, const Eigen::Vector3d& phi,
                                              const Eigen::Vector3d& phi_dot,
                                              double band = kDefaultEulerSingularBand);

/// E(φ)⁻¹, the rates φ̇ = E(φ)⁻¹ ω of an angular velocity ω and d(E⁻¹)/dt along
/// them: the two functions above with the trigonometry of φ done once (what a
/// task on the chart needs every step).
struct EulerRateInverse {
  Eigen::Matrix3d inverse, inverse_dot;
  Eigen::Vector3d phi_dot;
};
/// E(φ)⁻¹, φ̇ = E⁻¹ω and d(E⁻¹)/dt along that φ̇ (see EulerRateInverse).
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @param omega     ω, world coordinates, rad/s.
/// @param band      δ (≤ 0: exact).
/// @realtime
EulerRateInverse euler_rate_inverse_along(EulerSequence sequence, const Eigen::Vector3d& phi,
                                          const Eigen::Vector3d& omega,
                                          double band = kDefaultEulerSingularBand);

/// Angle rates and accelerations of an orientation trajectory with world-frame
/// angular velocity ω and acceleration ω̇:
///   φ̇ = E⁻¹ ω,   φ̈ = E⁻¹ (ω̇ − Ė(φ, φ̇) φ̇)
/// (regularised inverse with `band`). For analytic chart references.
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @param omega      ω, rad/s.
/// @param omega_dot  ω̇, rad/s².
/// @param phi_dot    output φ̇, rad/s.
/// @param phi_ddot   output φ̈, rad/s².
/// @param band       δ (≤ 0: exact).
/// @realtime
void euler_rates_from_angular(EulerSequence sequence, const Eigen::Vector3d& phi,
                              const Eigen::Vector3d& omega, const Eigen::Vector3d& omega_dot,
                              Eigen::Vector3d& phi_dot, Eigen::Vector3d& phi_ddot,
                              double band = kDefaultEulerSingularBand);

/// σ(b): sin b (proper Euler) or cos b (Tait–Bryan); |det E(φ)| = |σ(b)|.
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @realtime
double euler_singularity_measure(EulerSequence sequence, const Eigen::Vector3d& phi);
/// Angular distance (rad, in [0, π/2]) of the second angle b from the nearest
/// singular value of the chart (a multiple of π for proper Euler sequences, an
/// odd multiple of π/2 for Tait–Bryan ones). 0 at the singularity.
/// @param sequence  the chart.
/// @param phi       (a, b, c), rad.
/// @realtime
double euler_singularity_distance(EulerSequence sequence, const Eigen::Vector3d& phi);

}  // namespace hitrack
