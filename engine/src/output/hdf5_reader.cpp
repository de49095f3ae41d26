// The last snapshot of a file written by write_hdf5 (hdf5_writer.cpp describes the layout), read
// with the C API. The server reads its jobs' files with it to send the particle map to a client
// on another machine, so every failure names the file and the object that is missing.
#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/output.hpp"
#include "output/hdf5_common.hpp"
#include "output/output_internal.hpp"

namespace mesoshock {
namespace {

using output::Hid;

struct Reader {
  std::string path;  // for messages

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("read_hdf5_last_fields: " + path + ": " + what);
  }

  Hid group(hid_t parent, const std::string& name, const std::string& where) const {
    if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0) fail("has no group " + where);
    const hid_t g = H5Gopen2(parent, name.c_str(), H5P_DEFAULT);
    if (g < 0) fail(where + " is not a group");
    return {g, H5Gclose};
  }

  // A scalar attribute converted to mem_type (int or double).
  void attribute(hid_t obj, const char* name, hid_t mem_type, void* out,
                 const std::string& where) const {
    const std::string n = name;
    if (H5Aexists(obj, name) <= 0) fail(where + " has no attribute " + n);
    Hid attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    if (attr.get() < 0) fail("cannot open attribute " + n + " of " + where);
    Hid space(H5Aget_space(attr.get()), H5Sclose);
    if (space.get() < 0 || H5Sget_simple_extent_npoints(space.get()) != 1)
      fail("attribute " + n + " of " + where + " is not a single value");
    if (H5Aread(attr.get(), mem_type, out) < 0) fail("cannot read attribute " + n + " of " + where);
  }

