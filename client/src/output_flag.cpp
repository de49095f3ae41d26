// -o/--output FORMAT. See output_flag.hpp.
#include "output_flag.hpp"

#include <algorithm>

namespace mesoshock::cli {

CLI::Option* add_output_flag(CLI::App* sub, std::string& output,
                             const std::vector<std::string>& formats) {
  std::string list;
  for (size_t i = 0; i < formats.size(); ++i) list += (i ? ", " : "") + formats[i];
  output = formats.front();
  CLI::Validator one_of(
      [formats, list](std::string& v) -> std::string {
        if (std::find(formats.begin(), formats.end(), v) != formats.end()) return {};
        return "must be one of " + list + " (got '" + v + "')";
      },
      "FORMAT");
  return sub
      ->add_option("-o,--output", output,
                   "output format: " + list + " (default " + formats.front() + ")")
      ->check(one_of);
}

}  // namespace mesoshock::cli
