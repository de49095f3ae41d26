// Studies end to end: the study commands locally and through a mesoshock-server (the same
// answer), a repeated study answered by the result cache, and a server killed mid-study that
// resumes it without losing or doubling a run. Tiny beds (4 x 3 particles) at fast fidelity so
// that each run takes a fraction of a second.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

#include "../common/client_run.hpp"
#include "../service/server_process.hpp"
#include "store.hpp"

namespace mesoshock {
namespace {

namespace fs = std::filesystem;
using service::JobFilter;
using service::Store;
using service::StudyState;

// Ports of this test's servers.
constexpr int kPortEndToEnd = 51110, kPortKilled = 51111, kPortCampaign = 51112;

const std::string kCondition =
    "--material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 --fidelity fast "
    "--particles-across 4 --particles-along 3 --seeds 2";
const std::string kTransition = "transition " + kCondition + " --max-runs 24 --rel-width 0.1";

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("mesoshock-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json run_json(const std::string& args) {
  const test::Output o = test::run(args + " -o json");
  EXPECT_EQ(o.status, 0) << args;
  return nlohmann::json::parse(o.out);
}

std::vector<service::JobRecord> study_jobs(Store& store, const std::string& id) {
  JobFilter f;
  f.labels["study"] = id;
  f.limit = 100000;
  return store.list(f);
}

TEST(StudyServer, TransitionThroughTheServerMatchesTheLocalRunAndRepeatsFromTheCache) {
  const fs::path dir = temp_dir("study-e2e");
  test::ServerProcess server({"--listen", "127.0.0.1:" + std::to_string(kPortEndToEnd),
                              "--data-dir", dir.string(), "--workers", "2"},
                             (dir / "server.log").string());
  const std::string remote = " --server " + server.address();
  const nlohmann::json local = run_json(kTransition + " --parallel 2");
  const nlohmann::json served = run_json(kTransition + remote);

  // The keys of the answer, as numbers.
  ASSERT_TRUE(served["boundaries"].is_array());
  ASSERT_FALSE(served["boundaries"].empty());
  for (const auto& b : served["boundaries"]) {
    for (const char* k : {"velocity_km_s", "low_km_s", "high_km_s", "p_st_gpa"})
      ASSERT_TRUE(b[k].is_number()) << k;
    EXPECT_TRUE(b["from"].is_string());
    EXPECT_TRUE(b["to"].is_string());
    if (b["found"].get<bool>()) {
      EXPECT_LE(b["low_km_s"].get<double>(), b["velocity_km_s"].get<double>());
      EXPECT_GE(b["high_km_s"].get<double>(), b["velocity_km_s"].get<double>());
    }
  }
  EXPECT_LE(served["runs"].get<int>(), 24);
  // Nesterenko's P_c1 of `mesoshock predict` beside it (the same function: equal to 1e-12).
  const nlohmann::json predict = nlohmann::json::parse(
      test::run("predict --material ni-alloy-1 --porosity 0.4 --output json").out);
  EXPECT_NEAR(served["nesterenko"]["p_c1_gpa"].get<double>(), predict["p_c1_gpa"].get<double>(),
              1e-12);
  EXPECT_TRUE(served["nesterenko"]["u_c1_km_s"].is_number());

  // The engine is deterministic and the finder reads only the runs, so the server's study and
  // the local one ran the same velocities and seeds and give the same boundaries to the bit.
  EXPECT_EQ(served["runs"], local["runs"]);
  EXPECT_EQ(served["boundaries"], local["boundaries"]);

  // Again on the server: every run is answered by the result cache, the answer the same.
  const nlohmann::json again = run_json(kTransition + remote);
  EXPECT_EQ(again["boundaries"], served["boundaries"]);
  Store store((dir / "mesoshock.db").string());
  const auto studies = store.list_studies(10);
  ASSERT_EQ(studies.size(), 2u);
  const auto cached = study_jobs(store, studies[0].id);  // newest first
  ASSERT_EQ(static_cast<int>(cached.size()), again["runs"].get<int>());
  for (const auto& j : cached) EXPECT_TRUE(j.from_cache) << j.id;
}

TEST(StudyServer, KilledMidStudyResumesWithoutLostOrDoubledRuns) {
  const fs::path dir = temp_dir("study-kill");
  const std::string db = (dir / "mesoshock.db").string();
  const std::vector<std::string> args{"--listen",   "127.0.0.1:" + std::to_string(kPortKilled),
                                      "--data-dir", dir.string(),
                                      "--workers",  "1"};
  std::string id;
  {
    test::ServerProcess server(args, (dir / "server.log").string());
    const test::Output o =
        test::run(kTransition + " --server " + server.address() + " --no-wait -o json");
    ASSERT_EQ(o.status, 0);
    id = nlohmann::json::parse(o.out)["id"].get<std::string>();
    // Kill it once some runs are done and the study is still running.
    Store store(db);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    int done = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      done = 0;
      for (const auto& j : study_jobs(store, id)) done += j.state == service::JobState::kSucceeded;
      if (done >= 5) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GE(done, 5);
    server.signal(SIGKILL);
    EXPECT_EQ(server.wait(), 128 + SIGKILL);
    ASSERT_EQ(store.get_study(id)->state, StudyState::kRunning);
  }
  test::ServerProcess restarted(args, (dir / "server.log").string());
  Store store(db);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline &&
         store.get_study(id)->state == StudyState::kRunning)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto study = store.get_study(id);
  ASSERT_EQ(study->state, StudyState::kSucceeded) << study->error;

