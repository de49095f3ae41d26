// SQLite store of jobs. See store.hpp.
#include "store.hpp"

#include <google/protobuf/util/time_util.h>
#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <nlohmann/json.hpp>

#include "job_kind.hpp"
#include "mesoshock/spec_limits.hpp"
#include "proto_json.hpp"
#include "spec.hpp"

namespace mesoshock::service {

// ---------------------------------------------------------------------------------------------
// Schema. Append a migration to add v2; never edit one that has shipped: a database created by
// an older server is brought forward by running the migrations it has not seen, in order.
const std::vector<const char*>& schema_migrations() {
  static const std::vector<const char*> m = {
      // v0 -> v1
      R"sql(
CREATE TABLE jobs (
  id TEXT PRIMARY KEY,
  seq INTEGER NOT NULL UNIQUE,
  created_at TEXT NOT NULL,
  started_at TEXT,
  finished_at TEXT,
  state TEXT NOT NULL
    CHECK (state IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  priority INTEGER NOT NULL DEFAULT 0,
  kind TEXT NOT NULL DEFAULT 'powder' CHECK (kind IN ('powder', 'scene', 'slab')),
  material TEXT,
  porosity REAL,
  d_min_um REAL,
  d_max_um REAL,
  velocity_km_s REAL,
  particles_across INTEGER,
  particles_along INTEGER,
  cells_per_diameter REAL,
  seed INTEGER,
  fidelity TEXT,
  labels TEXT NOT NULL DEFAULT '{}',
  spec_json TEXT NOT NULL,
  spec_hash TEXT NOT NULL,
  error TEXT,
  progress REAL NOT NULL DEFAULT 0,
  progress_json TEXT,
  attempts INTEGER NOT NULL DEFAULT 0,
  from_cache INTEGER NOT NULL DEFAULT 0,
  cached_from TEXT REFERENCES jobs(id),
  regime TEXT,
  p_st_gpa REAL,
  p_cal_gpa REAL,
  rho_final_g_cc REAL,
  e_int_kj_kg REAL,
  e_mkin_kj_kg REAL,
  e_d_kj_kg REAL,
  shock_width_over_d REAL,
  achieved_porosity REAL,
  us_km_s REAL,
  wall_s REAL,
  cell_updates REAL,
  result_json TEXT,
  hdf5_path TEXT
);
CREATE INDEX jobs_by_state ON jobs(state, priority DESC, seq);
CREATE INDEX jobs_by_hash ON jobs(spec_hash, state);
CREATE INDEX jobs_by_material ON jobs(material);
CREATE TABLE job_labels (
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  key TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY (job_id, key)
);
CREATE INDEX job_labels_by_kv ON job_labels(key, value);
CREATE TABLE job_events (
  id INTEGER PRIMARY KEY,
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  at TEXT NOT NULL,
  state TEXT NOT NULL,
  message TEXT NOT NULL DEFAULT ''
);
CREATE INDEX job_events_by_job ON job_events(job_id, id);
CREATE TABLE profile_frames (
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  time_us REAL NOT NULL,
  frame_blob BLOB NOT NULL,
  PRIMARY KEY (job_id, seq)
);
)sql",
      // v1 -> v2: the engine's results revision of a succeeded job (NULL for results stored
      // before it was recorded). The result cache answers a spec only from its own revision.
      R"sql(
ALTER TABLE jobs ADD COLUMN results_revision INTEGER;
)sql",
      // v2 -> v3: the cost estimate (cells x steps) made before a job is queued, the identical
      // in-flight job a submission joined instead of running again (NULL: none), and the
      // specific internal energy at pore collapse beside e_int_kj_kg (which is per kg of solid
      // at the initial density, the paper's measure; NULL for older results).
      R"sql(
ALTER TABLE jobs ADD COLUMN estimated_cell_updates REAL;
ALTER TABLE jobs ADD COLUMN joined_to TEXT REFERENCES jobs(id);
CREATE INDEX jobs_by_joined_to ON jobs(joined_to, state);
ALTER TABLE jobs ADD COLUMN e_int_per_mass_kj_kg REAL;
)sql",
      // v3 -> v4: the Slurm batch job running a job (--executor slurm; NULL: none), by which a
      // restarted server finds its batch jobs again instead of submitting them twice.
      R"sql(
ALTER TABLE jobs ADD COLUMN slurm_job_id TEXT;
CREATE INDEX jobs_by_slurm_job_id ON jobs(slurm_job_id);
)sql",
      // v4 -> v5: one spelling of a regime in the column and in result_json, the label of
      // regime_label ('quasistatic', 'transitional', 'dynamic'; NULL when there is none) in
      // place of the protobuf enum name, so that no label contains another and a filter for
      // 'dynamic' cannot match the transitional runs. 64-bit integers of the stored JSON
      // (steps, cells) become JSON numbers, as message_to_json prints them now.
      R"sql(
UPDATE jobs SET regime = CASE regime
    WHEN 'REGIME_QUASISTATIC' THEN 'quasistatic'
    WHEN 'REGIME_QUASISTATIC_DYNAMIC_LOCALLY' THEN 'transitional'
    WHEN 'REGIME_DYNAMIC' THEN 'dynamic'
    ELSE NULL END
  WHERE regime LIKE 'REGIME!_%' ESCAPE '!';
UPDATE jobs SET result_json = json_set(result_json, '$.regime', CASE json_extract(result_json, '$.regime')
    WHEN 'REGIME_QUASISTATIC' THEN 'quasistatic'
    WHEN 'REGIME_QUASISTATIC_DYNAMIC_LOCALLY' THEN 'transitional'
    WHEN 'REGIME_DYNAMIC' THEN 'dynamic'
    ELSE json('null') END)
  WHERE json_valid(result_json) AND json_extract(result_json, '$.regime') LIKE 'REGIME!_%' ESCAPE '!';
UPDATE jobs SET result_json = json_set(result_json,
    '$.stats.steps', CAST(json_extract(result_json, '$.stats.steps') AS INTEGER))
  WHERE json_valid(result_json) AND json_type(result_json, '$.stats.steps') = 'text';
UPDATE jobs SET result_json = json_set(result_json,
    '$.stats.cells', CAST(json_extract(result_json, '$.stats.cells') AS INTEGER))
  WHERE json_valid(result_json) AND json_type(result_json, '$.stats.cells') = 'text';
UPDATE jobs SET progress_json = json_set(progress_json,
    '$.steps', CAST(json_extract(progress_json, '$.steps') AS INTEGER))
  WHERE json_valid(progress_json) AND json_type(progress_json, '$.steps') = 'text';
)sql",
      // v5 -> v6: studies. The classifier's ratio of a run beside its E_mkin; a study (an
      // ensemble, a transition or a map) with its answer in named columns and its boundaries
      // one row each; its runs are ordinary jobs labelled study=<id> (study_runs). One row per
      // condition of a campaign however often it was re-run (campaign_conditions: the latest
      // succeeded run of each spec, counted by label) and of a study (study_conditions: the
      // latest succeeded study of each condition).
      R"sql(
