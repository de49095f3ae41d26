// Job queue and worker pool. See queue.hpp.
#include "queue.hpp"

#include <filesystem>
#include <random>
#include <system_error>

#include "cost_estimate.hpp"
#include "disk_space.hpp"
#include "hdf5_provenance.hpp"
#include "job_runner.hpp"
#include "local_pool.hpp"
#include "log.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/results_revision.hpp"

namespace mesoshock::service {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Bridges the engine's observer to the store and the watchers: progress throttled to one write
// per progress_interval_s, every frame stored at once (late watchers replay them).
class Scheduler::Observer : public RunObserver {
 public:
  Observer(Scheduler& s, std::string id, std::shared_ptr<LiveJob> live, double rho_solid)
      : s_(s), id_(std::move(id)), live_(std::move(live)), rho_solid_(rho_solid) {}

  void on_progress(const Progress& p) override {
    const v1::Progress pp = progress_to_proto(p);
    {
      std::lock_guard lock(s_.mu_);
      live_->progress = pp;
    }
    const auto now = Clock::now();
    if (now - last_write_ >= std::chrono::duration<double>(s_.opt_.progress_interval_s)) {
      last_write_ = now;
      try {
        s_.store_.update_progress(id_, pp);
      } catch (const StoreFull& e) {
        stop_for_space(e.what());
      } catch (const std::exception& e) {
        log_warn("progress_write_failed", {{"job", id_}, {"error", e.what()}});
      }
    }
    s_.notify(id_);
  }

  void on_frame(const ProfileFrame& f) override {
    std::lock_guard lock(frame_mu_);
    if (!space_error().empty()) return;
    try {
      s_.store_.add_frame(id_, frames_, frame_to_proto(f, rho_solid_));
    } catch (const StoreFull& e) {
      stop_for_space(e.what());
      return;
    }
    ++frames_;
    s_.notify(id_);
  }

  int frames() const { return frames_; }
  // Set when the database had no room for the job's progress or frames: the run is stopped
  // (through its cancel token) and the job waits for space.
  std::string space_error() {
    std::lock_guard lock(space_mu_);
    return space_error_;
  }

 private:
  void stop_for_space(const std::string& why) {
    {
      std::lock_guard lock(space_mu_);
      if (space_error_.empty()) space_error_ = why;
    }
    live_->token.cancel();
  }

