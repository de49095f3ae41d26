// write_hdf5(): layout, values and units read back with the HDF5 C API; the XDMF index beside
// it; temporary names never left behind; failures reported with the path.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "mesoshock/output.hpp"
#include "mesoshock/results_revision.hpp"

namespace {

namespace fs = std::filesystem;
using mesoshock::FieldSnapshot;
using mesoshock::ProfileFrame;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("mesoshock_output_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

FieldSnapshot snapshot(double t, int nx, int ny, float base) {
  FieldSnapshot s;
  s.time_s = t;
  s.nx = nx;
  s.ny = ny;
  s.dx = 1.25e-8;
  s.dy = 2.5e-8;
  s.names = {"density", "material"};
  s.values.resize(2);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      // Values with full float mantissas, so any conversion would show.
      s.values[0].push_back(base + 0.1f * static_cast<float>(i) +
                            1.0f / 3.0f * static_cast<float>(j));
      s.values[1].push_back(static_cast<float>((i + j) % 3));
    }
  return s;
}

ProfileFrame frame(double t, int n) {
  ProfileFrame f;
  f.time_s = t;
  for (int k = 0; k < n; ++k) {
    const double y = k * 1e-7 / 3.0;
    f.y_m.push_back(y);
    f.e_tkin.push_back(1e8 / 7.0 * k);
    f.e_int.push_back(2e8 / 11.0 * k);
    f.e_mkin.push_back(3e7 / 13.0 * k);
    f.e_macro.push_back(7e7 / 17.0 * k);
    f.pressure_pa.push_back(1e9 / 3.0 * k);
    f.density_kg_m3.push_back(8260.0 * (0.6 + 0.4 * k / n));
    f.spin_1_s.push_back(1e6 / 9.0 * k);
    f.porosity.push_back(0.4 * (n - k) / n);
    f.velocity_m_s.push_back(220.0 / 3.0 * k);
  }
  return f;
}

// Small readers over the C API; each closes what it opens.
double read_double_attr(hid_t obj, const char* name) {
  double v = 0;
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  EXPECT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, &v), 0);
  H5Aclose(a);
  return v;
}
int read_int_attr(hid_t obj, const char* name) {
  int v = 0;
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << name;
  EXPECT_GE(H5Aread(a, H5T_NATIVE_INT, &v), 0);
  H5Aclose(a);
  return v;
}
std::string read_units(hid_t dataset) {
  const hid_t a = H5Aopen(dataset, "units", H5P_DEFAULT);
  EXPECT_GE(a, 0);
  const hid_t t = H5Aget_type(a);
  std::string s(H5Tget_size(t), '\0');
  EXPECT_GE(H5Aread(a, t, s.data()), 0);
  H5Tclose(t);
  H5Aclose(a);
  return s.c_str();  // drop the terminator
}
template <class T>
std::vector<T> read_dataset(hid_t parent, const std::string& name, hid_t mem_type,
                            std::vector<hsize_t>* dims, std::string* units) {
  const hid_t d = H5Dopen2(parent, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  const hid_t sp = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  dims->assign(static_cast<size_t>(rank), 0);
  H5Sget_simple_extent_dims(sp, dims->data(), nullptr);
  std::vector<T> v(static_cast<size_t>(H5Sget_simple_extent_npoints(sp)));
  if (!v.empty()) {
    EXPECT_GE(H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  }
  *units = read_units(d);
  H5Sclose(sp);
  H5Dclose(d);
  return v;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(WriteHdf5, FieldsAndProfilesReadBackExactly) {
  const fs::path dir = fresh_dir("roundtrip");
  const std::string path = (dir / "run.h5").string();
  const std::vector<FieldSnapshot> snaps = {snapshot(1e-10, 3, 2, 1.0f),
                                            snapshot(2e-10, 3, 2, 5.0f)};
  const std::vector<ProfileFrame> frames = {frame(1.5e-10, 5), frame(3e-10, 5)};
  mesoshock::write_hdf5(path, snaps, frames);

  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  // The root says which engine results revision computed the numbers.
  EXPECT_EQ(read_int_attr(f, "results_revision"), mesoshock::kResultsRevision);
  for (size_t k = 0; k < snaps.size(); ++k) {
    const std::string gname = "/fields/000" + std::to_string(k);
    const hid_t g = H5Gopen2(f, gname.c_str(), H5P_DEFAULT);
    ASSERT_GE(g, 0) << gname;
    // Attributes are stored as written (doubles and ints: exact).
    EXPECT_EQ(read_double_attr(g, "time_s"), snaps[k].time_s);
    EXPECT_EQ(read_int_attr(g, "nx"), 3);
    EXPECT_EQ(read_int_attr(g, "ny"), 2);
    EXPECT_EQ(read_double_attr(g, "dx_m"), 1.25e-8);
    EXPECT_EQ(read_double_attr(g, "dy_m"), 2.5e-8);
    std::vector<hsize_t> dims;
    std::string units;
    const auto rho = read_dataset<float>(g, "density", H5T_NATIVE_FLOAT, &dims, &units);
    ASSERT_EQ(dims, (std::vector<hsize_t>{2, 3}));  // [ny][nx]
    EXPECT_EQ(units, "kg/m^3");
    EXPECT_EQ(rho, snaps[k].values[0]);  // float32 on disk: bit-exact
    const auto mat = read_dataset<float>(g, "material", H5T_NATIVE_FLOAT, &dims, &units);
    EXPECT_EQ(mat, snaps[k].values[1]);
    EXPECT_EQ(units, "1");
    H5Gclose(g);
  }
  const struct {
    const char* name;
    std::vector<double> ProfileFrame::*member;
    const char* units;
  } quantities[] = {{"y_m", &ProfileFrame::y_m, "m"},
                    {"e_tkin", &ProfileFrame::e_tkin, "J/m^3"},
                    {"e_int", &ProfileFrame::e_int, "J/m^3"},
                    {"e_mkin", &ProfileFrame::e_mkin, "J/m^3"},
                    {"e_macro", &ProfileFrame::e_macro, "J/m^3"},
                    {"pressure_pa", &ProfileFrame::pressure_pa, "Pa"},
                    {"density_kg_m3", &ProfileFrame::density_kg_m3, "kg/m^3"},
                    {"spin_1_s", &ProfileFrame::spin_1_s, "1/s"},
                    {"porosity", &ProfileFrame::porosity, "1"},
                    {"velocity_m_s", &ProfileFrame::velocity_m_s, "m/s"}};
  for (size_t k = 0; k < frames.size(); ++k) {
    const std::string gname = "/profiles/000" + std::to_string(k);
    const hid_t g = H5Gopen2(f, gname.c_str(), H5P_DEFAULT);
    ASSERT_GE(g, 0) << gname;
    EXPECT_EQ(read_double_attr(g, "time_s"), frames[k].time_s);
    for (const auto& q : quantities) {
      std::vector<hsize_t> dims;
      std::string units;
      const auto v = read_dataset<double>(g, q.name, H5T_NATIVE_DOUBLE, &dims, &units);
      EXPECT_EQ(v, frames[k].*q.member) << q.name;  // float64 on disk: bit-exact
      EXPECT_EQ(units, q.units) << q.name;
    }
    H5Gclose(g);
  }
  H5Fclose(f);
  // Nothing left under temporary names.
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_FALSE(fs::exists((dir / "run.xdmf.tmp").string()));
}

TEST(WriteHdf5, XdmfIndexesEverySnapshotRelativeToTheFile) {
  const fs::path dir = fresh_dir("xdmf");
  const std::string path = (dir / "run.h5").string();
  std::vector<FieldSnapshot> snaps = {snapshot(1e-10, 7, 4, 1.0f), snapshot(2e-10, 7, 4, 2.0f)};
  mesoshock::write_hdf5(path, snaps, {});
  const fs::path xdmf = dir / "run.xdmf";  // extension replaced, beside the HDF5 file
  ASSERT_TRUE(fs::exists(xdmf));
  const std::string x = slurp(xdmf);
  EXPECT_NE(x.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_NE(x.find("</Xdmf>"), std::string::npos);
  EXPECT_NE(x.find("CollectionType=\"Temporal\""), std::string::npos);
  // Relative references, one per field and snapshot, to the flat views of the fields.
  for (const char* ref :
       {"run.h5:/xdmf/0000/density", "run.h5:/xdmf/0000/material", "run.h5:/xdmf/0001/density",
        "run.h5:/xdmf/0001/material", "run.h5:/mesh/quads", "run.h5:/mesh/xy"})
    EXPECT_NE(x.find(ref), std::string::npos) << ref;
  EXPECT_EQ(x.find(dir.string()), std::string::npos);  // no absolute path
  // 7 x 4 cells: 28 quadrilaterals on 8 x 5 = 40 nodes, one value per cell.
  EXPECT_NE(x.find("TopologyType=\"Quadrilateral\" NumberOfElements=\"28\""), std::string::npos);
  EXPECT_NE(x.find("Dimensions=\"28 4\""), std::string::npos);
  EXPECT_NE(x.find("GeometryType=\"XY\""), std::string::npos);
  EXPECT_NE(x.find("Dimensions=\"40 2\""), std::string::npos);
  EXPECT_NE(x.find("<Time Value=\"2e-10\"/>"), std::string::npos);
  // Balanced grids: the collection plus one per snapshot.
  size_t open = 0, close = 0;
  for (size_t p = 0; (p = x.find("<Grid ", p)) != std::string::npos; ++p) ++open;
  for (size_t p = 0; (p = x.find("</Grid>", p)) != std::string::npos; ++p) ++close;
  EXPECT_EQ(open, 3u);
  EXPECT_EQ(close, 3u);

  // One snapshot: a lone uniform grid without a time (what meshio.read takes).
  mesoshock::write_hdf5(path, {snaps[0]}, {});
  const std::string one = slurp(xdmf);
  EXPECT_EQ(one.find("Collection"), std::string::npos);
  EXPECT_EQ(one.find("<Time"), std::string::npos);
  EXPECT_NE(one.find("<Grid Name=\"fields\" GridType=\"Uniform\">"), std::string::npos);
}

TEST(WriteHdf5, TheFlatViewsAreTheFieldsAndTheMeshIsTheCells) {
  const fs::path dir = fresh_dir("views");
  const std::string path = (dir / "run.h5").string();
  const FieldSnapshot s = snapshot(1e-10, 7, 4, 3.0f);
  mesoshock::write_hdf5(path, {s}, {}, {"{\"porosity\": 0.4}", "[{\"name\": \"x\"}]"});
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  // The virtual dataset reads back as the 2D field's bytes in row-major order.
  for (size_t k = 0; k < s.names.size(); ++k) {
    const hid_t d = H5Dopen2(f, ("/xdmf/0000/" + s.names[k]).c_str(), H5P_DEFAULT);
    ASSERT_GE(d, 0) << s.names[k];
    std::vector<float> got(28);
    ASSERT_GE(H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, got.data()), 0);
    EXPECT_EQ(got, s.values[k]) << s.names[k];
    H5Dclose(d);
  }
  // Cell j*nx+i = 2*7+3 is the quad of nodes (3,2), (4,2), (4,3), (3,3): node j*(nx+1)+i.
  const hid_t q = H5Dopen2(f, "/mesh/quads", H5P_DEFAULT);
  std::vector<int> quads(28 * 4);
  ASSERT_GE(H5Dread(q, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, quads.data()), 0);
  H5Dclose(q);
  EXPECT_EQ(std::vector<int>(quads.begin() + 17 * 4, quads.begin() + 18 * 4),
            (std::vector<int>{2 * 8 + 3, 2 * 8 + 4, 3 * 8 + 4, 3 * 8 + 3}));
  const hid_t xy = H5Dopen2(f, "/mesh/xy", H5P_DEFAULT);
  std::vector<double> nodes(40 * 2);
  ASSERT_GE(H5Dread(xy, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, nodes.data()), 0);
  H5Dclose(xy);
  EXPECT_DOUBLE_EQ(nodes[(3 * 8 + 4) * 2], 4 * s.dx);
  EXPECT_DOUBLE_EQ(nodes[(3 * 8 + 4) * 2 + 1], 3 * s.dy);
  // The provenance strings at the root.
  for (const char* name : {"spec_json", "materials_json"}) {
    const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    ASSERT_GE(a, 0) << name;
    H5Aclose(a);
  }
  H5Fclose(f);
  // Snapshots of two meshes are refused, naming the one that differs.
  try {
    mesoshock::write_hdf5(path, {s, snapshot(2e-10, 6, 4, 1.0f)}, {});
    FAIL() << "two meshes accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("snapshot 1: its mesh differs"), std::string::npos)
        << e.what();
  }
}

TEST(WriteHdf5, OverwritesAnEarlierFile) {
  const fs::path dir = fresh_dir("overwrite");
  const std::string path = (dir / "run.h5").string();
  mesoshock::write_hdf5(path, {snapshot(1e-10, 3, 2, 1.0f)}, {frame(0, 3)});
  mesoshock::write_hdf5(path, {snapshot(9e-10, 3, 2, 1.0f)}, {});
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gopen2(f, "/fields/0000", H5P_DEFAULT);
  EXPECT_EQ(read_double_attr(g, "time_s"), 9e-10);  // the second write's content
  H5Gclose(g);
  EXPECT_EQ(H5Lexists(f, "/profiles/0000", H5P_DEFAULT), 0);  // no stale groups
  H5Fclose(f);
}

TEST(WriteHdf5, FailuresNameThePathAndLeaveNothing) {
  const fs::path dir = fresh_dir("fail");
  const std::string missing = (dir / "no_such_dir" / "run.h5").string();
  try {
    mesoshock::write_hdf5(missing, {snapshot(0, 3, 2, 1.0f)}, {});
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  // A field of the wrong size is refused before anything is written.
  const std::string path = (dir / "bad.h5").string();
  FieldSnapshot bad = snapshot(0, 3, 2, 1.0f);
  bad.values[1].pop_back();
  EXPECT_THROW(mesoshock::write_hdf5(path, {bad}, {}), std::runtime_error);
  ProfileFrame ragged = frame(0, 4);
  ragged.e_int.pop_back();
  EXPECT_THROW(mesoshock::write_hdf5(path, {}, {ragged}), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir));  // no half-written or temporary files
}

// Big enough that its image (about 2 x 4 bytes x 256 x 256 = 512 KiB) cannot fit the limits below.
FieldSnapshot big_snapshot() {
  return snapshot(1e-9, 256, 256, 2.0f);
}

// Files the library has open (any kind of identifier inside a file): none once write_hdf5 has
// returned or thrown. A file left open is closed again by the library's shutdown at exit.
ssize_t open_hdf5_objects() {
  return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
}

// The process's file-size limit (RLIMIT_FSIZE) as a disk that refuses bytes: writes past it fail
// with EFBIG. Needs no privileges; SIGXFSZ is ignored while it holds, so the write only fails.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    rlimit l = saved_;
    l.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &l);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    ::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  sighandler_t old_handler_;
};

TEST(WriteHdf5, AFileTheDiskRefusesFailsWithErrnoLeavesNothingAndNoOpenFile) {
  const fs::path dir = fresh_dir("refused");
  const std::string path = (dir / "run.h5").string();
  ASSERT_EQ(open_hdf5_objects(), 0);
  {
    const FileSizeLimit limit(64 * 1024);  // an eighth of the image
    bool threw = false;
    try {
      mesoshock::write_hdf5(path, {big_snapshot()}, {frame(1e-9, 50)});
    } catch (const std::runtime_error& e) {
      threw = true;
      // The errno comes with it, so that a caller can tell a full disk from a bad file.
      const auto* sys = dynamic_cast<const std::system_error*>(&e);
      EXPECT_TRUE(sys && sys->code() == std::errc::file_too_large) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_TRUE(threw);
  }
  // Nothing under the final name nor a temporary, and the library holds no file open (exactly
  // 0: any identifier left behind is a leak that the library's shutdown trips over).
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_EQ(open_hdf5_objects(), 0);
  // The same write succeeds once the disk takes the bytes, and reads back.
  mesoshock::write_hdf5(path, {big_snapshot()}, {frame(1e-9, 50)});
  const FieldSnapshot back = mesoshock::read_hdf5_last_fields(path, {"density"});
  EXPECT_EQ(back.nx, 256);
  EXPECT_EQ(back.values.at(0), big_snapshot().values[0]);  // float32 bit for bit
  EXPECT_EQ(open_hdf5_objects(), 0);
}

// A real full disk: a 256 KiB tmpfs (mounting needs root; the default suite runs as root here).
TEST(WriteHdf5, AFullDiskFailsWithNoSpaceAndLeavesNothing) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const fs::path dir = fs::path(::testing::TempDir()) / "mesoshock_output_full_disk";
  ::umount2(dir.c_str(), MNT_DETACH);  // one left by an aborted run
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k"), 0) << std::strerror(errno);
  struct Unmount {
    std::string p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{dir.string()};
  const std::string path = (dir / "run.h5").string();
  bool threw = false;
  try {
    mesoshock::write_hdf5(path, {big_snapshot()}, {});
  } catch (const std::runtime_error& e) {
    threw = true;
    const auto* sys = dynamic_cast<const std::system_error*>(&e);
    EXPECT_TRUE(sys && sys->code() == std::errc::no_space_on_device) << e.what();
  }
  EXPECT_TRUE(threw);
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_EQ(open_hdf5_objects(), 0);
}

}  // namespace