ALTER TABLE jobs ADD COLUMN e_mkin_over_e_ds REAL;
CREATE TABLE studies (
  id TEXT PRIMARY KEY,
  seq INTEGER NOT NULL UNIQUE,
  created_at TEXT NOT NULL,
  finished_at TEXT,
  state TEXT NOT NULL CHECK (state IN ('running', 'succeeded', 'failed', 'cancelled')),
  kind TEXT NOT NULL CHECK (kind IN ('ensemble', 'transition', 'map')),
  name TEXT,
  condition_hash TEXT NOT NULL,
  material TEXT,
  porosity REAL,
  d_min_um REAL,
  d_max_um REAL,
  velocity_km_s REAL,
  fidelity TEXT,
  seeds INTEGER,
  spec_json TEXT NOT NULL,
  result_json TEXT,
  error TEXT,
  runs INTEGER NOT NULL DEFAULT 0,
  majority TEXT,
  majority_share REAL,
  e_mkin_over_e_ds_median REAL,
  p_c1_gpa REAL,
  p_c2_gpa REAL,
  u_c1_km_s REAL,
  u_c2_km_s REAL
);
CREATE INDEX studies_by_state ON studies(state, seq);
CREATE INDEX studies_by_condition ON studies(condition_hash, state);
CREATE TABLE study_boundaries (
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  fidelity TEXT NOT NULL,
  boundary TEXT NOT NULL,
  u_star_km_s REAL,
  u_low_km_s REAL,
  u_high_km_s REAL,
  p_star_gpa REAL,
  found INTEGER NOT NULL,
  converged INTEGER NOT NULL,
  runs INTEGER NOT NULL,
  note TEXT,
  PRIMARY KEY (study_id, fidelity, boundary)
);
CREATE VIEW study_runs AS
  SELECT l.value AS study_id, j.* FROM jobs j JOIN job_labels l ON l.job_id = j.id
  WHERE l.key = 'study';
CREATE VIEW study_conditions AS
  SELECT s.* FROM studies s WHERE s.state = 'succeeded' AND s.seq = (
    SELECT MAX(t.seq) FROM studies t
    WHERE t.condition_hash = s.condition_hash AND t.state = 'succeeded');
CREATE VIEW campaign_conditions AS
  WITH runs AS (
    SELECT l.value AS campaign, j.* FROM jobs j JOIN job_labels l ON l.job_id = j.id
    WHERE l.key = 'campaign' AND j.state = 'succeeded' AND j.seq = (
      SELECT MAX(k.seq) FROM jobs k JOIN job_labels m ON m.job_id = k.id
      WHERE m.key = 'campaign' AND m.value = l.value AND k.spec_hash = j.spec_hash
        AND k.state = 'succeeded'))
  SELECT campaign, material, porosity, d_min_um, d_max_um, velocity_km_s, fidelity,
         particles_across, particles_along, COUNT(*) AS runs,
         SUM(regime = 'quasistatic') AS quasistatic,
         SUM(regime = 'transitional') AS transitional,
         SUM(regime = 'dynamic') AS dynamic,
         AVG(p_st_gpa) AS p_st_gpa_mean, AVG(e_mkin_kj_kg) AS e_mkin_kj_kg_mean,
         AVG(e_mkin_over_e_ds) AS e_mkin_over_e_ds_mean
  FROM runs
  GROUP BY campaign, material, porosity, d_min_um, d_max_um, velocity_km_s, fidelity,
           particles_across, particles_along;
)sql",
      // v6 -> v7: what the Slurm executor knows of a job's retries, so that a restarted server
      // keeps bounding them and keeps away from the nodes it failed on: the batch jobs submitted
      // for its current run, the earlier ones as the failure message names them (a JSON array
      // of "<slurm id> <state> on <node>"), and the runs per node that ended without a result.
      R"sql(
ALTER TABLE jobs ADD COLUMN slurm_submissions INTEGER;
ALTER TABLE jobs ADD COLUMN slurm_history TEXT;
CREATE TABLE slurm_node_failures (
  job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  node TEXT NOT NULL,
  failures INTEGER NOT NULL,
  PRIMARY KEY (job_id, node)
);
)sql",
      // v7 -> v8: e_int_per_mass_kj_kg for the files that reached v3 before v3 gained it. ADD
      // COLUMN has no IF NOT EXISTS, so Store::migrate adds the column where the table lacks
      // it (add_column_if_missing); this text itself changes nothing.
      R"sql(
SELECT 1;
)sql",
      // v8 -> v9: a map's transition points as rows of study_boundaries, one per porosity, so
      // the key gains the porosity (a transition study's own; the table is rebuilt, as SQLite
      // cannot change a primary key), and where a packing not in the study crosses.
      R"sql(
CREATE TABLE study_boundaries_v9 (
  study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
  fidelity TEXT NOT NULL,
  porosity REAL NOT NULL,
  boundary TEXT NOT NULL,
  u_star_km_s REAL,
  u_low_km_s REAL,
  u_high_km_s REAL,
  p_star_gpa REAL,
  found INTEGER NOT NULL,
  converged INTEGER NOT NULL,
  runs INTEGER NOT NULL,
  note TEXT,
  packing_low_km_s REAL,
  packing_high_km_s REAL,
  PRIMARY KEY (study_id, fidelity, porosity, boundary)
);
INSERT INTO study_boundaries_v9 (study_id, fidelity, porosity, boundary, u_star_km_s, u_low_km_s,
    u_high_km_s, p_star_gpa, found, converged, runs, note)
  SELECT b.study_id, b.fidelity, COALESCE(s.porosity, 0), b.boundary, b.u_star_km_s,
         b.u_low_km_s, b.u_high_km_s, b.p_star_gpa, b.found, b.converged, b.runs, b.note
  FROM study_boundaries b LEFT JOIN studies s ON s.id = b.study_id;
DROP TABLE study_boundaries;
ALTER TABLE study_boundaries_v9 RENAME TO study_boundaries;
)sql",
  };
  return m;
}

// ---------------------------------------------------------------------------------------------
const char* state_name(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kSucceeded:
      return "succeeded";
    case JobState::kFailed:
      return "failed";
    case JobState::kCancelled:
      return "cancelled";
  }
  return "queued";
}

std::optional<JobState> state_from_name(const std::string& s) {
  for (JobState st : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                      JobState::kFailed, JobState::kCancelled}) {
    if (s == state_name(st)) return st;
  }
  return std::nullopt;
}

v1::JobState state_to_proto(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return v1::JOB_STATE_QUEUED;
    case JobState::kRunning:
      return v1::JOB_STATE_RUNNING;
    case JobState::kSucceeded:
      return v1::JOB_STATE_SUCCEEDED;
    case JobState::kFailed:
      return v1::JOB_STATE_FAILED;
    case JobState::kCancelled:
      return v1::JOB_STATE_CANCELLED;
  }
  return v1::JOB_STATE_UNSPECIFIED;
}

