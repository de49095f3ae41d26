// "Did you mean" for mistyped subcommands. See command_suggest.hpp.
#include "command_suggest.hpp"

#include <algorithm>

namespace mesoshock::cli {

int edit_distance(const std::string& a, const std::string& b) {
  // Optimal string alignment distance: Levenshtein plus the swap of two neighbours, the most
  // common typing slip ("lsit" for "list").
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::vector<std::string> nearest_subcommands(const CLI::App& app, const std::string& typed) {
  std::vector<std::pair<int, std::string>> close;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    const std::string& name = sub->get_name();
    const int d = edit_distance(typed, name);
    const bool prefix = typed.size() >= 2 && name.rfind(typed, 0) == 0;
    if (d <= 2 || prefix) close.emplace_back(prefix ? 0 : d, name);
  }
  std::sort(close.begin(), close.end());
  std::vector<std::string> out;
  for (const auto& c : close) out.push_back(c.second);
  return out;
}

std::optional<std::string> unknown_command_message(const CLI::App& app, int argc,
                                                   const char* const* argv) {
  const CLI::App* level = &app;
  std::string path = app.get_name().empty() ? "mesoshock" : app.get_name();
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return std::nullopt;  // options: CLI11 judges them
    if (level->get_subcommands([](const CLI::App*) { return true; }).empty())
      return std::nullopt;  // a positional argument of a command
    const CLI::App* next = nullptr;
    try {
      next = const_cast<CLI::App*>(level)->get_subcommand(word);
    } catch (const CLI::OptionNotFound&) {
      next = nullptr;
    }
    if (next == nullptr) {
      std::string msg = "unknown command '" + word + "' for '" + path + "'";
      const auto near = nearest_subcommands(*level, word);
      if (!near.empty()) {
        msg += "\n\nDid you mean this?";
        for (const auto& n : near) msg += "\n\t" + n;
      }
      msg += "\n\nRun '" + path + " --help' for the commands.";
      return msg;
    }
    level = next;
    path += " " + word;
  }
  return std::nullopt;
}

}  // namespace mesoshock::cli
