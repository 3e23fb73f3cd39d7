#pragma once
// The robustness envelope of docs/robustness.md, items 1–5: which trials make
// up each study, and how their results are condensed into tables.
//
//   basin          random starts around q_d(0) (start_sampler.hpp): fig4d with
//                  Euler at 1 ms and with RK4 at 0.1 ms (controller and plant
//                  at 10 kHz, which separates the sampling from the law), and
//                  fig6 on MuJoCo;
//   mismatch       MuJoCo's inertial parameters perturbed by ±p and up to 1 cm
//                  of centre-of-mass shift, and joint damping and friction the
//                  model lacks (fig6_mujoco, fig4d_mujoco);
//   delay_noise    τ applied one and two periods late, measurement noise;
//   torque_limits  the plant saturates τ at the URDF's effort limits, from
//                  0.5 rad offsets (fig6_mujoco);
//   pushes         20 N on the tool for 0.2 s in x, y, z during the circle.
//
// A group is one table: one scenario file and its trials, in cells.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hitrack/study/scenario_overrides.hpp"
#include "hitrack/study/trial.hpp"

namespace hitrack {

/// Study sizes and settings (the defaults are the full study).
struct RobustnessOptions {
  /// Which studies: any of "basin", "mismatch", "delay_noise", "torque_limits", "pushes".
  std::vector<std::string> studies{"basin", "mismatch", "delay_noise", "torque_limits", "pushes"};
  /// Starts per cell: fig4d has 12 cells (6 amplitudes × q̇(0) at rest or
  /// random), fig6 has 4.
  int fig4d_starts_per_cell = 834;
  int fig4d_rk4_starts_per_cell = 834;
  int fig6_starts_per_cell = 250;
  /// Samples per mismatch level p > 0 (p = 0 is the nominal run, once).
  int mismatch_samples = 20;
  /// Seeds per noise cell, and random starts of the torque-limit study.
  int noise_seeds = 5;
  int torque_limit_starts = 10;
  std::uint64_t seed = 1;
  TrialCriteria criteria;
};

/// One table: the trials of one scenario file.
struct StudyGroup {
  /// e.g. "basin_fig4d_euler"; also the name of its CSV file.
  std::string id;
  std::string study;
  /// What the table shows, one line.
  std::string title;
  /// Relative to the data folder, e.g. "scenarios/fig4d.yaml".
  std::string scenario;
  std::vector<TrialSpec> specs;
  /// Settings of the scenario replaced for the whole group (a variant of the
  /// scenario, e.g. a bounded feedback velocity); empty for the file as it is.
  ScenarioOverrides overrides{};
  /// q_d(0), around which basin starts are drawn (empty for other studies).
  Eigen::VectorXd reference_q{};
};

/// The studies' groups and their trials.
/// @param data_directory  the folder with scenarios/ and robots/.
/// @param options         sizes, seed, which studies.
/// @throws std::invalid_argument for an unknown study name; ScenarioError if
///         a scenario cannot be loaded (its q_d(0) and limits are needed).
/// @setup
std::vector<StudyGroup> robustness_groups(const std::string& data_directory,
                                          const RobustnessOptions& options);

/// A group's results condensed per cell: count, converged count and fraction,
/// time to converge and max |τ| (median, max), stop reasons, per channel the
/// worst max-after-settle and push figures, saturation.
/// @param group    the group.
/// @param results  its trials' results, in order.
/// @setup
nlohmann::json summarise_group(const StudyGroup& group, const std::vector<TrialResult>& results);

/// One CSV row per trial (spec, outcome, per channel figures), with a header.
/// @param results  a group's results (all of one scenario: the same channels).
/// @setup
std::string trials_csv(const std::vector<TrialResult>& results);

/// The Markdown tables of the summary (one section per group).
/// @param summary  {"groups": [summarise_group(...), ...], ...}.
/// @setup
std::string robustness_markdown(const nlohmann::json& summary);

}  // namespace hitrack
