#pragma once
// The --material argument shared by the CLI commands: a library name (ni-alloy-1, ...) or the
// path of a JSON file holding one full material in the keys of material_to_json.
#include <string>

#include "mesoshock/material.hpp"

namespace mesoshock::cli {

// Throws std::invalid_argument naming the flag, the known library names and the file rule.
MaterialParams resolve_material(const std::string& name_or_path,
                                const std::string& flag = "--material");
// "ni-alloy-1, stainless-steel, ..." for messages.
std::string known_material_list();

}  // namespace mesoshock::cli
