#include "hitrack/common/join_names.hpp"

namespace hitrack {

std::string join_names(const std::vector<std::string>& names, const std::string& separator,
                       std::size_t max_names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i == max_names) {
      out += separator + "... (" + std::to_string(names.size() - max_names) + " more)";
      break;
    }
    out += (i ? separator : "") + names[i];
  }
  return out;
}

}  // namespace hitrack
