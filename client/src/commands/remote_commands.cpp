// Placeholder registration, replaced by the real remote commands.
#include "commands.hpp"

namespace mesoshock::cli {
void add_remote_commands(CLI::App&, CliContext&) {}
}  // namespace mesoshock::cli