std::optional<JobState> state_from_proto(v1::JobState s) {
  switch (s) {
    case v1::JOB_STATE_QUEUED:
      return JobState::kQueued;
    case v1::JOB_STATE_RUNNING:
      return JobState::kRunning;
    case v1::JOB_STATE_SUCCEEDED:
      return JobState::kSucceeded;
    case v1::JOB_STATE_FAILED:
      return JobState::kFailed;
    case v1::JOB_STATE_CANCELLED:
      return JobState::kCancelled;
    default:
      return std::nullopt;
  }
}

namespace {

// The error of the last call on db as the exception it stands for: a full disk (SQLite's own
// SQLITE_FULL, or an I/O error whose errno says so) is StoreFull, the rest StoreError.
[[noreturn]] void throw_sqlite(sqlite3* db, const std::string& what) {
  const int rc = sqlite3_errcode(db);
  const int err = sqlite3_system_errno(db);
  const std::string msg = what + ": " + sqlite3_errmsg(db);
  if (rc == SQLITE_FULL || (rc == SQLITE_IOERR && (err == ENOSPC || err == EDQUOT))) {
    throw StoreFull(msg);
  }
  throw StoreError(msg);
}

bool set_timestamp(const std::string& iso, google::protobuf::Timestamp* ts) {
  return !iso.empty() && google::protobuf::util::TimeUtil::FromString(iso, ts);
}

// A prepared statement with bound parameters; finalised on scope exit.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK) {
      throw StoreError(std::string("sqlite prepare: ") + sqlite3_errmsg(db) + " in: " + sql);
    }
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& bind(int i, const char* v) { return bind(i, std::string(v)); }
  Stmt& bind(int i, double v) {
    check(sqlite3_bind_double(st_, i, v));
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(st_, i, v));
    return *this;
  }
  Stmt& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Stmt& bind_blob(int i, const std::string& v) {
    check(sqlite3_bind_blob(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Stmt& bind_null(int i) {
    check(sqlite3_bind_null(st_, i));
    return *this;
  }
  Stmt& bind_opt(int i, const std::string& v) { return v.empty() ? bind_null(i) : bind(i, v); }

  // True while a row is available.
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw_sqlite(db_, "sqlite step");
  }
  void run() {
    while (step()) {
    }
  }
  int changes() const { return sqlite3_changes(db_); }

  std::string text(int c) const {
    const auto* p = sqlite3_column_text(st_, c);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(st_, c)))
             : std::string();
  }
  std::string blob(int c) const {
    const void* p = sqlite3_column_blob(st_, c);
    return p ? std::string(static_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(st_, c)))
             : std::string();
  }
  double real(int c) const { return sqlite3_column_double(st_, c); }
  std::int64_t integer(int c) const { return sqlite3_column_int64(st_, c); }
  bool is_null(int c) const { return sqlite3_column_type(st_, c) == SQLITE_NULL; }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw StoreError(std::string("sqlite bind: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
};

std::string material_label(const v1::MaterialRef& m) {
  if (m.has_params()) return m.params().name().empty() ? "custom" : m.params().name();
  return m.name();
}

constexpr const char* kJobColumns =
    "id, seq, spec_json, spec_hash, state, created_at, started_at, finished_at, error, "
    "progress_json, result_json, hdf5_path, from_cache, cached_from, attempts, progress, "
    "estimated_cell_updates, joined_to, slurm_job_id";

JobRecord read_job(const Stmt& s) {
  JobRecord r;
  r.id = s.text(0);
  r.seq = s.integer(1);
  message_from_json(s.text(2), &r.spec, "stored spec_json");
  // A slab or scene stored with a powder field beside it ran, and was hashed, without it.
  clear_stray_fields(&r.spec);
  r.spec_hash = s.text(3);
  r.state = state_from_name(s.text(4)).value_or(JobState::kQueued);
  r.created_at = s.text(5);
  r.started_at = s.text(6);
  r.finished_at = s.text(7);
  r.error = s.text(8);
  const std::string pj = s.text(9);
  if (!pj.empty()) message_from_json(pj, &r.progress, "stored progress_json");
  r.progress.set_fraction(s.real(15));
  const std::string rj = s.text(10);
  if (!rj.empty()) {
    message_from_json(rj, &r.result, "stored result_json");
    r.has_result = true;
  }
  r.hdf5_path = s.text(11);
  r.from_cache = s.integer(12) != 0;
  r.cached_from = s.text(13);
  r.attempts = static_cast<int>(s.integer(14));
  r.estimated_cell_updates = s.real(16);
  r.joined_to = s.text(17);
  r.slurm_job_id = s.text(18);
  return r;
}

}  // namespace

v1::Job job_to_proto(const JobRecord& r) {
  v1::Job j;
  j.set_id(r.id);
  *j.mutable_spec() = r.spec;
  j.set_state(state_to_proto(r.state));
  set_timestamp(r.created_at, j.mutable_created());
  if (!r.started_at.empty()) set_timestamp(r.started_at, j.mutable_started());
  if (!r.finished_at.empty()) set_timestamp(r.finished_at, j.mutable_finished());
  *j.mutable_progress() = r.progress;
  j.set_error(r.error);
  if (r.has_result) {
    *j.mutable_result() = r.result;
    j.mutable_result()->set_hdf5_path(r.hdf5_path);
    j.mutable_result()->set_from_cache(r.from_cache);
  }
  j.set_spec_hash(r.spec_hash);
  j.set_cached_from(r.cached_from);
  j.set_estimated_cell_updates(r.estimated_cell_updates);
  j.set_joined_to(r.joined_to);
  j.set_slurm_job_id(r.slurm_job_id);
  return j;
}

