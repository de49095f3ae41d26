// `mesoshock campaign` and `mesoshock plot` end to end: a mesoshock-server on a free port, a
// two-job grid of tiny beds, the JSON output parsed back, the profile PNG of one job.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/client_run.hpp"

namespace {

namespace fs = std::filesystem;

using mesoshock::test::Output;
using mesoshock::test::run;

class CampaignCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mesoshock-campaign-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      const std::string server = std::string(MESOSHOCK_BINARY_DIR) + "/server/mesoshock-server";
      const std::string data = (dir_ / "data").string();
      execl(server.c_str(), server.c_str(), "--listen", "127.0.0.1:0", "--data-dir", data.c_str(),
            "--workers", "2", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    FILE* in = fdopen(fds[0], "r");
    ASSERT_NE(in, nullptr);
    std::array<char, 512> line{};
    while (fgets(line.data(), line.size(), in)) {
      const std::string s = line.data();
      const auto at = s.find("listening on ");
      if (at != std::string::npos) {
        addr_ = s.substr(at + 13);
        addr_.erase(addr_.find_last_not_of(" \r\n") + 1);
        break;
      }
    }
    server_out_ = in;
    ASSERT_FALSE(addr_.empty()) << "the server did not say where it listens";
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
    if (server_out_) fclose(server_out_);
    fs::remove_all(dir_);
  }
  fs::path dir_;
  pid_t pid_ = -1;
  FILE* server_out_ = nullptr;
  std::string addr_;
};

TEST_F(CampaignCli, GridOfTwoJobsSucceedsWithRegimesAndPrediction) {
  const Output o = run(
      "campaign --materials ni-alloy-1 --porosities 0.4 --velocities 0.22,1.1 --sizes 0.74-0.88 "
      "--fidelity fast --particles-across 3 --particles-along 2 --name cli-test --server " +
      addr_ + " --output json");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j.at("campaign"), "cli-test");
  const auto& jobs = j.at("jobs");
  ASSERT_EQ(jobs.size(), 2u);
  std::string fast_id;
  for (const auto& job : jobs) {
    EXPECT_EQ(job.at("state"), "succeeded");
    EXPECT_EQ(job.at("material"), "ni-alloy-1");
    EXPECT_GT(job.at("p_st_gpa").get<double>(), 0);
    if (job.at("velocity_km_s").get<double>() > 1.0) {
      EXPECT_EQ(job.at("regime"), "dynamic");
      fast_id = job.at("id");
    }
  }
  ASSERT_FALSE(fast_id.empty());
  ASSERT_EQ(j.at("predict").size(), 1u);
  EXPECT_NEAR(j.at("predict")[0].at("p_c1_gpa").get<double>(), 3.20, 0.05);

  const std::string prefix = (dir_ / "fast").string();
  const Output p = run("plot " + fast_id + " --server " + addr_ + " --out " + prefix);
  ASSERT_EQ(p.status, 0) << p.out;
  EXPECT_NE(p.out.find(prefix + "_compaction.png"), std::string::npos) << p.out;
  EXPECT_GT(fs::file_size(prefix + "_compaction.png"), 1000u);
}

