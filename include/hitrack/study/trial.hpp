#pragma once
// One run of a robustness study: a scenario with some of its settings replaced
// (the initial state, the integration, the loop's disturbances, the plant's
// model errors), judged by the error channels (error_channels.hpp):
//   - converged: the run completed and every deciding channel stayed below the
//     tolerance over the final window [T − final_window, T];
//   - time to converge: the first t after which every deciding channel stays
//     below the tolerance to the end of the run;
//   - per channel: the largest value from the settle time on, the final value,
//     and, for a push, the peak from its start and the recovery time (from its
//     end until the channel is back below the tolerance for good).
// A trial can be written back as a scenario file that reproduces it (failures
// are kept that way).

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hitrack/io/scenario.hpp"
#include "hitrack/sim/loop_disturbances.hpp"
#include "hitrack/sim/mujoco_model.hpp"

namespace hitrack {

/// What a trial changes in its scenario (unset: the scenario's own).
struct TrialSpec {
  /// The study and the cell of its table the trial belongs to, and its index.
  std::string study, cell;
  int index = 0;
  /// Named parameters of the cell, as table columns (e.g. amplitude, p).
  std::map<std::string, double> parameters;

  std::optional<Eigen::VectorXd> q0, qd0;
  std::optional<Integrator> integrator;
  std::optional<double> dt;
  /// Replaces the scenario's loop disturbances.
  std::optional<LoopDisturbances> disturbances;
  /// Replace the scenario's MuJoCo inertial errors, joint damping and friction.
  std::optional<InertialPerturbation> inertial_error;
  std::optional<Eigen::VectorXd> joint_damping, joint_friction;
};

/// How runs are judged.
struct TrialCriteria {
  /// Bound on every deciding channel (rad, m), the 1e-3 of docs/robustness.md.
  double tolerance = 1e-3;
  /// The final window over which the bound must hold, s.
  double final_window = 1.0;
  /// From when the "max after settle" figures are taken, s.
  double settle_time = 3.0;
};

/// One channel's figures over a run (NaN where the run did not reach them).
struct ChannelFigures {
  double max_after_settle = std::numeric_limits<double>::quiet_NaN();
  double final = std::numeric_limits<double>::quiet_NaN();
  /// The value at the settle time (e.g. e_p at 3 s tells the antipode of Fig. 6).
  double at_settle = std::numeric_limits<double>::quiet_NaN();
  /// Largest value from the first push's start on (NaN without a push).
  double push_peak = std::numeric_limits<double>::quiet_NaN();
  /// From the first push's end until the value stays below the tolerance (0
  /// if it never exceeded it after the end; +inf if it did not come back).
  double push_recovery = std::numeric_limits<double>::quiet_NaN();
};

struct TrialResult {
  TrialSpec spec;
  /// The time step the trial ran at, s.
  double dt = 0.0;
  SimulationResult simulation;
  bool converged = false;
  /// +inf when the deciding channels did not settle below the tolerance.
  double time_to_converge = std::numeric_limits<double>::infinity();
  std::vector<std::string> channels;
  /// Per channel, whether it decides convergence (ErrorChannels::deciding()).
  std::vector<bool> deciding;
  std::vector<ChannelFigures> figures;  // per channel
  /// Any exception text (the trial could not be built); empty otherwise.
  std::string error;
};

/// The scenario with the trial's replacements.
/// @param base  the loaded scenario.
/// @param spec  what to replace.
/// @throws std::invalid_argument for a q0/qd0 not of size n.
/// @setup
Scenario apply_trial(const Scenario& base, const TrialSpec& spec);

/// Runs the trial on a fresh controller and plant of apply_trial(base, spec).
/// @param base      the loaded scenario.
/// @param spec      the trial.
/// @param criteria  tolerance, windows.
/// @return the figures; a trial that cannot be built has `error` set.
/// @setup An offline run.
TrialResult run_trial(const Scenario& base, const TrialSpec& spec, const TrialCriteria& criteria);

/// The scenario file's text with the trial's replacements written in, named
/// `name`: loading it and running it reproduces the trial.
/// @param base_yaml  the scenario file's text.
/// @param spec       the trial.
/// @param name       the new scenario name.
/// @param comment    a comment put at the top (e.g. why it is kept), may be empty.
/// @param urdf       replaces `robot.urdf` if not empty (the path relative to
///                   where the file is written).
/// @throws std::invalid_argument if the text is not a YAML map.
/// @setup
std::string trial_yaml(const std::string& base_yaml, const TrialSpec& spec, const std::string& name,
                       const std::string& comment, const std::string& urdf = "");

}  // namespace hitrack
