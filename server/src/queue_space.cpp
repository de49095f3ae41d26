// The scheduler out of disk space: the state, the jobs held meanwhile, and the thread that
// watches the disks and brings the held jobs back. See queue.hpp.
#include <algorithm>
#include <filesystem>

#include "disk_space.hpp"
#include "log.hpp"
#include "queue.hpp"

namespace mesoshock::service {

namespace fs = std::filesystem;

std::string Scheduler::db_dir() const {
  const fs::path parent = fs::path(store_.path()).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

std::string Scheduler::jobs_dir() const {
  return (fs::path(opt_.data_dir) / "jobs").string();
}

std::string Scheduler::space_message_locked() const {
  if (shortages_.empty()) return "";
  const Shortage& s = shortages_.front();
  const std::int64_t free = free_bytes(s.path);
  const std::int64_t want = std::max(s.needed, std::int64_t{0}) + opt_.min_free_bytes;
  return "the server is out of disk space on " + s.path + " (" +
         (free >= 0 ? format_bytes(static_cast<double>(free)) : std::string("unknown")) +
         " free, " + format_bytes(static_cast<double>(want)) + " needed: " + s.reason +
         "); it starts no jobs and takes no submissions until space is freed there";
}

std::optional<std::string> Scheduler::out_of_space() {
  std::lock_guard lock(mu_);
  if (shortages_.empty()) return std::nullopt;
  return space_message_locked();
}

void Scheduler::enter_out_of_space(const std::string& path, const std::string& reason,
                                   std::int64_t needed) {
  bool first = false;
  {
    std::lock_guard lock(mu_);
    first = shortages_.empty();
    ++shortage_generation_;
    auto it = std::find_if(shortages_.begin(), shortages_.end(),
                           [&](const Shortage& s) { return s.path == path; });
    if (it == shortages_.end()) {
      shortages_.push_back({path, reason, needed});
    } else {
      it->reason = reason;
      it->needed = std::max(it->needed, needed);
    }
  }
  if (first) {
    const std::int64_t free = free_bytes(path);
    log_error("out_of_space", {{"path", path},
                               {"free_bytes", std::to_string(free)},
                               {"needed_bytes", std::to_string(needed + opt_.min_free_bytes)},
                               {"error", reason}});
    if (opt_.on_space_change) opt_.on_space_change(false);
  }
  space_cv_.notify_all();
}

void Scheduler::hold(const std::string& id, const std::string& path, const std::string& reason,
                     std::int64_t needed) {
  log_warn("job_state", {{"job", id}, {"state", "held"}, {"reason", reason}});
  enter_out_of_space(path, reason, needed);
  {
    std::lock_guard lock(mu_);
    held_.insert(id);
  }
  notify(id);
}

bool Scheduler::check_free_space() {
  for (const std::string& dir : {jobs_dir(), db_dir()}) {
    const std::int64_t free = free_bytes(dir);
    if (free >= 0 && free < opt_.min_free_bytes) {
      enter_out_of_space(
          dir, "less than " + format_bytes(static_cast<double>(opt_.min_free_bytes)) + " free");
      return false;
    }
  }
  return true;
}

bool Scheduler::recover_held() {
  std::vector<std::string> ids;
  {
    std::lock_guard lock(mu_);
    ids.assign(held_.begin(), held_.end());
  }
  for (const auto& id : ids) {
    try {
      auto rec = store_.get(id);
      if (rec && rec->state == JobState::kRunning) {
        store_.requeue(id, "requeued: the disk was full", now_iso());
        rec = store_.get(id);
      }
      {
        std::lock_guard lock(mu_);
        held_.erase(id);
        if (rec && rec->state == JobState::kQueued && !queued_ids_.count(id)) {
          QueueItem item{rec->spec.priority(), rec->seq, rec->id};
          queue_.insert(item);
          queued_ids_.emplace(rec->id, item);
        }
      }
      log_info("job_state", {{"job", id},
                             {"state", rec ? state_name(rec->state) : "gone"},
                             {"reason", "disk space available"}});
      // Back in the queue: a worker waiting for work must see it.
      work_cv_.notify_all();
      notify(id);
    } catch (const StoreFull& e) {
      enter_out_of_space(db_dir(), e.what());
      return false;
    }
  }
  return true;
}

void Scheduler::space_loop() {
  std::unique_lock lock(mu_);
  while (!stopping_) {
    space_cv_.wait_for(lock, opt_.space_check_interval);
    if (stopping_) break;
    if (shortages_.empty()) {
      const bool retry_held = !held_.empty();
      lock.unlock();
      if (check_free_space() && retry_held) recover_held();
      lock.lock();
      continue;
    }
    const auto shortages = shortages_;
    const std::uint64_t generation = shortage_generation_;
    lock.unlock();
    bool room = true;
    for (const auto& s : shortages) {
      const std::int64_t free = free_bytes(s.path);
      if (free >= 0 && free < s.needed + opt_.min_free_bytes) room = false;
    }
    bool resumed = false;
    if (room && recover_held()) {
      std::lock_guard relock(mu_);
      if (shortage_generation_ == generation) {
        shortages_.clear();
        resumed = true;
      }
    }
    if (resumed) {
      log_info("space_available",
               {{"path", shortages.front().path},
                {"free_bytes", std::to_string(free_bytes(shortages.front().path))}});
      if (opt_.on_space_change) opt_.on_space_change(true);
      work_cv_.notify_all();
    }
    lock.lock();
  }
}

}  // namespace mesoshock::service
