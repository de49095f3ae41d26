#pragma once
// The SQLite store of the server: jobs, their labels, their state history and their profile
// frames, behind this one module. WAL journal, busy timeout, foreign keys on; the schema is
// versioned with PRAGMA user_version and brought up to date by ordered migrations when the file
// is opened. Every write is one transaction; a job is acknowledged only after its commit.
// Every statement is prepared with bound parameters. Thread-safe (one connection, one mutex).
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mesoshock/v1/mesoshock.pb.h"

struct sqlite3;

namespace mesoshock::service {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
// 'queued', 'running', 'succeeded', 'failed', 'cancelled': the text in jobs.state.
const char* state_name(JobState s);
std::optional<JobState> state_from_name(const std::string& s);
v1::JobState state_to_proto(JobState s);
std::optional<JobState> state_from_proto(v1::JobState s);
inline bool is_terminal(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kCancelled;
}

struct JobRecord {
  std::string id;
  std::int64_t seq = 0;  // submission order
  v1::JobSpec spec;
  std::string spec_hash;
  JobState state = JobState::kQueued;
  std::string created_at, started_at, finished_at;  // ISO-8601 UTC; empty when not yet
  std::string error;
  v1::Progress progress;
  bool has_result = false;
  v1::JobResult result;
  std::string hdf5_path;
  bool from_cache = false;
  std::string cached_from;
  int attempts = 0;  // times the job was started (a restart after a crash starts it again)
  double estimated_cell_updates = 0;  // cells x steps, estimated before the job was queued
  // The identical job in flight that this one joined: it waits for that job's run and takes
  // its result (or its failure) when it ends. Empty for a job that runs itself.
  std::string joined_to;
  // The Slurm batch job running it (--executor slurm); empty when none.
  std::string slurm_job_id;
};
v1::Job job_to_proto(const JobRecord& r);

// The retries of a job on Slurm: batch jobs submitted for its current run, the earlier ones
// ("<slurm id> <state> on <node>"), and its runs per node that ended without a result (a node
// with slurm node-failures-to-exclude of them is excluded from its next batch job).
struct SlurmRetries {
  int submissions = 0;
  std::vector<std::string> history;
  std::map<std::string, int> node_failures;
};

struct JobEvent {
  std::string at;
  JobState state;
  std::string message;
};

struct StoredFrame {
  int seq = 0;
  double time_us = 0;
  v1::ProfileFrame frame;
};

struct JobFilter {
  std::optional<JobState> state;
  std::map<std::string, std::string> labels;  // every one must match
  std::string material;                       // empty: any
  int limit = 50;
  std::int64_t before_seq = 0;  // paging: only jobs submitted before this one (0: none)
};

// A study (StudySpec): its state, its answer (the current estimate while it runs).
enum class StudyState { kRunning, kSucceeded, kFailed, kCancelled };
const char* study_state_name(StudyState s);  // 'running', 'succeeded', 'failed', 'cancelled'
struct StudyRecord {
  std::string id;
  std::int64_t seq = 0;
  v1::StudySpec spec;
  StudyState state = StudyState::kRunning;
  std::string created_at, finished_at, error;
  v1::StudyResult result;
};
v1::Study study_to_proto(const StudyRecord& r);

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A write the disk had no room for (SQLITE_FULL, ENOSPC, EDQUOT): its transaction was rolled
// back, the database holds what it held before.
class StoreFull : public StoreError {
 public:
  using StoreError::StoreError;
};

class Store {
 public:
  static constexpr int kSchemaVersion = 9;

  // Opens (creating if needed) and migrates the database at path. Throws StoreError.
  explicit Store(const std::string& path);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  int schema_version();
  const std::string& path() const { return path_; }

  // A new queued job, its labels and its first event, in one transaction. joined_to: the
  // identical job in flight it waits for (empty: it runs itself).
  JobRecord insert_job(const std::string& id, const v1::JobSpec& spec, const std::string& spec_hash,
                       const std::string& now, double estimated_cell_updates = 0,
                       const std::string& joined_to = "");
  // A new job answered from the stored result of `source` (state succeeded, from_cache): its
  // result and its frames are copied in the same transaction.
  JobRecord insert_cached_job(const std::string& id, const v1::JobSpec& spec,
                              const std::string& spec_hash, const JobRecord& source,
                              const std::string& now, double estimated_cell_updates = 0);

