// Studies end to end: the study commands locally and through a mesoshock-server (the same
// answer), a repeated study answered by the result cache, and a server killed mid-study that
// resumes it without losing or doubling a run. Tiny beds (4 x 3 particles) at fast fidelity so
// that each run takes a fraction of a second.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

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

// Submits the study `command` to a server, kills the server (SIGKILL) once `kill_after` runs
// are done, restarts it and waits for the study: it must succeed with one job per spec and as
// many jobs as its answer counts runs. Returns the study as stored.
service::StudyRecord kill_and_resume(const std::string& command, int port, const std::string& name,
                                     int kill_after) {
  const fs::path dir = temp_dir(name);
  const std::string db = (dir / "mesoshock.db").string();
  const std::vector<std::string> args{"--listen",   "127.0.0.1:" + std::to_string(port),
                                      "--data-dir", dir.string(),
                                      "--workers",  "1"};
  std::string id;
  {
    test::ServerProcess server(args, (dir / "server.log").string());
    const test::Output o =
        test::run(command + " --server " + server.address() + " --no-wait -o json");
    EXPECT_EQ(o.status, 0);
    id = nlohmann::json::parse(o.out)["id"].get<std::string>();
    // Kill it once some runs are done and the study is still running.
    Store store(db);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    int done = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      done = 0;
      for (const auto& j : study_jobs(store, id)) done += j.state == service::JobState::kSucceeded;
      if (done >= kill_after) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_GE(done, kill_after);
    server.signal(SIGKILL);
    EXPECT_EQ(server.wait(), 128 + SIGKILL);
    EXPECT_EQ(store.get_study(id)->state, StudyState::kRunning);
  }
  test::ServerProcess restarted(args, (dir / "server.log").string());
  Store store(db);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline &&
         store.get_study(id)->state == StudyState::kRunning)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto study = store.get_study(id);
  EXPECT_EQ(study->state, StudyState::kSucceeded) << study->error;

  // No run doubled: one job per spec; none lost: as many jobs as the answer counts runs.
  const auto jobs = study_jobs(store, id);
  std::set<std::string> hashes;
  for (const auto& j : jobs) {
    hashes.insert(j.spec_hash);
    EXPECT_EQ(j.state, service::JobState::kSucceeded) << j.id;
  }
  EXPECT_EQ(hashes.size(), jobs.size());
  EXPECT_EQ(static_cast<int>(jobs.size()), study->result.runs());
  return *study;
}

// A local study with --db records each run in that job database; the same study again is
// answered from it run by run, and either way the answer is the unrecorded one to the bit.
TEST(StudyServer, ALocalStudyWithADatabaseRecordsItsRunsAndIsAnsweredFromThemWhenRepeated) {
  const fs::path dir = temp_dir("study-local-db");
  const std::string db = (dir / "local.db").string();
  const std::string ensemble = "ensemble " + kCondition + " --velocity 0.6 --parallel 2";
  const nlohmann::json bare = run_json(ensemble);
  EXPECT_EQ(run_json(ensemble + " --db " + db), bare);
  Store store(db);
  auto all = [&] {
    JobFilter f;
    f.limit = 1000;
    return store.list(f);
  };
  std::vector<service::JobRecord> first = all();
  ASSERT_EQ(first.size(), 2u);  // --seeds 2: two packings, one run each
  for (const auto& j : first) {
    EXPECT_EQ(j.state, service::JobState::kSucceeded) << j.id << ": " << j.error;
    EXPECT_FALSE(j.from_cache) << j.id;
    EXPECT_EQ(j.id.rfind("l-", 0), 0u) << j.id;  // local jobs, as `mesoshock run` names them
  }
  EXPECT_EQ(run_json(ensemble + " --db " + db), bare);
  std::vector<service::JobRecord> again = all();
  ASSERT_EQ(again.size(), 4u);
  int stored = 0;
  for (const auto& j : again) stored += j.from_cache;
  EXPECT_EQ(stored, 2);  // the repeat ran nothing
  // --db belongs to a local study: with --server it is refused before anything is sent.
  const std::string err = (dir / "err.txt").string();
  const test::Output both = test::run(ensemble + " --db " + db + " --server 127.0.0.1:1", err);
  EXPECT_EQ(both.status, 2);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("--db records the runs of a local study"), std::string::npos) << text;
  fs::remove_all(dir);
}

