#pragma once
// The job queue and its worker pool. Jobs run in priority order, then submission order; each
// runs the engine in a worker thread with an observer that stores throttled progress and every
// profile frame in SQLite and wakes the watchers, and a cancel token. Results are written in
// one transaction with the state change, so a job killed mid-run is simply run again after a
// restart (jobs left 'running' go back to 'queued' at start-up) and never counted twice.
//
// Identical specs in flight run once: a submission whose spec hash matches a job still queued or
// running joins it (a job of its own that takes the other's result or failure when it ends).
// Each spec's cost (cells x steps) is estimated before it is queued and bounded.
//
// Out of space: when a write fails for lack of room (the database or a job's fields file), or
// less than min_free_bytes are free on either disk, the server stops starting jobs and refuses
// submissions (OutOfSpace), and holds every job whose row it could not bring up to date. When
// the disks have room again, those rows are written (a job left running goes back to queued)
// and the work resumes. Nothing is dropped: every job is in the queue, running, held, or done.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cost_estimate.hpp"
#include "executor.hpp"
#include "job_runner.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace mesoshock::service {

enum class ShutdownMode {
  kRequeue,  // cancel running jobs; they go back to queued and run after the restart
  kFinish,   // let running jobs finish; queued jobs stay queued
};

struct SchedulerOptions {
  int workers = 0;             // 0: std::thread::hardware_concurrency() (the local pool)
  std::string data_dir = ".";  // HDF5 files go to data_dir/jobs/<id>.h5
  SpecLimits limits;
  std::size_t max_queued = 10000;
  double progress_interval_s = 0.5;  // progress writes to SQLite at most this often per job
  bool paused = false;               // accept and store jobs, start none
  bool write_hdf5 = true;
  // Estimated cells x steps above which a job is refused (RESOURCE_EXHAUSTED); 0: no limit.
  double max_cell_updates = 0;
  // Free bytes below which a disk of the server counts as full.
  std::int64_t min_free_bytes = std::int64_t{1} << 20;
  // How often free space is checked (and, once out of space, whether it has come back).
  std::chrono::milliseconds space_check_interval{500};
  // A job whose fields file found no room this many times fails instead of waiting again.
  int max_space_attempts = 3;
  // Called (from a scheduler thread, no lock held) when the server runs out of disk space
  // (false) and when it has room again (true): the server's health follows it.
  std::function<void(bool has_space)> on_space_change;
  // Where jobs run; null: the local pool of `workers` threads.
  std::shared_ptr<Executor> executor;
  // Whether start() takes over the jobs the store holds (requeues those a stopped server left
  // running, queues the queued ones). A server does; the CLI's local run, whose database other
  // runs may be using at the same time, runs only the jobs submitted to it.
  bool adopt_stored_jobs = true;
  // The ids it gives: the prefix and 12 hex digits ("l-" for the local runs of the CLI).
  std::string id_prefix = "j-";
  // Where a job's fields file is written; null: data_dir/jobs/<id>.h5.
  std::function<std::string(const std::string& id)> fields_path;
  // Called (from the worker thread) with a succeeded job's engine output once its result is
  // recorded: the local run prints it and draws its profiles and figures from it.
  std::function<void(const std::string& id, EngineRunOutput&& output)> on_run_output;
};

// Refusals of submit() that are not a bad spec.
class QueueFull : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
class ShuttingDown : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A disk the server writes to is full; the message names it (RESOURCE_EXHAUSTED).
class OutOfSpace : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SchedulerStats {
  std::map<JobState, std::int64_t> jobs;  // by state, from the store
  double cell_updates_per_s = 0;          // summed over running jobs
  double cell_updates_total = 0;          // finished jobs since start-up
  std::size_t queued_in_memory = 0;
  std::size_t held = 0;    // jobs waiting for disk space
  std::size_t joined = 0;  // queued jobs waiting for an identical job in flight
};

class Scheduler {
 public:
  Scheduler(Store& store, SchedulerOptions options);
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // Requeues jobs a killed server left running, loads the queue, starts the workers.
  void start();

  // Validates the spec, estimates its cost and refuses it above max_cell_updates, stores it, then
  // queues it; unless spec.fresh is set, an identical spec that has succeeded answers it from the
  // cache and one queued or running is joined. Returns after the commit.
  // Throws SpecError, QueueFull, ShuttingDown or OutOfSpace.
  JobRecord submit(const v1::JobSpec& spec);

  // A queued job is cancelled at once; a running one is signalled and this waits (up to
  // `wait`) for its worker to record the cancellation. nullopt for an unknown id.
  std::optional<JobRecord> cancel(const std::string& id,
                                  std::chrono::milliseconds wait = std::chrono::seconds(5));

  // Progress of a running job, fresher than the store's throttled copy.
  std::optional<v1::Progress> live_progress(const std::string& id);
  // Overlays what the scheduler knows and the store does not yet: the live progress of a running
  // job; a joined job as running while the job it joined runs; a held job as queued.
  JobRecord with_live_progress(JobRecord r);
  // The job whose stored frames a watcher of `id` sees: the job it joined while joined, else id.
  std::string frames_source(const std::string& id);

  // Why the server cannot write now (naming the disk), or nullopt when it can.
  std::optional<std::string> out_of_space();

  // Change counter of a job: bumped on every progress, frame and state change.
  std::uint64_t version(const std::string& id);
  // Waits until the job's version differs from `seen`, shutdown, or timeout; returns the version.
  std::uint64_t wait_change(const std::string& id, std::uint64_t seen,
                            std::chrono::milliseconds timeout);

