// The SQLite job store without a server: schema and migrations, transitions, ordering,
// filtering, the crash-recovery requeue, the cache copy, jobs that joined an identical one in
// flight, a full disk, and opening databases made by v1 and v2.
#include "store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "log.hpp"
#include "mesoshock/results_revision.hpp"
#include "temp_dir.hpp"

namespace mesoshock::service {
namespace {

using test::TempDir;

// Raw SQL against the file, to check what the store wrote independently of its own readers.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) throw std::runtime_error("open");
  }
  ~RawDb() { sqlite3_close(db_); }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      std::string m = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error(m);
    }
  }
  std::string scalar(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      throw std::runtime_error(sqlite3_errmsg(db_));
    }
    std::string out = "<none>";
    if (sqlite3_step(st) == SQLITE_ROW) {
      const auto* t = sqlite3_column_text(st, 0);
      out = t ? reinterpret_cast<const char*>(t) : "<null>";
    }
    sqlite3_finalize(st);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

v1::JobSpec powder_spec(double velocity, const std::string& material = "ni-alloy-1") {
  v1::JobSpec s;
  s.mutable_material()->set_name(material);
  s.set_porosity(0.4);
  auto* size = s.add_sizes();
  size->set_d_min_um(0.74);
  size->set_d_max_um(0.88);
  s.set_velocity_km_s(velocity);
  return s;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { set_log_enabled(false); }
  TempDir dir;
  std::string db = dir.file("jobs.db");
};

TEST_F(StoreTest, NewDatabaseIsAtTheCurrentSchemaInWalMode) {
  Store store(db);
  // Nine migrations exist today (v2 adds results_revision, v3 the cost estimate, the joined
  // job and e_int_per_mass_kj_kg, v4 the Slurm job id, v5 the regime labels, v6 the studies,
  // v7 the Slurm retries, v8 e_int_per_mass_kj_kg where v3 missed it, v9 the porosity of a
  // study's boundaries), so a new file ends at user_version 9.
  EXPECT_EQ(store.schema_version(), 9);
  EXPECT_EQ(Store::kSchemaVersion, 9);
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("PRAGMA journal_mode"), "wal");  // WAL persists in the file header
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name IN "
                       "('jobs', 'job_labels', 'job_events', 'profile_frames')"),
            "4");
}

