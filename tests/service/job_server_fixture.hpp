#pragma once
// What the tests of a mesoshock-server process share, whichever executor it runs: the calls on
// a job (submit, get, wait, its profiles) and one SQL value from its database file, with a
// temporary directory per test. server_test.cpp and tests/slurm derive their fixtures from it.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "server_process.hpp"
#include "temp_dir.hpp"

namespace mesoshock::test {

// One SQL scalar from a server's database file (read while the server may be running: WAL
// lets a reader in beside the writer). "<none>" for no row, "<null>" for NULL.
inline std::string sql(const std::string& db, const std::string& query) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(h);
    return "<open failed>";
  }
  sqlite3_busy_timeout(h, 5000);
  sqlite3_stmt* st = nullptr;
  std::string out = "<error>";
  if (sqlite3_prepare_v2(h, query.c_str(), -1, &st, nullptr) == SQLITE_OK) {
    out = "<none>";
    if (sqlite3_step(st) == SQLITE_ROW) {
      const auto* t = sqlite3_column_text(st, 0);
      out = t ? reinterpret_cast<const char*>(t) : "<null>";
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

class JobServerTest : public ::testing::Test {
 protected:
  TempDir dir;

  // A refusal is returned in *status when given, else it fails the test.
  static v1::Job submit(v1::Mesoshock::Stub& stub, const v1::JobSpec& spec,
                        grpc::Status* status = nullptr, const std::string& token = "") {
    v1::SubmitJobRequest req;
    *req.mutable_spec() = spec;
    v1::Job job;
    auto ctx = context(30, token);
    const grpc::Status st = stub.SubmitJob(ctx.get(), req, &job);
    if (status) {
      *status = st;
    } else {
      EXPECT_TRUE(st.ok()) << st.error_message();
    }
    return job;
  }

  static v1::Job get(v1::Mesoshock::Stub& stub, const std::string& id) {
    v1::GetJobRequest req;
    req.set_id(id);
    v1::Job job;
    auto ctx = context();
    const grpc::Status st = stub.GetJob(ctx.get(), req, &job);
    EXPECT_TRUE(st.ok()) << st.error_message();
    return job;
  }

  // Polls until `until(job)` holds; a failure naming the job's state after `timeout`.
  template <class Pred>
  static v1::Job wait_job(v1::Mesoshock::Stub& stub, const std::string& id, Pred until,
                          std::chrono::seconds timeout = std::chrono::seconds(120),
                          std::chrono::milliseconds every = std::chrono::milliseconds(100)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    v1::Job j;
    while (std::chrono::steady_clock::now() < deadline) {
      j = get(stub, id);
      if (until(j)) return j;
      std::this_thread::sleep_for(every);
    }
    ADD_FAILURE() << "job " << id << " did not get there in time (is "
                  << v1::JobState_Name(j.state()) << ")";
    return j;
  }

  // Polls until the job reaches `state` (or any terminal state when state is unspecified).
  static v1::Job wait_for(v1::Mesoshock::Stub& stub, const std::string& id, v1::JobState state,
                          std::chrono::seconds timeout = std::chrono::seconds(120)) {
    return wait_job(
        stub, id,
        [state](const v1::Job& j) {
          return j.state() == state ||
                 (state == v1::JOB_STATE_UNSPECIFIED && j.state() >= v1::JOB_STATE_SUCCEEDED);
        },
        timeout, std::chrono::milliseconds(50));
  }

  static std::vector<v1::ProfileFrame> profiles(v1::Mesoshock::Stub& stub, const std::string& id) {
    v1::GetProfilesRequest req;
    req.set_id(id);
    auto ctx = context();
    auto reader = stub.GetProfiles(ctx.get(), req);
    std::vector<v1::ProfileFrame> out;
    v1::ProfileFrame f;
    while (reader->Read(&f)) out.push_back(f);
    EXPECT_TRUE(reader->Finish().ok());
    return out;
  }
};

}  // namespace mesoshock::test