  // Stops taking submissions and new work, then cancels (kRequeue) or lets finish (kFinish) the
  // running jobs, and joins the workers. Idempotent.
  void shutdown(ShutdownMode mode);
  bool accepting() const { return accepting_.load(); }
  bool stopped() const { return stopped_.load(); }

  SchedulerStats stats();
  int workers() const { return executor_->slots(); }
  const Executor& executor() const { return *executor_; }

  // ---- The executor's side (executor.hpp). ----
  // Blocks until a job may start (not paused, the disks have room, the queue not empty) and
  // takes it out of the queue as running in memory; nothing once the scheduler stops.
  std::optional<std::string> take_next();
  // take_next without waiting: nothing when no job may start now.
  std::optional<std::string> try_take_next();
  // The local pool's run of a job taken with take_next, in this thread.
  void run_in_process(const std::string& id);
  // A job taken with take_next, made ready to run elsewhere: the disks checked, the row marked
  // running, the spec converted and its cost checked again. nullopt when it must not start (it
  // was cancelled, is held for disk space, or failed its checks, which is recorded); the job
  // has then left the running jobs.
  struct RunStart {
    JobRecord record;
    EngineJob job;
    CostEstimate cost;
  };
  std::optional<RunStart> begin_run(const std::string& id);
  // A job the store says is running that the executor still runs (reattach): in memory again.
  void adopt_running(const JobRecord& r);
  bool cancel_requested(const std::string& id);
  // Progress (stored at most every progress_interval_s) and frames of a job run elsewhere.
  void report_progress(const std::string& id, const v1::Progress& p);
  void report_frame(const std::string& id, int seq, const v1::ProfileFrame& f);
  // Its run starts again from the beginning: progress and frames so far dropped.
  void restart_run(const std::string& id, const std::string& why);
  // The end of a job run elsewhere, recorded once (the store's transitions are from running
  // only); the job leaves the running jobs and its watchers are woken.
  void end_succeeded(const std::string& id, const v1::JobResult& result,
                     const std::string& hdf5_path);
  void end_failed(const std::string& id, const std::string& error);
  void end_cancelled(const std::string& id, const std::string& message);
  // Back to the queue (its row queued again), to be taken again in its turn.
  void end_requeued(const std::string& id, const std::string& why);
  const SchedulerOptions& options() const { return opt_; }
  Store& store() { return store_; }
  std::string jobs_dir() const;

 private:
  struct QueueItem {
    int priority;
    std::int64_t seq;
    std::string id;
    bool operator<(const QueueItem& o) const {
      if (priority != o.priority) return priority > o.priority;  // higher first
      return seq < o.seq;
    }
  };
  struct LiveJob {
    CancelToken token;
    bool requeue_on_cancel = false;
    v1::Progress progress;
    std::chrono::steady_clock::time_point last_progress_write{};
  };
  // A disk without room: the directory written to, why, and the bytes a retry needs.
  struct Shortage {
    std::string path;
    std::string reason;
    std::int64_t needed = 0;
  };
  class Observer;

  void run_job(const std::string& id);
  void release_running(const std::string& id);
  void notify(const std::string& id);
  std::string new_job_id();

  // Queues a stored queued job (mu_ held): a leader, or attached to the leader it joined.
  void enqueue_locked(const JobRecord& r);
  // Records the end of a leader with `write` (a store transition that also ends the jobs that
  // joined it) and forgets its followers; submissions wait meanwhile, so none joins a job that
  // has just ended. `promoted`: a follower that becomes a job of its own (a cancelled leader).
  void finish_leader(const std::string& id, const std::string& hash,
                     const std::function<void()>& write);
  void adopt_promoted(const std::string& old_leader, const std::string& promoted);

  // Out of space: the state, the jobs held meanwhile, and the thread that brings them back.
  void enter_out_of_space(const std::string& path, const std::string& reason,
                          std::int64_t needed = 0);
  void hold(const std::string& id, const std::string& path, const std::string& reason,
            std::int64_t needed = 0);
  bool check_free_space();  // false (and out of space) when a disk is below min_free_bytes
  bool recover_held();      // false when a write failed again
  void space_loop();
  std::string space_message_locked() const;
  std::string db_dir() const;

  Store& store_;
  SchedulerOptions opt_;
  std::atomic<bool> accepting_{true};
  std::atomic<bool> stopped_{false};

  std::mutex mu_;  // queue_, queued_ids_, running_, versions_, stopping_, finished_updates_
  std::condition_variable work_cv_;
  std::condition_variable change_cv_;
  std::set<QueueItem> queue_;
  std::map<std::string, QueueItem> queued_ids_;
  std::map<std::string, std::shared_ptr<LiveJob>> running_;
  std::map<std::string, std::uint64_t> versions_;
  std::map<std::string, std::string> leader_by_hash_;          // spec hash -> a job of it in flight
  std::map<std::string, std::vector<std::string>> followers_;  // leader -> jobs that joined it
  std::map<std::string, std::string> leader_of_;               // joined job -> its leader
  std::vector<Shortage> shortages_;                            // empty: the disks have room
  std::uint64_t shortage_generation_ = 0;
  std::set<std::string> held_;                 // jobs waiting for space to be written again
  std::map<std::string, int> space_failures_;  // fields files that found no room, per job
  bool stopping_ = false;
  bool joining_ = false;
  double finished_updates_ = 0;

  std::mutex submit_mu_;  // one submission (or leader's end) at a time: bound, ids, joins hold
  std::shared_ptr<Executor> executor_;
  bool executor_started_ = false;
  std::condition_variable space_cv_;
  std::thread space_thread_;
};

}  // namespace mesoshock::service
