#pragma once
// A chart that is switched on and off by a validity rule: the task decorator
// behind β φ_ZYZ and b (p_x − p_x0) of Section VII.
//
//   x = β x_inner,  J = β J_inner,  J̇ = β J̇_inner,   β ∈ {0, 1} from a GateRule
//
// Why this works with the hierarchy. A gated-off task has J = 0, hence
// J̄ = J P = 0 and J̄⁺ = 0 (rank 0 under any threshold): by Proposition 3 it is
// simply absent, the tasks below it get its degrees of freedom, and Theorem 2
// (each J̄_i zero or nonsingular) is what the gate establishes for a chart near
// its singularity. J̇ is the derivative away from the switching instants; at a
// switch J jumps (the paper notes that τ need not be continuous there).
//
// Error of a gated-off task. The controller forms x̃ = x ⊖ x_d with
// difference(). Here difference() returns 0 while the gate is off (and the
// inner chart's difference while it is on), whatever reference the stack gives
// the task, so the references need no gating of their own. The recommended
// stack reference is the inner chart's ungated one (x_d = φ_d even while off,
// which is what a log should show). A TaskMappedReference of this GatedTask
// also works for the sources desired and both: its copy reads the same signal
// reference, so it is off exactly when this task is. (With source current the
// copy would gate at q_d: while the robot's chart is on and its reference's is
// off, x_d = 0 and the error would be wrong; use the ungated reference there.)
// Either way the remaining reference terms are harmless while off: with
// J_i = 0 the i-th block row and column of T are those of the identity and
// Π_i = 0, so ẋ_d,i and ẍ_d,i reach neither v_d nor v̇_r of any task.
//
// Which state the rule reads (GateSource):
//   desired (default): the signal is x_d(t) of a Reference of the (ungated)
//     signal chart, evaluated at the update's t. The desired trajectory is
//     smooth and known in advance, so the switching times follow from it alone,
//     do not depend on the tracking error, and cannot chatter when the robot
//     lingers near a threshold. With a tracking error smaller than the margin
//     the robot is in the chart whenever its reference is, and the chart is on
//     exactly when its reference is well defined, so x ⊖ x_d compares two
//     points of the same valid chart.
//   current: the signal is the current value of the signal chart (the inner
//     task itself, or a separate signal task). This is what a chart's validity
//     literally means, and needs no reference, but the switching times move
//     with the tracking error and can chatter; when the robot is valid and its
//     reference is not, the chart's reference may be ill-defined (a, c of Euler
//     angles near the singularity).
//   both: on only when both the current and the desired signal are valid; the
//     most conservative (the error always compares two valid chart points).
//
// The signal chart. By default the rule reads the inner task's value. A rule
// whose signal is not the inner task's value (the quadrant rule needs both
// circle coordinates while x₄ has one) is given a separate `current_signal`
// task (e.g. a "circle_xy" CircleCoordinateTask) and/or a `desired_signal`
// reference of that chart. The desired-signal reference must give the UNGATED
// chart value, e.g. TaskMappedReference(model, inner-or-signal task, q_d) or an
// analytic reference of the chart coordinates, never a reference derived from
// this GatedTask (its value is 0 while off; deriving it from this very object
// would also make every evaluation recurse).
//
// Switch record, for logs and summaries: coefficient() of the last update; the
// first update only sets it, every later change is a switch, counted in
// switch_count(), with the time t, the new coefficient and the signal at the
// last switch.
//
// Ownership and clone(): the inner and signal tasks are owned and deep-copied;
// the rule and the desired-signal reference are shared (a reference evaluated
// twice at the same t gives the same value).
//
// Scenario parameters: inner (a task entry), rule (euler_singularity |
// circle_quadrant, with their parameters, see gate_rules.hpp), source (desired
// | current | both, default desired), signal_task (a task entry; default: the
// inner task), signal_reference (for desired/both: a reference of the signal
// chart, e.g. mapped from the scenario's q_d through the signal task).

#include <memory>

#include "hitrack/reference/reference.hpp"
#include "hitrack/tasks/gate_rules.hpp"
#include "hitrack/tasks/task.hpp"

