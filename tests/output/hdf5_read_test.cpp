// read_hdf5_last_fields(): what write_hdf5 wrote comes back bit for bit from the last snapshot;
// files that are missing, empty or malformed (made by hand with the C API) fail with a message
// naming the file and the missing object.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/output.hpp"

namespace {

namespace fs = std::filesystem;
using mesoshock::FieldSnapshot;
using mesoshock::read_hdf5_last_fields;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("mesoshock_read_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A material map of small integers (as the solver writes it: slot + 1, 0 = void) and a density
// with full float mantissas, so that any conversion on the way would show.
FieldSnapshot snapshot(double t, int nx, int ny, int shift) {
  FieldSnapshot s;
  s.time_s = t;
  s.nx = nx;
  s.ny = ny;
  s.dx = 1.25e-8;
  s.dy = 2.5e-8 / 3.0;
  s.names = {"material", "density"};
  s.values.resize(2);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      s.values[0].push_back(static_cast<float>((i * 7 + j * 3 + shift) % 18));
      s.values[1].push_back(8260.0f + 0.1f * static_cast<float>(i) +
                            1.0f / 3.0f * static_cast<float>(j));
    }
  return s;
}

// The message of the runtime_error that f throws ("" and a test failure if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::runtime_error";
  return "";
}

