#pragma once
// SHA-256 (FIPS 180-4, computed by OpenSSL) of a byte string, as 64 lower-case hex digits. Used
// for the canonical spec hash that keys the result cache.
#include <string>
#include <string_view>

namespace mesoshock::service {

std::string sha256_hex(std::string_view data);

}  // namespace mesoshock::service
