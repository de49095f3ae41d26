// The remote commands of the mesoshock CLI against a real server: submit prints the id,
// watch follows to the end, list/show/result/profiles read back, and the exit codes:
// 0 success, 1 job failed, 2 bad input, 3 server unreachable.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "server_process.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::test {
namespace {

class CliTest : public ::testing::Test {
 protected:
  TempDir dir;
  std::string err() const { return dir.file("cli.err"); }
};

TEST_F(CliTest, SubmitWatchListShowResultProfiles) {
  ServerProcess server({"--data-dir", dir.file("data"), "--workers", "1"}, dir.file("server.log"));
  const std::string s = "--server " + server.address();
  const CliRun sub = cli("submit " + s +
                             " --material stainless-steel --slab --cells 200 --velocity 1"
                             " --label campaign=cli --label run=1",
                         err());
  ASSERT_EQ(sub.code, 0) << read_text(err());
  const std::string id = sub.out.substr(0, sub.out.find('\n'));
  EXPECT_EQ(id.rfind("j-", 0), 0u) << sub.out;  // only the id, for scripts
  EXPECT_EQ(sub.out, id + "\n");

  const CliRun w = cli("watch " + s + " " + id, err());
  EXPECT_EQ(w.code, 0) << read_text(err());
  // Plain lines on stderr when not on a terminal: the state changes and a line per frame.
  EXPECT_NE(read_text(err()).find("job " + id + " succeeded"), std::string::npos);
  EXPECT_NE(read_text(err()).find("frame t="), std::string::npos);

  const CliRun show = cli("show " + s + " " + id + " --output json", err());
  ASSERT_EQ(show.code, 0);
  const auto job = nlohmann::json::parse(show.out);
  EXPECT_EQ(job["state"], "JOB_STATE_SUCCEEDED");
  EXPECT_EQ(job["spec"]["labels"]["campaign"], "cli");
  EXPECT_EQ(job["spec"]["cells"], 200);  // snake_case JSON mapping of the spec

  const CliRun res = cli("result " + s + " " + id + " --output json", err());
  ASSERT_EQ(res.code, 0);
  // Hugoniot of Table 1's steel at 1 km/s: 47.1 GPa (see server_test); within 10 %.
  EXPECT_NEAR(nlohmann::json::parse(res.out)["p_cal_gpa"].get<double>(), 47.1, 4.7);

  const CliRun list = cli("list " + s + " --label campaign=cli --state succeeded", err());
  ASSERT_EQ(list.code, 0);
  EXPECT_NE(list.out.find(id), std::string::npos);
  EXPECT_EQ(cli("list " + s + " --label campaign=other --output json", err()).out.find(id),
            std::string::npos);

  const CliRun csv = cli("profiles " + s + " " + id + " -o csv", err());
  ASSERT_EQ(csv.code, 0);
  EXPECT_EQ(csv.out.rfind("frame,time_us,y_um,e_tkin_kj_kg,", 0), 0u);
  // 10 frames of one 200-cell column: 2000 rows after the header.
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 2001);
  const CliRun js = cli("profiles " + s + " " + id + " -o json --out " + dir.file("p.json"), err());
  ASSERT_EQ(js.code, 0);
  EXPECT_EQ(nlohmann::json::parse(read_text(dir.file("p.json")))["frames"].size(), 10u);
}

TEST_F(CliTest, ExitCodes) {
  ServerProcess server({"--data-dir", dir.file("data"), "--workers", "1"}, dir.file("server.log"));
  const std::string s = "--server " + server.address();
  // Bad input named by the server: INVALID_ARGUMENT -> 2.
  const CliRun bad =
      cli("submit " + s + " --material ni-alloy-1 --porosity 0.9 --d-min 1 --velocity 0.5", err());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(read_text(err()).find("porosity must be in [0, 0.7] (got 0.9)"), std::string::npos);
  // An unknown job: NOT_FOUND -> 2.
  EXPECT_EQ(cli("show " + s + " j-000000000000", err()).code, 2);
  // A bad label: usage -> 2.
  EXPECT_EQ(cli("list " + s + " --label nokey", err()).code, 2);
  // A cancelled job's result is not a success -> 1.
  const CliRun sub = cli("submit " + s +
                             " --material stainless-steel --slab --cells 2000 "
                             "--velocity 1",
                         err());
  ASSERT_EQ(sub.code, 0);
  const std::string id = sub.out.substr(0, sub.out.find('\n'));
  EXPECT_EQ(cli("cancel " + s + " " + id, err()).code, 0);
  EXPECT_EQ(cli("result " + s + " " + id, err()).code, 1);
  // Nothing listening -> 3, and the message says what to do.
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(), 0);
  const CliRun gone = cli("list " + s, err());
  EXPECT_EQ(gone.code, 3);
  EXPECT_NE(read_text(err()).find("start one with mesoshock-server, or pass --server"),
            std::string::npos);
}

}  // namespace
}  // namespace mesoshock::test