// Hand-made files: a group /fields/NAME with the writer's attributes and one float32 dataset
// "material" of the given shape.
void add_group(hid_t file, const std::string& name, int nx, int ny, hsize_t rows, hsize_t cols,
               float value) {
  if (H5Lexists(file, "fields", H5P_DEFAULT) <= 0)
    H5Gclose(H5Gcreate2(file, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  const hid_t g =
      H5Gcreate2(file, ("fields/" + name).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(g, 0);
  const hid_t scalar = H5Screate(H5S_SCALAR);
  auto attr = [&](const char* n, hid_t type, const void* v) {
    const hid_t a = H5Acreate2(g, n, type, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, v);
    H5Aclose(a);
  };
  const double t = 1e-9, dx = 1e-8;
  attr("time_s", H5T_NATIVE_DOUBLE, &t);
  attr("nx", H5T_NATIVE_INT, &nx);
  attr("ny", H5T_NATIVE_INT, &ny);
  attr("dx_m", H5T_NATIVE_DOUBLE, &dx);
  attr("dy_m", H5T_NATIVE_DOUBLE, &dx);
  H5Sclose(scalar);
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t d =
      H5Dcreate2(g, "material", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const std::vector<float> v(rows * cols, value);
  H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(d);
  H5Sclose(space);
  H5Gclose(g);
}

TEST(ReadHdf5, LastSnapshotComesBackExactly) {
  const fs::path dir = fresh_dir("roundtrip");
  const std::string path = (dir / "run.h5").string();
  const std::vector<FieldSnapshot> snaps = {snapshot(1e-10, 5, 3, 0), snapshot(2e-10, 5, 3, 4),
                                            snapshot(3e-10, 5, 3, 11)};
  mesoshock::write_hdf5(path, snaps, {});

  const FieldSnapshot& want = snaps.back();
  const FieldSnapshot got = read_hdf5_last_fields(path, {"material"});
  EXPECT_EQ(got.time_s, want.time_s);
  EXPECT_EQ(got.nx, 5);
  EXPECT_EQ(got.ny, 3);
  EXPECT_EQ(got.dx, want.dx);
  EXPECT_EQ(got.dy, want.dy);
  ASSERT_EQ(got.names, std::vector<std::string>{"material"});
  ASSERT_EQ(got.values.size(), 1u);
  EXPECT_EQ(got.values[0], want.values[0]);  // integers in float32: exact

  // No names: every field of the snapshot, bit for bit.
  const FieldSnapshot all = read_hdf5_last_fields(path);
  ASSERT_EQ(all.names, (std::vector<std::string>{"density", "material"}));  // name order
  EXPECT_EQ(all.values[0], want.values[1]);
  EXPECT_EQ(all.values[1], want.values[0]);
}

TEST(ReadHdf5, TheLastSnapshotIsTheHighestIndexNotTheLastName) {
  // "10000" sorts before "9999" as text; the reader compares numbers.
  const fs::path dir = fresh_dir("order");
  const std::string path = (dir / "run.h5").string();
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  add_group(f, "9999", 2, 2, 2, 2, 1.0f);
  add_group(f, "10000", 2, 2, 2, 2, 2.0f);
  H5Fclose(f);
  const FieldSnapshot s = read_hdf5_last_fields(path, {"material"});
  EXPECT_EQ(s.values.at(0), std::vector<float>(4, 2.0f));
}

TEST(ReadHdf5, MissingFileGroupOrFieldIsNamed) {
  const fs::path dir = fresh_dir("missing");
  const std::string none = (dir / "none.h5").string();
  std::string m = error_of([&] { read_hdf5_last_fields(none); });
  EXPECT_NE(m.find(none), std::string::npos) << m;
  EXPECT_NE(m.find("no such file"), std::string::npos) << m;

  const std::string text = (dir / "text.h5").string();
  std::ofstream(text) << "not hdf5\n";
  m = error_of([&] { read_hdf5_last_fields(text); });
  EXPECT_NE(m.find(text), std::string::npos) << m;
  EXPECT_NE(m.find("not an HDF5 file"), std::string::npos) << m;

  // An HDF5 file without /fields.
  const std::string bare = (dir / "bare.h5").string();
  H5Fclose(H5Fcreate(bare.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  m = error_of([&] { read_hdf5_last_fields(bare); });
  EXPECT_NE(m.find(bare), std::string::npos) << m;
  EXPECT_NE(m.find("has no group /fields"), std::string::npos) << m;

  // A run that wrote profiles but no snapshot.
  const std::string empty = (dir / "empty.h5").string();
  mesoshock::write_hdf5(empty, {}, {});
  m = error_of([&] { read_hdf5_last_fields(empty); });
  EXPECT_NE(m.find(empty), std::string::npos) << m;
  EXPECT_NE(m.find("/fields holds no snapshot"), std::string::npos) << m;

  // A field the snapshot does not have.
  const std::string run = (dir / "run.h5").string();
  mesoshock::write_hdf5(run, {snapshot(0, 3, 2, 0), snapshot(1e-9, 3, 2, 1)}, {});
  m = error_of([&] { read_hdf5_last_fields(run, {"material", "temperature"}); });
  EXPECT_NE(m.find(run), std::string::npos) << m;
  EXPECT_NE(m.find("/fields/0001/temperature"), std::string::npos) << m;
}

TEST(ReadHdf5, MalformedSnapshotsAreRefused) {
  const fs::path dir = fresh_dir("malformed");
  // A field whose shape disagrees with nx, ny.
  const std::string shape = (dir / "shape.h5").string();
  hid_t f = H5Fcreate(shape.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  add_group(f, "0000", 4, 3, 3, 5, 1.0f);
  H5Fclose(f);
  std::string m = error_of([&] { read_hdf5_last_fields(shape, {"material"}); });
  EXPECT_NE(m.find(shape), std::string::npos) << m;
  EXPECT_NE(m.find("/fields/0000/material is 3 x 5, expected ny x nx = 3 x 4"), std::string::npos)
      << m;

  // A snapshot without its grid attributes.
  const std::string attrs = (dir / "attrs.h5").string();
  f = H5Fcreate(attrs.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(H5Gcreate2(f, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Gclose(H5Gcreate2(f, "fields/0000", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(f);
  m = error_of([&] { read_hdf5_last_fields(attrs); });
  EXPECT_NE(m.find(attrs), std::string::npos) << m;
  EXPECT_NE(m.find("/fields/0000 has no attribute time_s"), std::string::npos) << m;

  // Zero cells.
  const std::string zero = (dir / "zero.h5").string();
  f = H5Fcreate(zero.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  add_group(f, "0000", 0, 3, 3, 1, 1.0f);
  H5Fclose(f);
  m = error_of([&] { read_hdf5_last_fields(zero); });
  EXPECT_NE(m.find("both must be > 0"), std::string::npos) << m;
}

}  // namespace
