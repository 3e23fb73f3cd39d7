// `hitrack view RUN_DIR`: (re)writes RUN_DIR/replay.html, the run's 3D replay,
// from RUN_DIR/replay.json and the current viewer (e.g. after the viewer was
// rebuilt, or for a run written with --no-plots).
//
// Exit codes: 0 written; 2 no replay.json there, or no viewer found.

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "hitrack/tools/replay_page.hpp"
#include "run_support.hpp"

namespace hitrack::cli {

namespace {

int execute_view(const std::string& run_directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(fs::path(run_directory) / "replay.json", ec)) {
    std::cerr << "hitrack view: " << run_directory
              << " holds no replay.json (a run folder of `hitrack run` or `hitrack demo`)\n";
    return 2;
  }
  std::string problem;
  const auto web = find_web_directory(&problem);
  if (!web) {
    std::cerr << "hitrack view: " << problem << '\n';
    return 2;
  }
  try {
    std::cout << write_replay_page(run_directory, *web).string() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "hitrack view: " << e.what() << '\n';
    return 2;
  }
  return 0;
}

}  // namespace

void register_view_command(CLI::App& app, int& exit_code) {
  auto run_directory = std::make_shared<std::string>();
  CLI::App* view = app.add_subcommand(
      "view", "Write RUN_DIR/replay.html, the run's 3D replay, from RUN_DIR/replay.json");
  view->add_option("run_dir", *run_directory, "a run folder (with replay.json)")->required();
  view->callback([run_directory, &exit_code] { exit_code = execute_view(*run_directory); });
}

}  // namespace hitrack::cli