TEST_F(StoreTest, InsertedJobReadsBackWithLabelsAndHumanColumns) {
  Store store(db);
  auto spec = powder_spec(0.75);
  (*spec.mutable_labels())["campaign"] = "table10";
  spec.set_priority(3);
  const JobRecord r = store.insert_job("j-1", spec, "hash-1", "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(r.seq, 1);  // first job of the database
  auto got = store.get("j-1");
  ASSERT_TRUE(got);
  EXPECT_EQ(got->state, JobState::kQueued);
  EXPECT_EQ(got->spec.powder().velocity_km_s(), 0.75);
  EXPECT_EQ(got->spec.labels().at("campaign"), "table10");
  EXPECT_EQ(got->spec_hash, "hash-1");
  EXPECT_EQ(got->created_at, "2026-01-01T00:00:00.000Z");
  RawDb raw(db);
  // The columns meant for people's SQL hold the spec's values in user units.
  EXPECT_EQ(raw.scalar("SELECT material || ' ' || porosity || ' ' || velocity_km_s || ' ' || "
                       "d_min_um || ' ' || d_max_um || ' ' || priority FROM jobs"),
            "ni-alloy-1 0.4 0.75 0.74 0.88 3");
  // Defaults the spec leaves at 0 are stored as the values the engine will use.
  EXPECT_EQ(raw.scalar("SELECT particles_across || ' ' || particles_along || ' ' || seed || ' ' "
                       "|| fidelity FROM jobs"),
            "10 5 1 standard");
  EXPECT_EQ(raw.scalar("SELECT key || '=' || value FROM job_labels WHERE job_id = 'j-1'"),
            "campaign=table10");
  EXPECT_EQ(raw.scalar("SELECT labels FROM jobs"), R"({"campaign":"table10"})");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM job_events WHERE job_id = 'j-1'"), "1");
  EXPECT_FALSE(store.get("j-unknown"));
}

TEST_F(StoreTest, QueuedOrderIsPriorityThenSubmission) {
  Store store(db);
  auto low = powder_spec(0.2);
  auto high = powder_spec(0.3);
  high.set_priority(5);
  store.insert_job("a", low, "h", "t1");
  store.insert_job("b", high, "h", "t2");
  store.insert_job("c", low, "h", "t3");
  const auto q = store.queued_in_order();
  ASSERT_EQ(q.size(), 3u);
  // b has the higher priority; a was submitted before c at the same priority.
  EXPECT_EQ(q[0].id, "b");
  EXPECT_EQ(q[1].id, "a");
  EXPECT_EQ(q[2].id, "c");
}

TEST_F(StoreTest, TransitionsHappenOnlyFromTheExpectedState) {
  Store store(db);
  store.insert_job("j", powder_spec(0.5), "h", "t0");
  EXPECT_TRUE(store.mark_running("j", "t1"));
  EXPECT_FALSE(store.mark_running("j", "t2"));  // already running: a second worker must not
  v1::JobResult res;
  res.set_regime(v1::REGIME_DYNAMIC);
  res.set_p_st_gpa(6.9);
  res.set_e_mkin_kj_kg(12.5);
  res.mutable_stats()->set_steps(1234);
  EXPECT_TRUE(store.finish_succeeded("j", res, "/data/jobs/j.h5", "t3"));
  EXPECT_FALSE(store.finish_failed("j", "late failure", "t4"));  // a finished job stays so
  EXPECT_FALSE(store.finish_cancelled("j", "late cancel", "t4"));
  auto got = store.get("j");
  ASSERT_TRUE(got);
  EXPECT_EQ(got->state, JobState::kSucceeded);
  EXPECT_TRUE(got->has_result);
  EXPECT_EQ(got->result.stats().steps(), 1234);
  EXPECT_EQ(got->attempts, 1);
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT regime || ' ' || p_st_gpa || ' ' || e_mkin_kj_kg || ' ' || "
                       "hdf5_path || ' ' || progress FROM jobs"),
            "dynamic 6.9 12.5 /data/jobs/j.h5 1.0");
  // The stored JSON spells the regime as the column does, and its 64-bit integers are numbers.
  EXPECT_EQ(raw.scalar("SELECT json_extract(result_json, '$.regime') FROM jobs"), "dynamic");
  EXPECT_EQ(raw.scalar("SELECT json_type(result_json, '$.stats.steps') FROM jobs"), "integer");
  // The stored result JSON prints zeros too, so json_extract finds every field.
  EXPECT_EQ(raw.scalar("SELECT json_extract(result_json, '$.achieved_porosity') FROM jobs"), "0");
  EXPECT_EQ(raw.scalar("SELECT group_concat(state, ',') FROM (SELECT state FROM job_events "
                       "ORDER BY id)"),
            "queued,running,succeeded");
}

TEST_F(StoreTest, CancelQueuedOnlyCancelsQueuedJobs) {
  Store store(db);
  store.insert_job("q", powder_spec(0.5), "h", "t0");
  store.insert_job("r", powder_spec(0.6), "h", "t0");
  ASSERT_TRUE(store.mark_running("r", "t1"));
  EXPECT_TRUE(store.cancel_queued("q", "by request", "t2"));
  EXPECT_FALSE(store.cancel_queued("r", "by request", "t2"));  // running: the worker decides
  EXPECT_TRUE(store.finish_cancelled("r", "by request", "t3"));
  EXPECT_EQ(store.get("q")->state, JobState::kCancelled);
  EXPECT_EQ(store.get("r")->state, JobState::kCancelled);
  EXPECT_EQ(store.get("q")->finished_at, "t2");
}

TEST_F(StoreTest, InterruptedJobsGoBackToQueuedWithoutTheirFrames) {
  {
    Store store(db);
    store.insert_job("j", powder_spec(0.5), "h", "t0");
    store.insert_job("k", powder_spec(0.6), "h", "t0");
    ASSERT_TRUE(store.mark_running("j", "t1"));
    v1::ProfileFrame f;
    f.set_time_us(0.01);
    f.add_y_um(1.0);
    store.add_frame("j", 0, f);
    store.add_frame("j", 1, f);
    EXPECT_EQ(store.frames("j").size(), 2u);
    // The store is closed here as if the server were killed mid-run.
  }
  Store store(db);
  const auto ids = store.requeue_interrupted("t2");
  ASSERT_EQ(ids.size(), 1u);  // only j was running; k never started
  EXPECT_EQ(ids[0], "j");
  EXPECT_EQ(store.get("j")->state, JobState::kQueued);
  EXPECT_TRUE(store.frames("j").empty());  // it runs again from the start
  EXPECT_EQ(store.queued_in_order().size(), 2u);
  ASSERT_TRUE(store.mark_running("j", "t3"));
  EXPECT_EQ(store.get("j")->attempts, 2);  // started twice, finished once at most
  const auto ev = store.events("j");
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(ev[2].state, JobState::kQueued);
  EXPECT_NE(ev[2].message.find("server stopped"), std::string::npos);
}