// BEGIN IMMEDIATE ... COMMIT; rolled back when left by an exception.
class Store::Tx {
 public:
  explicit Tx(Store& s) : s_(s) { s_.exec("BEGIN IMMEDIATE"); }
  ~Tx() {
    if (!done_) sqlite3_exec(s_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    s_.exec("COMMIT");
    done_ = true;
  }

 private:
  Store& s_;
  bool done_ = false;
};

Store::Store(const std::string& path) : path_(path) {
  const int rc =
      sqlite3_open_v2(path.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError("cannot open database " + path + ": " + msg);
  }
  try {
    sqlite3_busy_timeout(db_, 10000);
    exec("PRAGMA journal_mode = WAL");
    // FULL: a commit is on disk before the job is acknowledged, even across a power loss.
    exec("PRAGMA synchronous = FULL");
    exec("PRAGMA foreign_keys = ON");
    migrate();
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Store::~Store() {
  if (db_) sqlite3_close(db_);
}

void Store::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    sqlite3_free(err);  // the same text as sqlite3_errmsg, which throw_sqlite reads
    throw_sqlite(db_, "sqlite");
  }
}

int Store::schema_version() {
  std::lock_guard lock(mu_);
  Stmt s(db_, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

void Store::migrate() {
  std::lock_guard lock(mu_);
  const auto& migrations = schema_migrations();
  Tx tx(*this);
  int version = 0;
  {
    Stmt s(db_, "PRAGMA user_version");
    if (s.step()) version = static_cast<int>(s.integer(0));
  }
  if (version > static_cast<int>(migrations.size())) {
    throw StoreError("database schema v" + std::to_string(version) +
                     " is newer than this server understands (v" +
                     std::to_string(migrations.size()) + ")");
  }
  for (int v = version; v < static_cast<int>(migrations.size()); ++v) {
    exec(migrations[static_cast<size_t>(v)]);
    if (v + 1 == 8) add_column_if_missing("jobs", "e_int_per_mass_kj_kg", "REAL");
    // PRAGMA takes no bound parameters; the version is our own integer.
    exec(("PRAGMA user_version = " + std::to_string(v + 1)).c_str());
  }
  tx.commit();
}

void Store::add_column_if_missing(const char* table, const char* column, const char* type) {
  bool present = false;
  {
    Stmt s(db_, "SELECT 1 FROM pragma_table_info(?) WHERE name = ?");
    s.bind(1, std::string(table)).bind(2, std::string(column));
    present = s.step();
  }
  // Table, column and type are this file's own constants, never user input.
  if (!present) {
    exec(("ALTER TABLE " + std::string(table) + " ADD COLUMN " + column + " " + type).c_str());
  }
}

void Store::add_event(const std::string& id, JobState s, const std::string& message,
                      const std::string& now) {
  Stmt(db_, "INSERT INTO job_events (job_id, at, state, message) VALUES (?, ?, ?, ?)")
      .bind(1, id)
      .bind(2, now)
      .bind(3, state_name(s))
      .bind(4, message)
      .run();
}

JobRecord Store::insert_locked(const std::string& id, const v1::JobSpec& given,
                               const std::string& spec_hash, JobState state, const std::string& now,
                               double estimated_cell_updates, const std::string& joined_to) {
  const v1::JobSpec spec = upgraded_spec(given);
  const JobKind kind = job_kind(spec);
  const v1::PowderJob& powder = spec.powder();
  std::int64_t seq = 1;
  {
    Stmt s(db_, "SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs");
    if (s.step()) seq = s.integer(0);
  }
  double dmin = 0, dmax = 0;
  for (int i = 0; i < powder.sizes_size(); ++i) {
    dmin = i == 0 ? powder.sizes(i).d_min_um() : std::min(dmin, powder.sizes(i).d_min_um());
    dmax = std::max(dmax, powder.sizes(i).d_max_um());
  }
  nlohmann::json labels = nlohmann::json::object();
  for (const auto& [k, v] : spec.labels()) labels[k] = v;

  Stmt ins(db_,
           "INSERT INTO jobs (id, seq, created_at, state, priority, kind, material, porosity, "
           "d_min_um, d_max_um, velocity_km_s, particles_across, particles_along, "
           "cells_per_diameter, seed, fidelity, labels, spec_json, spec_hash, "
           "estimated_cell_updates, joined_to) "
           "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, id).bind(2, seq).bind(3, now).bind(4, state_name(state));
  ins.bind(5, spec.priority()).bind(6, job_kind_name(kind));
  switch (kind) {
    case JobKind::kScene:
      ins.bind_null(7);
      break;
    case JobKind::kSlab:
      ins.bind(7, material_label(spec.solid_slab().material()));
      break;
    case JobKind::kPowder:
      ins.bind(7, material_label(powder.material()));
      break;
  }
  if (kind == JobKind::kPowder) {
    ins.bind(8, powder.porosity());
    if (powder.sizes_size() > 0) {
      ins.bind(9, dmin).bind(10, dmax);
    } else {
      ins.bind_null(9).bind_null(10);
    }
    ins.bind(11, powder.velocity_km_s());
    ins.bind(12, mesoshock::limits::int_default(mesoshock::limits::kParticlesAcross,
                                                powder.particles_across()));
    ins.bind(13, mesoshock::limits::int_default(mesoshock::limits::kParticlesAlong,
                                                powder.particles_along()));
    ins.bind(14, powder.cells_per_diameter());
    // SQLite integers are signed 64-bit: seeds above 2^63 read back negative here (the exact
    // seed is always in spec_json).
    ins.bind(15, static_cast<std::int64_t>(powder.seed() == 0 ? 1 : powder.seed()));
    ins.bind(16, fidelity_key(powder.fidelity()));
  } else {
    for (int i = 8; i <= 16; ++i) ins.bind_null(i);
    if (kind == JobKind::kSlab) ins.bind(11, spec.solid_slab().velocity_km_s());
  }
  ins.bind(17, labels.dump()).bind(18, message_to_json(spec)).bind(19, spec_hash);
  if (estimated_cell_updates > 0) {
    ins.bind(20, estimated_cell_updates);
  } else {
    ins.bind_null(20);
  }
  ins.bind_opt(21, joined_to);
  ins.run();
  for (const auto& [k, v] : spec.labels()) {
    Stmt(db_, "INSERT INTO job_labels (job_id, key, value) VALUES (?, ?, ?)")
        .bind(1, id)
        .bind(2, k)
        .bind(3, v)
        .run();
  }
  add_event(id, JobState::kQueued,
            joined_to.empty() ? "submitted"
                              : "submitted; joined " + joined_to + ", identical and in flight",
            now);
  JobRecord r;
  r.id = id;
  r.seq = seq;
  r.spec = spec;
  r.spec_hash = spec_hash;
  r.state = state;
  r.created_at = now;
  r.estimated_cell_updates = estimated_cell_updates;
  r.joined_to = joined_to;
  return r;
}

JobRecord Store::insert_job(const std::string& id, const v1::JobSpec& spec,
                            const std::string& spec_hash, const std::string& now,
                            double estimated_cell_updates, const std::string& joined_to) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  JobRecord r =
      insert_locked(id, spec, spec_hash, JobState::kQueued, now, estimated_cell_updates, joined_to);
  if (!joined_to.empty()) {
    // Joining a job that already runs: it runs with it from now on.
    bool leader_running = false;
    {
      Stmt s(db_, "SELECT state = 'running' FROM jobs WHERE id = ?");
      s.bind(1, joined_to);
      leader_running = s.step() && s.integer(0) != 0;
    }
    if (leader_running && transition(id, JobState::kQueued, JobState::kRunning,
                                     "running with " + joined_to + ", which it joined", now)) {
      Stmt(db_, "UPDATE jobs SET started_at = ? WHERE id = ?").bind(1, now).bind(2, id).run();
      r = *get_locked(id);
    }
  }
  tx.commit();
  return r;
}

JobRecord Store::insert_cached_job(const std::string& id, const v1::JobSpec& spec,
                                   const std::string& spec_hash, const JobRecord& source,
                                   const std::string& now, double estimated_cell_updates) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  insert_locked(id, spec, spec_hash, JobState::kQueued, now, estimated_cell_updates, "");
  copy_result_locked(id, source.id, now, "answered from the stored result of " + source.id);
  auto r = get_locked(id);
  tx.commit();
  return *r;
}

void Store::copy_result_locked(const std::string& target, const std::string& source,
                               const std::string& now, const std::string& message) {
  // The result columns, copied from the source row, and the state change in one statement.
  Stmt(
      db_,
      "UPDATE jobs SET (state, started_at, finished_at, progress, progress_json, from_cache, "
      "cached_from, regime, p_st_gpa, p_cal_gpa, rho_final_g_cc, e_int_kj_kg, e_mkin_kj_kg, "
      "e_d_kj_kg, shock_width_over_d, achieved_porosity, us_km_s, wall_s, cell_updates, "
      "result_json, hdf5_path, results_revision, e_int_per_mass_kj_kg, e_mkin_over_e_ds) = (SELECT "
      "'succeeded', "
      "?1, ?1, 1.0, s.progress_json, 1, s.id, s.regime, s.p_st_gpa, s.p_cal_gpa, "
      "s.rho_final_g_cc, s.e_int_kj_kg, s.e_mkin_kj_kg, s.e_d_kj_kg, s.shock_width_over_d, "
      "s.achieved_porosity, s.us_km_s, s.wall_s, s.cell_updates, s.result_json, s.hdf5_path, "
      "s.results_revision, s.e_int_per_mass_kj_kg, s.e_mkin_over_e_ds "
      "FROM jobs s WHERE s.id = ?2) WHERE id = ?3")
      .bind(1, now)
      .bind(2, source)
      .bind(3, target)
      .run();
  Stmt(db_,
       "INSERT OR REPLACE INTO profile_frames (job_id, seq, time_us, frame_blob) "
       "SELECT ?1, seq, time_us, frame_blob FROM profile_frames WHERE job_id = ?2")
      .bind(1, target)
      .bind(2, source)
      .run();
  add_event(target, JobState::kSucceeded, message, now);
}

std::vector<std::string> Store::followers_locked(const std::string& leader) {
  // Queued while their leader is, running while it runs.
  Stmt s(db_,
         "SELECT id FROM jobs WHERE joined_to = ? AND state IN ('queued', 'running') ORDER BY seq");
  s.bind(1, leader);
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.text(0));
  return out;
}

std::vector<std::string> Store::followers(const std::string& leader) {
  std::lock_guard lock(mu_);
  return followers_locked(leader);
}

std::string Store::promote_followers_locked(const std::string& leader, const std::string& now) {
  const auto ids = followers_locked(leader);
  if (ids.empty()) return "";
  // The first runs itself and the others join it: all queued (the leader may have been
  // running, and they with it).
  auto back_to_queued = [&](const std::string& id, const std::string& message) {
    if (!transition(id, JobState::kRunning, JobState::kQueued, message, now))
      add_event(id, JobState::kQueued, message, now);
    Stmt(db_, "UPDATE jobs SET started_at = NULL WHERE id = ?").bind(1, id).run();
  };
  Stmt(db_, "UPDATE jobs SET joined_to = NULL WHERE id = ?").bind(1, ids.front()).run();
  back_to_queued(ids.front(), "the job it joined, " + leader + ", was cancelled; runs itself");
  for (size_t i = 1; i < ids.size(); ++i) {
    Stmt(db_, "UPDATE jobs SET joined_to = ? WHERE id = ?")
        .bind(1, ids.front())
        .bind(2, ids[i])
        .run();
    back_to_queued(ids[i],
                   "the job it joined, " + leader + ", was cancelled; joined " + ids.front());
  }
  return ids.front();
}

void Store::detach(const std::string& id) {
  std::lock_guard lock(mu_);
  Stmt(db_, "UPDATE jobs SET joined_to = NULL WHERE id = ?").bind(1, id).run();
}

bool Store::transition(const std::string& id, JobState from, JobState to,
                       const std::string& message, const std::string& now) {
  Stmt s(db_, "UPDATE jobs SET state = ? WHERE id = ? AND state = ?");
  s.bind(1, state_name(to)).bind(2, id).bind(3, state_name(from)).run();
  if (s.changes() == 0) return false;
  add_event(id, to, message, now);
  return true;
}

bool Store::mark_running(const std::string& id, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  if (!transition(id, JobState::kQueued, JobState::kRunning, "started", now)) return false;
  Stmt(db_,
       "UPDATE jobs SET started_at = ?, attempts = attempts + 1, progress = 0, "
       "progress_json = NULL, error = NULL WHERE id = ?")
      .bind(1, now)
      .bind(2, id)
      .run();
  // The jobs that joined it run with it (their rows say so; they take its end).
  for (const auto& f : followers_locked(id)) {
    if (transition(f, JobState::kQueued, JobState::kRunning,
                   "running: " + id + ", the identical job it joined, started", now)) {
      Stmt(db_, "UPDATE jobs SET started_at = ? WHERE id = ?").bind(1, now).bind(2, f).run();
    }
  }
  tx.commit();
  return true;
}

void Store::update_progress(const std::string& id, const v1::Progress& p) {
  std::lock_guard lock(mu_);
  Stmt(db_, "UPDATE jobs SET progress = ?, progress_json = ? WHERE id = ? AND state = 'running'")
      .bind(1, p.fraction())
      .bind(2, message_to_json(p))
      .bind(3, id)
      .run();
}

void Store::add_frame(const std::string& id, int seq, const v1::ProfileFrame& f) {
  std::lock_guard lock(mu_);
  std::string blob;
  f.SerializeToString(&blob);
  Stmt(db_,
       "INSERT OR REPLACE INTO profile_frames (job_id, seq, time_us, frame_blob) "
       "VALUES (?, ?, ?, ?)")
      .bind(1, id)
      .bind(2, seq)
      .bind(3, f.time_us())
      .bind_blob(4, blob)
      .run();
}

bool Store::finish_succeeded(const std::string& id, const v1::JobResult& result,
                             const std::string& hdf5_path, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  if (!transition(id, JobState::kRunning, JobState::kSucceeded, "succeeded", now)) return false;
  const v1::Regime regime = result.regime();
  Stmt s(db_,
         "UPDATE jobs SET finished_at = ?, progress = 1.0, regime = ?, p_st_gpa = ?, "
         "p_cal_gpa = ?, rho_final_g_cc = ?, e_int_kj_kg = ?, e_mkin_kj_kg = ?, e_d_kj_kg = ?, "
         "shock_width_over_d = ?, achieved_porosity = ?, us_km_s = ?, wall_s = ?, "
         "cell_updates = ?, result_json = ?, hdf5_path = ?, results_revision = ?, "
         "e_int_per_mass_kj_kg = ?, e_mkin_over_e_ds = ? WHERE id = ?");
  s.bind(1, now);
  if (regime == v1::REGIME_UNSPECIFIED) {
    s.bind_null(2);
  } else {
    s.bind(2, regime_label(regime));
  }
  s.bind(3, result.p_st_gpa()).bind(4, result.p_cal_gpa()).bind(5, result.rho_final_g_cc());
  s.bind(6, result.e_int_kj_kg()).bind(7, result.e_mkin_kj_kg()).bind(8, result.e_d_kj_kg());
  s.bind(9, result.shock_width_over_d()).bind(10, result.achieved_porosity());
  s.bind(11, result.us_km_s()).bind(12, result.stats().wall_s());
  s.bind(13, result.stats().cell_updates());
  s.bind(14, message_to_json(result, false, true)).bind_opt(15, hdf5_path);
  // A result that names no revision (0) is stored as unknown, so no cache lookup matches it.
  if (result.results_revision() > 0) {
    s.bind(16, static_cast<std::int64_t>(result.results_revision()));
  } else {
    s.bind_null(16);
  }
  s.bind(17, result.e_int_per_mass_kj_kg());
  if (std::isfinite(result.e_mkin_over_e_ds())) {
    s.bind(18, result.e_mkin_over_e_ds());
  } else {
    s.bind_null(18);
  }
  s.bind(19, id);
  s.run();
  for (const auto& f : followers_locked(id)) {
    copy_result_locked(f, id, now, "answered by the run of " + id + ", which it joined in flight");
  }
  tx.commit();
  return true;
}

bool Store::finish_failed(const std::string& id, const std::string& error, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  if (!transition(id, JobState::kRunning, JobState::kFailed, error, now)) return false;
  Stmt(db_, "UPDATE jobs SET finished_at = ?, error = ? WHERE id = ?")
      .bind(1, now)
      .bind(2, error)
      .bind(3, id)
      .run();
  for (const auto& f : followers_locked(id)) {
    const std::string e = "the identical job it joined, " + id + ", failed: " + error;
    if (!transition(f, JobState::kRunning, JobState::kFailed, e, now))
      transition(f, JobState::kQueued, JobState::kFailed, e, now);
    Stmt(db_, "UPDATE jobs SET finished_at = ?, error = ? WHERE id = ?")
        .bind(1, now)
        .bind(2, e)
        .bind(3, f)
        .run();
  }
  tx.commit();
  return true;
}

bool Store::finish_cancelled(const std::string& id, const std::string& message,
                             const std::string& now, std::string* promoted) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  if (!transition(id, JobState::kQueued, JobState::kCancelled, message, now) &&
      !transition(id, JobState::kRunning, JobState::kCancelled, message, now)) {
    return false;
  }
  Stmt(db_, "UPDATE jobs SET finished_at = ? WHERE id = ?").bind(1, now).bind(2, id).run();
  const std::string p = promote_followers_locked(id, now);
  tx.commit();
  if (promoted) *promoted = p;
  return true;
}