namespace hitrack {

enum class GateSource { current, desired, both };
/// "current", "desired" or "both" (a static string).
/// @realtime
const char* to_string(GateSource source);
/// Parses "current", "desired" or "both".
/// @param name  the source's name, as in scenario files.
/// @throws std::invalid_argument for any other name.
/// @setup
GateSource gate_source_from_string(const std::string& name);

/// A task switched on and off by a GateRule: x = β x_inner (see the header
/// comment). The accessors are real-time safe.
class GatedTask final : public Task {
 public:
  /// Ownership: `inner` and `current_signal` are owned (and deep-copied by
  /// clone()); `rule` and `desired_signal` are shared.
  /// @param name            the task's name.
  /// @param inner           the chart, m_i rows on n joints; not null.
  /// @param rule            the validity rule; not null.
  /// @param source          which signal the rule reads.
  /// @param desired_signal  a reference of the UNGATED signal chart: required
  ///                        for desired/both, forbidden for current.
  /// @param current_signal  optional task whose value is the current signal
  ///                        (default: the inner task); forbidden for desired.
  /// @throws std::invalid_argument for a null inner task or rule, a missing or
  ///         superfluous signal source, a signal size the rule does not accept,
  ///         current and desired signals of different sizes, a signal task
  ///         built for another number of joints, or an EulerSingularityGate
  ///         whose sequence is not that of the EulerTask it reads.
  /// @setup
  GatedTask(std::string name, std::unique_ptr<Task> inner, std::shared_ptr<const GateRule> rule,
            GateSource source = GateSource::desired,
            std::shared_ptr<Reference> desired_signal = nullptr,
            std::unique_ptr<Task> current_signal = nullptr);

  /// "gated".
  std::string type() const override { return "gated"; }
  /// Deep copy of the inner and signal tasks; rule and desired-signal reference
  /// shared; the switch record copied.
  /// @setup
  std::unique_ptr<Task> clone() const override;
  /// Updates the inner (and signal) task, evaluates the desired-signal
  /// reference at t and the rule, writes β·(x, J, J̇) and records a switch.
  /// @param model  the model the tasks were built on, updated at (q, q̇).
  /// @param t      time, s (the desired signal is read at t).
  /// @pre `model` has the frames the inner and signal tasks requested.
  /// @realtime As long as the inner task, the signal task, the reference and
  ///           the rule are (those of this library are).
  void update(const RobotModel& model, double t) override;
  /// As Task::difference(): 0 while gated off; the inner task's x ⊖ x_d while
  /// on. @realtime
  void difference(const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& xd,
                  Eigen::Ref<Eigen::VectorXd> out) const override;

  const Task& inner() const { return *inner_; }
  const GateRule& rule() const { return *rule_; }
  GateSource source() const { return source_; }

  /// β of the last update (0 before the first).
  double coefficient() const { return coefficient_; }
  /// True once update() has run.
  bool initialised() const { return initialised_; }
  /// Number of changes of β after the first update.
  int switch_count() const { return switch_count_; }
  /// Time, new β and signal (current, or desired for source desired) of the
  /// last switch; NaN, 0 and a zero vector while there has been none.
  double last_switch_time() const { return last_switch_time_; }
  double last_switch_coefficient() const { return last_switch_coefficient_; }
  const Eigen::VectorXd& last_switch_signal() const { return last_switch_signal_; }
  /// The signals read by the last update (a source that is not used stays 0).
  const Eigen::VectorXd& current_signal() const { return current_signal_value_; }
  const Eigen::VectorXd& desired_signal() const { return desired_signal_value_; }
  /// The reference the desired signal is read from (null for the current source).
  const std::shared_ptr<Reference>& desired_signal_reference() const { return desired_signal_; }
  /// Forget the switch record (not the coefficient): the next update counts
  /// from the current β.
  /// @realtime
  void reset_switch_record();

 private:
  GatedTask(const GatedTask& other);
  const Task& signal_task() const { return signal_task_ ? *signal_task_ : *inner_; }

  std::unique_ptr<Task> inner_;
  std::shared_ptr<const GateRule> rule_;
  GateSource source_;
  std::shared_ptr<Reference> desired_signal_;
  std::unique_ptr<Task> signal_task_;  // null: the inner task is the signal

  double coefficient_ = 0.0;
  bool initialised_ = false;
  int switch_count_ = 0;
  double last_switch_time_;
  double last_switch_coefficient_ = 0.0;
  // workspace, sized at construction
  Eigen::VectorXd current_signal_value_, desired_signal_value_;
  Eigen::VectorXd desired_signal_rate_, desired_signal_acceleration_;
  Eigen::VectorXd last_switch_signal_;
};

}  // namespace hitrack