TEST_F(StoreTest, SlurmRetriesOutliveTheStoreAndEndWithARequeue) {
  SlurmRetries r;
  r.submissions = 2;
  r.history = {"101 NODE_FAIL on n1", "102 FAILED on n1"};
  r.node_failures = {{"n1", 2}, {"n2", 1}};
  {
    Store store(db);
    store.insert_job("j", powder_spec(0.5), "h", "t0");
    EXPECT_FALSE(store.slurm_retries("j"));  // none recorded yet
    ASSERT_TRUE(store.mark_running("j", "t1"));
    store.set_slurm_job_id("j", "103", "t2");
    store.set_slurm_retries("j", r);
    // Closed here as if the server were killed while batch job 103 runs.
  }
  Store store(db);
  const auto back = store.slurm_retries("j");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->submissions, 2);
  EXPECT_EQ(back->history, r.history);  // in order: the failure message names them so
  EXPECT_EQ(back->node_failures, r.node_failures);
  EXPECT_EQ(store.get("j")->slurm_job_id, "103");
  // Back to the queue: its next run starts its retries afresh, as the executor's memory does.
  ASSERT_TRUE(store.requeue("j", "queued again", "t3"));
  EXPECT_FALSE(store.slurm_retries("j"));
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM slurm_node_failures"), "0");
}

TEST_F(StoreTest, CachedJobCopiesTheResultAndFrames) {
  Store store(db);
  store.insert_job("src", powder_spec(0.5), "same", "t0");
  ASSERT_TRUE(store.mark_running("src", "t1"));
  v1::ProfileFrame f;
  f.set_time_us(0.02);
  f.add_e_mkin_kj_kg(3.5);
  store.add_frame("src", 0, f);
  v1::JobResult res;
  res.set_p_cal_gpa(1.25);
  res.set_results_revision(kResultsRevision);
  ASSERT_TRUE(store.finish_succeeded("src", res, "/h5/src.h5", "t2"));

  auto found = store.find_succeeded("same", kResultsRevision);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->id, "src");
  EXPECT_FALSE(store.find_succeeded("other", kResultsRevision));
  const JobRecord c = store.insert_cached_job("copy", powder_spec(0.5), "same", *found, "t3");
  EXPECT_EQ(c.state, JobState::kSucceeded);
  EXPECT_TRUE(c.from_cache);
  EXPECT_EQ(c.cached_from, "src");
  EXPECT_EQ(c.result.p_cal_gpa(), 1.25);
  EXPECT_EQ(c.result.results_revision(), kResultsRevision);
  EXPECT_EQ(c.hdf5_path, "/h5/src.h5");
  const auto frames = store.frames("copy");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].frame.e_mkin_kj_kg(0), 3.5);
  // A cache answer is never itself the source of the next one: the original stays.
  EXPECT_EQ(store.find_succeeded("same", kResultsRevision)->id, "src");
  // The copy carries its source's revision in the column that campaigns filter on.
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT results_revision FROM jobs WHERE id = 'copy'"),
            std::to_string(kResultsRevision));
}

// A result computed by an engine of another results revision may differ in value or meaning
// (mesoshock/results_revision.hpp), so it must not answer a spec for the running engine; a
// result that names no revision is stored as unknown and answers none.
TEST_F(StoreTest, StoredResultOfAnotherRevisionAnswersNoSpec) {
  Store store(db);
  store.insert_job("older", powder_spec(0.5), "same", "t0");
  ASSERT_TRUE(store.mark_running("older", "t1"));
  v1::JobResult res;
  res.set_e_mkin_kj_kg(30.9);
  res.set_results_revision(kResultsRevision - 1);
  ASSERT_TRUE(store.finish_succeeded("older", res, "", "t2"));
  store.insert_job("unknown", powder_spec(0.5), "same", "t3");
  ASSERT_TRUE(store.mark_running("unknown", "t4"));
  ASSERT_TRUE(store.finish_succeeded("unknown", v1::JobResult(), "", "t5"));

  EXPECT_FALSE(store.find_succeeded("same", kResultsRevision));
  ASSERT_TRUE(store.find_succeeded("same", kResultsRevision - 1));
  EXPECT_EQ(store.find_succeeded("same", kResultsRevision - 1)->id, "older");
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT results_revision FROM jobs WHERE id = 'older'"),
            std::to_string(kResultsRevision - 1));
  EXPECT_EQ(raw.scalar("SELECT results_revision FROM jobs WHERE id = 'unknown'"), "<null>");
}

