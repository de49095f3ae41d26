#pragma once
// The output-format flag every command shares: -o/--output FORMAT, as kubectl and gh spell it.
// A file to write is always --out FILE; -o never names a file.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace mesoshock::cli {

// Adds -o,--output to `sub`, the first of `formats` the default; any other value is refused at
// parse time with "--output must be one of table, json (got 'x')" (exit 2), so nothing is ever
// written under a misread name.
CLI::Option* add_output_flag(CLI::App* sub, std::string& output,
                             const std::vector<std::string>& formats = {"table", "json"});

}  // namespace mesoshock::cli
