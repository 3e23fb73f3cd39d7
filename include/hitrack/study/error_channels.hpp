#pragma once
// The errors a robustness study judges a run by, evaluated at the plant's true
// state (with measurement noise the controller's own x̃ is measured, not true):
//   - with a scenario `metrics` section, the chart-free e_O, e_p, e_q of Fig. 7
//     (orientation and position of the frame against its path, and the posture
//     error ‖q − q_d‖), which are the "converged" channels;
//   - always, ‖x̃_i‖ of every task, named by the task (the converged channels
//     when there is no metrics section, as on the planar arm).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/io/scenario.hpp"
#include "hitrack/reference/frame_trajectory.hpp"

namespace hitrack {

/// The error channels of a scenario's runs (see the header comment).
class ErrorChannels {
 public:
  /// @param scenario    the scenario (kept by reference: it must outlive this).
  /// @param controller  a controller of the scenario (its stack is cloned).
  /// @param true_state  evaluate on an own model copy at the state given to
  ///                    evaluate() (needed with measurement noise); otherwise
  ///                    read the controller's model and x̃, which are the same.
  /// @setup
  ErrorChannels(const Scenario& scenario, const TrackingController& controller, bool true_state);
  /// "e_O", "e_p", "e_q" (with metrics) then the task names.
  const std::vector<std::string>& names() const { return names_; }
  /// Which channels decide convergence: the chart-free ones, or every task's.
  const std::vector<bool>& deciding() const { return deciding_; }
  /// The channels at step t, after the controller's step.
  /// @param t           time, s.
  /// @param q, qd       the plant's true state, size n each.
  /// @param controller  the controller given to the constructor.
  /// @realtime
  void evaluate(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                const TrackingController& controller);
  /// The last evaluate()'s values, in names() order.
  const Eigen::VectorXd& values() const { return values_; }

 private:
  const Scenario& scenario_;
  std::unique_ptr<RobotModel> model_;  // null: the controller's is read
  std::vector<std::unique_ptr<Task>> tasks_;
  std::vector<std::string> names_;
  std::vector<bool> deciding_;
  Eigen::VectorXd values_, error_;
  int first_task_ = 0;  // index of the first task channel
  FrameSample desired_;
};

}  // namespace hitrack