  // No run doubled: one job per spec; none lost: as many jobs as the answer counts runs.
  const auto jobs = study_jobs(store, id);
  std::set<std::string> hashes;
  for (const auto& j : jobs) {
    hashes.insert(j.spec_hash);
    EXPECT_EQ(j.state, service::JobState::kSucceeded) << j.id;
  }
  EXPECT_EQ(hashes.size(), jobs.size());
  EXPECT_EQ(static_cast<int>(jobs.size()), study->result.runs());
  // And the answer is the uninterrupted one: the same study run locally.
  const nlohmann::json local = run_json(kTransition + " --parallel 2");
  EXPECT_EQ(local["runs"].get<int>(), study->result.runs());
  ASSERT_EQ(static_cast<int>(local["boundaries"].size()), study->result.boundaries_size());
  for (int k = 0; k < study->result.boundaries_size(); ++k)
    EXPECT_EQ(local["boundaries"][k]["velocity_km_s"].get<double>(),
              study->result.boundaries(k).velocity_km_s());
}

TEST(StudyServer, CampaignWithSeedsGivesMajorityPerCellAndOneRowPerConditionWhenRerun) {
  const fs::path dir = temp_dir("study-campaign");
  test::ServerProcess server({"--listen", "127.0.0.1:" + std::to_string(kPortCampaign),
                              "--data-dir", dir.string(), "--workers", "2"},
                             (dir / "server.log").string());
  // 0.3 km/s is far below the first threshold at porosity 0.4 (E_mkin/E_ds about 0.1) and 0.9
  // far above the second (about 1.1): every packing agrees, share 1.
  const std::string cmd = "campaign --server " + server.address() +
                          " --materials ni-alloy-1 --porosities 0.4 --velocities 0.3,0.9 "
                          "--sizes 0.74-0.88 --fidelity fast --particles-across 4 "
                          "--particles-along 3 --seeds 3 --name c1";
  const nlohmann::json first = run_json(cmd);
  run_json(cmd);  // the same campaign again: its jobs are added, answered by the cache
  ASSERT_EQ(first["cells"].size(), 2u);
  EXPECT_EQ(first["cells"][0]["runs"], 3);
  EXPECT_EQ(first["cells"][0]["majority"], "quasistatic");
  EXPECT_EQ(first["cells"][0]["majority_share"], 1.0);
  EXPECT_EQ(first["cells"][1]["majority"], "dynamic");
  // The view: one row per condition however often the campaign ran, its three packings.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "mesoshock.db").string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT velocity_km_s, runs, quasistatic, dynamic FROM "
                               "campaign_conditions WHERE campaign = 'c1' ORDER BY velocity_km_s",
                               -1, &st, nullptr),
            SQLITE_OK);
  int rows = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    ++rows;
    EXPECT_EQ(sqlite3_column_int(st, 1), 3);
    EXPECT_EQ(sqlite3_column_int(st, rows == 1 ? 2 : 3), 3);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  EXPECT_EQ(rows, 2);
}

}  // namespace
}  // namespace mesoshock