TEST_F(StoreTest, ListFiltersByStateLabelsMaterialAndPages) {
  Store store(db);
  const std::vector<std::string> ids = {"j0", "j1", "j2", "j3", "j4"};
  const std::vector<std::string> campaigns = {"a", "a", "a", "b", "b"};
  for (int i = 0; i < 5; ++i) {
    auto s = powder_spec(0.2 + 0.1 * i, i % 2 ? "stainless-steel" : "ni-alloy-1");
    s.mutable_labels()->insert({"campaign", campaigns[i]});
    store.insert_job(ids[i], s, "h", "t");
  }
  ASSERT_TRUE(store.mark_running("j4", "t"));
  JobFilter f;
  f.labels["campaign"] = "a";
  EXPECT_EQ(store.list(f).size(), 3u);  // j0, j1, j2
  f.material = "stainless-steel";
  ASSERT_EQ(store.list(f).size(), 1u);  // j1 only: odd index and campaign a
  EXPECT_EQ(store.list(f)[0].id, "j1");
  JobFilter running;
  running.state = JobState::kRunning;
  ASSERT_EQ(store.list(running).size(), 1u);
  EXPECT_EQ(store.list(running)[0].id, "j4");
  // Newest first, two per page: j4 j3 | j2 j1 | j0.
  JobFilter page;
  page.limit = 2;
  auto p1 = store.list(page);
  ASSERT_EQ(p1.size(), 2u);
  EXPECT_EQ(p1[0].id, "j4");
  page.before_seq = p1.back().seq;
  auto p2 = store.list(page);
  ASSERT_EQ(p2.size(), 2u);
  EXPECT_EQ(p2[0].id, "j2");
  EXPECT_EQ(p2[1].id, "j1");
}

TEST_F(StoreTest, ValuesWithQuotesAreDataNotSql) {
  Store store(db);
  auto s = powder_spec(0.5);
  const std::string evil = "x'); DROP TABLE jobs; --";
  (*s.mutable_labels())["note"] = evil;
  store.insert_job("j'1", s, "h", "t");
  JobFilter f;
  f.labels["note"] = evil;
  const auto rows = store.list(f);
  ASSERT_EQ(rows.size(), 1u);  // bound parameters: the value matched literally
  EXPECT_EQ(rows[0].id, "j'1");
  EXPECT_TRUE(store.get("j'1"));
}

TEST_F(StoreTest, CountsByState) {
  Store store(db);
  store.insert_job("a", powder_spec(0.5), "h", "t");
  store.insert_job("b", powder_spec(0.5), "h", "t");
  store.insert_job("c", powder_spec(0.5), "h", "t");
  store.mark_running("a", "t");
  store.finish_failed("a", "boom", "t");
  store.cancel_queued("b", "x", "t");
  const auto n = store.count_by_state();
  EXPECT_EQ(n.at(JobState::kFailed), 1);
  EXPECT_EQ(n.at(JobState::kCancelled), 1);
  EXPECT_EQ(n.at(JobState::kQueued), 1);
  EXPECT_EQ(n.at(JobState::kRunning), 0);  // listed even when empty
}

// The v1 schema as it shipped, frozen here: whatever later migrations do, a database created
// by a v1 server must open and read.
constexpr const char* kV1Schema = R"sql(
CREATE TABLE jobs (
  id TEXT PRIMARY KEY, seq INTEGER NOT NULL UNIQUE, created_at TEXT NOT NULL, started_at TEXT,
  finished_at TEXT,
  state TEXT NOT NULL CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  priority INTEGER NOT NULL DEFAULT 0,
  kind TEXT NOT NULL DEFAULT 'powder' CHECK (kind IN ('powder', 'scene', 'slab')),
  material TEXT, porosity REAL, d_min_um REAL, d_max_um REAL, velocity_km_s REAL,
  particles_across INTEGER, particles_along INTEGER, cells_per_diameter REAL, seed INTEGER,
  fidelity TEXT, labels TEXT NOT NULL DEFAULT '{}', spec_json TEXT NOT NULL,
  spec_hash TEXT NOT NULL, error TEXT, progress REAL NOT NULL DEFAULT 0, progress_json TEXT,
  attempts INTEGER NOT NULL DEFAULT 0, from_cache INTEGER NOT NULL DEFAULT 0,
  cached_from TEXT REFERENCES jobs(id), regime TEXT, p_st_gpa REAL, p_cal_gpa REAL,
  rho_final_g_cc REAL, e_int_kj_kg REAL, e_mkin_kj_kg REAL, e_d_kj_kg REAL,
  shock_width_over_d REAL, achieved_porosity REAL, us_km_s REAL, wall_s REAL,
  cell_updates REAL, result_json TEXT, hdf5_path TEXT);
