// The `hitrack` command-line tool: runs scenario files, the paper's experiments
// and model checks. Exit codes: 0 success, 1 a check or run failed, 2 bad input.

#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hitrack: hierarchical tracking control with arbitrary task dimensions"};
  app.set_version_flag("--version", "hitrack " HITRACK_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  hitrack::cli::register_run_command(app, exit_code);
  hitrack::cli::register_compare_command(app, exit_code);
  hitrack::cli::register_demo_command(app, exit_code);
  hitrack::cli::register_model_check_command(app, exit_code);
  hitrack::cli::register_view_command(app, exit_code);
  hitrack::cli::register_robustness_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  return exit_code;
}
