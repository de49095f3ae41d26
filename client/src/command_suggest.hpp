#pragma once
// "Did you mean": the subcommand nearest to a mistyped one, as git and gh suggest.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace mesoshock::cli {

// Edit distance (insertions, deletions, substitutions and swaps of neighbours each cost 1).
int edit_distance(const std::string& a, const std::string& b);

// The subcommands of `app` within a distance of 2 of `typed` (or that start with it), nearest
// first; empty if none is close.
std::vector<std::string> nearest_subcommands(const CLI::App& app, const std::string& typed);

// When argv names a subcommand that does not exist (at the top level, or below a command that
// has subcommands of its own), the message to print: "unknown command 'lsit' for 'mesoshock'"
// with the suggestions. nullopt when every command word is known.
std::optional<std::string> unknown_command_message(const CLI::App& app, int argc,
                                                   const char* const* argv);

}  // namespace mesoshock::cli