bool Store::cancel_queued(const std::string& id, const std::string& message, const std::string& now,
                          std::string* promoted) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  // A joined job runs with its leader, and its row says running meanwhile: it is cancelled
  // from there (its leader runs on).
  bool joined = false;
  {
    Stmt j(db_, "SELECT joined_to IS NOT NULL FROM jobs WHERE id = ?");
    j.bind(1, id);
    joined = j.step() && j.integer(0) != 0;
  }
  if (!transition(id, JobState::kQueued, JobState::kCancelled, message, now) &&
      !(joined && transition(id, JobState::kRunning, JobState::kCancelled, message, now))) {
    return false;
  }
  Stmt(db_, "UPDATE jobs SET finished_at = ? WHERE id = ?").bind(1, now).bind(2, id).run();
  const std::string p = promote_followers_locked(id, now);
  tx.commit();
  if (promoted) *promoted = p;
  return true;
}

bool Store::requeue(const std::string& id, const std::string& message, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  if (!transition(id, JobState::kRunning, JobState::kQueued, message, now)) return false;
  // A run from the queue starts its retries afresh, as the executor's memory of it does.
  Stmt(db_,
       "UPDATE jobs SET started_at = NULL, progress = 0, progress_json = NULL, "
       "slurm_job_id = NULL, slurm_submissions = NULL, slurm_history = NULL WHERE id = ?")
      .bind(1, id)
      .run();
  Stmt(db_, "DELETE FROM slurm_node_failures WHERE job_id = ?").bind(1, id).run();
  Stmt(db_, "DELETE FROM profile_frames WHERE job_id = ?").bind(1, id).run();
  // The jobs that joined it wait with it.
  for (const auto& f : followers_locked(id)) {
    if (transition(f, JobState::kRunning, JobState::kQueued,
                   "queued again with " + id + ", the identical job it joined", now)) {
      Stmt(db_, "UPDATE jobs SET started_at = NULL WHERE id = ?").bind(1, f).run();
    }
  }
  tx.commit();
  return true;
}

