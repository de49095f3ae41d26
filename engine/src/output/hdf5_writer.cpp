// HDF5 output of a run (C API, HDF5 1.10):
//   /                  attributes format, results_revision (mesoshock/results_revision.hpp) and,
//                      when given, spec_json (the job as run) and materials_json (the material
//                      table), so a file explains itself
//   /fields/NNNN/      one group per snapshot; attributes time_s, nx, ny, dx_m, dy_m;
//                      one float32 dataset [ny][nx] per field
//   /mesh/             the snapshots' mesh as an unstructured grid for XDMF readers: xy, float64
//                      [(ny+1)(nx+1)][2] node coordinates (m, node j*(nx+1)+i at (i dx, j dy));
//                      quads, int32 [ny*nx][4], cell j*nx+i counter-clockwise from its lower
//                      left node; both deflated (they compress ~50x)
//   /xdmf/NNNN/        each field of /fields/NNNN again as a flat [ny*nx] virtual dataset (no
//                      copy: an HDF5 virtual dataset mapped onto the 2D one), the shape cell
//                      data has in XDMF readers that take one value per cell (meshio)
//   /profiles/NNNN/    one group per profile frame; attribute time_s; float64 datasets y_m,
//                      e_tkin, e_int, e_mkin, e_macro, pressure_pa, density_kg_m3, spin_1_s,
//                      porosity, velocity_m_s
// Every dataset carries a "units" string attribute. The file is built in memory, written under a
// temporary name and renamed when complete; the XDMF index is written beside it the same way.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/results_revision.hpp"
#include "output/hdf5_common.hpp"
#include "output/output_internal.hpp"

namespace mesoshock {
namespace {

using output::Hid;

struct Writer {
  std::string path;  // for messages

  hid_t check(hid_t id, const std::string& what) const {
    if (id < 0) throw std::runtime_error("write_hdf5: " + path + ": cannot " + what);
    return id;
  }
  void check(herr_t status, const char* what, const std::string& name) const {
    if (status < 0)
      throw std::runtime_error("write_hdf5: " + path + ": cannot " + what + " " + name);
  }

  Hid group(hid_t parent, const std::string& name) const {
    return {check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  "create group " + name),
            H5Gclose};
  }

  void attribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type,
                 const void* value) const {
    Hid space(check(H5Screate(H5S_SCALAR), "create dataspace"), H5Sclose);
    Hid attr(check(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   std::string("create attribute ") + name),
             H5Aclose);
    check(H5Awrite(attr.get(), mem_type, value), "write attribute", name);
  }
  void attribute(hid_t obj, const char* name, double v) const {
    attribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
  }
  void attribute(hid_t obj, const char* name, int v) const {
    attribute(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT, &v);
  }
  // Fixed-length, null-terminated ASCII string.
  void attribute(hid_t obj, const char* name, const std::string& v) const {
    Hid type(check(H5Tcopy(H5T_C_S1), "copy string type"), H5Tclose);
    check(H5Tset_size(type.get(), v.size() + 1), "size string type", name);
    check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "pad string type", name);
    attribute(obj, name, type.get(), type.get(), v.c_str());
  }

  void dataset(hid_t parent, const std::string& name, int rank, const hsize_t* dims,
               hid_t file_type, hid_t mem_type, const void* data, const std::string& units,
               bool deflate = false) const {
    Hid space(check(H5Screate_simple(rank, dims, nullptr), "create dataspace for " + name),
              H5Sclose);
    Hid dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "create dataset properties"), H5Pclose);
    if (deflate) {
      hsize_t chunk[2] = {std::min<hsize_t>(dims[0], 65536), rank > 1 ? dims[1] : 1};
      check(H5Pset_chunk(dcpl.get(), rank, chunk), "chunk", name);
      check(H5Pset_deflate(dcpl.get(), 4), "deflate", name);
    }
    Hid set(check(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                             H5P_DEFAULT),
                  "create dataset " + name),
            H5Dclose);
    hsize_t n = 1;
    for (int k = 0; k < rank; ++k) n *= dims[k];
    if (n > 0)
      check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write", name);
    attribute(set.get(), "units", units);
  }

  // A flat [n] float32 virtual dataset showing the 2D [ny][nx] dataset `source` of this file.
  void flat_view(hid_t parent, const std::string& name, const std::string& source,
                 const hsize_t* dims2, const std::string& units) const {
    const hsize_t n = dims2[0] * dims2[1];
    Hid vspace(check(H5Screate_simple(1, &n, nullptr), "create dataspace for " + name), H5Sclose);
    Hid sspace(check(H5Screate_simple(2, dims2, nullptr), "create dataspace for " + source),
               H5Sclose);
    Hid dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "create dataset properties"), H5Pclose);
    check(H5Pset_virtual(dcpl.get(), vspace.get(), ".", source.c_str(), sspace.get()),
          "map the virtual dataset", name);
    Hid set(check(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F32LE, vspace.get(), H5P_DEFAULT,
                             dcpl.get(), H5P_DEFAULT),
                  "create virtual dataset " + name),
            H5Dclose);
    attribute(set.get(), "units", units);
  }
};

