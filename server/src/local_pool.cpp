// The local pool. See local_pool.hpp.
#include "local_pool.hpp"

#include "queue.hpp"

namespace mesoshock::service {

std::vector<std::string> LocalPool::reattach(Scheduler&, const std::vector<JobRecord>& running) {
  std::vector<std::string> ids;
  for (const auto& r : running) ids.push_back(r.id);
  return ids;
}

void LocalPool::start(Scheduler& s) {
  for (int i = 0; i < workers_; ++i) {
    threads_.emplace_back([&s] {
      while (auto id = s.take_next()) s.run_in_process(*id);
    });
  }
}

void LocalPool::stop() {
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

}  // namespace mesoshock::service