CREATE INDEX jobs_by_state ON jobs(state, priority DESC, seq);
CREATE INDEX jobs_by_hash ON jobs(spec_hash, state);
CREATE INDEX jobs_by_material ON jobs(material);
CREATE TABLE job_labels (job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  key TEXT NOT NULL, value TEXT NOT NULL, PRIMARY KEY (job_id, key));
CREATE INDEX job_labels_by_kv ON job_labels(key, value);
CREATE TABLE job_events (id INTEGER PRIMARY KEY,
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE, at TEXT NOT NULL,
  state TEXT NOT NULL, message TEXT NOT NULL DEFAULT '');
CREATE INDEX job_events_by_job ON job_events(job_id, id);
CREATE TABLE profile_frames (job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL, time_us REAL NOT NULL, frame_blob BLOB NOT NULL,
  PRIMARY KEY (job_id, seq));
PRAGMA user_version = 1;
INSERT INTO jobs (id, seq, created_at, finished_at, state, material, porosity, velocity_km_s,
  spec_json, spec_hash, regime, p_st_gpa, result_json, labels)
VALUES ('j-old', 1, '2026-01-01T00:00:00.000Z', '2026-01-01T00:01:00.000Z', 'succeeded',
  'ni-alloy-1', 0.4, 0.75,
  '{"material":{"name":"ni-alloy-1"},"porosity":0.4,"velocity_km_s":0.75}', 'abc',
  'REGIME_DYNAMIC', 6.9, '{"regime":"REGIME_DYNAMIC","p_st_gpa":6.9}', '{"campaign":"old"}');
INSERT INTO jobs (id, seq, created_at, finished_at, state, material, porosity, velocity_km_s,
  spec_json, spec_hash, regime, p_st_gpa, result_json, labels)
VALUES ('j-old-qdl', 2, '2026-01-01T00:00:00.000Z', '2026-01-01T00:01:00.000Z', 'succeeded',
  'ni-alloy-1', 0.4, 0.22,
  '{"material":{"name":"ni-alloy-1"},"porosity":0.4,"velocity_km_s":0.22}', 'abd',
  'REGIME_QUASISTATIC_DYNAMIC_LOCALLY', 1.2,
  '{"regime":"REGIME_QUASISTATIC_DYNAMIC_LOCALLY","p_st_gpa":1.2,"stats":{"steps":"480"}}',
  '{"campaign":"old"}');
INSERT INTO job_labels VALUES ('j-old', 'campaign', 'old');
INSERT INTO job_labels VALUES ('j-old-qdl', 'campaign', 'old');
)sql";

TEST_F(StoreTest, OpensADatabaseCreatedByV1) {
  {
    RawDb raw(db);
    raw.exec(kV1Schema);
  }
  Store store(db);
  EXPECT_EQ(store.schema_version(), Store::kSchemaVersion);
  auto old = store.get("j-old");
  ASSERT_TRUE(old);
  EXPECT_EQ(old->state, JobState::kSucceeded);
  EXPECT_EQ(old->spec.powder().velocity_km_s(), 0.75);  // the flat form, upgraded
  EXPECT_EQ(old->result.regime(), v1::REGIME_DYNAMIC);
  EXPECT_EQ(old->result.p_st_gpa(), 6.9);
  JobFilter f;
  f.labels["campaign"] = "old";
  EXPECT_EQ(store.list(f).size(), 2u);
  // New jobs continue the old sequence.
  EXPECT_EQ(store.insert_job("j-new", powder_spec(0.2), "h", "t").seq, 3);
  // The v1 result names no results revision: it stays readable but answers no new spec.
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT results_revision FROM jobs WHERE id = 'j-old'"), "<null>");
  EXPECT_FALSE(store.find_succeeded("abc", kResultsRevision));
  // Rows from before the cost estimate and the joining of jobs read as neither.
  EXPECT_EQ(old->estimated_cell_updates, 0.0);
  EXPECT_EQ(old->joined_to, "");
  // v4 spells the regimes as labels, in the column and in result_json: a filter for dynamic
  // finds the dynamic row only, even as a substring match; the string "480" became a number.
  EXPECT_EQ(raw.scalar("SELECT group_concat(id) FROM jobs WHERE regime LIKE '%dynamic%'"), "j-old");
  EXPECT_EQ(raw.scalar("SELECT regime FROM jobs WHERE id = 'j-old-qdl'"), "transitional");
  EXPECT_EQ(raw.scalar("SELECT json_extract(result_json, '$.regime') FROM jobs WHERE id = "
                       "'j-old-qdl'"),
            "transitional");
  EXPECT_EQ(raw.scalar("SELECT json_type(result_json, '$.stats.steps') FROM jobs WHERE id = "
                       "'j-old-qdl'"),
            "integer");
  EXPECT_EQ(store.get("j-old-qdl")->result.regime(), v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY);
  EXPECT_EQ(store.get("j-old-qdl")->result.stats().steps(), 480);
}