  Scheduler& s_;
  std::string id_;
  std::shared_ptr<LiveJob> live_;
  double rho_solid_;
  Clock::time_point last_write_{};
  std::mutex frame_mu_;
  std::mutex space_mu_;
  int frames_ = 0;
  std::string space_error_;
};

Scheduler::Scheduler(Store& store, SchedulerOptions options)
    : store_(store), opt_(std::move(options)) {
  if (opt_.workers <= 0) opt_.workers = std::max(1u, std::thread::hardware_concurrency());
  executor_ = opt_.executor ? opt_.executor : std::make_shared<LocalPool>(opt_.workers);
}

Scheduler::~Scheduler() {
  shutdown(ShutdownMode::kRequeue);
}

void Scheduler::enqueue_locked(const JobRecord& r) {
  if (!r.joined_to.empty()) {
    followers_[r.joined_to].push_back(r.id);
    leader_of_[r.id] = r.joined_to;
    return;
  }
  QueueItem item{r.spec.priority(), r.seq, r.id};
  queue_.insert(item);
  queued_ids_.emplace(r.id, item);
  leader_by_hash_.try_emplace(r.spec_hash, r.id);
}

void Scheduler::start() {
  if (!opt_.adopt_stored_jobs) {
    // Nothing of the store's is touched: its running and queued jobs belong to other processes.
    check_free_space();
    executor_->start(*this);
    executor_started_ = true;
    space_thread_ = std::thread([this] { space_loop(); });
    return;
  }
  fs::create_directories(fs::path(opt_.data_dir) / "jobs");
  // Jobs a stopped server left running: those its executor still runs (Slurm batch jobs) are
  // re-attached, the others run again.
  const std::vector<JobRecord> running = store_.running();
  const std::vector<std::string> orphans = executor_->reattach(*this, running);
  std::set<std::string> in_flight;
  for (const auto& r : running) in_flight.insert(r.id);
  if (orphans.size() == running.size()) {
    store_.requeue_interrupted(now_iso());
  } else {
    for (const auto& id : orphans) {
      store_.requeue(id, "requeued: the server stopped during the run", now_iso());
    }
  }
  for (const auto& id : orphans) {
    in_flight.erase(id);
    log_info("job_state", {{"job", id}, {"state", "queued"}, {"reason", "server restarted"}});
  }
  // The jobs that joined a re-attached run run with it, as their rows say.
  std::vector<JobRecord> riding;
  for (const auto& leader : in_flight) {
    for (const auto& f : store_.followers(leader)) {
      if (auto r = store_.get(f); r && r->state == JobState::kRunning) riding.push_back(*r);
    }
  }
  {
    const auto queued = store_.queued_in_order();
    std::lock_guard lock(mu_);
    for (const auto& r : riding) enqueue_locked(r);
    for (const auto& r : queued) {
      if (r.joined_to.empty()) {
        enqueue_locked(r);
        in_flight.insert(r.id);
      }
    }
    // A joined job whose leader is no longer in flight (it cannot end without ending its
    // followers in the same transaction, so only by a hand-edited database) runs itself.
    for (auto r : queued) {
      if (r.joined_to.empty()) continue;
      if (!in_flight.count(r.joined_to)) {
        store_.detach(r.id);
        r.joined_to.clear();
      }
      enqueue_locked(r);
    }
  }
  log_info("queue_loaded", {{"queued", std::to_string(queue_.size())},
                            {"joined", std::to_string(leader_of_.size())},
                            {"running", std::to_string(running.size() - orphans.size())},
                            {"executor", executor_->name()},
                            {"workers", std::to_string(executor_->slots())},
                            {"paused", opt_.paused ? "true" : "false"}});
  check_free_space();
  executor_->start(*this);
  executor_started_ = true;
  space_thread_ = std::thread([this] { space_loop(); });
}

std::string Scheduler::new_job_id() {
  static thread_local std::mt19937_64 rng{
      std::random_device{}() ^ (static_cast<std::uint64_t>(std::random_device{}()) << 32)};
  static constexpr char kHex[] = "0123456789abcdef";
  for (;;) {
    std::uint64_t v = rng();
    std::string id = opt_.id_prefix;
    for (int i = 0; i < 12; ++i, v >>= 4) id += kHex[v & 0xf];
    if (!store_.get(id)) return id;
  }
}

JobRecord Scheduler::submit(const v1::JobSpec& given) {
  if (!accepting_) throw ShuttingDown("the server is shutting down; submit again after restart");
  // In either form (an older client sends the flat one); kept and stored as the oneof.
  const v1::JobSpec spec = upgraded_spec(given);
  const EngineJob job = spec_to_engine(spec, opt_.limits);  // throws SpecError naming the field
  const CostEstimate cost = estimate_cost(job);
  check_cost(cost, opt_.max_cell_updates, spec);
  const std::string hash = spec_hash(spec);

  std::lock_guard sub(submit_mu_);
  if (!accepting_) throw ShuttingDown("the server is shutting down; submit again after restart");
  if (auto why = out_of_space()) throw OutOfSpace(*why);
  try {
    const std::string id = new_job_id();
    if (!spec.fresh()) {
      if (auto src = store_.find_succeeded(hash, kResultsRevision)) {
        JobRecord r = store_.insert_cached_job(id, spec, hash, *src, now_iso(), cost.cell_updates);
        log_info("job_state", {{"job", id}, {"state", "succeeded"}, {"cached_from", src->id}});
        notify(id);
        return r;
      }
    }
    std::string leader;
    {
      std::lock_guard lock(mu_);
      if (queue_.size() + leader_of_.size() >= opt_.max_queued) {
        throw QueueFull("the queue is full (" + std::to_string(opt_.max_queued) +
                        " queued jobs); retry later");
      }
      // A fresh spec asks for a run of its own; any other joins an identical one in flight.
      if (!spec.fresh()) {
        if (auto it = leader_by_hash_.find(hash); it != leader_by_hash_.end()) leader = it->second;
      }
    }
    JobRecord r = store_.insert_job(id, spec, hash, now_iso(), cost.cell_updates, leader);
    {
      std::lock_guard lock(mu_);
      enqueue_locked(r);
    }
    log_info("job_state", {{"job", id},
                           {"state", "queued"},
                           {"priority", std::to_string(spec.priority())},
                           {"spec_hash", hash.substr(0, 16)},
                           {"estimated_cell_updates", format_number(cost.cell_updates)},
                           {"joined", leader.empty() ? "none" : leader}});
    if (leader.empty()) work_cv_.notify_one();
    notify(id);
    return r;
  } catch (const StoreFull& e) {
    enter_out_of_space(db_dir(), e.what());
    throw OutOfSpace(out_of_space().value_or(e.what()));
  }
}

std::optional<JobRecord> Scheduler::cancel(const std::string& id, std::chrono::milliseconds wait) {
  auto rec = store_.get(id);
  if (!rec) return std::nullopt;
  if (is_terminal(rec->state)) return rec;
  std::shared_ptr<LiveJob> live;
  {
    std::lock_guard lock(mu_);
    auto it = running_.find(id);
    if (it != running_.end()) live = it->second;
  }
  if (live) {
    // A worker holds it (running_ is filled when the job leaves the queue): signal and wait
    // for the worker to record the cancellation.
    live->token.cancel();
    executor_->cancel(id);
    const auto deadline = Clock::now() + wait;
    std::unique_lock lock(mu_);
    change_cv_.wait_until(lock, deadline, [&] { return running_.find(id) == running_.end(); });
    return store_.get(id);
  }
  // Queued, joined or held: the row changes first (a full disk refuses it and nothing moves),
  // then the memory; submissions wait meanwhile, so none joins a job as it is cancelled.
  std::lock_guard sub(submit_mu_);
  bool held;
  {
    std::lock_guard lock(mu_);
    held = held_.count(id) > 0;
  }
  std::string promoted;
  bool done = false;
  try {
    // Only a held job may be cancelled from running here: any other running one belongs to a
    // worker, which records its end.
    done = held ? store_.finish_cancelled(id, "cancelled by request", now_iso(), &promoted)
                : store_.cancel_queued(id, "cancelled by request", now_iso(), &promoted);
  } catch (const StoreFull& e) {
    enter_out_of_space(db_dir(), e.what());
    throw OutOfSpace(out_of_space().value_or(e.what()));
  }
  if (done) {
    {
      std::lock_guard lock(mu_);
      if (auto q = queued_ids_.find(id); q != queued_ids_.end()) {
        queue_.erase(q->second);
        queued_ids_.erase(q);
      }
      held_.erase(id);
      if (auto l = leader_of_.find(id); l != leader_of_.end()) {
        auto& f = followers_[l->second];
        f.erase(std::remove(f.begin(), f.end(), id), f.end());
        leader_of_.erase(l);
      }
      if (auto h = leader_by_hash_.find(rec->spec_hash);
          h != leader_by_hash_.end() && h->second == id) {
        leader_by_hash_.erase(h);
      }
    }
    log_info("job_state", {{"job", id}, {"state", "cancelled"}});
    if (!promoted.empty()) adopt_promoted(id, promoted);
    notify(id);
  }
  return store_.get(id);
}

void Scheduler::adopt_promoted(const std::string& old_leader, const std::string& promoted) {
  auto rec = store_.get(promoted);
  if (!rec) return;
  std::vector<std::string> moved;
  {
    std::lock_guard lock(mu_);
    auto it = followers_.find(old_leader);
    if (it != followers_.end()) {
      moved = std::move(it->second);
      followers_.erase(it);
    }
    leader_of_.erase(promoted);
    for (const auto& f : moved) {
      if (f == promoted) continue;
      followers_[promoted].push_back(f);
      leader_of_[f] = promoted;
    }
    auto h = leader_by_hash_.find(rec->spec_hash);
    if (h == leader_by_hash_.end() || h->second == old_leader) {
      leader_by_hash_[rec->spec_hash] = promoted;
    }
    QueueItem item{rec->spec.priority(), rec->seq, rec->id};
    queue_.insert(item);
    queued_ids_.emplace(rec->id, item);
  }
  log_info("job_state",
           {{"job", promoted}, {"state", "queued"}, {"reason", old_leader + " cancelled"}});
  work_cv_.notify_one();
  notify(promoted);
}

std::optional<v1::Progress> Scheduler::live_progress(const std::string& id) {
  std::lock_guard lock(mu_);
  auto it = running_.find(id);
  if (it == running_.end()) return std::nullopt;
  return it->second->progress;
}

JobRecord Scheduler::with_live_progress(JobRecord r) {
  std::lock_guard lock(mu_);
  if (r.state == JobState::kRunning) {
    if (auto it = running_.find(r.id); it != running_.end()) {
      r.progress = it->second->progress;
    } else if (held_.count(r.id)) {
      r.state = JobState::kQueued;  // what its row will say once the disk has room
      r.progress = v1::Progress();
    }
  } else if (r.state == JobState::kRunning && !r.joined_to.empty()) {
    // Joined: it runs with its leader, whose progress it shows.
    if (auto it = running_.find(r.joined_to); it != running_.end())
      r.progress = it->second->progress;
  } else if (r.state == JobState::kQueued && !r.joined_to.empty()) {
    if (auto l = leader_of_.find(r.id); l != leader_of_.end()) {
      if (auto it = running_.find(l->second); it != running_.end()) {
        r.state = JobState::kRunning;
        r.progress = it->second->progress;
      }
    }
  }
  return r;
}

std::string Scheduler::frames_source(const std::string& id) {
  std::lock_guard lock(mu_);
  auto l = leader_of_.find(id);
  return l == leader_of_.end() ? id : l->second;
}

void Scheduler::notify(const std::string& id) {
  {
    std::lock_guard lock(mu_);
    ++versions_[id];
    if (auto f = followers_.find(id); f != followers_.end()) {
      for (const auto& j : f->second) ++versions_[j];
    }
  }
  change_cv_.notify_all();
}

std::uint64_t Scheduler::version(const std::string& id) {
  std::lock_guard lock(mu_);
  auto it = versions_.find(id);
  return it == versions_.end() ? 0 : it->second;
}

std::uint64_t Scheduler::wait_change(const std::string& id, std::uint64_t seen,
                                     std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  auto current = [&] {
    auto it = versions_.find(id);
    return it == versions_.end() ? std::uint64_t{0} : it->second;
  };
  change_cv_.wait_for(lock, timeout, [&] { return current() != seen || stopped_.load(); });
  return current();
}

std::optional<std::string> Scheduler::try_take_next() {
  std::lock_guard lock(mu_);
  if (stopping_ || opt_.paused || !shortages_.empty() || queue_.empty()) return std::nullopt;
  auto it = queue_.begin();
  std::string id = it->id;
  queued_ids_.erase(id);
  queue_.erase(it);
  running_[id] = std::make_shared<LiveJob>();
  return id;
}

std::optional<std::string> Scheduler::take_next() {
  std::unique_lock lock(mu_);
  work_cv_.wait(
      lock, [&] { return stopping_ || (!opt_.paused && shortages_.empty() && !queue_.empty()); });
  if (stopping_) return std::nullopt;
  auto it = queue_.begin();
  std::string id = it->id;
  queued_ids_.erase(id);
  queue_.erase(it);
  // Visible to cancel() and shutdown() from the moment it leaves the queue.
  running_[id] = std::make_shared<LiveJob>();
  return id;
}

void Scheduler::run_in_process(const std::string& id) {
  try {
    run_job(id);
  } catch (const std::exception& e) {
    // Not a full disk (run_job holds those jobs itself) but a store that failed otherwise:
    // the job is held, not dropped, and its row is written again at the next space check.
    log_error("job_error", {{"job", id}, {"error", e.what()}});
    {
      std::lock_guard lock(mu_);
      held_.insert(id);
    }
  }
  notify(id);
}

void Scheduler::finish_leader(const std::string& id, const std::string& hash,
                              const std::function<void()>& write) {
  std::vector<std::string> followers;
  {
    std::lock_guard sub(submit_mu_);
    write();
    std::lock_guard lock(mu_);
    if (auto h = leader_by_hash_.find(hash); h != leader_by_hash_.end() && h->second == id) {
      leader_by_hash_.erase(h);
    }
    if (auto f = followers_.find(id); f != followers_.end()) {
      followers = std::move(f->second);
      followers_.erase(f);
    }
    for (const auto& f : followers) leader_of_.erase(f);
    space_failures_.erase(id);
  }
  for (const auto& f : followers) notify(f);
}

namespace {

// Bytes of the HDF5 file of these snapshots and frames (float32 fields, float64 profiles, and
// the mesh of /mesh: float64 node coordinates and int32 quads, counted undeflated, a bound), for
// the room a retry needs; the file's own structure adds a few per cent.
std::int64_t fields_file_bytes(const std::vector<FieldSnapshot>& snapshots,
                               const std::vector<ProfileFrame>& frames) {
  double bytes = 0;
  if (!snapshots.empty()) {
    const double nx = snapshots.front().nx, ny = snapshots.front().ny;
    bytes += 8.0 * 2 * (nx + 1) * (ny + 1) + 4.0 * 4 * nx * ny;
  }
  for (const auto& s : snapshots) bytes += 4.0 * s.nx * s.ny * static_cast<double>(s.names.size());
  for (const auto& f : frames) bytes += 8.0 * 10.0 * static_cast<double>(f.y_m.size());
  return static_cast<std::int64_t>(1.1 * bytes) + (64 << 10);
}

}  // namespace

void Scheduler::run_job(const std::string& id) {
  std::shared_ptr<LiveJob> live;
  {
    std::lock_guard lock(mu_);
    live = running_.at(id);
  }
  struct Release {  // the job leaves running_ however run_job ends
    Scheduler& s;
    const std::string& id;
    ~Release() {
      std::lock_guard lock(s.mu_);
      s.running_.erase(id);
    }
  } release{*this, id};

  auto rec = store_.get(id);
  if (!rec) return;
  if (!check_free_space()) {
    hold(id, jobs_dir(), "waiting for disk space before starting");
    return;
  }
  try {
    if (!store_.mark_running(id, now_iso())) return;  // cancelled before it started
  } catch (const StoreFull& e) {
    hold(id, db_dir(), e.what());
    return;
  }
  log_info("job_state",
           {{"job", id}, {"state", "running"}, {"attempt", std::to_string(rec->attempts + 1)}});
  const std::string& hash = rec->spec_hash;
  // Every write from here on may find the database full: the job is then held (its row says
  // running) and requeued once there is room.
  try {
    EngineJob job;
    try {
      job = spec_to_engine(rec->spec, opt_.limits);
      check_cost(estimate_cost(job), opt_.max_cell_updates, rec->spec);
    } catch (const std::exception& e) {
      // The limits may have changed since the job was accepted.
      const std::string error = e.what();
      finish_leader(id, hash, [&] { store_.finish_failed(id, error, now_iso()); });
      log_info("job_state", {{"job", id}, {"state", "failed"}, {"error", error}});
      return;
    }

    notify(id);
    Observer observer(*this, id, live, job.rho_solid);
    // A cancel or shutdown that came between the queue and here is honoured by the engine's
    // first check of the token.

    EngineRunOutput run = run_engine_job(job, &observer, &live->token);
    v1::JobResult& result = run.result;
    std::vector<FieldSnapshot>& snapshots = run.snapshots;
    std::vector<ProfileFrame>& frames = run.frames;
    const bool cancelled = run.cancelled;
    const std::string& error = run.error;
    if (const std::string why = observer.space_error(); !why.empty()) {
      hold(id, db_dir(), why);
      return;
    }

    const std::string now = now_iso();
    if (!error.empty()) {
      finish_leader(id, hash, [&] { store_.finish_failed(id, error, now); });
      log_info("job_state", {{"job", id}, {"state", "failed"}, {"error", error}});
      return;
    }
    if (cancelled) {
      bool requeue;
      {
        std::lock_guard lock(mu_);
        requeue = live->requeue_on_cancel;
      }
      if (requeue) {
        // Still in flight: the jobs that joined it keep waiting for it.
        store_.requeue(id, "requeued: the server shut down during the run", now);
        log_info("job_state", {{"job", id}, {"state", "queued"}, {"reason", "shutdown"}});
      } else {
        std::string promoted;
        finish_leader(id, hash,
                      [&] { store_.finish_cancelled(id, "cancelled by request", now, &promoted); });
        log_info("job_state", {{"job", id}, {"state", "cancelled"}});
        if (!promoted.empty()) adopt_promoted(id, promoted);
      }
      return;
    }

    // Frames the engine returned but did not report through the observer.
    if (observer.frames() == 0) {
      for (size_t i = 0; i < frames.size(); ++i) {
        store_.add_frame(id, static_cast<int>(i), frame_to_proto(frames[i], job.rho_solid));
      }
    }
    std::string h5;
    if (opt_.write_hdf5) {
      h5 = opt_.fields_path ? opt_.fields_path(id) : (fs::path(jobs_dir()) / (id + ".h5")).string();
      try {
        write_hdf5(h5, snapshots, frames, hdf5_provenance(rec->spec, job));
      } catch (const std::exception& e) {
        // write_hdf5 leaves no partial file. A full disk: the job waits for room and runs
        // again (a few times at most); any other failure fails it, the reason in its error.
        log_error("hdf5_write_failed", {{"job", id}, {"path", h5}, {"error", e.what()}});
        const auto* sys = dynamic_cast<const std::system_error*>(&e);
        const bool space = sys && is_space_error(sys->code());
        const std::int64_t needed = fields_file_bytes(snapshots, frames);
        const std::int64_t disk = total_bytes(jobs_dir());
        const bool never_fits = space && disk >= 0 && needed + opt_.min_free_bytes > disk;
        int failures = 0;
        if (space && !never_fits) {
          std::lock_guard lock(mu_);
          failures = ++space_failures_[id];
        }
        if (failures > 0 && failures < opt_.max_space_attempts) {
          hold(id, jobs_dir(), std::string("its fields file found no room: ") + e.what(), needed);
          return;
        }
        std::string why = std::string(
                              "the run finished but its fields file could not be "
                              "written, so no result is kept: ") +
                          e.what();
        if (never_fits) {
          why += " (the file needs about " + format_bytes(static_cast<double>(needed)) +
                 ", more than the " + format_bytes(static_cast<double>(disk)) + " filesystem of " +
                 jobs_dir() + " holds)";
        } else if (failures > 0) {
          why += " (" + std::to_string(failures) + " attempts; free space in " + jobs_dir() +
                 " and submit it again)";
        }
        finish_leader(id, hash, [&] { store_.finish_failed(id, why, now); });
        log_info("job_state", {{"job", id}, {"state", "failed"}, {"error", why}});
        return;
      }
    }
    try {
      finish_leader(id, hash, [&] { store_.finish_succeeded(id, result, h5, now); });
    } catch (const StoreFull&) {
      // The result is not recorded: the job runs again, and its file is written again.
      std::error_code ec;
      if (!h5.empty()) {
        fs::remove(h5, ec);
        fs::remove(fs::path(h5).replace_extension(".xdmf"), ec);
      }
      throw;
    } catch (const StoreError& e) {
      // Not a full disk but a row the store refuses (a schema it does not hold, say): running
      // the job again would end the same way, so it fails with the reason, and its file goes.
      std::error_code ec;
      if (!h5.empty()) {
        fs::remove(h5, ec);
        fs::remove(fs::path(h5).replace_extension(".xdmf"), ec);
      }
      const std::string why =
          std::string("the run finished but its result could not be recorded, so none is kept: ") +
          e.what();
      finish_leader(id, hash, [&] { store_.finish_failed(id, why, now); });
      log_error("job_state", {{"job", id}, {"state", "failed"}, {"error", why}});
      return;
    }
    log_info("job_state", {{"job", id},
                           {"state", "succeeded"},
                           {"regime", regime_label(result.regime())},
                           {"wall_s", std::to_string(result.stats().wall_s())},
                           {"cell_updates", std::to_string(result.stats().cell_updates())}});
    {
      std::lock_guard lock(mu_);
      finished_updates_ += result.stats().cell_updates();
    }
    if (opt_.on_run_output) opt_.on_run_output(id, std::move(run));
  } catch (const StoreFull& e) {
    hold(id, db_dir(), e.what());
  }
}

void Scheduler::shutdown(ShutdownMode mode) {
  accepting_ = false;
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
    // Batch jobs of an executor that outlives the server keep running; the next start
    // re-attaches them.
    if (mode == ShutdownMode::kRequeue && !executor_->jobs_outlive_server()) {
      for (auto& [id, live] : running_) {
        live->requeue_on_cancel = true;
        live->token.cancel();
      }
    }
    // A second call (a second signal turning "finish" into "requeue") only cancels; the
    // first caller joins the workers.
    if (joining_) return;
    joining_ = true;
  }
  work_cv_.notify_all();
  space_cv_.notify_all();
  if (executor_started_) executor_->stop();
  if (space_thread_.joinable()) space_thread_.join();
  stopped_ = true;
  change_cv_.notify_all();
}

SchedulerStats Scheduler::stats() {
  SchedulerStats s;
  s.jobs = store_.count_by_state();
  std::lock_guard lock(mu_);
  for (const auto& [id, live] : running_)
    s.cell_updates_per_s += live->progress.cell_updates_per_s();
  s.cell_updates_total = finished_updates_;
  s.queued_in_memory = queue_.size();
  s.held = held_.size();
  s.joined = leader_of_.size();
  return s;
}

}  // namespace mesoshock::service
