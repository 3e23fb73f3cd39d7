// Placeholder registration until the command is implemented.
#include "commands.hpp"
namespace hitrack::cli {
void register_run_command(CLI::App&, int&) {}
}  // namespace hitrack::cli
