// See local_executor.hpp.
#include "commands/local_executor.hpp"

#include <algorithm>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include "mesoshock/run.hpp"
#include "remote/format.hpp"
#include "spec.hpp"

namespace mesoshock::cli {

using remote::format_number;

LocalExecutor::LocalExecutor(int parallel, bool verbose)
    : parallel_(std::max(1, parallel)), verbose_(verbose) {}

std::vector<v1::Job> LocalExecutor::run(const std::vector<v1::JobSpec>& specs) {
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
      if (verbose_) {
        std::lock_guard<std::mutex> lock(mu);
        std::cerr << "mesoshock: run " << ++done_ << ": "
                  << format_number(specs[i].powder().velocity_km_s()) << " km/s, seed "
                  << specs[i].powder().seed() << ": "
                  << (j.state() == v1::JOB_STATE_SUCCEEDED
                          ? service::regime_label(j.result().regime()) + ", E_mkin/E_ds " +
                                format_number(j.result().e_mkin_over_e_ds(), 3)
                          : "failed: " + j.error())
                  << "\n";
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < parallel_; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  return jobs;
}

}  // namespace mesoshock::cli