// A v2 database (results_revision, no cost estimate, no joined jobs) opened by this server: v3
// adds the columns, the rows keep their values and read with no estimate and no join.
TEST_F(StoreTest, OpensADatabaseCreatedByV2) {
  {
    RawDb raw(db);
    raw.exec(schema_migrations().at(0));
    raw.exec(schema_migrations().at(1));
    raw.exec("PRAGMA user_version = 2");
    raw.exec(
        "INSERT INTO jobs (id, seq, created_at, state, spec_json, spec_hash, labels) VALUES "
        "('j-v2', 1, 't', 'queued', '{\"slab\":true}', 'h2', '{}')");
  }
  Store store(db);
  EXPECT_EQ(store.schema_version(), Store::kSchemaVersion);
  auto old = store.get("j-v2");
  ASSERT_TRUE(old);
  EXPECT_EQ(old->state, JobState::kQueued);
  EXPECT_EQ(old->estimated_cell_updates, 0.0);
  EXPECT_EQ(old->joined_to, "");
  EXPECT_EQ(old->slurm_job_id, "");  // v4: no Slurm batch job for a row from before it
  const JobRecord r = store.insert_job("j-new", powder_spec(0.2), "h", "t", 1.5e9);
  EXPECT_EQ(store.get("j-new")->estimated_cell_updates, 1.5e9);
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT estimated_cell_updates FROM jobs WHERE id = 'j-new'"),
            "1500000000.0");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM pragma_index_list('jobs') "
                       "WHERE name = 'jobs_by_joined_to'"),
            "1");
}

// A file that reached v3 before v3 gained e_int_per_mass_kj_kg (v3's text was edited after it
// shipped): v8 adds the column, so a succeeded job's row can be written; a file at v3 that has
// it gains no second one.
TEST_F(StoreTest, AV3DatabaseWithoutTheSpecificInternalEnergyGainsItAtV8) {
  {
    RawDb raw(db);
    raw.exec(schema_migrations().at(0));
    raw.exec(schema_migrations().at(1));
    std::string v3 = schema_migrations().at(2);
    const std::string line = "ALTER TABLE jobs ADD COLUMN e_int_per_mass_kj_kg REAL;";
    const auto at = v3.find(line);
    ASSERT_NE(at, std::string::npos);
    v3.erase(at, line.size());
    raw.exec(v3);
    raw.exec("PRAGMA user_version = 3");
    EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM pragma_table_info('jobs') WHERE name = "
                         "'e_int_per_mass_kj_kg'"),
              "0");
  }
  {
    Store store(db);
    EXPECT_EQ(store.schema_version(), Store::kSchemaVersion);
    store.insert_job("j", powder_spec(0.5), "h", "t0");
    ASSERT_TRUE(store.mark_running("j", "t1"));
    v1::JobResult r;
    r.set_e_int_per_mass_kj_kg(12.5);
    store.finish_succeeded("j", r, "", "t2");
    EXPECT_EQ(store.get("j")->state, JobState::kSucceeded);
  }
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT e_int_per_mass_kj_kg FROM jobs WHERE id = 'j'"), "12.5");
  EXPECT_EQ(raw.scalar("SELECT COUNT(*) FROM pragma_table_info('jobs') WHERE name = "
                       "'e_int_per_mass_kj_kg'"),
            "1");
}

