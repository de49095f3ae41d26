// --material NAME | FILE.json
#include "commands/material_arg.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace mesoshock::cli {

std::string known_material_list() {
  std::string s;
  for (const auto& n : material_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

MaterialParams resolve_material(const std::string& name_or_path, const std::string& flag) {
  if (auto m = find_material(name_or_path)) return *m;
  const std::filesystem::path path(name_or_path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(flag + ": unknown material '" + name_or_path +
                                "' (known: " + known_material_list() +
                                "; or the path of a JSON file with a full material)");
  }
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(flag + ": cannot read '" + name_or_path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(flag + ": '" + name_or_path + "' is not valid JSON: " + e.what());
  }
  // Either the material object itself or {"material": {...}}.
  if (j.is_object() && j.size() == 1 && j.contains("material")) j = j.at("material");
  try {
    return material_from_json(j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(flag + " " + name_or_path + ": " + e.what());
  }
}

}  // namespace mesoshock::cli
