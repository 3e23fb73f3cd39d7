#pragma once
// The files of one run: DIR/log.csv (one row per recorded step) and
// DIR/summary.json (the outcome). docs/scenarios.md lists every column and field.
//
// log.csv columns, with n joints and task i of dimension m_i (1-based names):
//   t, q1…qn, qd1…qdn, tau1…taun,
//   per task: taskI.x1…taskI.xm, taskI.xd1…taskI.xdm, taskI.error (‖x̃_i‖), taskI.rank,
//     and for gated tasks taskI.gate (the coefficient β ∈ {0, 1}),
//   with a `metrics` section: e_O, e_p, e_q (Fig. 7) and the frame's position p_x, p_y, p_z
//     and the path's pd_x, pd_y, pd_z,
//   s_norm, status (ok, degraded, singular, …), finite (1 if every number in the row is finite)
// A non-finite number is written as nan/inf and its row has finite = 0.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hitrack/io/scenario.hpp"
#include "hitrack/io/scenario_run.hpp"

namespace hitrack {

class RunRecorder {
 public:
  /// Creates DIR/log.csv (DIR must exist) and writes its header. Every
  /// `log_every`-th step is written, and always the last one.
  /// @param directory  an existing folder.
  /// @param scenario   the scenario of the run (its stack and metrics).
  /// @param log_every  ≥ 1 (smaller values count as 1).
  /// @throws std::runtime_error if the file cannot be written.
  /// @setup
  RunRecorder(const std::filesystem::path& directory, const Scenario& scenario, int log_every = 1);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// Formats the step's row; writes it if it is a `log_every`-th step.
  /// @param t           time, s.
  /// @param q, qd       the state, size n each.
  /// @param controller  the controller after its step.
  /// @setup Formats text (allocates).
  void record(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
              const TrackingController& controller);
  /// A StepObserver that calls record() (the recorder must outlive the run).
  /// @setup
  StepObserver observer();

  /// Writes a skipped last step, closes the log and writes DIR/summary.json.
  /// @param scenario  the scenario of the run.
  /// @param outcome   the run's outcome.
  /// @throws std::runtime_error if log.csv or summary.json cannot be written.
  /// @setup
  void finish(const Scenario& scenario, const RunOutcome& outcome);

  const std::vector<std::string>& columns() const { return columns_; }
  long rows_written() const { return rows_written_; }

 private:
  void write_pending();

  std::filesystem::path directory_;
  std::FILE* log_ = nullptr;
  std::vector<std::string> columns_;
  std::vector<bool> gated_;               // per task: it has a `taskI.gate` column
  const MetricsSpec* metrics_ = nullptr;  // the scenario's, if it has a `metrics` section
  int log_every_;
  long steps_seen_ = 0, rows_written_ = 0;
  std::string pending_;  // the formatted row of the last step
  bool pending_written_ = true;
};

/// summary.json's text for a finished run.
/// @param scenario  the scenario of the run.
/// @param outcome   the run's outcome.
/// @setup
std::string summary_json(const Scenario& scenario, const RunOutcome& outcome);

}  // namespace hitrack
