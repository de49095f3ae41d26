#pragma once
// Powder runs of a batch in this process, on --parallel threads (one engine thread each, unless
// a spec asks for more): how the studies and `campaign --local` run without a server. With a
// database (--db) the runs go through the server's scheduler and job runner on it instead: each
// is recorded there as a local job (l-..., as `mesoshock run` records one) and a run of a spec
// already stored there, at this results revision, is answered from it.
#include <atomic>
#include <string>
#include <vector>

#include "mesoshock/v1/mesoshock.pb.h"
#include "study.hpp"

namespace mesoshock::cli {

class LocalExecutor : public service::StudyExecutor {
 public:
  // verbose: one line on stderr per finished run (its velocity, seed, label and ratio).
  // db: the local job database to record the runs in; empty: not recorded.
  LocalExecutor(int parallel, bool verbose, std::string db = "");
  std::vector<v1::Job> run(const std::vector<v1::JobSpec>& specs) override;

 private:
  std::vector<v1::Job> run_unrecorded(const std::vector<v1::JobSpec>& specs);
  std::vector<v1::Job> run_recorded(const std::vector<v1::JobSpec>& specs);
  void report(const v1::JobSpec& spec, const v1::Job& job);

  int parallel_;
  bool verbose_;
  std::string db_;
  std::atomic<int> counter_{0};
  int done_ = 0;
};

}  // namespace mesoshock::cli