TEST_F(CampaignCli, LocalCampaignRunsInProcessAsTheServerWould) {
  // --local: the same grid in this process, no server. Each job is the engine's run of its
  // spec, so its E_mkin equals `mesoshock run` of that spec to the bit, and each cell reports
  // its majority over the packings as with a server. In this 3 x 2 bed packing 1 is dynamic
  // (E_mkin/E_ds about 2.6) and packing 2 locally dynamic (about 0.5): a tie, which goes to the
  // label of the median ratio (about 1.5, dynamic), with a share of one half.
  const Output o =
      run("campaign --materials ni-alloy-1 --porosities 0.4 --velocities 1.1 --sizes 0.74-0.88 "
          "--fidelity fast --particles-across 3 --particles-along 2 --seeds 2 --name local-test "
          "--local --parallel 2 --output json");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto j = nlohmann::json::parse(o.out.substr(o.out.find('{')));
  ASSERT_EQ(j.at("jobs").size(), 2u);
  double e_mkin_seed1 = 0;
  for (const auto& job : j.at("jobs")) {
    EXPECT_EQ(job.at("state"), "succeeded");
    EXPECT_EQ(job.at("regime"), job.at("seed") == 1 ? "dynamic" : "transitional");
    if (job.at("seed") == 1) e_mkin_seed1 = job.at("e_mkin_kj_kg").get<double>();
  }
  ASSERT_EQ(j.at("cells").size(), 1u);
  EXPECT_EQ(j.at("cells")[0].at("majority"), "dynamic");
  EXPECT_DOUBLE_EQ(j.at("cells")[0].at("majority_share").get<double>(), 0.5);
  const Output r =
      run("run --material ni-alloy-1 --porosity 0.4 --velocity 1.1 --d-min 0.74 --d-max 0.88 "
          "--fidelity fast --particles-across 3 --particles-along 2 --output json --no-record");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string last = r.out.substr(r.out.find_last_of('\n', r.out.size() - 2) + 1);
  EXPECT_EQ(nlohmann::json::parse(last).at("e_mkin_kj_kg").get<double>(), e_mkin_seed1);
  // --local with --server is refused, naming both.
  const Output bad =
      run("campaign --materials ni-alloy-1 --porosities 0.4 --velocities 1.1 "
          "--sizes 0.8 --local "
          "--server " +
              addr_,
          "&1");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("--local"), std::string::npos) << bad.out;
}

TEST_F(CampaignCli, BedSidesReachTheJobs) {
  // A campaign of cut beds runs the same job as `mesoshock run --bed-sides cut` locally: the
  // same E_mkin to the bit (same engine, same spec), and not the walls' (another bed).
  const std::string scene =
      "--material ni-alloy-1 --porosity 0.4 --velocity 1.1 --d-min 0.74 --d-max 0.88 "
      "--fidelity fast --particles-across 3 --particles-along 2 --output json --no-record";
  const Output cut_local = run("run " + scene + " --bed-sides cut");
  const Output walls_local = run("run " + scene);
  ASSERT_EQ(cut_local.status, 0) << cut_local.out;
  ASSERT_EQ(walls_local.status, 0) << walls_local.out;
  // `run --output json` prints the result as its last line.
  auto e_mkin = [](const std::string& out) {
    const std::string last = out.substr(out.find_last_of('\n', out.size() - 2) + 1);
    return nlohmann::json::parse(last).at("e_mkin_kj_kg").get<double>();
  };
  const double cut_e = e_mkin(cut_local.out), walls_e = e_mkin(walls_local.out);
  const Output o =
      run("campaign --materials ni-alloy-1 --porosities 0.4 --velocities 1.1 --sizes 0.74-0.88 "
          "--fidelity fast --particles-across 3 --particles-along 2 --bed-sides cut --name cut "
          "--server " +
          addr_ + " --output json");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto jobs = nlohmann::json::parse(o.out).at("jobs");
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].at("e_mkin_kj_kg").get<double>(), cut_e);
  EXPECT_NE(jobs[0].at("e_mkin_kj_kg").get<double>(), walls_e);
  // A campaign file with another value is refused before anything is submitted.
  const fs::path file = dir_ / "bad_sides.json";
  std::ofstream(file) << R"({"materials": ["ni-alloy-1"], "porosities": [0.4],
    "velocities_km_s": [1.1], "sizes_um": [[0.74, 0.88]], "bed_sides": "sides"})";
  const Output bad = run("campaign " + file.string() + " --server " + addr_, "&1");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("bed_sides must be"), std::string::npos) << bad.out;
}

TEST_F(CampaignCli, BadInputExitsTwo) {
  EXPECT_EQ(run("campaign --materials ni-alloy-1 --porosities 0.4 --velocities 9 --sizes 0.8 "
                "--server " +
                addr_)
                .status,
            2);
  EXPECT_EQ(run("campaign --porosities 0.4 --velocities 1 --sizes 0.8 --server " + addr_).status,
            2);
}

}  // namespace
