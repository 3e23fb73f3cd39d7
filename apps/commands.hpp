#pragma once
// Subcommands of the `hitrack` tool; each file apps/<name>_command.cpp adds one.
// A subcommand's callback returns the process exit code through `exit_code`.

#include <CLI/CLI.hpp>

namespace hitrack::cli {

/// `hitrack run SCENARIO [--out DIR] [--controller NAME]`
void register_run_command(CLI::App& app, int& exit_code);
/// `hitrack compare SCENARIO --controllers A,B [--out DIR]`
void register_compare_command(CLI::App& app, int& exit_code);
/// `hitrack demo --out DIR`
void register_demo_command(CLI::App& app, int& exit_code);
/// `hitrack model-check URDF --base B --tip T [--samples N] [--seed S] [--json]`
void register_model_check_command(CLI::App& app, int& exit_code);
/// `hitrack view RUN_DIR`
void register_view_command(CLI::App& app, int& exit_code);
/// `hitrack robustness [--out DIR] [--only STUDIES] [--quick] [sizes] [--jobs N]`
void register_robustness_command(CLI::App& app, int& exit_code);

}  // namespace hitrack::cli