  // queued -> running (attempts + 1). False when the job is no longer queued (cancelled).
  bool mark_running(const std::string& id, const std::string& now);
  void update_progress(const std::string& id, const v1::Progress& p);
  void add_frame(const std::string& id, int seq, const v1::ProfileFrame& f);
  // running -> succeeded with the result, in one transaction. False if not running. The jobs
  // that joined it take the same result (from_cache, cached_from = id) in the same transaction.
  bool finish_succeeded(const std::string& id, const v1::JobResult& result,
                        const std::string& hdf5_path, const std::string& now);
  // running -> failed; the jobs that joined it fail with the same error, in one transaction.
  bool finish_failed(const std::string& id, const std::string& error, const std::string& now);
  // queued or running -> cancelled. False if already finished. The jobs that joined it do not
  // inherit the cancellation: the oldest becomes a job of its own and the others join it, in
  // the same transaction; *promoted receives its id (empty when none joined).
  bool finish_cancelled(const std::string& id, const std::string& message, const std::string& now,
                        std::string* promoted = nullptr);
  // queued -> cancelled only. False if the job is not queued. Promotes as finish_cancelled.
  bool cancel_queued(const std::string& id, const std::string& message, const std::string& now,
                     std::string* promoted = nullptr);
  // A joined job becomes a job of its own (its leader is gone).
  void detach(const std::string& id);
  // running -> queued (shutdown with --on-shutdown=requeue); its frames so far are dropped, as
  // the job runs again from the start.
  bool requeue(const std::string& id, const std::string& message, const std::string& now);
  // The Slurm batch job of a running job, with an event naming it.
  void set_slurm_job_id(const std::string& id, const std::string& slurm_job_id,
                        const std::string& now);
  // What the Slurm executor knows of a running job's retries (kept across a restart of the
  // server); a requeue to the queue clears it. nullopt: none recorded.
  void set_slurm_retries(const std::string& id, const SlurmRetries& r);
  std::optional<SlurmRetries> slurm_retries(const std::string& id);
  // A running job whose run starts again from the beginning (Slurm requeued its batch job): its
  // progress and frames so far are dropped; it stays running and is counted once.
  void restart_run(const std::string& id, const std::string& message, const std::string& now);
  // Jobs in state running that run themselves (not the jobs that joined them), in submission
  // order.
  std::vector<JobRecord> running();
  // Every job left running by a server that was killed goes back to queued. Returns their ids.
  std::vector<std::string> requeue_interrupted(const std::string& now);

  std::optional<JobRecord> get(const std::string& id);
  std::vector<JobRecord> list(const JobFilter& f);
  // The most recent succeeded job of this spec hash that ran (not itself a cache answer) and
  // whose result was computed at this engine results revision (mesoshock/results_revision.hpp).
  std::optional<JobRecord> find_succeeded(const std::string& spec_hash, int results_revision);
  // Queued jobs that joined `leader`, in submission order.
  std::vector<std::string> followers(const std::string& leader);
  // Queued jobs in run order: priority descending, then submission order.
  std::vector<JobRecord> queued_in_order();
  std::vector<StoredFrame> frames(const std::string& id, int after_seq = -1);
  std::vector<JobEvent> events(const std::string& id);
  std::map<JobState, std::int64_t> count_by_state();

  // Studies. condition_hash: what the study asks without its name (studies of one condition
  // share it; study_conditions keeps the latest).
  StudyRecord insert_study(const std::string& id, const v1::StudySpec& spec,
                           const std::string& condition_hash, const std::string& now);
  // The current estimate of a running study.
  void update_study_result(const std::string& id, const v1::StudyResult& result);
  // running -> succeeded, failed or cancelled, with the answer in its columns and the
  // boundaries in study_boundaries, in one transaction. False if the study is not running.
  bool finish_study(const std::string& id, StudyState state, const v1::StudyResult& result,
                    const std::string& error, const std::string& now);
  std::optional<StudyRecord> get_study(const std::string& id);
  // Newest first; state nullopt: all.
  std::vector<StudyRecord> list_studies(int limit, std::optional<StudyState> state = {});

 private:
  class Tx;
  friend class Tx;
  void exec(const char* sql);
  void migrate();
  // Adds a column an older migration may have left out (see migration v8).
  void add_column_if_missing(const char* table, const char* column, const char* type);
  void add_event(const std::string& id, JobState s, const std::string& message,
                 const std::string& now);
  bool transition(const std::string& id, JobState from, JobState to, const std::string& message,
                  const std::string& now);
  std::optional<JobRecord> get_locked(const std::string& id);
  JobRecord insert_locked(const std::string& id, const v1::JobSpec& spec,
                          const std::string& spec_hash, JobState state, const std::string& now,
                          double estimated_cell_updates, const std::string& joined_to);
  // The result columns and frames of `source` copied to `target`, which becomes succeeded.
  void copy_result_locked(const std::string& target, const std::string& source,
                          const std::string& now, const std::string& message);
  std::vector<std::string> followers_locked(const std::string& leader);
  std::string promote_followers_locked(const std::string& leader, const std::string& now);

  std::string path_;
  sqlite3* db_ = nullptr;
  std::recursive_mutex mu_;
};

// The ordered schema migrations: migration i takes user_version i to i + 1. Exposed for the
// tests that build an old database by hand.
const std::vector<const char*>& schema_migrations();

}  // namespace mesoshock::service
