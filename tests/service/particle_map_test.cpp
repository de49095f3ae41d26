// The particle map of a remote job: GetParticleMap against a real server (the map is the last
// snapshot of the job's HDF5 file, byte for byte; the status codes of the cases without one;
// the token and the message-size limit), and `mesoshock plot` drawing the particle map and
// energy profiles from it, or only the profile figures, with a note, from a server that has no
// map to give.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mesoshock/output.hpp"
#include "server_process.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::test {
namespace {

using grpc::StatusCode;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

v1::JobSpec slab(int cells) {
  v1::JobSpec s;
  s.mutable_material()->set_name("stainless-steel");
  s.set_slab(true);
  s.set_cells(cells);
  s.set_velocity_km_s(1.0);
  return s;
}

v1::Job submit(v1::Mesoshock::Stub& stub, const v1::JobSpec& spec, const std::string& token = "") {
  v1::SubmitJobRequest req;
  *req.mutable_spec() = spec;
  v1::Job job;
  auto ctx = context(30, token);
  const grpc::Status st = stub.SubmitJob(ctx.get(), req, &job);
  EXPECT_TRUE(st.ok()) << st.error_message();
  return job;
}

// Polls until the job is in a terminal state.
v1::Job wait_done(v1::Mesoshock::Stub& stub, const std::string& id, const std::string& token = "") {
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  v1::Job j;
  while (std::chrono::steady_clock::now() < deadline) {
    v1::GetJobRequest req;
    req.set_id(id);
    auto ctx = context(30, token);
    EXPECT_TRUE(stub.GetJob(ctx.get(), req, &j).ok());
    if (j.state() >= v1::JOB_STATE_SUCCEEDED) return j;
    std::this_thread::sleep_for(50ms);
  }
  ADD_FAILURE() << "job " << id << " did not finish";
  return j;
}

grpc::Status particle_map(v1::Mesoshock::Stub& stub, const std::string& id, v1::ParticleMap* out,
                          const std::string& token = "") {
  v1::GetParticleMapRequest req;
  req.set_id(id);
  auto ctx = context(30, token);
  return stub.GetParticleMap(ctx.get(), req, out);
}

// Width and height from a PNG's IHDR chunk (the first chunk, by the PNG specification).
std::pair<int, int> png_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  EXPECT_TRUE(in && h[1] == 'P' && h[2] == 'N' && h[3] == 'G') << path << " is not a PNG";
  EXPECT_EQ(std::string(reinterpret_cast<char*>(h + 12), 4), "IHDR");
  auto be32 = [&](int at) {
    return (h[at] << 24) | (h[at + 1] << 16) | (h[at + 2] << 8) | h[at + 3];
  };
  return {be32(16), be32(20)};
}

class ParticleMapTest : public ::testing::Test {
 protected:
  TempDir dir;
  std::string err() const { return dir.file("cli.err"); }
  std::unique_ptr<ServerProcess> start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--data-dir", dir.file("data"), "--stats-interval",
                                     "0",          "--workers",      "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<ServerProcess>(args, dir.file("server.log"));
  }
};

TEST_F(ParticleMapTest, IsTheLastSnapshotOfTheJobsFieldsFile) {
  auto server = start();
  auto stub = server->stub();
  const v1::Job job = wait_done(*stub, submit(*stub, tiny_powder()).id());
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.error();

  v1::ParticleMap map;
  const grpc::Status st = particle_map(*stub, job.id(), &map);
  ASSERT_TRUE(st.ok()) << st.error_message();
  const FieldSnapshot file = read_hdf5_last_fields(job.result().hdf5_path(), {"material"});
  EXPECT_EQ(map.id(), job.id());
  EXPECT_EQ(map.nx(), file.nx);
  EXPECT_EQ(map.ny(), file.ny);
  EXPECT_DOUBLE_EQ(map.dx_um(), file.dx * 1e6);
  EXPECT_DOUBLE_EQ(map.dy_um(), file.dy * 1e6);
  EXPECT_DOUBLE_EQ(map.time_us(), file.time_s * 1e6);
  ASSERT_EQ(map.material().size(), static_cast<size_t>(file.nx) * file.ny);
  bool particles = false;
  for (size_t k = 0; k < map.material().size(); ++k) {
    const int v = static_cast<unsigned char>(map.material()[k]);
    ASSERT_EQ(static_cast<float>(v), file.values[0][k]) << "cell " << k;
    particles |= v > 0;
  }
  EXPECT_TRUE(particles);
}