TEST(StudyServer, KilledMidStudyResumesWithoutLostOrDoubledRuns) {
  const service::StudyRecord study = kill_and_resume(kTransition, kPortKilled, "study-kill", 5);
  ASSERT_EQ(study.state, StudyState::kSucceeded);
  // And the answer is the uninterrupted one: the same study run locally.
  const nlohmann::json local = run_json(kTransition + " --parallel 2");
  EXPECT_EQ(local["runs"].get<int>(), study.result.runs());
  ASSERT_EQ(static_cast<int>(local["boundaries"].size()), study.result.boundaries_size());
  for (int k = 0; k < study.result.boundaries_size(); ++k)
    EXPECT_EQ(local["boundaries"][k]["velocity_km_s"].get<double>(),
              study.result.boundaries(k).velocity_km_s());
}

// A map's transitions from the finder: two porosities of the tiny bed, three grid velocities.
// The grid velocities around each crossing, read independently from the answer's cells (the
// median E_mkin/E_ds of each against the classifier's thresholds 0.37 and 0.72), bracket each
// boundary's 90% interval, or the boundary's note says why not.
const std::string kMap =
    "map --material ni-alloy-1 --d-min 0.74 --d-max 0.88 --fidelity fast --particles-across 4 "
    "--particles-along 3 --seeds 2 --porosities 0.3,0.4 --velocities 0.3,0.5,0.75 "
    "--max-runs 12 --rel-width 0.1";
constexpr int kPortMap = 51460, kPortMapKilled = 51461;

// The grid velocities either side of the crossings of the thresholds a boundary stands for
// (both for a merged quasistatic -> dynamic one) at one porosity; {0, 0} if the grid shows none.
std::pair<double, double> grid_bracket(const nlohmann::json& map, double porosity,
                                       const std::string& from, const std::string& to) {
  std::vector<std::pair<double, double>> cells;  // velocity, median ratio
  for (const auto& c : map["cells"])
    if (c["porosity"].get<double>() == porosity)
      cells.emplace_back(c["velocity_km_s"].get<double>(),
                         c["quantities"]["e_mkin_over_e_ds"]["median"].get<double>());
  std::vector<double> thresholds;
  if (from == "quasistatic") thresholds.push_back(0.37);
  if (to == "dynamic") thresholds.push_back(0.72);
  double lo = 0, hi = 0;
  for (double t : thresholds)
    for (std::size_t k = 0; k + 1 < cells.size(); ++k)
      if (cells[k].second < t && cells[k + 1].second >= t) {
        lo = lo == 0 ? cells[k].first : std::min(lo, cells[k].first);
        hi = std::max(hi, cells[k + 1].first);
      }
  return {lo, hi};
}

