// Write-then-rename, so that a crash or a full disk never leaves a truncated file under the final
// name (the server records the path of the HDF5 file in its job table).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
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

void write_file(const std::string& path, const void* data, std::size_t size, const char* who) {
  auto fail = [&](int err, int fd) {
    if (fd >= 0) ::close(fd);
    ::unlink(path.c_str());
    throw std::system_error(err, std::generic_category(),
                            std::string(who) + ": cannot write " + path);
  };
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(errno, -1);
  const auto* p = static_cast<const char*>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(n < 0 ? errno : EIO, fd);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail(errno, fd);
  if (::close(fd) != 0) fail(errno, -1);
}

std::string xdmf_path_for(const std::string& h5_path) {
  return std::filesystem::path(h5_path).replace_extension(".xdmf").string();
}

}  // namespace mesoshock::output