TEST_F(ParticleMapTest, StatusWithoutAMap) {
  auto server = start();
  auto stub = server->stub();
  v1::ParticleMap map;
  EXPECT_EQ(particle_map(*stub, "", &map).error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(particle_map(*stub, "j-000000000000", &map).error_code(), StatusCode::NOT_FOUND);

  // Its fields file gone from the data directory: NOT_FOUND, naming the file.
  const v1::Job job = wait_done(*stub, submit(*stub, slab(50)).id());
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED);
  ASSERT_TRUE(particle_map(*stub, job.id(), &map).ok());
  fs::remove(job.result().hdf5_path());
  const grpc::Status gone = particle_map(*stub, job.id(), &map);
  EXPECT_EQ(gone.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(gone.error_message().find(job.result().hdf5_path()), std::string::npos)
      << gone.error_message();

  // A cancelled job wrote no fields: NOT_FOUND.
  const v1::Job slow = submit(*stub, slab(4000));
  v1::CancelJobRequest creq;
  creq.set_id(slow.id());
  v1::Job cancelled;
  auto ctx = context();
  ASSERT_TRUE(stub->CancelJob(ctx.get(), creq, &cancelled).ok());
  ASSERT_EQ(wait_done(*stub, slow.id()).state(), v1::JOB_STATE_CANCELLED);
  const grpc::Status none = particle_map(*stub, slow.id(), &map);
  EXPECT_EQ(none.error_code(), StatusCode::NOT_FOUND);
  EXPECT_NE(none.error_message().find("has no fields file"), std::string::npos);
}

TEST_F(ParticleMapTest, QueuedJobIsAFailedPreconditionAndTheTokenIsRequired) {
  { std::ofstream(dir.file("token")) << "s3cret\n"; }
  auto server = start({"--paused", "--token-file", dir.file("token")});
  auto stub = server->stub();
  const v1::Job job = submit(*stub, tiny_powder(), "s3cret");
  v1::ParticleMap map;
  EXPECT_EQ(particle_map(*stub, job.id(), &map).error_code(), StatusCode::UNAUTHENTICATED);
  const grpc::Status st = particle_map(*stub, job.id(), &map, "s3cret");
  EXPECT_EQ(st.error_code(), StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(st.error_message().find("has not finished"), std::string::npos) << st.error_message();
}

TEST_F(ParticleMapTest, AMapLargerThanTheMessageLimitIsRefusedWithTheRemedy) {
  auto server = start({"--max-message-bytes", "1024"});
  auto stub = server->stub();
  const v1::Job job = wait_done(*stub, submit(*stub, slab(1500)).id());  // 1 x 1500+ cells
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED);
  v1::ParticleMap map;
  const grpc::Status st = particle_map(*stub, job.id(), &map);
  EXPECT_EQ(st.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(st.error_message().find("max-message-bytes"), std::string::npos) << st.error_message();
}

TEST_F(ParticleMapTest, PlotWritesTheParticleMapAndTheProfiles) {
  auto server = start();
  auto stub = server->stub();
  const v1::Job job = wait_done(*stub, submit(*stub, tiny_powder()).id());
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.error();
  const FieldSnapshot file = read_hdf5_last_fields(job.result().hdf5_path(), {"material"});

  const std::string prefix = dir.file("fig");
  const std::string s = " --server " + server->address();
  const CliRun js = cli("plot " + job.id() + s + " --out " + prefix + " -o json", err());
  ASSERT_EQ(js.code, 0) << read_text(err());
  const auto j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j.at("id"), job.id());
  const std::vector<std::string> want = {prefix + "_compaction.png",
                                         prefix + "_density_pressure.png", prefix + "_spin.png"};
  EXPECT_EQ(j.at("figures").get<std::vector<std::string>>(), want);
  EXPECT_FALSE(j.contains("particles_not_drawn"));
  // The map is the server's snapshot: a bed 2 diameters across and 1 along, with half a
  // diameter of piston and the compacted layer, is less than 1.6 times wider than tall, so the
  // profiles sit beside the map in an 1800 px wide figure.
  EXPECT_GT(file.nx, 0);
  EXPECT_EQ(png_size(prefix + "_compaction.png").first, 1800);
  for (const auto& p : want) EXPECT_GT(fs::file_size(p), 1000u) << p;

  // The table output: the paths, one a line.
  const CliRun table = cli("plot " + job.id() + s + " --out " + prefix, err());
  ASSERT_EQ(table.code, 0);
  EXPECT_EQ(table.out, want[0] + "\n" + want[1] + "\n" + want[2] + "\n");

  // Without the fields file: the profiles still, a note, exit 0.
  fs::remove(job.result().hdf5_path());
  for (const auto& p : want) fs::remove(p);
  const CliRun partial = cli("plot " + job.id() + s + " --out " + prefix + " -o json", err());
  ASSERT_EQ(partial.code, 0) << read_text(err());
  const auto p = nlohmann::json::parse(partial.out);
  EXPECT_EQ(p.at("figures").get<std::vector<std::string>>(),
            (std::vector<std::string>{prefix + "_profiles.png", want[1], want[2]}));
  EXPECT_NE(p.at("particles_not_drawn").get<std::string>().find("no longer on the server"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(prefix + "_compaction.png"));
  EXPECT_NE(read_text(err()).find("particle map not drawn"), std::string::npos);

  // Bad usage and an unreachable server keep their exit codes.
  EXPECT_EQ(cli("plot " + job.id() + s + " -o yaml", err()).code, 2);
  server->signal(SIGTERM);
  ASSERT_EQ(server->wait(), 0);
  EXPECT_EQ(cli("plot " + job.id() + s + " --out " + prefix, err()).code, 3);
}

TEST_F(ParticleMapTest, FieldsFetchesTheJobsFileWholeAndWritesItsIndex) {
  auto server = start();
  auto stub = server->stub();
  const v1::Job job = wait_done(*stub, submit(*stub, tiny_powder()).id());
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.error();
  const std::string out = dir.file("copy.h5");
  const CliRun js =
      cli("fields " + job.id() + " --server " + server->address() + " --out " + out + " -o json",
          err());
  ASSERT_EQ(js.code, 0) << read_text(err());
  // Byte for byte the server's file, its size reported; no temporary left behind.
  EXPECT_EQ(read_text(out), read_text(job.result().hdf5_path()));
  EXPECT_EQ(nlohmann::json::parse(js.out).at("bytes").get<std::uintmax_t>(),
            fs::file_size(job.result().hdf5_path()));
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  // The index beside it names the copy, not the server's file.
  const std::string x = read_text(dir.file("copy.xdmf"));
  EXPECT_NE(x.find("copy.h5:/mesh/quads"), std::string::npos) << x;
  EXPECT_EQ(x.find(job.id() + ".h5"), std::string::npos);
  EXPECT_EQ(read_hdf5_last_fields(out, {"material"}).values,
            read_hdf5_last_fields(job.result().hdf5_path(), {"material"}).values);

  // An unknown job: NOT_FOUND (exit 2), nothing written.
  const std::string none = dir.file("none.h5");
  EXPECT_EQ(
      cli("fields j-000000000000 --server " + server->address() + " --out " + none, err()).code, 2);
  EXPECT_FALSE(fs::exists(none));
  EXPECT_FALSE(fs::exists(none + ".tmp"));
}

// A server from before GetParticleMap: it answers GetJob and GetProfiles, and UNIMPLEMENTED
// (the generated base class) for the map.
class OldServer final : public v1::Mesoshock::Service {
 public:
  grpc::Status GetJob(grpc::ServerContext*, const v1::GetJobRequest* req, v1::Job* out) override {
    out->set_id(req->id());
    out->set_state(v1::JOB_STATE_SUCCEEDED);
    *out->mutable_spec() = tiny_powder();
    out->mutable_result()->set_hdf5_path("/srv/mesoshock/jobs/" + req->id() + ".h5");
    return grpc::Status::OK;
  }
  grpc::Status GetProfiles(grpc::ServerContext*, const v1::GetProfilesRequest*,
                           grpc::ServerWriter<v1::ProfileFrame>* writer) override {
    v1::ProfileFrame f;
    f.set_time_us(0.5);
    for (int k = 0; k < 8; ++k) {
      f.add_y_um(0.2 * k);
      f.add_e_tkin_kj_kg(10.0 * k);
      f.add_e_int_kj_kg(5.0 * k);
      f.add_e_mkin_kj_kg(2.0 * k);
    }
    writer->Write(f);
    return grpc::Status::OK;
  }
};

TEST_F(ParticleMapTest, PlotAgainstAnOlderServerDrawsTheProfilesOnly) {
  OldServer service;
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  const std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_TRUE(server && port > 0);

  const std::string prefix = dir.file("old");
  const CliRun js = cli("plot j-0123456789ab --server 127.0.0.1:" + std::to_string(port) +
                            " --out " + prefix + " -o json",
                        err());
  ASSERT_EQ(js.code, 0) << read_text(err());
  const auto j = nlohmann::json::parse(js.out);
  // Its frames carry the energies only: the energy profiles alone.
  EXPECT_EQ(j.at("figures").get<std::vector<std::string>>(),
            (std::vector<std::string>{prefix + "_profiles.png"}));
  EXPECT_TRUE(j.contains("particles_not_drawn"));
  EXPECT_TRUE(fs::exists(prefix + "_profiles.png"));
  EXPECT_FALSE(fs::exists(prefix + "_compaction.png"));
  const std::string note = read_text(err());
  EXPECT_NE(note.find("predates"), std::string::npos) << note;
  EXPECT_NE(note.find("/srv/mesoshock/jobs/j-0123456789ab.h5"), std::string::npos) << note;
  server->Shutdown(std::chrono::system_clock::now() + 1s);
}

}  // namespace
}  // namespace mesoshock::test