TEST(StudyServer, MapTransitionsFromTheFinderLocallyAndOnTheServerAlike) {
  const fs::path dir = temp_dir("study-map");
  test::ServerProcess server({"--listen", "127.0.0.1:" + std::to_string(kPortMap), "--data-dir",
                              dir.string(), "--workers", "2"},
                             (dir / "server.log").string());
  const nlohmann::json local = run_json(kMap + " --parallel 2");
  const nlohmann::json served = run_json(kMap + " --server " + server.address());
  const nlohmann::json grid = run_json(kMap + " --transitions grid --parallel 2");

  EXPECT_EQ(local["transitions_from"], "finder");
  EXPECT_EQ(grid["transitions_from"], "grid");
  // The grid alone: 2 porosities x 3 velocities x 2 seeds. The finder adds velocities at each
  // porosity, at most its budget (12) beyond the grid's 6 runs there.
  EXPECT_EQ(grid["runs"], 12);
  EXPECT_GT(local["runs"].get<int>(), 12);
  EXPECT_LE(local["runs"].get<int>(), 12 + 2 * 12);
  EXPECT_EQ(local["cells"], grid["cells"]);  // the same grid runs either way

  int found = 0, inside_grid = 0;
  for (const auto& t : local["transitions"]) {
    SCOPED_TRACE(t.dump());
    for (const char* k : {"porosity", "velocity_km_s", "low_km_s", "high_km_s", "p_st_gpa",
                          "grid_low_km_s", "grid_high_km_s", "runs"})
      ASSERT_TRUE(t[k].is_number()) << k;
    if (!t["found"].get<bool>()) continue;
    ++found;
    const double u = t["velocity_km_s"], lo = t["low_km_s"], hi = t["high_km_s"];
    EXPECT_LE(lo, u);
    EXPECT_GE(hi, u);
    // The answer's grid bracket is the one the cells show.
    const auto [g_lo, g_hi] = grid_bracket(local, t["porosity"], t["from"].get<std::string>(),
                                           t["to"].get<std::string>());
    EXPECT_EQ(t["grid_low_km_s"].get<double>(), g_lo);
    EXPECT_EQ(t["grid_high_km_s"].get<double>(), g_hi);
    const bool inside = g_lo > 0 && lo >= g_lo && hi <= g_hi;
    inside_grid += inside;
    if (!inside) {
      EXPECT_NE(t["note"].get<std::string>().find("grid"), std::string::npos);
    }
    // The runs at that porosity: the grid's 6 and the finder's, within its budget.
    EXPECT_GE(t["runs"].get<int>(), 6);
    EXPECT_LE(t["runs"].get<int>(), 6 + 12);
  }
  // ni-alloy-1 at porosity 0.3 and 0.4 crosses both thresholds between 0.3 and 0.75 km/s (the
  // grid shows it): at least one boundary found per porosity.
  EXPECT_GE(found, 2);
  // Most crossings lie well between grid velocities 0.2-0.25 km/s apart, with intervals of a
  // few percent: at least two of the (usually four) intervals are inside the grid's bracket.
  EXPECT_GE(inside_grid, 2);

  // The plan is deterministic and reads only the runs: the server ran the same specs and gives
  // the same transitions to the bit.
  EXPECT_EQ(served["runs"], local["runs"]);
  EXPECT_EQ(served["cells"], local["cells"]);
  EXPECT_EQ(served["transitions"], local["transitions"]);
  // The finder asked no spec the grid had run: one job per spec, as many as the runs counted.
  Store store((dir / "mesoshock.db").string());
  const auto studies = store.list_studies(10);
  ASSERT_EQ(studies.size(), 1u);
  const auto jobs = study_jobs(store, studies[0].id);
  std::set<std::string> hashes;
  for (const auto& j : jobs) hashes.insert(j.spec_hash);
  EXPECT_EQ(hashes.size(), jobs.size());
  EXPECT_EQ(static_cast<int>(jobs.size()), served["runs"].get<int>());

  // The map's transition points are rows of study_boundaries, one per porosity and boundary,
  // with the numbers the JSON prints (SQL: the campaign's transitions without the JSON).
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "mesoshock.db").string().c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db,
                               "SELECT porosity, boundary, u_star_km_s, u_low_km_s, u_high_km_s, "
                               "runs FROM study_boundaries WHERE study_id = ? ORDER BY rowid",
                               -1, &st, nullptr),
            SQLITE_OK);
  sqlite3_bind_text(st, 1, studies[0].id.c_str(), -1, SQLITE_TRANSIENT);
  std::size_t row = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    ASSERT_LT(row, served["transitions"].size());
    const auto& t = served["transitions"][row++];
    EXPECT_EQ(sqlite3_column_double(st, 0), t["porosity"].get<double>());
    EXPECT_EQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 1)),
              t["from"].get<std::string>() + "->" + t["to"].get<std::string>());
    if (t["found"].get<bool>()) {
      EXPECT_EQ(sqlite3_column_double(st, 2), t["velocity_km_s"].get<double>());
      EXPECT_EQ(sqlite3_column_double(st, 3), t["low_km_s"].get<double>());
      EXPECT_EQ(sqlite3_column_double(st, 4), t["high_km_s"].get<double>());
    }
    EXPECT_EQ(sqlite3_column_int(st, 5), t["runs"].get<int>());
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  EXPECT_EQ(row, served["transitions"].size());
}

TEST(StudyServer, MapKilledMidStudyResumesItsFinderWithoutLostOrDoubledRuns) {
  // Killed in the finder's first round: past the grid's 12 runs, before the finder's last.
  const service::StudyRecord study = kill_and_resume(kMap, kPortMapKilled, "study-map-kill", 14);
  ASSERT_EQ(study.state, StudyState::kSucceeded);
  // The uninterrupted answer: the same map run locally, its transitions to the bit.
  const nlohmann::json local = run_json(kMap + " --parallel 2");
  EXPECT_EQ(local["runs"].get<int>(), study.result.runs());
  ASSERT_EQ(static_cast<int>(local["transitions"].size()), study.result.map_boundaries_size());
  for (int k = 0; k < study.result.map_boundaries_size(); ++k) {
    const auto& b = study.result.map_boundaries(k);
    EXPECT_EQ(local["transitions"][k]["porosity"].get<double>(), b.porosity());
    EXPECT_EQ(local["transitions"][k]["velocity_km_s"].get<double>(), b.velocity_km_s());
    EXPECT_EQ(local["transitions"][k]["low_km_s"].get<double>(), b.low_km_s());
    EXPECT_EQ(local["transitions"][k]["high_km_s"].get<double>(), b.high_km_s());
    EXPECT_EQ(local["transitions"][k]["p_st_gpa"].get<double>(), b.p_st_gpa());
  }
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
