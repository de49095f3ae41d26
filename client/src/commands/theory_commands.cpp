// Placeholder registration, replaced by the real theory commands.
#include "commands.hpp"

namespace mesoshock::cli {
void add_theory_commands(CLI::App&, CliContext&) {}
}  // namespace mesoshock::cli
