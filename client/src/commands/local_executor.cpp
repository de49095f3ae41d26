// See local_executor.hpp.
#include "commands/local_executor.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "local_jobs.hpp"
#include "log.hpp"
#include "mesoshock/run.hpp"
#include "queue.hpp"
#include "remote/format.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace mesoshock::cli {

namespace fs = std::filesystem;
using remote::format_number;

LocalExecutor::LocalExecutor(int parallel, bool verbose, std::string db)
    : parallel_(std::max(1, parallel)), verbose_(verbose), db_(std::move(db)) {}

std::vector<v1::Job> LocalExecutor::run(const std::vector<v1::JobSpec>& specs) {
  return db_.empty() ? run_unrecorded(specs) : run_recorded(specs);
}

void LocalExecutor::report(const v1::JobSpec& spec, const v1::Job& j) {
  if (!verbose_) return;
  std::cerr << "mesoshock: run " << ++done_ << ": " << format_number(spec.powder().velocity_km_s())
            << " km/s, seed " << spec.powder().seed() << ": "
            << (j.state() == v1::JOB_STATE_SUCCEEDED
                    ? service::regime_label(j.result().regime()) + ", E_mkin/E_ds " +
                          format_number(j.result().e_mkin_over_e_ds(), 3) +
                          (j.result().from_cache() ? " (stored)" : "")
                    : "failed: " + j.error())
            << "\n";
}

std::vector<v1::Job> LocalExecutor::run_unrecorded(const std::vector<v1::JobSpec>& specs) {
  std::vector<v1::Job> jobs(specs.size());
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < specs.size();) {
      v1::Job& j = jobs[i];
      *j.mutable_spec() = specs[i];
      j.set_id("local-" + std::to_string(++counter_));
      try {
        const service::EngineJob e = service::spec_to_engine(specs[i]);
        const PowderRunResult r = run_powder(e.powder, nullptr, nullptr);
        *j.mutable_result() = service::result_to_proto(r);
        j.set_state(v1::JOB_STATE_SUCCEEDED);
      } catch (const std::exception& ex) {
        j.set_state(v1::JOB_STATE_FAILED);
        j.set_error(ex.what());
      }
      std::lock_guard<std::mutex> lock(mu);
      report(specs[i], j);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < parallel_; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  return jobs;
}

std::vector<v1::Job> LocalExecutor::run_recorded(const std::vector<v1::JobSpec>& specs) {
  service::set_log_enabled(false);  // the scheduler's log is the server's; the CLI prints its own
  const fs::path parent = fs::path(db_).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  service::Store store(db_);
  service::Scheduler scheduler(store, local_scheduler_options(db_, parallel_, false));
  scheduler.start();
  std::vector<std::string> ids(specs.size());
  std::vector<v1::Job> jobs(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    try {
      ids[i] = scheduler.submit(specs[i]).id;
    } catch (const std::exception& e) {
      // Refused before it was stored (the study's own specs are valid; a full disk is not).
      *jobs[i].mutable_spec() = specs[i];
      jobs[i].set_state(v1::JOB_STATE_FAILED);
      jobs[i].set_error(e.what());
      report(specs[i], jobs[i]);
    }
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (ids[i].empty()) continue;
    std::uint64_t seen = 0;
    for (;;) {
      auto rec = store.get(ids[i]);
      if (rec && service::is_terminal(rec->state)) {
        jobs[i] = service::job_to_proto(*rec);
        break;
      }
      if (auto why = scheduler.out_of_space()) {
        scheduler.shutdown(service::ShutdownMode::kRequeue);
        throw std::runtime_error(*why);
      }
      seen = scheduler.wait_change(ids[i], seen, std::chrono::milliseconds(200));
    }
    report(specs[i], jobs[i]);
  }
  scheduler.shutdown(service::ShutdownMode::kFinish);
  return jobs;
}

}  // namespace mesoshock::cli