std::string index_name(size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04zu", k);
  return buf;
}

void check_inputs(const std::string& path, const std::vector<FieldSnapshot>& snapshots,
                  const std::vector<ProfileFrame>& frames) {
  auto fail = [&](const std::string& m) {
    throw std::runtime_error("write_hdf5: " + path + ": " + m);
  };
  for (size_t k = 0; k < snapshots.size(); ++k) {
    const FieldSnapshot& s = snapshots[k];
    const std::string at = "snapshot " + std::to_string(k) + ": ";
    if (s.nx <= 0 || s.ny <= 0) fail(at + "nx and ny must be > 0");
    if (s.names.size() != s.values.size()) fail(at + "names and values differ in count");
    for (size_t f = 0; f < s.names.size(); ++f) {
      const std::string& n = s.names[f];
      if (n.empty() || n.find('/') != std::string::npos || n == ".")
        fail(at + "bad field name '" + n + "'");
      if (s.values[f].size() != static_cast<size_t>(s.nx) * s.ny)
        fail(at + "field " + n + " has " + std::to_string(s.values[f].size()) +
             " values, expected nx*ny = " + std::to_string(static_cast<size_t>(s.nx) * s.ny));
    }
  }
  for (size_t k = 1; k < snapshots.size(); ++k) {
    const FieldSnapshot &a = snapshots[0], &b = snapshots[k];
    if (a.nx != b.nx || a.ny != b.ny || a.dx != b.dx || a.dy != b.dy)
      fail("snapshot " + std::to_string(k) +
           ": its mesh differs from snapshot 0's (the snapshots of one file share one mesh)");
  }
  for (size_t k = 0; k < frames.size(); ++k) {
    const ProfileFrame& f = frames[k];
    const size_t n = f.y_m.size();
    for (const std::vector<double>* v :
         {&f.e_tkin, &f.e_int, &f.e_mkin, &f.e_macro, &f.pressure_pa, &f.density_kg_m3, &f.spin_1_s,
          &f.porosity, &f.velocity_m_s})
      if (!v->empty() && v->size() != n)
        fail("profile " + std::to_string(k) + ": a quantity has " + std::to_string(v->size()) +
             " values, y_m has " + std::to_string(n));
  }
}

void write_mesh(const Writer& w, hid_t file, const FieldSnapshot& s) {
  Hid mesh = w.group(file, "mesh");
  const std::size_t nx = static_cast<std::size_t>(s.nx), ny = static_cast<std::size_t>(s.ny);
  std::vector<double> xy;
  xy.reserve((nx + 1) * (ny + 1) * 2);
  for (std::size_t j = 0; j <= ny; ++j)
    for (std::size_t i = 0; i <= nx; ++i) {
      xy.push_back(static_cast<double>(i) * s.dx);
      xy.push_back(static_cast<double>(j) * s.dy);
    }
  std::vector<std::int32_t> quads;
  quads.reserve(nx * ny * 4);
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      const auto a = static_cast<std::int32_t>(j * (nx + 1) + i);
      const auto up = static_cast<std::int32_t>(nx + 1);
      quads.insert(quads.end(), {a, a + 1, a + 1 + up, a + up});
    }
  const hsize_t dxy[2] = {(nx + 1) * (ny + 1), 2}, dq[2] = {nx * ny, 4};
  w.dataset(mesh.get(), "xy", 2, dxy, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, xy.data(), "m", true);
  w.dataset(mesh.get(), "quads", 2, dq, H5T_STD_I32LE, H5T_NATIVE_INT32, quads.data(), "1", true);
}

