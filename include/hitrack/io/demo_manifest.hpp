#pragma once
// scenarios/demo.yaml: the scenarios `hitrack demo` runs, each with a title and
// the paper figure (and panel) it reproduces, for the index page.
//
//   runs:
//     - file: fig4b.yaml          # relative to demo.yaml
//       name: fig4b               # output sub-folder (default: file name stem)
//       title: "[13], Cartesian position only"
//       figure: "4"               # runs of one figure are laid out side by side
//       panel: "b"                # optional
//       expect_completed: false   # optional: the run is expected to stop early
//       note: "..."               # optional, shown under the title

#include <optional>
#include <string>
#include <vector>

namespace hitrack {

struct DemoEntry {
  std::string name, file, title, figure, panel, note;
  std::optional<bool> expect_completed;
};

/// Reads scenarios/demo.yaml (or another manifest of that form).
/// @param path  the manifest; scenario files are relative to its folder.
/// @throws ScenarioError (key path e.g. "runs[2].file") for an unreadable or
///         malformed manifest, a missing scenario file or a repeated name.
/// @setup
std::vector<DemoEntry> load_demo_manifest(const std::string& path);

}  // namespace hitrack
