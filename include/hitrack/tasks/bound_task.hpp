#pragma once
// Inequality task: bounds x_lo ≤ x ≤ x_hi on the coordinates of an inner task
// (joint limits: the inner task is a JointTask), as rows of a hierarchical
// active set.
//
//   row a inactive:  J_a = 0, J̇_a = 0         (no degrees of freedom taken)
//   row a active:    J_a = J_inner,a, with its own reference x_d,a(t): a
//                    braking profile that brings x_a to rest at the stop point
//                    x_hi − δ (x_lo + δ), δ = stop_margin
//
// Why an active set and not a smooth activation. In this hierarchy a task
// takes degrees of freedom through J̄_i = J_i P_{i−1} and the truncated WMPI:
// scaling a row of J by an activation factor h ∈ (0, 1] leaves J̄⁺ and Π
// unchanged as soon as the singular value passes ε (the pseudo-inverse undoes
// the scaling), so a smooth activation would need a different inverse
// (Mansard, Khatib, Kheddar, T-RO 2009). An inactive row with J_a = 0, on the
// other hand, is exactly what the hierarchy already handles: its singular value
// is 0, it is truncated, it takes no rank, and the tasks below keep its
// freedom (Proposition 3, the same mechanism as a gated-off chart). The
// discontinuity is then in the switch, and the activation rule makes it
// small: a row is switched on with a reference that starts at the row's
// current value, velocity and (predicted) acceleration, so x̃_a = 0 and
// s_a = 0 at the switch and the joint keeps, at that instant, the acceleration
// the rest of the stack was giving it.
//
// The rule, for an upper bound (a lower one is its mirror image):
//   activation: ẋ_a > 0 and x_a + ẋ_a²/(2 a_b) ≥ x_hi − δ (the joint, braked
//     at a_b = braking_acceleration, would pass the stop point), or x_a > x_hi.
//     The reference is the quintic from (x_a, ẋ_a, ẍ_free,a) to rest at
//     x_hi − δ over T = 2 (x_hi − δ − x_a)/ẋ_a (shortened, down to
//     min_braking_time, while the profile would pass the stop point;
//     max_braking_time at most), then holds. A row switched on at or past
//     its stop point (inside the margin, beyond the bound, or at rest) turns
//     back over T = √(5.78 |Δ|/a_b) + 2 ẋ_a/a_b, the quintic's peak
//     acceleration being about a_b, shortened only while it would pass the
//     bound.
//   release: once the profile has come to its hold, inside the bounds, the
//     rest of the stack would pull the coordinate away:
//     ẍ_free,a < −release_acceleration and ẋ_a ≤ release_velocity, where
//     ẍ_free = J_inner q̈_free + J̇_inner q̇ and q̈_free is the acceleration the
//     same stack without any bound row would command (the controller computes
//     it, see TrackingController; with several rows active at once, q̈_free
//     has all of them off, so a row's test also ignores the others' hold).
//     Releasing at the sign change of ẍ_free
//     from a rest at the stop point is what keeps the torque continuous
//     there, and the two thresholds are the hysteresis: after a release the
//     coordinate moves away (ẋ_a < 0) and the activation rule, which needs
//     ẋ_a > 0, cannot switch it on again until the stack turns back. Against
//     measurement noise at the stop point (where a release happens, and
//     where a noisy ẋ_a changes sign), a released row switches on again only
//     at x_hi − δ/2 until it has been 2δ away from the bound.
// This is the hierarchical active set of the inequality-task literature
// (Kanoun, Lamiraux, Wieber, T-RO 2011; Escande, Mansard, Wieber, IJRR 2014),
// with the release test of the multiplier replaced by the free acceleration:
// in the dynamically consistent hierarchy the lower tasks act in the null
// space of the bound rows, so the bound rows' own force says nothing about
// whether the rest of the stack pushes into the bound.
//
// The task's reference is its own (hold_reference()): the stack entry of a
// BoundTask has no Reference. Record for logs: activation and release counts,
// last switch time, and the margin min(x − x_lo, x_hi − x) per row with its
// running minimum (negative: the bound was crossed).

#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "hitrack/tasks/task.hpp"

