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
//
//   compare:                      # optional: `hitrack compare` runs, DIR/compare/<name>/
//     - file: fig4d.yaml          # relative to demo.yaml
//       name: fig4d               # output sub-folder (default: file name stem)
//       controllers: [hierarchical, soft_weighted]   # each one of controller_names()
//       title: "..."
//       note: "..."               # optional
//       leakage: true             # optional (default true): measure the priority leakage
//       leakage_every: 1          # optional: ... at every N-th step only

#include <optional>
#include <string>
#include <vector>

namespace hitrack {

struct DemoEntry {
  std::string name, file, title, figure, panel, note;
  std::optional<bool> expect_completed;
};

/// One comparison of the demo (`hitrack compare` into `DIR/compare/NAME/`).
struct DemoComparison {
  std::string name, file, title, note;
  std::vector<std::string> controllers;
  bool leakage = true;
  int leakage_every = 1;
};

struct DemoManifest {
  std::vector<DemoEntry> runs;
  std::vector<DemoComparison> comparisons;
};

/// Reads scenarios/demo.yaml (or another manifest of that form): its runs
/// and its comparisons.
/// @param path  the manifest; scenario files are relative to its folder.
/// @throws ScenarioError (key path e.g. "runs[2].file", "compare[0].controllers[1]")
///         for an unreadable or malformed manifest, a missing scenario file, a
///         repeated name, an unknown or repeated controller name.
/// @setup
DemoManifest load_demo(const std::string& path);

/// The runs of load_demo().
/// @param path  the manifest; scenario files are relative to its folder.
/// @throws ScenarioError (key path e.g. "runs[2].file") for an unreadable or
///         malformed manifest, a missing scenario file or a repeated name.
/// @setup
std::vector<DemoEntry> load_demo_manifest(const std::string& path);

}  // namespace hitrack