  // Names of the links in a group, in name order.
  std::vector<std::string> links(hid_t g, const std::string& where) const {
    H5G_info_t info;
    if (H5Gget_info(g, &info) < 0) fail("cannot list " + where);
    std::vector<std::string> out;
    for (hsize_t k = 0; k < info.nlinks; ++k) {
      const ssize_t n =
          H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
      if (n < 0) fail("cannot list " + where);
      std::string name(static_cast<size_t>(n) + 1, '\0');
      H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(),
                         H5P_DEFAULT);
      name.resize(static_cast<size_t>(n));
      out.push_back(std::move(name));
    }
    return out;
  }

  bool is_dataset(hid_t g, const std::string& name) const {
    const Hid obj(H5Oopen(g, name.c_str(), H5P_DEFAULT), H5Oclose);
    return obj.get() >= 0 && H5Iget_type(obj.get()) == H5I_DATASET;
  }

  std::vector<float> field(hid_t g, const std::string& name, const FieldSnapshot& s,
                           const std::string& where) const {
    const std::string at = where + "/" + name;
    if (H5Lexists(g, name.c_str(), H5P_DEFAULT) <= 0 || !is_dataset(g, name))
      fail("has no field dataset " + at);
    Hid set(H5Dopen2(g, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (set.get() < 0) fail("cannot open " + at);
    Hid type(H5Dget_type(set.get()), H5Tclose);
    const H5T_class_t cls = type.get() < 0 ? H5T_NO_CLASS : H5Tget_class(type.get());
    if (cls != H5T_FLOAT && cls != H5T_INTEGER) fail(at + " is not numeric");
    Hid space(H5Dget_space(set.get()), H5Sclose);
    hsize_t dims[2] = {0, 0};
    if (space.get() < 0 || H5Sget_simple_extent_ndims(space.get()) != 2 ||
        H5Sget_simple_extent_dims(space.get(), dims, nullptr) != 2)
      fail(at + " is not a 2D dataset [ny][nx]");
    if (dims[0] != static_cast<hsize_t>(s.ny) || dims[1] != static_cast<hsize_t>(s.nx))
      fail(at + " is " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
           ", expected ny x nx = " + std::to_string(s.ny) + " x " + std::to_string(s.nx));
    std::vector<float> v(static_cast<size_t>(s.nx) * static_cast<size_t>(s.ny));
    if (H5Dread(set.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail("cannot read " + at);
    return v;
  }
};

// The snapshot groups are named by their index, zero-padded ("0000", "0001", ...); a wider
// index would sort wrong as text, so compare the numbers.
std::optional<std::uint64_t> snapshot_index(const std::string& name) {
  if (name.empty() || name.size() > 18) return std::nullopt;
  std::uint64_t k = 0;
  for (char c : name) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    k = k * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return k;
}

// The snapshot groups of /fields by index.
std::vector<std::string> snapshot_groups(const Reader& r, hid_t fields) {
  std::vector<std::pair<std::uint64_t, std::string>> found;
  for (const std::string& name : r.links(fields, "/fields"))
    if (const auto k = snapshot_index(name)) found.push_back({*k, name});
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  if (out.empty()) r.fail("/fields holds no snapshot group (0000, 0001, ...)");
  return out;
}

// One snapshot group: its attributes, the fields in `names` (every dataset when empty), their
// values only when with_values.
FieldSnapshot read_group(const Reader& r, hid_t fields, const std::string& last,
                         const std::vector<std::string>& names, bool with_values) {
  const std::string where = "/fields/" + last;
  Hid g = r.group(fields, last, where);

  FieldSnapshot s;
  r.attribute(g.get(), "time_s", H5T_NATIVE_DOUBLE, &s.time_s, where);
  r.attribute(g.get(), "nx", H5T_NATIVE_INT, &s.nx, where);
  r.attribute(g.get(), "ny", H5T_NATIVE_INT, &s.ny, where);
  r.attribute(g.get(), "dx_m", H5T_NATIVE_DOUBLE, &s.dx, where);
  r.attribute(g.get(), "dy_m", H5T_NATIVE_DOUBLE, &s.dy, where);
  if (s.nx <= 0 || s.ny <= 0)
    r.fail(where + " has nx = " + std::to_string(s.nx) + ", ny = " + std::to_string(s.ny) +
           " (both must be > 0)");

  if (names.empty()) {
    for (const std::string& name : r.links(g.get(), where))
      if (r.is_dataset(g.get(), name)) s.names.push_back(name);
  } else {
    s.names = names;
  }
  if (with_values)
    for (const std::string& name : s.names) s.values.push_back(r.field(g.get(), name, s, where));
  return s;
}

FieldSnapshot read_last(const Reader& r, hid_t file, const std::vector<std::string>& names) {
  Hid fields = r.group(file, "fields", "/fields");
  return read_group(r, fields.get(), snapshot_groups(r, fields.get()).back(), names, true);
}

}  // namespace

FieldSnapshot read_hdf5_last_fields(const std::string& path,
                                    const std::vector<std::string>& names) {
  const Reader r{path};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) r.fail("no such file");
  std::lock_guard lock(output::hdf5_mutex());
  const output::QuietHdf5Errors quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) r.fail("not an HDF5 file");
  Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.get() < 0) r.fail("cannot open");
  return read_last(r, file.get(), names);
}

void write_xdmf_index(const std::string& path) {
  const Reader r{path};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) r.fail("no such file");
  std::vector<FieldSnapshot> index;
  {
    std::lock_guard lock(output::hdf5_mutex());
    const output::QuietHdf5Errors quiet;
    if (H5Fis_hdf5(path.c_str()) <= 0) r.fail("not an HDF5 file");
    Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (file.get() < 0) r.fail("cannot open");
    if (H5Lexists(file.get(), "mesh", H5P_DEFAULT) <= 0 ||
        H5Lexists(file.get(), "xdmf", H5P_DEFAULT) <= 0)
      r.fail("has no /mesh and /xdmf (a file of format version 1): no XDMF index to write");
    Hid fields = r.group(file.get(), "fields", "/fields");
    for (const std::string& g : snapshot_groups(r, fields.get()))
      index.push_back(read_group(r, fields.get(), g, {}, false));
  }
  const std::string xdmf = output::xdmf_path_for(path);
  const std::string text =
      output::xdmf_document(std::filesystem::path(path).filename().string(), index);
  const std::string tmp = output::temporary_path(xdmf);
  output::write_file(tmp, text.data(), text.size(), "write_xdmf_index");
  output::publish(tmp, xdmf);
}

}  // namespace mesoshock
