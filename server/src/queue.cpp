// Job queue and worker pool. See queue.hpp.
#include "queue.hpp"

#include <filesystem>
#include <random>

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
      } catch (const std::exception& e) {
        log_warn("progress_write_failed", {{"job", id_}, {"error", e.what()}});
      }
    }
    s_.notify(id_);
  }

  void on_frame(const ProfileFrame& f) override {
    std::lock_guard lock(frame_mu_);
    s_.store_.add_frame(id_, frames_, frame_to_proto(f, rho_solid_));
    ++frames_;
    s_.notify(id_);
  }

  int frames() const { return frames_; }

 private:
  Scheduler& s_;
  std::string id_;
  std::shared_ptr<LiveJob> live_;
  double rho_solid_;
  Clock::time_point last_write_{};
  std::mutex frame_mu_;
  int frames_ = 0;
};

Scheduler::Scheduler(Store& store, SchedulerOptions options)
    : store_(store), opt_(std::move(options)) {
  if (opt_.workers <= 0) opt_.workers = std::max(1u, std::thread::hardware_concurrency());
}

Scheduler::~Scheduler() {
  shutdown(ShutdownMode::kRequeue);
}

void Scheduler::start() {
  fs::create_directories(fs::path(opt_.data_dir) / "jobs");
  for (const auto& id : store_.requeue_interrupted(now_iso())) {
    log_info("job_state", {{"job", id}, {"state", "queued"}, {"reason", "server restarted"}});
  }
  {
    std::lock_guard lock(mu_);
    for (const auto& r : store_.queued_in_order()) {
      QueueItem item{r.spec.priority(), r.seq, r.id};
      queue_.insert(item);
      queued_ids_.emplace(r.id, item);
    }
  }
  log_info("queue_loaded", {{"queued", std::to_string(queue_.size())},
                            {"workers", std::to_string(opt_.workers)},
                            {"paused", opt_.paused ? "true" : "false"}});
  for (int i = 0; i < opt_.workers; ++i) threads_.emplace_back([this] { worker_loop(); });
}

std::string Scheduler::new_job_id() {
  static thread_local std::mt19937_64 rng{
      std::random_device{}() ^ (static_cast<std::uint64_t>(std::random_device{}()) << 32)};
  static constexpr char kHex[] = "0123456789abcdef";
  for (;;) {
    std::uint64_t v = rng();
    std::string id = "j-";
    for (int i = 0; i < 12; ++i, v >>= 4) id += kHex[v & 0xf];
    if (!store_.get(id)) return id;
  }
}

JobRecord Scheduler::submit(const v1::JobSpec& spec) {
  if (!accepting_) throw ShuttingDown("the server is shutting down; submit again after restart");
  (void)spec_to_engine(spec, opt_.limits);  // throws SpecError naming the field
  const std::string hash = spec_hash(spec);

  std::lock_guard sub(submit_mu_);
  if (!accepting_) throw ShuttingDown("the server is shutting down; submit again after restart");
  const std::string id = new_job_id();
  if (!spec.fresh()) {
    if (auto src = store_.find_succeeded(hash, kResultsRevision)) {
      JobRecord r = store_.insert_cached_job(id, spec, hash, *src, now_iso());
      log_info("job_state", {{"job", id}, {"state", "succeeded"}, {"cached_from", src->id}});
      notify(id);
      return r;
    }
  }
  {
    std::lock_guard lock(mu_);
    if (queue_.size() >= opt_.max_queued) {
      throw QueueFull("the queue is full (" + std::to_string(opt_.max_queued) +
                      " queued jobs); retry later");
    }
  }
  JobRecord r = store_.insert_job(id, spec, hash, now_iso());
  {
    std::lock_guard lock(mu_);
    QueueItem item{spec.priority(), r.seq, id};
    queue_.insert(item);
    queued_ids_.emplace(id, item);
  }
  log_info("job_state", {{"job", id},
                         {"state", "queued"},
                         {"priority", std::to_string(spec.priority())},
                         {"spec_hash", hash.substr(0, 16)}});
  work_cv_.notify_one();
  notify(id);
  return r;
}

std::optional<JobRecord> Scheduler::cancel(const std::string& id, std::chrono::milliseconds wait) {
  auto rec = store_.get(id);
  if (!rec) return std::nullopt;
  if (is_terminal(rec->state)) return rec;
  std::shared_ptr<LiveJob> live;
  {
    std::lock_guard lock(mu_);
    auto q = queued_ids_.find(id);
    if (q != queued_ids_.end()) {
      queue_.erase(q->second);
      queued_ids_.erase(q);
    }
    auto it = running_.find(id);
    if (it != running_.end()) live = it->second;
  }
  if (live) {
    // A worker holds it (running_ is filled when the job leaves the queue): signal and wait
    // for the worker to record the cancellation.
    live->token.cancel();
    const auto deadline = Clock::now() + wait;
    std::unique_lock lock(mu_);
    change_cv_.wait_until(lock, deadline, [&] { return running_.find(id) == running_.end(); });
  } else if (store_.cancel_queued(id, "cancelled by request", now_iso())) {
    // Still queued; if a submit is about to queue it, the worker finds it cancelled and skips.
    log_info("job_state", {{"job", id}, {"state", "cancelled"}});
    notify(id);
  }
  return store_.get(id);
}

