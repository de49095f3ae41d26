#pragma once
// Internal pieces of the output writers: publishing a finished file under its final name, the
// XDMF index.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mesoshock/output.hpp"

namespace mesoshock::output {

// Files are written under "<path>.tmp" and renamed once complete: rename() within a directory is
// atomic on POSIX, so a reader sees the old file, no file, or the whole new file.
std::string temporary_path(const std::string& path);
// Renames tmp to path; on failure removes tmp and throws std::runtime_error naming path.
void publish(const std::string& tmp, const std::string& path);
// Writes the bytes to path (created or truncated) and syncs them to the disk, so that a full
// disk is reported here and not at some later write-back. On failure removes path and throws
// std::system_error carrying errno (std::errc::no_space_on_device on a full disk), its message
// "<who>: cannot write <path>: <reason>".
void write_file(const std::string& path, const void* data, std::size_t size, const char* who);

// PATH with its extension replaced by .xdmf (run.h5 -> run.xdmf).
std::string xdmf_path_for(const std::string& h5_path);
// The XDMF 3 index of the fields in h5_file_name (referenced by its name relative to the XDMF
// file, which sits beside it).
std::string xdmf_document(const std::string& h5_file_name,
                          const std::vector<FieldSnapshot>& snapshots);

// Units of a field by name, as the solver's snapshot names them ("" when unknown).
std::string field_units(std::string_view name);

}  // namespace mesoshock::output
