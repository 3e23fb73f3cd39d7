#include "hitrack/study/scenario_overrides.hpp"

#include <cctype>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace hitrack {

namespace {

// One step of a key path: a map key or a list index.
struct PathStep {
  std::string key;
  int index = -1;
};

std::vector<PathStep> parse_path(const std::string& path) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  auto fail = [&] { throw std::invalid_argument("malformed key path '" + path + "'"); };
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) fail();
      for (std::size_t k = i + 1; k < close; ++k)
        if (!std::isdigit(static_cast<unsigned char>(path[k]))) fail();
      steps.push_back({"", std::stoi(path.substr(i + 1, close - i - 1))});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    std::size_t end = path.find_first_of(".[", i);
    if (end == std::string::npos) end = path.size();
    if (end == i) fail();
    steps.push_back({path.substr(i, end - i), -1});
    i = end;
    if (i < path.size() && path[i] == '.') {
      ++i;
      if (i == path.size()) fail();
    }
  }
  if (steps.empty()) fail();
  return steps;
}

}  // namespace

std::string apply_overrides(const std::string& yaml_text, const ScenarioOverrides& overrides) {
  if (overrides.empty()) return yaml_text;
  YAML::Node root = YAML::Load(yaml_text);
  for (const auto& [path, value] : overrides) {
    const std::vector<PathStep> steps = parse_path(path);
    // yaml-cpp nodes are handles: a child reached through missing map keys is
    // created when the value is assigned at the end of the path
    std::vector<YAML::Node> chain{root};
    for (std::size_t s = 0; s + 1 < steps.size(); ++s) {
      YAML::Node parent = chain.back();
      YAML::Node child;
      if (steps[s].index >= 0) {
        if (!parent.IsSequence() || steps[s].index >= static_cast<int>(parent.size()))
          throw std::invalid_argument("key path '" + path + "': no list element [" +
                                      std::to_string(steps[s].index) + "]");
        child = parent[steps[s].index];
      } else {
        if (parent.IsScalar())
          throw std::invalid_argument("key path '" + path + "': '" + steps[s].key +
                                      "' is under a scalar");
        child = parent[steps[s].key];
      }
      chain.push_back(child);
    }
    YAML::Node parent = chain.back();
    const PathStep& last = steps.back();
    const YAML::Node parsed = YAML::Load(value);
    if (last.index >= 0) {
      if (!parent.IsSequence() || last.index >= static_cast<int>(parent.size()))
        throw std::invalid_argument("key path '" + path + "': no list element [" +
                                    std::to_string(last.index) + "]");
      parent[last.index] = parsed;
    } else {
      if (parent.IsScalar())
        throw std::invalid_argument("key path '" + path + "': '" + last.key +
                                    "' is under a scalar");
      parent[last.key] = parsed;
    }
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace hitrack