void Store::set_slurm_job_id(const std::string& id, const std::string& slurm_job_id,
                             const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  Stmt(db_, "UPDATE jobs SET slurm_job_id = ? WHERE id = ?")
      .bind(1, slurm_job_id)
      .bind(2, id)
      .run();
  add_event(id, JobState::kRunning, "submitted to Slurm as batch job " + slurm_job_id, now);
  tx.commit();
}

void Store::set_slurm_retries(const std::string& id, const SlurmRetries& r) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  Stmt(db_, "UPDATE jobs SET slurm_submissions = ?, slurm_history = ? WHERE id = ?")
      .bind(1, static_cast<std::int64_t>(r.submissions))
      .bind(2, nlohmann::json(r.history).dump())
      .bind(3, id)
      .run();
  Stmt(db_, "DELETE FROM slurm_node_failures WHERE job_id = ?").bind(1, id).run();
  for (const auto& [node, failures] : r.node_failures) {
    Stmt(db_, "INSERT INTO slurm_node_failures (job_id, node, failures) VALUES (?, ?, ?)")
        .bind(1, id)
        .bind(2, node)
        .bind(3, static_cast<std::int64_t>(failures))
        .run();
  }
  tx.commit();
}

std::optional<SlurmRetries> Store::slurm_retries(const std::string& id) {
  std::lock_guard lock(mu_);
  SlurmRetries r;
  {
    Stmt s(db_, "SELECT slurm_submissions, slurm_history FROM jobs WHERE id = ?");
    s.bind(1, id);
    if (!s.step() || s.is_null(0)) return std::nullopt;
    r.submissions = static_cast<int>(s.integer(0));
    const std::string h = s.text(1);
    const nlohmann::json j = nlohmann::json::parse(h.empty() ? "[]" : h, nullptr, false);
    if (j.is_array()) {
      for (const auto& e : j)
        if (e.is_string()) r.history.push_back(e.get<std::string>());
    }
  }
  Stmt s(db_, "SELECT node, failures FROM slurm_node_failures WHERE job_id = ? ORDER BY node");
  s.bind(1, id);
  while (s.step()) r.node_failures[s.text(0)] = static_cast<int>(s.integer(1));
  return r;
}

void Store::restart_run(const std::string& id, const std::string& message, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  Stmt(db_, "UPDATE jobs SET progress = 0, progress_json = NULL WHERE id = ? AND state = 'running'")
      .bind(1, id)
      .run();
  Stmt(db_, "DELETE FROM profile_frames WHERE job_id = ?").bind(1, id).run();
  add_event(id, JobState::kRunning, message, now);
  tx.commit();
}

