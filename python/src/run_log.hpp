#pragma once
// A run's log in memory, for Python: the rows the CLI writes to log.csv
// (io/run_recorder.hpp), kept as numbers and handed over as numpy arrays.
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <Eigen/Core>

#include "hitrack/control/controller.hpp"

namespace hitrack::python {

class RunLog {
 public:
  /// Keeps every `log_every`-th step and the last one.
  /// @throws ValueError for log_every < 1.
  explicit RunLog(int log_every);
  /// The step at t, computed from (q, q̇) (a simulator observer).
  void record(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
              const TrackingController& controller);
  /// {"t": (N,), "q", "qd", "tau": (N, n), "x", "x_desired", "error": (N, m),
  ///  "error_norm": (N, r), "ranks": (N, r) int, "gate": (N, r) (NaN for tasks
  ///  that are not gated), "s_norm": (N,), "status": (N,) int (StepStatus)};
  /// also the layout: "task_names", "task_dims", "joint_names" (lists).
  pybind11::dict arrays() const;

 private:
  void append_row();

  int every_;
  long seen_ = 0;
  bool last_appended_ = true;
  int n_ = -1, m_ = 0, r_ = 0;
  std::vector<std::string> task_names_, joint_names_;
  std::vector<int> task_dims_;
  // the current step's row: t | q | q̇ | τ | x | x_d | x̃ | ‖x̃_i‖ | rank_i | β_i | ‖s‖ | status
  std::vector<double> row_;
  std::vector<double> rows_;  // appended rows, row-major
};

}  // namespace hitrack::python
