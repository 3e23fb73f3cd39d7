#include "hitrack/io/demo_manifest.hpp"

#include <filesystem>
#include <set>

#include "hitrack/common/text_file.hpp"
#include "hitrack/io/scenario.hpp"
#include "yaml_value.hpp"

namespace hitrack {

namespace fs = std::filesystem;

std::vector<DemoEntry> load_demo_manifest(const std::string& path) {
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
  doc.allow_keys({"runs"});
  const detail::YamlValue runs = doc.get("runs");
  runs.require_sequence(-1, "a list of runs");
  const fs::path base = fs::path(path).parent_path();
  std::vector<DemoEntry> entries;
  std::set<std::string> names;
  for (int i = 0; i < runs.size(); ++i) {
    const detail::YamlValue r = runs.element(i);
    r.require_map("a run (a map with file, title, figure)");
    r.allow_keys({"file", "name", "title", "figure", "panel", "expect_completed", "note"});
    DemoEntry e;
    const detail::YamlValue file = r.get("file");
    fs::path f = file.text();
    if (f.is_relative()) f = base / f;
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) file.fail("no such scenario file '" + f.string() + "'");
    e.file = f.string();
    e.name = fs::path(file.text()).stem().string();
    if (auto n = r.find("name")) e.name = n->text();
    if (e.name.empty() || e.name.find('/') != std::string::npos || e.name[0] == '.')
      r.fail("expected a name usable as a folder name, got '" + e.name + "'");
    if (!names.insert(e.name).second) r.fail("the name '" + e.name + "' is used twice");
    e.title = r.get("title").text();
    e.figure = r.get("figure").text();
    if (auto p = r.find("panel")) e.panel = p->text();
    if (auto n = r.find("note")) e.note = n->text();
    if (auto x = r.find("expect_completed")) e.expect_completed = x->boolean();
    entries.push_back(e);
  }
  return entries;
}

}  // namespace hitrack
