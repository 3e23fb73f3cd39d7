#pragma once
// `hitrack model-check`: the URDF/KDL model (KdlModel) against MuJoCo's own
// reading of the same URDF (MujocoModelEvaluator), on random states inside the
// joint limits. Compared, in the base frame and the model's joint order:
//
//   M         joint-space inertia M(q)                     (mj_fullM)
//   bias      C(q, q̇) q̇ + g(q)                            (qfrc_bias)
//   gravity   g(q)                                         (qfrc_bias at q̇ = 0)
//   tip_pose  pose of the tip frame: position, and the angle of R_kdlᵀ R_mujoco
//   tip_jacobian  6×n Jacobian of the tip frame            (mj_jacBody)
//
// A third column compares the native spatial-algebra backend (NativeModel) with
// MuJoCo the same way, so that the check also covers the faster backend; a
// quantity passes when both backends are within the tolerance.
//
// Per state, the relative error of a quantity with values A (KDL) and B (MuJoCo)
// is ‖A − B‖_F / max(‖A‖_F, ‖B‖_F, floor), where floor = 1e-6 × a scale of the
// robot (m L² for M, m L (|gravity| + L v²) for torques, L for positions and
// Jacobians, with m the moving mass, L the length of the chain at q = 0 and v
// the velocity range), so that a quantity that is zero on both sides (g of a
// horizontal arm) compares as zero. For tip_pose it is the larger of the
// position's relative error and the orientation error in radians.
//
// Beyond the numbers, the report says what disagrees: links whose mass, centre
// of mass or inertia MuJoCo ended up with differs from the URDF's, settings of
// the URDF's own <mujoco><compiler> block, and which quantity points where.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hitrack {

/// Options of check_model() (the flags of `hitrack model-check`).
struct ModelCheckOptions {
  std::string urdf_path;
  std::string base = "base";
  std::string tip = "ee";
  int samples = 100;
  std::uint64_t seed = 1;
  /// A quantity fails when its largest relative error exceeds this.
  double tolerance = 1e-9;
  /// Joint velocities are drawn uniformly in [−v, v] (rad/s or m/s).
  double velocity_range = 2.0;
  /// In the base frame, m/s².
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
};

struct QuantityCheck {
  std::string name;         // "M", "bias", "gravity", "tip_pose", "tip_jacobian"
  std::string description;  // e.g. "joint-space inertia M(q)"
  double max_rel_error = 0.0;
  double max_abs_error = 0.0;
  int worst_sample = -1;  // index of the state with the largest relative error
  Eigen::VectorXd worst_q, worst_qd;
  /// The entry that differs most at the worst state, with both values.
  std::string worst_entry;
  bool passed = true;
  /// The same comparison for NativeModel against MuJoCo (largest relative error).
  double native_max_rel_error = 0.0;
  bool native_passed = true;
};

/// A chain link whose rigid-body inertia in MuJoCo differs from the URDF's.
struct InertiaDifference {
  std::string link;
  double mass_urdf = 0.0, mass_mujoco = 0.0;  // kg
  double com_difference = 0.0;                // m
  double inertia_rel_difference = 0.0;        // ‖ΔI‖_F / ‖I_urdf‖_F about the com
};

struct ModelCheckReport {
  std::string urdf, base, tip;
  std::vector<std::string> joints;
  int samples = 0;
  std::uint64_t seed = 0;
  double tolerance = 0.0;
  double velocity_range = 0.0;
  std::vector<QuantityCheck> quantities;
  std::vector<InertiaDifference> inertia_differences;
  /// Compiler attributes the URDF's own `<mujoco>` block sets.
  std::vector<std::string> urdf_compiler_attributes;
  /// What disagrees, in sentences (empty when everything passes).
  std::vector<std::string> explanations;
  /// True if every quantity passed (KdlModel and NativeModel).
  bool passed() const;
  /// The check of one quantity.
  /// @param name  "M", "bias", "gravity", "tip_pose" or "tip_jacobian".
  /// @throws std::invalid_argument for another name.
  const QuantityCheck& quantity(const std::string& name) const;
};

/// Loads both models and compares them.
/// @param options  the URDF, base and tip links, samples, seed, tolerance.
/// @throws std::invalid_argument (bad options, invalid URDF, unknown links, a
///         model MuJoCo cannot compile) or std::runtime_error (an unreadable
///         file), with a message naming the file.
/// @setup
ModelCheckReport check_model(const ModelCheckOptions& options);

/// A human-readable report (a table, the worst states, the verdict and, on
/// failure, what disagrees).
/// @param report  a report of check_model().
/// @setup
std::string format_text(const ModelCheckReport& report);
/// The report as a JSON document; `quantities.NAME.max_rel_error` per quantity.
/// @param report  a report of check_model().
/// @setup
std::string format_json(const ModelCheckReport& report);

}  // namespace hitrack