// A v8 file's study boundaries keep their values at v9 and take their study's porosity, the key's
// new part (a map's boundaries are one set per porosity).
TEST_F(StoreTest, AV8StudyBoundaryTakesItsStudysPorosityAtV9) {
  {
    RawDb raw(db);
    for (int v = 0; v < 8; ++v) raw.exec(schema_migrations().at(static_cast<std::size_t>(v)));
    raw.exec("PRAGMA user_version = 8");
    raw.exec(
        "INSERT INTO studies (id, seq, created_at, state, kind, condition_hash, porosity, "
        "spec_json) VALUES ('s-1', 1, 't', 'succeeded', 'transition', 'c', 0.4, '{}')");
    raw.exec(
        "INSERT INTO study_boundaries (study_id, fidelity, boundary, u_star_km_s, u_low_km_s, "
        "u_high_km_s, p_star_gpa, found, converged, runs, note) VALUES ('s-1', 'FIDELITY_FAST', "
        "'quasistatic->transitional', 0.5, 0.49, 0.51, 3.1, 1, 1, 40, NULL)");
  }
  {
    Store store(db);
    EXPECT_EQ(store.schema_version(), 9);
  }
  RawDb raw(db);
  EXPECT_EQ(raw.scalar("SELECT porosity || ' ' || u_star_km_s || ' ' || runs || ' ' || "
                       "IFNULL(packing_low_km_s, 'null') FROM study_boundaries"),
            "0.4 0.5 40 null");
}

// Jobs that joined a leader end with it in its transaction: its result (as a cache answer from
// it, with its frames) when it succeeds, its error when it fails.
TEST_F(StoreTest, JoinedJobsTakeTheLeadersResultOrFailure) {
  Store store(db);
  store.insert_job("lead", powder_spec(0.5), "same", "t0", 2e9);
  store.insert_job("f1", powder_spec(0.5), "same", "t0", 2e9, "lead");
  store.insert_job("f2", powder_spec(0.5), "same", "t0", 2e9, "lead");
  EXPECT_EQ(store.followers("lead"), (std::vector<std::string>{"f1", "f2"}));
  EXPECT_EQ(store.get("f1")->joined_to, "lead");
  ASSERT_TRUE(store.mark_running("lead", "t1"));
  // The jobs that joined it run with it, in their rows; only the leader is a run to re-attach.
  EXPECT_EQ(store.get("f1")->state, JobState::kRunning);
  EXPECT_EQ(store.get("f2")->started_at, "t1");
  ASSERT_EQ(store.running().size(), 1u);
  EXPECT_EQ(store.running()[0].id, "lead");
  // Requeued, they wait with it; started again, they run with it again.
  ASSERT_TRUE(store.requeue("lead", "shutdown", "t1"));
  EXPECT_EQ(store.get("f1")->state, JobState::kQueued);
  EXPECT_EQ(store.get("f2")->started_at, "");
  ASSERT_TRUE(store.mark_running("lead", "t1"));
  EXPECT_EQ(store.get("f2")->state, JobState::kRunning);
  // One joining now, while it runs, runs with it from its submission.
  store.insert_job("f4", powder_spec(0.5), "same", "t1", 2e9, "lead");
  EXPECT_EQ(store.get("f4")->state, JobState::kRunning);
  // A joined job cancelled alone, from running: its leader runs on.
  ASSERT_TRUE(store.cancel_queued("f4", "cancelled by request", "t1"));
  EXPECT_EQ(store.get("f4")->state, JobState::kCancelled);
  EXPECT_EQ(store.get("lead")->state, JobState::kRunning);
  v1::ProfileFrame f;
  f.set_time_us(0.5);
  store.add_frame("lead", 0, f);
  v1::JobResult res;
  res.set_p_cal_gpa(2.5);
  res.set_results_revision(kResultsRevision);
  ASSERT_TRUE(store.finish_succeeded("lead", res, "/h5/lead.h5", "t2"));
  for (const char* id : {"f1", "f2"}) {
    const auto r = store.get(id);
    EXPECT_EQ(r->state, JobState::kSucceeded) << id;
    EXPECT_EQ(r->result.p_cal_gpa(), 2.5) << id;
    EXPECT_EQ(r->hdf5_path, "/h5/lead.h5") << id;
    EXPECT_TRUE(r->from_cache) << id;
    EXPECT_EQ(r->cached_from, "lead") << id;
    EXPECT_EQ(store.frames(id).size(), 1u) << id;
  }
  EXPECT_TRUE(store.followers("lead").empty());
  // The cache still answers from the job that ran.
  EXPECT_EQ(store.find_succeeded("same", kResultsRevision)->id, "lead");

  store.insert_job("bad", powder_spec(0.6), "other", "t3");
  store.insert_job("f3", powder_spec(0.6), "other", "t3", 0, "bad");
  ASSERT_TRUE(store.mark_running("bad", "t4"));
  ASSERT_TRUE(store.finish_failed("bad", "engine error: boom", "t5"));
  const auto f3 = store.get("f3");
  EXPECT_EQ(f3->state, JobState::kFailed);
  EXPECT_EQ(f3->error, "the identical job it joined, bad, failed: engine error: boom");
}

