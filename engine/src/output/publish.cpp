// Write-then-rename, so that a crash or a full disk never leaves a truncated file under the final
// name (the server records the path of the HDF5 file in its job table).
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "output/output_internal.hpp"

namespace mesoshock::output {

std::string temporary_path(const std::string& path) {
  return path + ".tmp";
}

void publish(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
}

std::string xdmf_path_for(const std::string& h5_path) {
  return std::filesystem::path(h5_path).replace_extension(".xdmf").string();
}

}  // namespace mesoshock::output