namespace hitrack {

/// The parameters of the activation rule (see the header comment), in the
/// inner task's units (rad, m) and seconds.
struct BoundSettings {
  /// δ ≥ 0: an active row is brought to rest at x_hi − δ (x_lo + δ).
  double stop_margin = 0.02;
  /// a_b > 0: the deceleration the activation rule plans with.
  double braking_acceleration = 5.0;
  /// ≥ 0: release when the free acceleration points away by more than this.
  double release_acceleration = 0.0;
  /// ≥ 0: ... and the velocity towards the bound is at most this.
  double release_velocity = 1e-3;
  /// 0 < min ≤ max: the braking profile's duration bounds.
  double min_braking_time = 0.05;
  double max_braking_time = 2.0;
};

/// Bounds on the coordinates of an inner task, as an active set of rows (see
/// the header comment). The accessors are real-time safe.
class BoundTask final : public Task {
 public:
  /// @param name      the task's name.
  /// @param inner     the bounded coordinates, m_i rows on n joints; not null
  ///                  (owned, deep-copied by clone()).
  /// @param lower     x_lo, size m_i (−inf: no lower bound on that row).
  /// @param upper     x_hi, size m_i (+inf: none); x_lo < x_hi where both are
  ///                  finite, and x_hi − x_lo > 2 δ.
  /// @param settings  the activation rule's parameters.
  /// @throws std::invalid_argument for a null inner task, bounds of the wrong
  ///         size, NaN, x_lo ≥ x_hi − 2δ, a row with no bound at all, or
  ///         settings out of range.
  /// @setup
  BoundTask(std::string name, std::unique_ptr<Task> inner, Eigen::VectorXd lower,
            Eigen::VectorXd upper, BoundSettings settings = {});

  /// "bounds".
  std::string type() const override { return "bounds"; }
  /// @setup
  std::unique_ptr<Task> clone() const override;
  /// Updates the inner task, the rate ẋ = J_inner q̇, the margins and which
  /// rows are due to activate; writes x (all rows) and J, J̇ (active rows; the
  /// others zero). The active set itself changes only in update_active_set().
  /// @realtime As long as the inner task is.
  void update(const RobotModel& model, double t) override;
  /// x ⊖ x_d of the inner task on active rows, 0 on the others. @realtime
  void difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& xd,
                  Eigen::Ref<Eigen::VectorXd> out) const override;

  /// True if the last update() found an active row or a row due to activate:
  /// then update_active_set() needs the free acceleration.
  /// @realtime
  bool needs_free_motion() const { return needs_free_motion_; }
  /// Applies the rule at time t (see the header comment) and rewrites J, J̇.
  /// @param t         the time of the last update(), s.
  /// @param qdd_free  q̈ the stack would command without bound rows, size n;
  ///                  empty if it could not be computed (then rows due
  ///                  activate with ẍ_d = 0 and none is released).
  /// @return the number of rows switched (on or off) by this call.
  /// @pre update() has run at this state.
  /// @realtime
  int update_active_set(double t, const Eigen::Ref<const Eigen::VectorXd>& qdd_free);
  /// The task's own reference at t: the braking profile (then the hold) on
  /// active rows; x_d = x, ẋ_d = ẍ_d = 0 on inactive rows (whose error is 0).
  /// @param t    time, s.
  /// @param x, xd, xdd  outputs, size m_i.
  /// @realtime
  void hold_reference(double t, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> xd,
                      Eigen::Ref<Eigen::VectorXd> xdd) const;

  const Task& inner() const { return *inner_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const BoundSettings& settings() const { return settings_; }
  /// Whether row a is active.
  bool active(int row) const { return rows_[row].side != 0; }
  /// Number of active rows.
  int active_count() const;
  /// Activations and releases since construction (or reset_record()).
  int activations() const { return activations_; }
  int releases() const { return releases_; }
  /// Time of the last switch (NaN: none yet).
  double last_switch_time() const { return last_switch_time_; }
  /// Per row, min(x − x_lo, x_hi − x) at the last update (negative: outside).
  const Eigen::VectorXd& margin() const { return margin_; }
  /// The smallest margin of any row over all updates since construction or
  /// reset_record() (+inf before the first).
  double min_margin() const { return min_margin_; }
  /// Forget the counts and the running minimum (not the active set).
  /// @realtime
  void reset_record();
  /// Switch every row off and forget its profile (TrackingController does it
  /// when the task is switched off, so that it starts afresh when on again).
  /// @realtime
  void reset_active_set();

 private:
  BoundTask(const BoundTask& other);
  // One row's braking profile: a quintic in τ = (t − t0)/T, then the hold.
  struct Row {
    int side = 0;  // 0 inactive, +1 held below x_hi, −1 held above x_lo
    double t0 = 0.0, duration = 1.0;
    double c[6] = {0, 0, 0, 0, 0, 0};
    bool due = false;            // the activation rule holds at the last update
    bool released_near = false;  // released, not yet 2δ away from the bound
  };
  void activate(int row, double t, double acceleration);
  void write_rows();

  std::unique_ptr<Task> inner_;
  Eigen::VectorXd lower_, upper_;
  BoundSettings settings_;
  std::vector<Row> rows_;
  Eigen::VectorXd rate_, bias_, free_acceleration_, margin_;  // ẋ, J̇q̇, ẍ_free, margins
  bool needs_free_motion_ = false;
  int activations_ = 0, releases_ = 0;
  double last_switch_time_ = std::numeric_limits<double>::quiet_NaN();
  double min_margin_ = std::numeric_limits<double>::infinity();
};

}  // namespace hitrack
