#pragma once
// The job queue and its worker pool. Jobs run in priority order, then submission order; each
// runs the engine in a worker thread with an observer that stores throttled progress and every
// profile frame in SQLite and wakes the watchers, and a cancel token. Results are written in
// one transaction with the state change, so a job killed mid-run is simply run again after a
// restart (jobs left 'running' go back to 'queued' at start-up) and never counted twice.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "spec.hpp"
#include "store.hpp"

namespace mesoshock::service {

enum class ShutdownMode {
  kRequeue,  // cancel running jobs; they go back to queued and run after the restart
  kFinish,   // let running jobs finish; queued jobs stay queued
};

struct SchedulerOptions {
  int workers = 0;             // 0: std::thread::hardware_concurrency()
  std::string data_dir = ".";  // HDF5 files go to data_dir/jobs/<id>.h5
  SpecLimits limits;
  std::size_t max_queued = 10000;
  double progress_interval_s = 0.5;  // progress writes to SQLite at most this often per job
  bool paused = false;               // accept and store jobs, start none
  bool write_hdf5 = true;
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

struct SchedulerStats {
  std::map<JobState, std::int64_t> jobs;  // by state, from the store
  double cell_updates_per_s = 0;          // summed over running jobs
  double cell_updates_total = 0;          // finished jobs since start-up
  std::size_t queued_in_memory = 0;
};

class Scheduler {
 public:
  Scheduler(Store& store, SchedulerOptions options);
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // Requeues jobs a killed server left running, loads the queue, starts the workers.
  void start();

  // Validates and stores the spec, then queues it (or answers it from the cache when an
  // identical spec has succeeded and spec.fresh is not set). Returns after the commit.
  // Throws SpecError, QueueFull or ShuttingDown.
  JobRecord submit(const v1::JobSpec& spec);

  // A queued job is cancelled at once; a running one is signalled and this waits (up to
  // `wait`) for its worker to record the cancellation. nullopt for an unknown id.
  std::optional<JobRecord> cancel(const std::string& id,
                                  std::chrono::milliseconds wait = std::chrono::seconds(5));

  // Progress of a running job, fresher than the store's throttled copy.
  std::optional<v1::Progress> live_progress(const std::string& id);
  // Overlays the live progress on a record of a running job.
  JobRecord with_live_progress(JobRecord r);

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
  int workers() const { return static_cast<int>(threads_.size()); }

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
  };
  class Observer;

  void worker_loop();
  void run_job(const std::string& id);
  void notify(const std::string& id);
  std::string new_job_id();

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
  bool stopping_ = false;
  bool joining_ = false;
  double finished_updates_ = 0;

  std::mutex submit_mu_;  // one submission at a time: the queue bound and id uniqueness hold
  std::vector<std::thread> threads_;
};

}  // namespace mesoshock::service
