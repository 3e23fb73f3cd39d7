#include "hitrack/io/demo_manifest.hpp"

#include <filesystem>
#include <set>

#include "hitrack/common/text_file.hpp"
#include "hitrack/io/scenario.hpp"
#include "yaml_value.hpp"

namespace hitrack {

namespace fs = std::filesystem;

namespace {

// The scenario file of a run or comparison, relative to the manifest's folder.
std::string scenario_file(const detail::YamlValue& file, const fs::path& base) {
  fs::path f = file.text();
  if (f.is_relative()) f = base / f;
  std::error_code ec;
  if (!fs::is_regular_file(f, ec)) file.fail("no such scenario file '" + f.string() + "'");
  return f.string();
}

// An entry's output folder name: `name`, or the file's stem.
std::string folder_name(const detail::YamlValue& entry, std::set<std::string>& names) {
  std::string name = fs::path(entry.get("file").text()).stem().string();
  if (auto n = entry.find("name")) name = n->text();
  if (name.empty() || name.find('/') != std::string::npos || name[0] == '.')
    entry.fail("expected a name usable as a folder name, got '" + name + "'");
  if (!names.insert(name).second) entry.fail("the name '" + name + "' is used twice");
  return name;
}

DemoComparison read_comparison(const detail::YamlValue& c, const fs::path& base,
                               std::set<std::string>& names) {
  c.require_map("a comparison (a map with file, controllers, title)");
  c.allow_keys({"file", "name", "controllers", "title", "note", "leakage", "leakage_every"});
  DemoComparison e;
  e.file = scenario_file(c.get("file"), base);
  e.name = folder_name(c, names);
  const detail::YamlValue list = c.get("controllers");
  list.require_sequence(-1, "a list of controller names");
  if (list.size() == 0) list.fail("expected at least one controller");
  for (int k = 0; k < list.size(); ++k) {
    const detail::YamlValue v = list.element(k);
    const std::string name = v.text();
    bool known = false;
    for (const std::string& n : controller_names()) known = known || n == name;
    if (!known) {
      std::string expected;
      for (const std::string& n : controller_names())
        expected += (expected.empty() ? "'" : ", '") + n + "'";
      v.fail("unknown controller '" + name + "' (expected one of " + expected + ")");
    }
    for (const std::string& earlier : e.controllers)
      if (earlier == name) v.fail("controller '" + name + "' is listed twice");
    e.controllers.push_back(name);
  }
  e.title = c.get("title").text();
  if (auto n = c.find("note")) e.note = n->text();
  if (auto l = c.find("leakage")) e.leakage = l->boolean();
  if (auto every = c.find("leakage_every")) {
    e.leakage_every = every->integer();
    if (e.leakage_every < 1)
      every->fail("expected a number of steps >= 1, got " + every->describe());
  }
  return e;
}

}  // namespace

std::vector<DemoEntry> load_demo_manifest(const std::string& path) { return load_demo(path).runs; }

DemoManifest load_demo(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const TextFileError& e) {
    throw ScenarioError(path, "", "cannot read the file: " + e.reason());
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(path, "",
                        "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const detail::YamlValue doc(root, "", std::make_shared<const std::string>(path));
  doc.require_map("a map with 'runs'");
  doc.allow_keys({"runs", "compare"});
  const detail::YamlValue runs = doc.get("runs");
  runs.require_sequence(-1, "a list of runs");
  const fs::path base = fs::path(path).parent_path();
  DemoManifest manifest;
  std::vector<DemoEntry>& entries = manifest.runs;
  std::set<std::string> names;
  for (int i = 0; i < runs.size(); ++i) {
    const detail::YamlValue r = runs.element(i);
    r.require_map("a run (a map with file, title, figure)");
    r.allow_keys({"file", "name", "title", "figure", "panel", "expect_completed", "note"});
    DemoEntry e;
    e.file = scenario_file(r.get("file"), base);
    e.name = folder_name(r, names);
    if (e.name == "compare")
      r.fail("the name 'compare' is the comparisons' folder; choose another");
    e.title = r.get("title").text();
    e.figure = r.get("figure").text();
    if (auto p = r.find("panel")) e.panel = p->text();
    if (auto n = r.find("note")) e.note = n->text();
    if (auto x = r.find("expect_completed")) e.expect_completed = x->boolean();
    entries.push_back(e);
  }
  // comparisons go to compare/<name>/: their names are a namespace of their own
  if (auto compare = doc.find("compare")) {
    compare->require_sequence(-1, "a list of comparisons");
    std::set<std::string> compare_names;
    for (int i = 0; i < compare->size(); ++i)
      manifest.comparisons.push_back(read_comparison(compare->element(i), base, compare_names));
  }
  return manifest;
}

}  // namespace hitrack