// A cancelled leader does not cancel the jobs that joined it: the oldest runs itself, the rest
// join that one, in the cancel's transaction.
TEST_F(StoreTest, CancellingALeaderPromotesTheOldestJobThatJoinedIt) {
  Store store(db);
  store.insert_job("lead", powder_spec(0.5), "same", "t0");
  store.insert_job("f1", powder_spec(0.5), "same", "t0", 0, "lead");
  store.insert_job("f2", powder_spec(0.5), "same", "t0", 0, "lead");
  std::string promoted;
  ASSERT_TRUE(store.cancel_queued("lead", "cancelled by request", "t1", &promoted));
  EXPECT_EQ(promoted, "f1");
  EXPECT_EQ(store.get("lead")->state, JobState::kCancelled);
  EXPECT_EQ(store.get("f1")->state, JobState::kQueued);
  EXPECT_EQ(store.get("f1")->joined_to, "");
  EXPECT_EQ(store.get("f2")->joined_to, "f1");
  // Running leaders too.
  ASSERT_TRUE(store.mark_running("f1", "t2"));
  ASSERT_TRUE(store.finish_cancelled("f1", "cancelled by request", "t3", &promoted));
  EXPECT_EQ(promoted, "f2");
  EXPECT_EQ(store.get("f2")->joined_to, "");
  ASSERT_TRUE(store.cancel_queued("f2", "cancelled by request", "t4", &promoted));
  EXPECT_EQ(promoted, "");
}

// A database on a full disk: the write is refused as StoreFull (what the scheduler waits on),
// nothing of it lands, and writes work again once there is room. A 1 MiB tmpfs (root only).
TEST_F(StoreTest, AFullDiskRefusesTheWriteAsStoreFullAndKeepsTheDatabaseWhole) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  TempDir mnt;
  ASSERT_EQ(::mount("tmpfs", mnt.path().c_str(), "tmpfs", 0, "size=1m"), 0) << std::strerror(errno);
  struct Unmount {
    std::string p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt.path()};
  const std::string path = mnt.file("jobs.db");
  int stored = 0;
  {
    Store store(path);
    // Frames of 64 KiB each until the disk refuses one.
    store.insert_job("j", powder_spec(0.5), "h", "t0");
    ASSERT_TRUE(store.mark_running("j", "t1"));
    v1::ProfileFrame f;
    for (int k = 0; k < 8192; ++k) f.add_y_um(k);
    bool full = false;
    for (int k = 0; k < 64 && !full; ++k) {
      try {
        store.add_frame("j", k, f);
        ++stored;
      } catch (const StoreFull& e) {
        full = true;
        EXPECT_NE(std::string(e.what()).find("full"), std::string::npos) << e.what();
      }
    }
    ASSERT_TRUE(full) << "a 1 MiB disk took 64 frames of 64 KiB";
    // The pages a refused 64 KiB frame did not get may still hold a small write: fill them with
    // frames of 1 KiB until one of those is refused too (how much room is left over depends on
    // the schema's own pages).
    v1::ProfileFrame small;
    for (int k = 0; k < 128; ++k) small.add_y_um(k);
    bool small_full = false;
    for (int k = 64; k < 64 + 2048 && !small_full; ++k) {
      try {
        store.add_frame("j", k, small);
        ++stored;
      } catch (const StoreFull&) {
        small_full = true;
      }
    }
    ASSERT_TRUE(small_full);
    EXPECT_THROW(store.finish_failed("j", "x", "t2"), StoreFull);
    EXPECT_EQ(store.get("j")->state, JobState::kRunning);  // rolled back whole
    ASSERT_EQ(::mount("tmpfs", mnt.path().c_str(), "tmpfs", MS_REMOUNT, "size=16m"), 0);
    EXPECT_TRUE(store.finish_failed("j", "x", "t2"));
  }
  Store again(path);
  EXPECT_EQ(again.get("j")->state, JobState::kFailed);
  EXPECT_EQ(static_cast<int>(again.frames("j").size()), stored);
}

TEST_F(StoreTest, RefusesADatabaseFromANewerServer) {
  {
    RawDb raw(db);
    raw.exec("PRAGMA user_version = 99");
  }
  try {
    Store store(db);
    FAIL() << "a v99 database must not be opened by this server";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("v99"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mesoshock::service
