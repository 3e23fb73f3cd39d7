// Placeholder registration until the command is implemented.
#include "commands.hpp"
namespace hitrack::cli {
void register_demo_command(CLI::App&, int&) {}
}  // namespace hitrack::cli
