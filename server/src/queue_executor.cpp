// The scheduler's side of an executor that runs jobs outside the server's worker threads: the
// start of a run, the progress and frames it reports, and its end. See queue.hpp, executor.hpp.
#include "log.hpp"
#include "queue.hpp"
#include "spec.hpp"

namespace mesoshock::service {

void Scheduler::release_running(const std::string& id) {
  {
    std::lock_guard lock(mu_);
    running_.erase(id);
  }
  notify(id);
}

std::optional<Scheduler::RunStart> Scheduler::begin_run(const std::string& id) {
  auto rec = store_.get(id);
  if (!rec) {
    release_running(id);
    return std::nullopt;
  }
  if (!check_free_space()) {
    release_running(id);
    hold(id, jobs_dir(), "waiting for disk space before starting");
    return std::nullopt;
  }
  try {
    if (!store_.mark_running(id, now_iso())) {  // cancelled before it started
      release_running(id);
      return std::nullopt;
    }
  } catch (const StoreFull& e) {
    release_running(id);
    hold(id, db_dir(), e.what());
    return std::nullopt;
  }
  RunStart start;
  try {
    start.job = spec_to_engine(rec->spec, opt_.limits);
    start.cost = estimate_cost(start.job);
    check_cost(start.cost, opt_.max_cell_updates, rec->spec);
  } catch (const std::exception& e) {
    // The limits may have changed since the job was accepted.
    end_failed(id, e.what());
    return std::nullopt;
  }
  start.record = *store_.get(id);
  log_info("job_state", {{"job", id},
                         {"state", "running"},
                         {"executor", executor_->name()},
                         {"attempt", std::to_string(start.record.attempts)}});
  notify(id);
  return start;
}

void Scheduler::adopt_running(const JobRecord& r) {
  std::lock_guard lock(mu_);
  running_[r.id] = std::make_shared<LiveJob>();
  running_[r.id]->progress = r.progress;
  leader_by_hash_.try_emplace(r.spec_hash, r.id);
}

bool Scheduler::cancel_requested(const std::string& id) {
  std::lock_guard lock(mu_);
  auto it = running_.find(id);
  return it != running_.end() && it->second->token.cancelled();
}

void Scheduler::report_progress(const std::string& id, const v1::Progress& p) {
  bool write = false;
  {
    std::lock_guard lock(mu_);
    auto it = running_.find(id);
    if (it == running_.end()) return;
    it->second->progress = p;
    const auto now = std::chrono::steady_clock::now();
    if (now - it->second->last_progress_write >=
        std::chrono::duration<double>(opt_.progress_interval_s)) {
      it->second->last_progress_write = now;
      write = true;
    }
  }
  if (write) {
    try {
      store_.update_progress(id, p);
    } catch (const std::exception& e) {
      log_warn("progress_write_failed", {{"job", id}, {"error", e.what()}});
    }
  }
  notify(id);
}

void Scheduler::report_frame(const std::string& id, int seq, const v1::ProfileFrame& f) {
  try {
    store_.add_frame(id, seq, f);
  } catch (const std::exception& e) {
    // Frames are replayed from the run's events file on the next read; a full database is
    // noticed by the space checks.
    log_warn("frame_write_failed", {{"job", id}, {"error", e.what()}});
    return;
  }
  notify(id);
}

void Scheduler::restart_run(const std::string& id, const std::string& why) {
  store_.restart_run(id, why, now_iso());
  {
    std::lock_guard lock(mu_);
    if (auto it = running_.find(id); it != running_.end()) it->second->progress = v1::Progress();
  }
  log_info("job_state", {{"job", id}, {"state", "running"}, {"reason", why}});
  notify(id);
}

void Scheduler::end_succeeded(const std::string& id, const v1::JobResult& result,
                              const std::string& hdf5_path) {
  auto rec = store_.get(id);
  if (!rec) return release_running(id);
  bool recorded = false;
  try {
    finish_leader(id, rec->spec_hash,
                  [&] { recorded = store_.finish_succeeded(id, result, hdf5_path, now_iso()); });
  } catch (const StoreFull& e) {
    // Held: its row is requeued once there is room, and its run directory still holds the
    // result, which the next run of the job finds and takes at once.
    release_running(id);
    hold(id, db_dir(), e.what());
    return;
  }
  if (recorded) {
    log_info("job_state", {{"job", id},
                           {"state", "succeeded"},
                           {"executor", executor_->name()},
                           {"regime", regime_label(result.regime())},
                           {"wall_s", std::to_string(result.stats().wall_s())},
                           {"cell_updates", std::to_string(result.stats().cell_updates())}});
    std::lock_guard lock(mu_);
    finished_updates_ += result.stats().cell_updates();
  }
  release_running(id);
}

void Scheduler::end_failed(const std::string& id, const std::string& error) {
  auto rec = store_.get(id);
  if (!rec) return release_running(id);
  try {
    finish_leader(id, rec->spec_hash, [&] { store_.finish_failed(id, error, now_iso()); });
  } catch (const StoreFull& e) {
    release_running(id);
    hold(id, db_dir(), e.what());
    return;
  }
  log_info("job_state", {{"job", id}, {"state", "failed"}, {"error", error}});
  release_running(id);
}

void Scheduler::end_cancelled(const std::string& id, const std::string& message) {
  auto rec = store_.get(id);
  if (!rec) return release_running(id);
  std::string promoted;
  try {
    finish_leader(id, rec->spec_hash,
                  [&] { store_.finish_cancelled(id, message, now_iso(), &promoted); });
  } catch (const StoreFull& e) {
    release_running(id);
    hold(id, db_dir(), e.what());
    return;
  }
  log_info("job_state", {{"job", id}, {"state", "cancelled"}});
  release_running(id);
  if (!promoted.empty()) adopt_promoted(id, promoted);
}

void Scheduler::end_requeued(const std::string& id, const std::string& why) {
  bool requeued = false;
  try {
    requeued = store_.requeue(id, why, now_iso());
  } catch (const StoreFull& e) {
    release_running(id);
    hold(id, db_dir(), e.what());
    return;
  }
  auto rec = store_.get(id);
  {
    std::lock_guard lock(mu_);
    running_.erase(id);
    if (requeued && rec && !queued_ids_.count(id)) {
      QueueItem item{rec->spec.priority(), rec->seq, rec->id};
      queue_.insert(item);
      queued_ids_.emplace(rec->id, item);
    }
  }
  log_info("job_state", {{"job", id}, {"state", "queued"}, {"reason", why}});
  work_cv_.notify_one();
  notify(id);
}

}  // namespace mesoshock::service