void write_contents(const Writer& w, hid_t file, const std::vector<FieldSnapshot>& snapshots,
                    const std::vector<ProfileFrame>& frames, const Hdf5Provenance& about) {
  w.attribute(file, "format", std::string("mesoshock fields and profiles, version 2"));
  // What the numbers mean depends on the engine's results revision, not on the file format.
  w.attribute(file, "results_revision", kResultsRevision);
  if (!about.spec_json.empty()) w.attribute(file, "spec_json", about.spec_json);
  if (!about.materials_json.empty()) w.attribute(file, "materials_json", about.materials_json);
  if (!snapshots.empty()) write_mesh(w, file, snapshots[0]);
  Hid flat = w.group(file, "xdmf");
  Hid fields = w.group(file, "fields");
  for (size_t k = 0; k < snapshots.size(); ++k) {
    const FieldSnapshot& s = snapshots[k];
    Hid g = w.group(fields.get(), index_name(k));
    w.attribute(g.get(), "time_s", s.time_s);
    w.attribute(g.get(), "nx", s.nx);
    w.attribute(g.get(), "ny", s.ny);
    w.attribute(g.get(), "dx_m", s.dx);
    w.attribute(g.get(), "dy_m", s.dy);
    const hsize_t dims[2] = {static_cast<hsize_t>(s.ny), static_cast<hsize_t>(s.nx)};
    for (size_t f = 0; f < s.names.size(); ++f)
      w.dataset(g.get(), s.names[f], 2, dims, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, s.values[f].data(),
                output::field_units(s.names[f]));
    Hid v = w.group(flat.get(), index_name(k));
    for (size_t f = 0; f < s.names.size(); ++f)
      w.flat_view(v.get(), s.names[f], "/fields/" + index_name(k) + "/" + s.names[f], dims,
                  output::field_units(s.names[f]));
  }
  Hid profiles = w.group(file, "profiles");
  for (size_t k = 0; k < frames.size(); ++k) {
    const ProfileFrame& f = frames[k];
    Hid g = w.group(profiles.get(), index_name(k));
    w.attribute(g.get(), "time_s", f.time_s);
    const struct {
      const char* name;
      const std::vector<double>& v;
      const char* units;
    } quantities[] = {{"y_m", f.y_m, "m"},
                      {"e_tkin", f.e_tkin, "J/m^3"},
                      {"e_int", f.e_int, "J/m^3"},
                      {"e_mkin", f.e_mkin, "J/m^3"},
                      {"e_macro", f.e_macro, "J/m^3"},
                      {"pressure_pa", f.pressure_pa, "Pa"},
                      {"density_kg_m3", f.density_kg_m3, "kg/m^3"},
                      {"spin_1_s", f.spin_1_s, "1/s"},
                      {"porosity", f.porosity, "1"},
                      {"velocity_m_s", f.velocity_m_s, "m/s"}};
    for (const auto& q : quantities) {
      const hsize_t dims[1] = {q.v.size()};
      w.dataset(g.get(), q.name, 1, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, q.v.data(), q.units);
    }
  }
}

// The whole HDF5 file as bytes: built with the core (memory) driver without a backing store.
std::vector<unsigned char> hdf5_image(const std::string& path,
                                      const std::vector<FieldSnapshot>& snapshots,
                                      const std::vector<ProfileFrame>& frames,
                                      const Hdf5Provenance& about) {
  std::lock_guard lock(output::hdf5_mutex());
  const output::QuietHdf5Errors quiet;
  const Writer w{path};
  Hid fapl(w.check(H5Pcreate(H5P_FILE_ACCESS), "create file access list"), H5Pclose);
  // The image grows in steps of 1 MiB; no backing store: nothing is written by the library.
  w.check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0), "select the memory driver", "");
  Hid file(w.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), "create file"),
           H5Fclose);
  write_contents(w, file.get(), snapshots, frames, about);
  w.check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush", "");
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  if (size <= 0) throw std::runtime_error("write_hdf5: " + path + ": cannot size the file image");
  std::vector<unsigned char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file.get(), image.data(), image.size()) != size)
    throw std::runtime_error("write_hdf5: " + path + ": cannot copy the file image");
  return image;
}

}  // namespace

namespace output {

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

std::string field_units(std::string_view name) {
  if (name == "density") return "kg/m^3";
  if (name == "pressure") return "Pa";
  if (name == "internal_energy") return "J/kg";
  if (name == "velocity_x" || name == "velocity_y") return "m/s";
  if (name == "material") return "1";  // dominant material slot + 1, 0 = void
  if (name == "void_fraction" || name == "plastic_strain" || name == "porosity") return "1";
  if (name == "temperature") return "K";
  return "";
}

}  // namespace output

void write_hdf5(const std::string& path, const std::vector<FieldSnapshot>& snapshots,
                const std::vector<ProfileFrame>& frames, const Hdf5Provenance& about) {
  check_inputs(path, snapshots, frames);
  const std::string xdmf = output::xdmf_path_for(path);
  if (xdmf == path) throw std::runtime_error("write_hdf5: " + path + ": must not end in .xdmf");
  // The library builds the file in memory and hands over its image: it never meets a failing
  // disk, so every identifier closes cleanly on every path (a file whose close fails on a full
  // disk stays open inside the library, and its shutdown at exit then crashes). The image goes
  // to disk by plain writes, whose errors (ENOSPC, EDQUOT, EFBIG) are reported with errno.
  const std::vector<unsigned char> image = hdf5_image(path, snapshots, frames, about);
  const std::string tmp = output::temporary_path(path);
  output::write_file(tmp, image.data(), image.size(), "write_hdf5");
  output::publish(tmp, path);

  const std::string text =
      output::xdmf_document(std::filesystem::path(path).filename().string(), snapshots);
  const std::string xtmp = output::temporary_path(xdmf);
  try {
    output::write_file(xtmp, text.data(), text.size(), "write_hdf5");
    output::publish(xtmp, xdmf);
  } catch (...) {
    // Without its index the HDF5 file is not the whole output: neither is left behind.
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw;
  }
}

}  // namespace mesoshock