std::vector<JobRecord> Store::running() {
  std::lock_guard lock(mu_);
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE state = 'running' AND joined_to IS NULL ORDER BY seq")
                  .c_str());
  std::vector<JobRecord> out;
  while (s.step()) out.push_back(read_job(s));
  return out;
}

std::vector<std::string> Store::requeue_interrupted(const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  std::vector<std::string> ids;
  {
    Stmt s(db_, "SELECT id FROM jobs WHERE state = 'running' ORDER BY seq");
    while (s.step()) ids.push_back(s.text(0));
  }
  for (const auto& id : ids) {
    transition(id, JobState::kRunning, JobState::kQueued,
               "requeued: the server stopped during the run", now);
    Stmt(db_,
         "UPDATE jobs SET started_at = NULL, progress = 0, progress_json = NULL, "
         "slurm_submissions = NULL, slurm_history = NULL WHERE id = ?")
        .bind(1, id)
        .run();
    Stmt(db_, "DELETE FROM profile_frames WHERE job_id = ?").bind(1, id).run();
    Stmt(db_, "DELETE FROM slurm_node_failures WHERE job_id = ?").bind(1, id).run();
  }
  tx.commit();
  return ids;
}

std::optional<JobRecord> Store::get_locked(const std::string& id) {
  Stmt s(db_, (std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_job(s);
}

std::optional<JobRecord> Store::get(const std::string& id) {
  std::lock_guard lock(mu_);
  return get_locked(id);
}

std::vector<JobRecord> Store::list(const JobFilter& f) {
  std::lock_guard lock(mu_);
  // Fixed SQL fragments only; every value the user gave is a bound parameter.
  std::string sql = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE 1";
  if (f.state) sql += " AND state = ?";
  if (!f.material.empty()) sql += " AND material = ?";
  if (f.before_seq > 0) sql += " AND seq < ?";
  for (size_t i = 0; i < f.labels.size(); ++i) {
    sql +=
        " AND EXISTS (SELECT 1 FROM job_labels l WHERE l.job_id = jobs.id AND l.key = ? AND "
        "l.value = ?)";
  }
  sql += " ORDER BY seq DESC LIMIT ?";
  Stmt s(db_, sql.c_str());
  int i = 1;
  if (f.state) s.bind(i++, state_name(*f.state));
  if (!f.material.empty()) s.bind(i++, f.material);
  if (f.before_seq > 0) s.bind(i++, f.before_seq);
  for (const auto& [k, v] : f.labels) {
    s.bind(i++, k);
    s.bind(i++, v);
  }
  s.bind(i++, std::max(1, f.limit));
  std::vector<JobRecord> out;
  while (s.step()) out.push_back(read_job(s));
  return out;
}

std::optional<JobRecord> Store::find_succeeded(const std::string& spec_hash, int results_revision) {
  std::lock_guard lock(mu_);
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE spec_hash = ? AND results_revision = ? AND state = 'succeeded' "
               "AND from_cache = 0 ORDER BY seq DESC LIMIT 1")
                  .c_str());
  s.bind(1, spec_hash).bind(2, static_cast<std::int64_t>(results_revision));
  if (!s.step()) return std::nullopt;
  return read_job(s);
}

std::vector<JobRecord> Store::queued_in_order() {
  std::lock_guard lock(mu_);
  Stmt s(db_, (std::string("SELECT ") + kJobColumns +
               " FROM jobs WHERE state = 'queued' ORDER BY priority DESC, seq ASC")
                  .c_str());
  std::vector<JobRecord> out;
  while (s.step()) out.push_back(read_job(s));
  return out;
}

