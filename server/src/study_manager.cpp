// The server's studies (study_manager.hpp).
#include "study_manager.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <chrono>
#include <random>
#include <set>

#include "log.hpp"
#include "proto_json.hpp"
#include "sha256.hpp"
#include "spec.hpp"

namespace mesoshock::service {
namespace {

std::string new_study_id() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::mt19937_64 rng{std::random_device{}()};
  std::uint64_t v = rng();
  std::string id = "s-";
  for (int i = 0; i < 12; ++i, v >>= 4) id += kHex[v & 0xf];
  return id;
}

bool terminal(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

}  // namespace

std::string study_condition_hash(const v1::StudySpec& normalised) {
  v1::StudySpec s = normalised;
  s.clear_name();
  *s.mutable_base() = canonical_spec(s.base());
  std::string bytes;
  google::protobuf::io::StringOutputStream out(&bytes);
  {
    google::protobuf::io::CodedOutputStream coded(&out);
    coded.SetSerializationDeterministic(true);
    s.SerializeToCodedStream(&coded);
  }
  return sha256_hex(bytes);
}

// Runs a batch as jobs of the study: each spec labelled study=<id>, reused if the study already
// has a job of that spec hash (a resumed study), else submitted; then waits for them all.
class StudyManager::Executor : public StudyExecutor {
 public:
  Executor(StudyManager& m, std::string id, std::shared_ptr<Live> live)
      : m_(m), id_(std::move(id)), live_(std::move(live)) {}

