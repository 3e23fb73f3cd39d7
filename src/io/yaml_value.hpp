#pragma once
// A YAML node together with where it came from (file and key path), so that
// every setup error can say exactly which entry is wrong, what was expected and
// what was given. Private to the scenario loader (yaml-cpp is not part of the
// public interface).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

namespace hitrack::detail {

class YamlValue {
 public:
  /// `path` is the key path of `node` ("" for the document root), `file` the
  /// name used in messages.
  YamlValue(YAML::Node node, std::string path, std::shared_ptr<const std::string> file);

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  const YAML::Node& node() const { return node_; }

  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  bool is_null() const { return !node_.IsDefined() || node_.IsNull(); }
  /// A short description of what the node is, for "got ..." in messages.
  std::string describe() const;

  // ---------------------------------------------------------------- maps
  /// Throws unless this is a map.
  void require_map(const std::string& what = "a map") const;
  bool has(const std::string& key) const;
  /// The value of a required key; throws naming the key when it is missing.
  YamlValue get(const std::string& key) const;
  std::optional<YamlValue> find(const std::string& key) const;
  /// Keys in document order (throws on a duplicate key).
  std::vector<std::string> keys() const;
  /// Throws for a key not in `allowed` (typos must not pass silently).
  void allow_keys(const std::vector<std::string>& allowed) const;
  /// Throws unless exactly one of `alternatives` is present; returns it.
  std::string one_of(const std::vector<std::string>& alternatives) const;

  // ---------------------------------------------------------------- lists
  /// Throws unless this is a list (of `expected` items if expected >= 0).
  void require_sequence(int expected = -1, const std::string& what = "a list") const;
  int size() const;
  YamlValue element(int index) const;

  // ---------------------------------------------------------------- scalars
  /// A finite number.
  double number() const;
  /// A number that may be +inf (for bounds that can be switched off).
  double number_or_infinity() const;
  double positive_number() const;
  int integer() const;
  bool boolean() const;
  std::string text() const;
  /// A list of finite numbers (of `expected_size` if >= 0).
  Eigen::VectorXd vector(int expected_size = -1) const;
  /// A list of `rows` lists of `cols` finite numbers.
  Eigen::MatrixXd matrix(int rows, int cols) const;

  /// Throws ScenarioError for this node: "<file>: <path>: <message> (line L)".
  [[noreturn]] void fail(const std::string& message) const;

 private:
  YamlValue child(YAML::Node node, const std::string& key) const;
  double parse_number(bool allow_infinity, const std::string& what) const;
  // the scalar as T (yaml-cpp's conversion), or fail("expected <expected>, ...")
  template <class T>
  T scalar_as(const char* expected) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
};

/// "'a', 'b' or 'c'" (or "... and 'c'" with conjunction "and").
std::string quoted_list(const std::vector<std::string>& items,
                        const std::string& conjunction = "or");

}  // namespace hitrack::detail