std::vector<StoredFrame> Store::frames(const std::string& id, int after_seq) {
  std::lock_guard lock(mu_);
  Stmt s(db_,
         "SELECT seq, time_us, frame_blob FROM profile_frames WHERE job_id = ? AND seq > ? "
         "ORDER BY seq");
  s.bind(1, id).bind(2, after_seq);
  std::vector<StoredFrame> out;
  while (s.step()) {
    StoredFrame f;
    f.seq = static_cast<int>(s.integer(0));
    f.time_us = s.real(1);
    if (!f.frame.ParseFromString(s.blob(2))) throw StoreError("corrupt frame blob of job " + id);
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<JobEvent> Store::events(const std::string& id) {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT at, state, message FROM job_events WHERE job_id = ? ORDER BY id");
  s.bind(1, id);
  std::vector<JobEvent> out;
  while (s.step()) {
    out.push_back({s.text(0), state_from_name(s.text(1)).value_or(JobState::kQueued), s.text(2)});
  }
  return out;
}

std::map<JobState, std::int64_t> Store::count_by_state() {
  std::lock_guard lock(mu_);
  std::map<JobState, std::int64_t> out;
  for (JobState st : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded,
                      JobState::kFailed, JobState::kCancelled}) {
    out[st] = 0;
  }
  Stmt s(db_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  while (s.step()) {
    if (auto st = state_from_name(s.text(0))) out[*st] = s.integer(1);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Studies.

const char* study_state_name(StudyState s) {
  switch (s) {
    case StudyState::kRunning:
      return "running";
    case StudyState::kSucceeded:
      return "succeeded";
    case StudyState::kFailed:
      return "failed";
    case StudyState::kCancelled:
      return "cancelled";
  }
  return "running";
}

v1::Study study_to_proto(const StudyRecord& r) {
  v1::Study s;
  s.set_id(r.id);
  *s.mutable_spec() = r.spec;
  switch (r.state) {
    case StudyState::kRunning:
      s.set_state(v1::STUDY_STATE_RUNNING);
      break;
    case StudyState::kSucceeded:
      s.set_state(v1::STUDY_STATE_SUCCEEDED);
      break;
    case StudyState::kFailed:
      s.set_state(v1::STUDY_STATE_FAILED);
      break;
    case StudyState::kCancelled:
      s.set_state(v1::STUDY_STATE_CANCELLED);
      break;
  }
  set_timestamp(r.created_at, s.mutable_created());
  set_timestamp(r.finished_at, s.mutable_finished());
  s.set_error(r.error);
  *s.mutable_result() = r.result;
  s.set_runs_done(r.result.runs());
  return s;
}

namespace {

const char* study_kind_name(v1::StudyKind k) {
  switch (k) {
    case v1::STUDY_KIND_TRANSITION:
      return "transition";
    case v1::STUDY_KIND_MAP:
      return "map";
    default:
      return "ensemble";
  }
}

constexpr const char* kStudyColumns =
    "id, seq, created_at, finished_at, state, spec_json, result_json, error";

StudyRecord read_study(const Stmt& s) {
  StudyRecord r;
  r.id = s.text(0);
  r.seq = s.integer(1);
  r.created_at = s.text(2);
  r.finished_at = s.text(3);
  const std::string state = s.text(4);
  for (StudyState st :
       {StudyState::kRunning, StudyState::kSucceeded, StudyState::kFailed, StudyState::kCancelled})
    if (state == study_state_name(st)) r.state = st;
  message_from_json(s.text(5), &r.spec);
  if (const std::string res = s.text(6); !res.empty()) message_from_json(res, &r.result);
  r.error = s.text(7);
  return r;
}

}  // namespace

StudyRecord Store::insert_study(const std::string& id, const v1::StudySpec& spec,
                                const std::string& condition_hash, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  std::int64_t seq = 1;
  {
    Stmt q(db_, "SELECT COALESCE(MAX(seq), 0) + 1 FROM studies");
    if (q.step()) seq = q.integer(0);
  }
  const v1::JobSpec base = upgraded_spec(spec.base());
  const v1::PowderJob& b = base.powder();  // a study's condition is a powder bed
  Stmt ins(db_,
           "INSERT INTO studies (id, seq, created_at, state, kind, name, condition_hash, material, "
           "porosity, d_min_um, d_max_um, velocity_km_s, fidelity, seeds, spec_json) "
           "VALUES (?, ?, ?, 'running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, id).bind(2, seq).bind(3, now).bind(4, study_kind_name(spec.kind()));
  ins.bind_opt(5, spec.name()).bind(6, condition_hash).bind(7, material_label(b.material()));
  if (spec.kind() == v1::STUDY_KIND_MAP) {
    ins.bind_null(8);
  } else {
    ins.bind(8, b.porosity());
  }
  if (b.sizes_size() > 0) {
    ins.bind(9, b.sizes(0).d_min_um()).bind(10, b.sizes(0).d_max_um());
  } else {
    ins.bind_null(9).bind_null(10);
  }
  if (spec.kind() == v1::STUDY_KIND_ENSEMBLE) {
    ins.bind(11, b.velocity_km_s());
  } else {
    ins.bind_null(11);
  }
  std::string fid;
  for (int f : spec.fidelities())
    fid += (fid.empty() ? "" : ",") + v1::Fidelity_Name(static_cast<v1::Fidelity>(f));
  ins.bind_opt(12, fid).bind(13, spec.seeds()).bind(14, message_to_json(spec, false, true));
  ins.run();
  tx.commit();
  StudyRecord r;
  r.id = id;
  r.seq = seq;
  r.spec = spec;
  r.created_at = now;
  return r;
}

void Store::update_study_result(const std::string& id, const v1::StudyResult& result) {
  std::lock_guard lock(mu_);
  Stmt(db_, "UPDATE studies SET result_json = ?, runs = ? WHERE id = ? AND state = 'running'")
      .bind(1, message_to_json(result, false, true))
      .bind(2, result.runs())
      .bind(3, id)
      .run();
}

bool Store::finish_study(const std::string& id, StudyState state, const v1::StudyResult& result,
                         const std::string& error, const std::string& now) {
  std::lock_guard lock(mu_);
  Tx tx(*this);
  {
    Stmt q(db_, "SELECT state FROM studies WHERE id = ?");
    q.bind(1, id);
    if (!q.step() || q.text(0) != "running") return false;
  }
  Stmt u(db_,
         "UPDATE studies SET state = ?, finished_at = ?, result_json = ?, error = ?, runs = ?, "
         "majority = ?, majority_share = ?, e_mkin_over_e_ds_median = ?, p_c1_gpa = ?, "
         "p_c2_gpa = ?, u_c1_km_s = ?, u_c2_km_s = ? WHERE id = ?");
  u.bind(1, study_state_name(state)).bind(2, now).bind(3, message_to_json(result, false, true));
  u.bind_opt(4, error).bind(5, result.runs());
  if (result.ensembles_size() == 1) {
    const auto& e = result.ensembles(0);
    u.bind(6, regime_label(e.majority())).bind(7, e.majority_share());
    auto it = e.quantities().find("e_mkin_over_e_ds");
    if (it != e.quantities().end()) {
      u.bind(8, it->second.median());
    } else {
      u.bind_null(8);
    }
  } else {
    u.bind_null(6).bind_null(7).bind_null(8);
  }
  const auto& n = result.nesterenko();
  u.bind(9, n.p_c1_gpa()).bind(10, n.p_c2_gpa()).bind(11, n.u_c1_km_s()).bind(12, n.u_c2_km_s());
  u.bind(13, id);
  u.run();
  // A transition study's boundaries at its own porosity, with the study's runs; a map's, one
  // set per porosity, each with its porosity's runs.
  double porosity = 0;
  {
    Stmt q(db_, "SELECT porosity FROM studies WHERE id = ?");
    q.bind(1, id);
    if (q.step()) porosity = q.real(0);
  }
  auto insert_boundary = [&](const v1::StudyBoundary& b, double at_porosity, int runs) {
    Stmt ins(db_,
             "INSERT OR REPLACE INTO study_boundaries (study_id, fidelity, porosity, boundary, "
             "u_star_km_s, u_low_km_s, u_high_km_s, p_star_gpa, found, converged, runs, note, "
             "packing_low_km_s, packing_high_km_s) "
             "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    ins.bind(1, id).bind(2, v1::Fidelity_Name(b.fidelity())).bind(3, at_porosity);
    ins.bind(4, regime_label(b.from()) + "->" + regime_label(b.to()));
    if (b.found()) {
      ins.bind(5, b.velocity_km_s()).bind(6, b.low_km_s()).bind(7, b.high_km_s());
      ins.bind(8, b.p_st_gpa());
    } else {
      ins.bind_null(5).bind_null(6).bind_null(7).bind_null(8);
    }
    ins.bind(9, b.found() ? 1 : 0).bind(10, b.converged() ? 1 : 0).bind(11, runs);
    ins.bind_opt(12, b.note());
    if (b.found() && b.packing_low_km_s() > 0) {
      ins.bind(13, b.packing_low_km_s()).bind(14, b.packing_high_km_s());
    } else {
      ins.bind_null(13).bind_null(14);
    }
    ins.run();
  };
  for (const auto& b : result.boundaries()) insert_boundary(b, porosity, result.runs());
  for (const auto& b : result.map_boundaries()) insert_boundary(b, b.porosity(), b.runs());
  tx.commit();
  return true;
}

std::optional<StudyRecord> Store::get_study(const std::string& id) {
  std::lock_guard lock(mu_);
  Stmt s(db_, (std::string("SELECT ") + kStudyColumns + " FROM studies WHERE id = ?").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return read_study(s);
}

std::vector<StudyRecord> Store::list_studies(int limit, std::optional<StudyState> state) {
  std::lock_guard lock(mu_);
  std::string sql = std::string("SELECT ") + kStudyColumns + " FROM studies";
  if (state) sql += " WHERE state = ?";
  sql += " ORDER BY seq DESC LIMIT ?";
  Stmt s(db_, sql.c_str());
  int i = 1;
  if (state) s.bind(i++, study_state_name(*state));
  s.bind(i, std::max(1, limit));
  std::vector<StudyRecord> out;
  while (s.step()) out.push_back(read_study(s));
  return out;
}

}  // namespace mesoshock::service
