// Placeholder registration, replaced by the real run commands.
#include "commands.hpp"

namespace mesoshock::cli {
void add_run_command(CLI::App&, CliContext&) {}
}  // namespace mesoshock::cli