std::optional<v1::Progress> Scheduler::live_progress(const std::string& id) {
  std::lock_guard lock(mu_);
  auto it = running_.find(id);
  if (it == running_.end()) return std::nullopt;
  return it->second->progress;
}

JobRecord Scheduler::with_live_progress(JobRecord r) {
  if (r.state == JobState::kRunning) {
    if (auto p = live_progress(r.id)) r.progress = *p;
  }
  return r;
}

void Scheduler::notify(const std::string& id) {
  {
    std::lock_guard lock(mu_);
    ++versions_[id];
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

void Scheduler::worker_loop() {
  for (;;) {
    std::string id;
    {
      std::unique_lock lock(mu_);
      work_cv_.wait(lock, [&] { return stopping_ || (!opt_.paused && !queue_.empty()); });
      if (stopping_) return;
      auto it = queue_.begin();
      id = it->id;
      queued_ids_.erase(id);
      queue_.erase(it);
      // Visible to cancel() and shutdown() from the moment it leaves the queue.
      running_[id] = std::make_shared<LiveJob>();
    }
    try {
      run_job(id);
    } catch (const std::exception& e) {
      // Store failures (disk full, ...): the job stays where the store left it and runs again
      // after a restart if it was left running.
      log_error("job_error", {{"job", id}, {"error", e.what()}});
    }
    notify(id);
  }
}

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
  if (!rec || !store_.mark_running(id, now_iso())) return;  // cancelled before it started
  log_info("job_state",
           {{"job", id}, {"state", "running"}, {"attempt", std::to_string(rec->attempts + 1)}});

  EngineJob job;
  try {
    job = spec_to_engine(rec->spec, opt_.limits);
  } catch (const std::exception& e) {
    // The limits may have changed since the job was accepted.
    store_.finish_failed(id, e.what(), now_iso());
    log_info("job_state", {{"job", id}, {"state", "failed"}, {"error", e.what()}});
    return;
  }

  notify(id);
  Observer observer(*this, id, live, job.rho_solid);
  // A cancel or shutdown that came between the queue and here is honoured by the engine's
  // first check of the token.

  v1::JobResult result;
  std::vector<FieldSnapshot> snapshots;
  std::vector<ProfileFrame> frames;
  bool cancelled = false;
  std::string error;
  try {
    switch (job.kind) {
      case EngineJob::Kind::kPowder: {
        PowderRunResult r = run_powder(job.powder, &observer, &live->token);
        cancelled = r.cancelled;
        result = result_to_proto(r);
        if (r.final_fields.nx > 0) snapshots.push_back(std::move(r.final_fields));
        frames = std::move(r.frames);
        break;
      }
      case EngineJob::Kind::kScene: {
        SceneRunResult r = run_scene(job.scene, &observer, &live->token);
        cancelled = r.cancelled;
        result = result_to_proto(r);
        snapshots.push_back(std::move(r.final_fields));
        frames = std::move(r.frames);
        break;
      }
      case EngineJob::Kind::kSlab: {
        SlabRunResult r =
            run_slab(job.slab.material, job.slab.velocity, job.slab.cells, &observer, &live->token);
        cancelled = r.run.cancelled;
        result = result_to_proto(r);
        snapshots.push_back(std::move(r.run.final_fields));
        frames = std::move(r.run.frames);
        break;
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "engine error";
  }

  const std::string now = now_iso();
  if (!error.empty()) {
    store_.finish_failed(id, error, now);
    log_info("job_state", {{"job", id}, {"state", "failed"}, {"error", error}});
  } else if (cancelled) {
    bool requeue;
    {
      std::lock_guard lock(mu_);
      requeue = live->requeue_on_cancel;
    }
    if (requeue) {
      store_.requeue(id, "requeued: the server shut down during the run", now);
      log_info("job_state", {{"job", id}, {"state", "queued"}, {"reason", "shutdown"}});
    } else {
      store_.finish_cancelled(id, "cancelled by request", now);
      log_info("job_state", {{"job", id}, {"state", "cancelled"}});
    }
  } else {
    // Frames the engine returned but did not report through the observer.
    if (observer.frames() == 0) {
      for (size_t i = 0; i < frames.size(); ++i) {
        store_.add_frame(id, static_cast<int>(i), frame_to_proto(frames[i], job.rho_solid));
      }
    }
    std::string h5;
    if (opt_.write_hdf5) {
      h5 = (fs::path(opt_.data_dir) / "jobs" / (id + ".h5")).string();
      try {
        write_hdf5(h5, snapshots, frames);
      } catch (const std::exception& e) {
        log_error("hdf5_write_failed", {{"job", id}, {"path", h5}, {"error", e.what()}});
        h5.clear();
      }
    }
    store_.finish_succeeded(id, result, h5, now);
    log_info("job_state", {{"job", id},
                           {"state", "succeeded"},
                           {"regime", v1::Regime_Name(result.regime())},
                           {"wall_s", std::to_string(result.stats().wall_s())},
                           {"cell_updates", std::to_string(result.stats().cell_updates())}});
  }
  if (!cancelled && error.empty()) {
    std::lock_guard lock(mu_);
    finished_updates_ += result.stats().cell_updates();
  }
}

void Scheduler::shutdown(ShutdownMode mode) {
  accepting_ = false;
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
    if (mode == ShutdownMode::kRequeue) {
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
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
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
  return s;
}

}  // namespace mesoshock::service
