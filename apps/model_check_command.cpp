// `hitrack model-check URDF --base B --tip T [--samples N] [--seed S] [--json]`
//
// Compares the URDF/KDL model with MuJoCo's reading of the same URDF on random
// states inside the joint limits (see hitrack/tools/model_check.hpp) and prints
// the largest relative error of M, C q̇ + g, g, the tip pose and the tip
// Jacobian, the worst states and, on failure, what disagrees.
//
// Exit codes: 0 every relative error within the tolerance; 1 some above it;
// 2 bad input (unreadable or invalid URDF, unknown links, bad options).

#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hitrack/tools/model_check.hpp"

namespace hitrack::cli {

void register_model_check_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ModelCheckOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand(
      "model-check",
      "Compare the URDF/KDL model of a chain with MuJoCo's reading of the same URDF");
  sub->add_option("urdf", options->urdf_path, "URDF file")->required();
  sub->add_option("--base", options->base, "the chain's base link (its frame is the world)")
      ->required();
  sub->add_option("--tip", options->tip, "the chain's tip link")->required();
  sub->add_option("--samples", options->samples, "number of random states")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--seed", options->seed, "random seed")->capture_default_str();
  sub->add_option("--tolerance", options->tolerance, "largest relative error that passes")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--velocity-range", options->velocity_range,
                  "joint velocities are drawn in [-v, v] (rad/s or m/s)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--json", *json, "print the report as JSON");
  sub->callback([options, json, &exit_code] {
    try {
      const ModelCheckReport report = check_model(*options);
      std::cout << (*json ? format_json(report) : format_text(report));
      exit_code = report.passed() ? 0 : 1;
    } catch (const std::exception& e) {
      std::cerr << "hitrack model-check: " << e.what() << '\n';
      if (*json) std::cout << nlohmann::json{{"error", e.what()}}.dump(2) << '\n';
      exit_code = 2;
    }
  });
}

}  // namespace hitrack::cli
