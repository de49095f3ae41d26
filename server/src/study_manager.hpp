#pragma once
// The server's studies: each running study is driven by a thread of its own through the
// shared study loop (study.hpp), its runs submitted to the scheduler as ordinary jobs labelled
// study=<id>. A run the study needs is looked up among its jobs by spec hash before it is
// submitted, so a study resumed after a restart (or a crash) re-reads the runs it has and
// submits only those it lacks: none is lost or run twice. A repeated study's runs are
// answered by the result cache.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "queue.hpp"
#include "store.hpp"
#include "study.hpp"

namespace mesoshock::service {

class StudyManager {
 public:
  StudyManager(Store& store, Scheduler& scheduler);
  ~StudyManager();
  StudyManager(const StudyManager&) = delete;
  StudyManager& operator=(const StudyManager&) = delete;

  // Resumes every study a previous server left running.
  void start();
  // Checks the spec (SpecError), stores the study and starts it.
  StudyRecord submit(const v1::StudySpec& spec);
  std::optional<v1::Study> get(const std::string& id);
  // Cancels a running study and its unfinished runs; nullopt for an unknown id.
  std::optional<v1::Study> cancel(const std::string& id);
  std::uint64_t version(const std::string& id);
  std::uint64_t wait_change(const std::string& id, std::uint64_t seen,
                            std::chrono::milliseconds timeout);
  // Stops the study threads; running studies stay running in the store (resumed at start()).
  void shutdown();

 private:
  struct Live {
    std::thread thread;
    std::atomic<bool> cancel{false};
    int runs_done = 0, runs_submitted = 0;
  };
  class Executor;
  void launch(const StudyRecord& r);
  void drive(const std::string& id, v1::StudySpec spec, std::shared_ptr<Live> live);
  void bump(const std::string& id);

  Store& store_;
  Scheduler& scheduler_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, std::shared_ptr<Live>> live_;
  std::map<std::string, std::uint64_t> versions_;
  std::atomic<bool> stopping_{false};
};

// What a study asks, without its name: equal for studies of one condition.
std::string study_condition_hash(const v1::StudySpec& normalised);

}  // namespace mesoshock::service
