#pragma once
// Powder runs of a batch in this process, on --parallel threads (one engine thread each, unless
// a spec asks for more): how the studies and `campaign --local` run without a server.
#include <atomic>
#include <vector>

#include "mesoshock/v1/mesoshock.pb.h"
#include "study.hpp"

namespace mesoshock::cli {

class LocalExecutor : public service::StudyExecutor {
 public:
  // verbose: one line on stderr per finished run (its velocity, seed, label and ratio).
  LocalExecutor(int parallel, bool verbose);
  std::vector<v1::Job> run(const std::vector<v1::JobSpec>& specs) override;

 private:
  int parallel_;
  bool verbose_;
  std::atomic<int> counter_{0};
  int done_ = 0;
};

}  // namespace mesoshock::cli
