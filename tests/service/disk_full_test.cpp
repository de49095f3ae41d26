// mesoshock-server on a real small filesystem (a tmpfs; mounting needs root, and CI runs as
// root): a disk that fills up while jobs run holds them, says so (health NOT_SERVING, a log
// line, submissions refused with RESOURCE_EXHAUSTED naming the disk) and runs them all once
// the disk is enlarged; a fields file that cannot be written fails its job, leaves no partial
// file, and the server still exits 0 at SIGTERM.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <thread>

#include "server_process.hpp"
#include "temp_dir.hpp"

namespace mesoshock::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// A general scene of nx x ny cells of the Ni alloy's fluid, stopped after 3 steps: it runs in
// milliseconds and its fields file holds 9 float32 fields, 36 bytes per cell. `tag` makes specs
// differ (the background's energy) so that none joins or is answered by another.
v1::JobSpec scene(int nx, int ny, int tag = 0) {
  v1::JobSpec s;
  auto* g = s.mutable_scene();
  g->set_width_um(nx);
  g->set_height_um(ny);
  g->set_cells_x(nx);
  g->set_cells_y(ny);
  g->add_materials()->set_name("ni-alloy-1-fluid");
  auto* bg = g->mutable_background();
  bg->set_material(0);
  bg->set_density_g_cc(8.26);
  bg->set_energy_kj_kg(1.0 + tag);
  g->set_bottom(v1::BOUNDARY_PISTON);
  g->set_piston_velocity_km_s(1.0);
  g->set_end_time_us(1.0);
  g->set_max_steps(3);
  return s;
}

// A tmpfs of the given size at path, unmounted (lazily) on scope exit.
class SmallDisk {
 public:
  SmallDisk(const std::string& path, const std::string& size) : path_(path) {
    fs::create_directories(path);
    ok_ = ::mount("tmpfs", path.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
    if (!ok_) error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (ok_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  bool resize(const std::string& size) {
    return ::mount("tmpfs", path_.c_str(), "tmpfs", MS_REMOUNT, ("size=" + size).c_str()) == 0;
  }

 private:
  std::string path_;
  bool ok_ = false;
  std::string error_;
};

class DiskFullTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  }
  TempDir dir;
  std::string log() const { return dir.file("server.log"); }

  static grpc::Status submit(v1::Mesoshock::Stub& stub, const v1::JobSpec& spec, v1::Job* job) {
    v1::SubmitJobRequest req;
    *req.mutable_spec() = spec;
    auto ctx = context();
    return stub.SubmitJob(ctx.get(), req, job);
  }
  static v1::Job get(v1::Mesoshock::Stub& stub, const std::string& id) {
    v1::GetJobRequest req;
    req.set_id(id);
    v1::Job job;
    auto ctx = context();
    EXPECT_TRUE(stub.GetJob(ctx.get(), req, &job).ok());
    return job;
  }
  static bool all_terminal(v1::Mesoshock::Stub& stub, const std::vector<std::string>& ids) {
    for (const auto& id : ids) {
      if (get(stub, id).state() < v1::JOB_STATE_SUCCEEDED) return false;
    }
    return true;
  }
};

// The case: data directory and database on a 3 MB tmpfs, two workers, jobs whose
// fields files (about 250 KB each) fill it. Every job is kept: none fails, none is dropped; the
// server says it is out of space; once the disk is enlarged every job runs and succeeds.
TEST_F(DiskFullTest, AFullDiskHoldsTheJobsAndRunsThemAllOnceItIsEnlarged) {
  const std::string mnt = dir.file("mnt");
  SmallDisk disk(mnt, "3m");
  ASSERT_TRUE(disk.ok()) << disk.error();
  ServerProcess server({"--data-dir", mnt + "/data", "--workers", "2", "--stats-interval", "0"},
                       log());
  auto stub = server.stub();
  std::vector<std::string> ids;
  int refused = 0;
  for (int k = 0; k < 16; ++k) {
    v1::Job job;
    const grpc::Status st = submit(*stub, scene(70, 100, k), &job);
    if (st.ok()) {
      ids.push_back(job.id());
    } else {
      // Refused only for the disk, and then with the disk named.
      EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
      EXPECT_NE(st.error_message().find(mnt), std::string::npos) << st.error_message();
      ++refused;
    }
  }
  ASSERT_GE(ids.size(), 8u) << "the submissions themselves should fit";

  // The disk fills: the server stops, says why, and keeps every job.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (read_text(log()).find("event=out_of_space") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_NE(read_text(log()).find("event=out_of_space"), std::string::npos) << read_text(log());
  std::this_thread::sleep_for(1500ms);            // the running jobs meet the full disk too
  EXPECT_EQ(health_status(server.channel()), 2);  // NOT_SERVING
  v1::Job refused_job;
  const grpc::Status st = submit(*stub, scene(10, 10, 99), &refused_job);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  EXPECT_NE(st.error_message().find("out of disk space on " + mnt), std::string::npos)
      << st.error_message();
  int waiting = 0;
  for (const auto& id : ids) {
    const v1::Job j = get(*stub, id);
    // Nothing runs while the disk is full, nothing failed for it, nothing is lost.
    EXPECT_TRUE(j.state() == v1::JOB_STATE_QUEUED || j.state() == v1::JOB_STATE_SUCCEEDED)
        << id << " is " << v1::JobState_Name(j.state()) << ": " << j.error();
    waiting += j.state() == v1::JOB_STATE_QUEUED;
  }
  EXPECT_GT(waiting, 0) << "the disk filled before every job had run";

  // Room again: every job runs, the server serves again and takes submissions.
  ASSERT_TRUE(disk.resize("64m"));
  const auto done_by = std::chrono::steady_clock::now() + 120s;
  while (!all_terminal(*stub, ids) && std::chrono::steady_clock::now() < done_by) {
    std::this_thread::sleep_for(100ms);
  }
  for (const auto& id : ids) {
    const v1::Job j = get(*stub, id);
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << id << ": " << j.error();
    EXPECT_TRUE(fs::is_regular_file(j.result().hdf5_path())) << id;
    // The file is whole: 9 fields of 70 x 100 float32 are at least 252 000 bytes.
    EXPECT_GE(fs::file_size(j.result().hdf5_path()), 252000u) << id;
  }
  EXPECT_EQ(health_status(server.channel()), 1);  // SERVING
  EXPECT_NE(read_text(log()).find("event=space_available"), std::string::npos);
  v1::Job late;
  EXPECT_TRUE(submit(*stub, scene(10, 10, 98), &late).ok());
  // No temporary file is left in the jobs directory.
  for (const auto& e : fs::directory_iterator(mnt + "/data/jobs")) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(), 0);
}

