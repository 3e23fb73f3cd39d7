#pragma once
// Runs many trials of one scenario file on worker threads. Each worker loads
// the scenario itself (a Scenario's references are shared by its controllers,
// so one Scenario serves one thread) and takes trials in order from a shared
// counter; results come back in the order of the specs.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "hitrack/study/scenario_overrides.hpp"
#include "hitrack/study/trial.hpp"

namespace hitrack {

/// The scenario file's text with `overrides` applied (apply_overrides).
/// @param path       the scenario file.
/// @param overrides  settings replaced (may be empty: the text as it is).
/// @throws ScenarioError for an unreadable file; std::invalid_argument for an
///         override that does not fit the file.
/// @setup
std::string scenario_text(const std::string& path, const ScenarioOverrides& overrides);

/// The scenario file with `overrides` applied (apply_overrides), loaded.
/// @param path       the scenario file.
/// @param overrides  settings replaced before loading (may be empty).
/// @throws ScenarioError as load_scenario(); std::invalid_argument for an
///         override that does not fit the file.
/// @setup
Scenario load_with_overrides(const std::string& path, const ScenarioOverrides& overrides);

/// Called from the workers (serialised) after each trial with done and total.
using TrialProgress = std::function<void(std::size_t done, std::size_t total)>;

/// Runs `specs` on `scenario_path`'s scenario with `workers` threads.
/// @param scenario_path  the scenario file.
/// @param overrides      settings replaced in it before it is loaded (may be empty).
/// @param specs          the trials.
/// @param criteria       how runs are judged.
/// @param workers        threads (≥ 1; more than trials are not started).
/// @param progress       called after each trial (may be empty).
/// @return one result per spec, in order.
/// @throws ScenarioError if the scenario cannot be loaded;
///         std::invalid_argument for an override that does not fit it.
/// @setup
std::vector<TrialResult> run_trials(const std::string& scenario_path,
                                    const ScenarioOverrides& overrides,
                                    const std::vector<TrialSpec>& specs,
                                    const TrialCriteria& criteria, int workers,
                                    const TrialProgress& progress = {});

}  // namespace hitrack