  std::vector<v1::Job> run(const std::vector<v1::JobSpec>& specs) override {
    JobFilter f;
    f.labels["study"] = id_;
    f.limit = 100000;
    std::map<std::string, std::string> have;  // spec hash -> job id (the newest not cancelled)
    for (const auto& r : m_.store_.list(f))
      if (r.state != JobState::kCancelled && !have.count(r.spec_hash)) have[r.spec_hash] = r.id;
    std::vector<std::string> ids;
    for (v1::JobSpec spec : specs) {
      (*spec.mutable_labels())["study"] = id_;
      const std::string hash = spec_hash(spec);
      auto it = have.find(hash);
      if (it != have.end()) {
        ids.push_back(it->second);
        continue;
      }
      const JobRecord r = m_.scheduler_.submit(spec);
      have[hash] = r.id;
      ids.push_back(r.id);
    }
    live_->runs_submitted = runs_before_ + static_cast<int>(ids.size());
    m_.bump(id_);
    std::vector<v1::Job> jobs(ids.size());
    while (true) {
      int done = 0;
      for (std::size_t i = 0; i < ids.size(); ++i) {
        if (terminal(jobs[i].state())) {
          ++done;
          continue;
        }
        if (auto r = m_.store_.get(ids[i])) {
          jobs[i] = job_to_proto(*r);
          if (terminal(jobs[i].state())) ++done;
        }
      }
      if (live_->runs_done != runs_before_ + done) {
        live_->runs_done = runs_before_ + done;
        m_.bump(id_);
      }
      if (done == static_cast<int>(ids.size())) break;
      if (cancelled()) {
        for (const auto& j : ids) m_.scheduler_.cancel(j, std::chrono::milliseconds(0));
        throw StudyCancelled("the study was cancelled");
      }
      if (m_.stopping_) throw Stopping();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    runs_before_ += static_cast<int>(ids.size());
    return jobs;
  }
  bool cancelled() override { return live_->cancel.load(); }

  struct Stopping {};

 private:
  StudyManager& m_;
  std::string id_;
  std::shared_ptr<Live> live_;
  int runs_before_ = 0;
};

StudyManager::StudyManager(Store& store, Scheduler& scheduler)
    : store_(store), scheduler_(scheduler) {}

StudyManager::~StudyManager() {
  shutdown();
}

void StudyManager::start() {
  for (const auto& r : store_.list_studies(100000, StudyState::kRunning)) {
    log_info("study_resumed", {{"study", r.id}});
    launch(r);
  }
}

StudyRecord StudyManager::submit(const v1::StudySpec& spec) {
  const v1::StudySpec s = normalise_study(spec);
  const StudyRecord r = store_.insert_study(new_study_id(), s, study_condition_hash(s), now_iso());
  log_info("study_submitted", {{"study", r.id}});
  launch(r);
  return r;
}

void StudyManager::launch(const StudyRecord& r) {
  auto live = std::make_shared<Live>();
  std::lock_guard lock(mu_);
  if (stopping_) return;
  live_[r.id] = live;
  live->thread = std::thread([this, id = r.id, spec = r.spec, live] { drive(id, spec, live); });
}

void StudyManager::drive(const std::string& id, v1::StudySpec spec, std::shared_ptr<Live> live) {
  Executor exec(*this, id, live);
  try {
    const v1::StudyResult result = run_study(spec, exec, [&](const v1::StudyResult& now) {
      store_.update_study_result(id, now);
      bump(id);
    });
    store_.finish_study(id, StudyState::kSucceeded, result, "", now_iso());
    log_info("study_succeeded", {{"study", id}, {"runs", std::to_string(result.runs())}});
  } catch (const Executor::Stopping&) {
    return;  // left running: resumed by the next start()
  } catch (const StudyCancelled& e) {
    auto r = store_.get_study(id);
    store_.finish_study(id, StudyState::kCancelled, r ? r->result : v1::StudyResult(), e.what(),
                        now_iso());
  } catch (const std::exception& e) {
    if (stopping_) return;
    auto r = store_.get_study(id);
    store_.finish_study(id, StudyState::kFailed, r ? r->result : v1::StudyResult(), e.what(),
                        now_iso());
    log_info("study_failed", {{"study", id}, {"error", e.what()}});
  }
  bump(id);
}

std::optional<v1::Study> StudyManager::get(const std::string& id) {
  auto r = store_.get_study(id);
  if (!r) return std::nullopt;
  v1::Study s = study_to_proto(*r);
  std::lock_guard lock(mu_);
  if (auto it = live_.find(id); it != live_.end() && r->state == StudyState::kRunning) {
    s.set_runs_done(it->second->runs_done);
    s.set_runs_submitted(it->second->runs_submitted);
  } else {
    s.set_runs_submitted(s.runs_done());
  }
  return s;
}

std::optional<v1::Study> StudyManager::cancel(const std::string& id) {
  auto r = store_.get_study(id);
  if (!r) return std::nullopt;
  std::shared_ptr<Live> live;
  {
    std::lock_guard lock(mu_);
    if (auto it = live_.find(id); it != live_.end()) live = it->second;
  }
  if (live && r->state == StudyState::kRunning) {
    live->cancel = true;
    // The study's thread sees it within a poll and records the cancellation.
    for (int i = 0; i < 100; ++i) {
      auto now = store_.get_study(id);
      if (now && now->state != StudyState::kRunning) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  } else if (r->state == StudyState::kRunning) {
    store_.finish_study(id, StudyState::kCancelled, r->result, "cancelled", now_iso());
  }
  return get(id);
}

void StudyManager::bump(const std::string& id) {
  {
    std::lock_guard lock(mu_);
    ++versions_[id];
  }
  cv_.notify_all();
}

std::uint64_t StudyManager::version(const std::string& id) {
  std::lock_guard lock(mu_);
  return versions_[id];
}

std::uint64_t StudyManager::wait_change(const std::string& id, std::uint64_t seen,
                                        std::chrono::milliseconds timeout) {
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, timeout, [&] { return versions_[id] != seen || stopping_.load(); });
  return versions_[id];
}

void StudyManager::shutdown() {
  std::map<std::string, std::shared_ptr<Live>> live;
  {
    std::lock_guard lock(mu_);
    if (stopping_.exchange(true)) return;
    live.swap(live_);
  }
  cv_.notify_all();
  for (auto& [id, l] : live)
    if (l->thread.joinable()) l->thread.join();
}

}  // namespace mesoshock::service
