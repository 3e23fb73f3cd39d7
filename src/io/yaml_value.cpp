#include "yaml_value.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "hitrack/io/scenario.hpp"

namespace hitrack::detail {

namespace {
// Long scalars are cut in messages so that one line stays readable.
std::string shorten(const std::string& s) { return s.size() <= 40 ? s : s.substr(0, 37) + "..."; }
}  // namespace

std::string quoted_list(const std::vector<std::string>& items, const std::string& conjunction) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? " " + conjunction + " " : ", ";
    out += "'" + items[i] + "'";
  }
  return out;
}

YamlValue::YamlValue(YAML::Node node, std::string path, std::shared_ptr<const std::string> file)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {}

std::string YamlValue::describe() const {
  if (is_null()) return "nothing (null)";
  if (node_.IsScalar()) return "'" + shorten(node_.Scalar()) + "'";
  if (node_.IsSequence()) {
    const size_t n = node_.size();
    return "a list of " + std::to_string(n) + (n == 1 ? " item" : " items");
  }
  if (node_.IsMap()) {
    std::vector<std::string> k;
    for (const auto& kv : node_) k.push_back(kv.first.as<std::string>(""));
    return "a map with keys " + quoted_list(k, "and");
  }
  return "an unknown YAML node";
}

void YamlValue::fail(const std::string& message) const {
  std::string m = message;
  const YAML::Mark mark = node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark();
  if (mark.line >= 0) m += " (line " + std::to_string(mark.line + 1) + ")";
  throw ScenarioError(*file_, path_, m);
}

YamlValue YamlValue::child(YAML::Node node, const std::string& key) const {
  return YamlValue(std::move(node), path_.empty() ? key : path_ + "." + key, file_);
}

void YamlValue::require_map(const std::string& what) const {
  if (!node_.IsMap()) fail("expected " + what + ", got " + describe());
}

bool YamlValue::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

YamlValue YamlValue::get(const std::string& key) const {
  require_map();
  const YAML::Node n = node_[key];
  if (!n.IsDefined()) {
    // report at the missing key's own path, with the map's line
    std::string m = "missing (this key is required)";
    const YAML::Mark mark = node_.Mark();
    if (mark.line >= 0) m += " (in the map at line " + std::to_string(mark.line + 1) + ")";
    throw ScenarioError(*file_, path_.empty() ? key : path_ + "." + key, m);
  }
  return child(n, key);
}

std::optional<YamlValue> YamlValue::find(const std::string& key) const {
  require_map();
  const YAML::Node n = node_[key];
  if (!n.IsDefined()) return std::nullopt;
  return child(n, key);
}

std::vector<std::string> YamlValue::keys() const {
  require_map();
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar())
      YamlValue(kv.first, path_, file_)
          .fail("expected a key name, got " + YamlValue(kv.first, path_, file_).describe());
    const std::string k = kv.first.Scalar();
    if (!seen.insert(k).second) child(kv.second, k).fail("this key appears twice");
    out.push_back(k);
  }
  return out;
}

void YamlValue::allow_keys(const std::vector<std::string>& allowed) const {
  for (const std::string& k : keys()) {
    bool ok = false;
    for (const std::string& a : allowed) ok = ok || a == k;
    if (!ok) child(node_[k], k).fail("unknown key (allowed here: " + quoted_list(allowed) + ")");
  }
}

std::string YamlValue::one_of(const std::vector<std::string>& alternatives) const {
  require_map();
  std::vector<std::string> present;
  for (const std::string& a : alternatives)
    if (has(a)) present.push_back(a);
  if (present.size() != 1)
    fail("expected exactly one of " + quoted_list(alternatives) + ", got " +
         (present.empty() ? std::string("none") : quoted_list(present, "and")));
  return present.front();
}

void YamlValue::require_sequence(int expected, const std::string& what) const {
  if (!node_.IsSequence()) {
    fail("expected " + what +
         (expected >= 0 ? " of " + std::to_string(expected) + " items" : std::string()) + ", got " +
         describe());
  }
  if (expected >= 0 && static_cast<int>(node_.size()) != expected)
    fail("expected " + what + " of " + std::to_string(expected) + " items, got " + describe());
}

int YamlValue::size() const {
  require_sequence();
  return static_cast<int>(node_.size());
}

YamlValue YamlValue::element(int index) const {
  require_sequence();
  return YamlValue(node_[index], path_ + "[" + std::to_string(index) + "]", file_);
}

double YamlValue::parse_number(bool allow_infinity, const std::string& what) const {
  if (!node_.IsScalar()) fail("expected " + what + ", got " + describe());
  double value = 0.0;
  try {
    value = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected " + what + ", got " + describe());
  }
  if (std::isnan(value) || (std::isinf(value) && !(allow_infinity && value > 0)))
    fail("expected " + what + (allow_infinity ? " or .inf" : "") + ", got " + describe());
  return value;
}

double YamlValue::number() const { return parse_number(false, "a finite number"); }

double YamlValue::number_or_infinity() const { return parse_number(true, "a finite number"); }

double YamlValue::positive_number() const {
  const double v = parse_number(false, "a positive number");
  if (!(v > 0.0)) fail("expected a positive number, got " + describe());
  return v;
}

template <class T>
T YamlValue::scalar_as(const char* expected) const {
  if (node_.IsScalar()) {
    try {
      return node_.as<T>();
    } catch (const YAML::Exception&) {
    }
  }
  fail(std::string("expected ") + expected + ", got " + describe());
}

int YamlValue::integer() const { return scalar_as<int>("an integer"); }

bool YamlValue::boolean() const { return scalar_as<bool>("true or false"); }

std::string YamlValue::text() const {
  if (!node_.IsScalar()) fail("expected a text value, got " + describe());
  return node_.Scalar();
}

Eigen::VectorXd YamlValue::vector(int expected_size) const {
  const std::string what =
      "a list of " + (expected_size >= 0 ? std::to_string(expected_size) + " " : "") + "numbers";
  if (!node_.IsSequence()) fail("expected " + what + ", got " + describe());
  const int n = static_cast<int>(node_.size());
  if (expected_size >= 0 && n != expected_size) fail("expected " + what + ", got " + describe());
  if (n == 0) fail("expected a non-empty list of numbers, got an empty list");
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = element(i).number();
  return v;
}

Eigen::MatrixXd YamlValue::matrix(int rows, int cols) const {
  const std::string what = "a " + std::to_string(rows) + "x" + std::to_string(cols) +
                           " matrix (a list of " + std::to_string(rows) + " rows of " +
                           std::to_string(cols) + " numbers)";
  if (!node_.IsSequence() || static_cast<int>(node_.size()) != rows)
    fail("expected " + what + ", got " + describe());
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) m.row(i) = element(i).vector(cols).transpose();
  return m;
}

}  // namespace hitrack::detail
