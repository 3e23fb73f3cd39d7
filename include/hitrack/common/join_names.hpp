#pragma once
// Lists of names in messages (links, joints, attributes): one wording everywhere.

#include <cstddef>
#include <string>
#include <vector>

namespace hitrack {

/// Names joined by `separator`, at most `max_names` of them (then "... (k more)"),
/// so that a message about a large model stays readable.
std::string join_names(const std::vector<std::string>& names, const std::string& separator = ", ",
                       std::size_t max_names = 40);

}  // namespace hitrack
