#pragma once
// The default executor: worker threads of the server process, each running one job at a time
// in-process (Scheduler::run_in_process, the engine through job_runner.hpp).
#include <thread>
#include <vector>

#include "executor.hpp"

namespace mesoshock::service {

class LocalPool final : public Executor {
 public:
  explicit LocalPool(int workers) : workers_(workers) {}
  std::string name() const override { return "local"; }
  int slots() const override { return workers_; }
  // A run in a process that ended is lost with it: every one goes back to the queue.
  std::vector<std::string> reattach(Scheduler&, const std::vector<JobRecord>& running) override;
  void start(Scheduler& s) override;
  // The engine checks the job's cancel token every step; the worker records the end.
  void cancel(const std::string&) override {}
  bool jobs_outlive_server() const override { return false; }
  void stop() override;

 private:
  int workers_;
  std::vector<std::thread> threads_;
};

}  // namespace mesoshock::service
