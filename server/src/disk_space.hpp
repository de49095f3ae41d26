#pragma once
// Free space of the filesystems the server writes to, and the errors that mean "disk full".
#include <cstdint>
#include <string>
#include <system_error>

namespace mesoshock::service {

// Bytes an unprivileged writer may still use on the filesystem holding path (statvfs f_bavail x
// f_frsize); -1 when it cannot be told (the path is gone, ...).
std::int64_t free_bytes(const std::string& path);
// The size of that filesystem (f_blocks x f_frsize); -1 when it cannot be told.
std::int64_t total_bytes(const std::string& path);

// ENOSPC, EDQUOT and EFBIG: the disk (or a quota, or a file-size limit) has no room for the bytes.
bool is_space_error(const std::error_code& ec);

// "3.2 MiB", "512 B": sizes for messages.
std::string format_bytes(double bytes);

}  // namespace mesoshock::service
