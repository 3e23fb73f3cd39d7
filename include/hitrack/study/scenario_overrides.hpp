#pragma once
// Settings of a scenario file replaced by key path before it is loaded, for
// study variants that differ from a scenario in a few keys (a gain bound, a
// gate's source) without a second copy of the file:
//   {"stack[0].gains.max_feedback_velocity", "1.0"}, {"stack[3].source", "current"}

#include <string>
#include <utility>
#include <vector>

namespace hitrack {

/// (key path, YAML value text) pairs, applied in order.
using ScenarioOverrides = std::vector<std::pair<std::string, std::string>>;

/// The scenario text with each key path set to its value (maps gain missing
/// keys; list indices must exist).
/// @param yaml_text  the scenario file's text.
/// @param overrides  key paths such as `a.b[2].c` and YAML values.
/// @return the new text (comments are not kept).
/// @throws std::invalid_argument naming the key path for a malformed path,
///         an index past a list's end, or a path through a scalar.
/// @setup
std::string apply_overrides(const std::string& yaml_text, const ScenarioOverrides& overrides);

}  // namespace hitrack