// The database on a roomy disk, the data directory on a 3 MB tmpfs: a fields file larger than
// its whole disk (5.8 MB) fails its job, saying why; the files of the jobs after it fill the
// disk, and those that find no room wait. No job succeeds without its whole file, no partial
// file is left, and SIGTERM afterwards exits 0 (a file left open inside the HDF5 library by a
// failed write crashed its shutdown at exit).
TEST_F(DiskFullTest, FieldsFilesThatCannotBeWrittenNeverPassForResultsAndTheServerExitsCleanly) {
  const std::string mnt = dir.file("mnt");
  SmallDisk disk(mnt, "3m");
  ASSERT_TRUE(disk.ok()) << disk.error();
  ServerProcess server({"--data-dir", mnt + "/data", "--db", dir.file("jobs.db"), "--workers", "2",
                        "--stats-interval", "0"},
                       log());
  auto stub = server.stub();
  v1::Job big;
  ASSERT_TRUE(submit(*stub, scene(400, 400), &big).ok());
  std::vector<std::string> ids;
  for (int k = 0; k < 15; ++k) {
    v1::Job job;
    if (submit(*stub, scene(70, 100, k), &job).ok()) ids.push_back(job.id());
  }
  // Until the big job has failed and the disk is full (or all ran).
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (std::chrono::steady_clock::now() < deadline &&
         (get(*stub, big.id()).state() < v1::JOB_STATE_SUCCEEDED ||
          (read_text(log()).find("event=out_of_space") == std::string::npos &&
           !all_terminal(*stub, ids)))) {
    std::this_thread::sleep_for(50ms);
  }
  std::this_thread::sleep_for(1500ms);  // the jobs in flight meet the full disk too
  const v1::Job b = get(*stub, big.id());
  EXPECT_EQ(b.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(b.result().hdf5_path(), "");
  EXPECT_NE(b.error().find("fields file could not be written"), std::string::npos) << b.error();
  EXPECT_NE(b.error().find("No space left on device"), std::string::npos) << b.error();
  int succeeded = 0;
  for (const auto& id : ids) {
    const v1::Job j = get(*stub, id);
    if (j.state() == v1::JOB_STATE_SUCCEEDED) {
      ++succeeded;
      // 9 fields of 70 x 100 float32: a whole file is at least 252 000 bytes.
      EXPECT_FALSE(j.result().hdf5_path().empty()) << id << " succeeded without its file";
      if (j.result().hdf5_path().empty()) continue;
      EXPECT_GE(fs::file_size(j.result().hdf5_path()), 252000u) << id;
    } else {
      EXPECT_EQ(j.state(), v1::JOB_STATE_QUEUED) << id << ": " << j.error();  // waiting for room
    }
  }
  EXPECT_GT(succeeded, 0);
  // Nothing of the big job is left on the disk, and no temporary file of any job.
  for (const auto& e : fs::directory_iterator(mnt + "/data/jobs")) {
    EXPECT_EQ(e.path().string().find(big.id()), std::string::npos) << e.path();
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(), 0);  // no crash in the HDF5 library's shutdown (was 139)
}

}  // namespace
}  // namespace mesoshock::test
