#pragma once
// Torque limits |τ_j| ≤ τ_max,j applied to the law's command, in one of two ways:
//
//   clip   each joint saturated on its own (what a drive does): simple, but the
//          clipped τ no longer realises any task's closed loop, the top one's
//          included.
//   scale  priority-preserving: τ = g + Σ_i s_i J̄_iᵀ f_i with the task shares
//          J̄_iᵀ f_i of the law (TrackingLaw::task_forces()) scaled from the
//          top down: s_1 as large as the limits allow (1 if they allow it),
//          then s_2 with what is left, and so on. In the dynamically
//          consistent hierarchy task i's share acts in the null space of the
//          tasks above it, so scaling a lower share leaves the higher tasks'
//          closed loop (21) untouched: lower priorities give way first, as
//          with the saturation in the null space of Flacco, De Luca, Khatib
//          (SNS, IROS 2012), here on torque shares rather than on task
//          velocities. What is left over limits after all shares (g alone
//          beyond them) is clipped, and reported.
// Every step reports what was done (TorqueLimitReport). apply() allocates
// nothing.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/control/stack_decomposition.hpp"

namespace hitrack {

enum class TorqueLimitMode { off, clip, scale };
/// "off", "clip" or "scale" (a static string).
/// @realtime
const char* to_string(TorqueLimitMode mode);
/// Parses "off", "clip" or "scale".
/// @param name  the mode's name, as in scenario files.
/// @throws std::invalid_argument for any other name.
/// @setup
TorqueLimitMode torque_limit_mode_from_string(const std::string& name);

/// What one apply() did.
struct TorqueLimitReport {
  /// The law's τ exceeded a limit (before anything was done).
  bool exceeded = false;
  /// max_j (|τ_law,j| − τ_max,j), > 0 when exceeded, N m.
  double excess = 0.0;
  /// scale: the first (highest-priority) level whose share was scaled below
  /// 1, 0-based; −1 if none was.
  int first_scaled_level = -1;
  /// scale: that level's factor s (1 if none).
  double first_scale = 1.0;
  /// Joints clipped (clip: every one beyond its limit; scale: those still
  /// beyond after scaling, g alone exceeding).
  int clipped_joints = 0;
};

/// Applies torque limits to τ = g + J̄ᵀ f (see the header comment).
class TorqueLimiter {
 public:
  /// @param limits  τ_max, size n, each > 0 (+inf: none).
  /// @param mode    clip or scale (off: apply() leaves τ alone).
  /// @param layout  the stack's task dimensions (for the shares of scale).
  /// @throws std::invalid_argument for a limit that is NaN or ≤ 0.
  /// @setup
  TorqueLimiter(Eigen::VectorXd limits, TorqueLimitMode mode, StackLayout layout);

  TorqueLimitMode mode() const { return mode_; }
  const Eigen::VectorXd& limits() const { return limits_; }
  /// Limits τ (in place) and reports what was done.
  /// @param g     gravity torque of this step, size n.
  /// @param jbar  J̄ of this step, m×n.
  /// @param f     the task forces of this step, size m (τ = g + J̄ᵀ f).
  /// @param tau   the law's τ on input, the limited τ on output, size n.
  /// @pre The sizes are as stated.
  /// @realtime
  const TorqueLimitReport& apply(const Eigen::VectorXd& g, const Eigen::MatrixXd& jbar,
                                 const Eigen::VectorXd& f, Eigen::Ref<Eigen::VectorXd> tau);
  /// The same for a law whose τ = base + Σ_i share_i, with the shares given
  /// (an acceleration-level law: base = g + C q̇, share_i = M Δq̈_i).
  /// @param base    size n.
  /// @param shares  n×r, column i the share of stack level i.
  /// @param tau     the law's τ on input, the limited τ on output, size n.
  /// @realtime
  const TorqueLimitReport& apply_shares(const Eigen::VectorXd& base, const Eigen::MatrixXd& shares,
                                        Eigen::Ref<Eigen::VectorXd> tau);
  /// Off or clip only, for a law without task shares.
  /// @param tau  the law's τ on input, the limited τ on output, size n.
  /// @pre mode() is not scale.
  /// @realtime
  const TorqueLimitReport& apply_clip(Eigen::Ref<Eigen::VectorXd> tau);
  const TorqueLimitReport& report() const { return report_; }
  /// scale: every level's factor s_i at the last apply() (1 for clip and off).
  const Eigen::VectorXd& scales() const { return scales_; }

 private:
  /// share_of(i, share) writes level i's share (n) into `share`.
  template <class ShareOf>
  const TorqueLimitReport& limit(const Eigen::VectorXd& base, Eigen::Ref<Eigen::VectorXd> tau,
                                 ShareOf&& share_of);
  Eigen::VectorXd limits_;
  TorqueLimitMode mode_;
  StackLayout layout_;
  TorqueLimitReport report_;
  Eigen::VectorXd scales_, base_, share_;  // r, n, n
};

}  // namespace hitrack
