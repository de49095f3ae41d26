// mesoshock-server as a process on a loopback port, with a real SQLite file in a temporary
// directory: submit/watch/result, cancel, list filters, SIGKILL and restart, bad inputs, many
// concurrent submissions, token auth, rate and queue limits, the result cache, graceful
// shutdown, and the refusal to serve a remote address insecurely.
#include <google/protobuf/util/time_util.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <thread>

#include "job_server_fixture.hpp"
#include "server_process.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::test {
namespace {

using grpc::StatusCode;
using namespace std::chrono_literals;

// A slab of stainless steel (Table 1) hit at 1 km/s: one column of cells, quick to run.
v1::JobSpec slab_spec(int cells = 200) {
  v1::JobSpec s;
  s.mutable_material()->set_name("stainless-steel");
  s.set_slab(true);
  s.set_cells(cells);
  s.set_velocity_km_s(1.0);
  return s;
}

class ServerTest : public JobServerTest {
 protected:
  std::string data() const { return dir.file("data"); }
  std::string db() const { return dir.file("data/mesoshock.db"); }
  std::string log() const { return dir.file("server.log"); }

  std::unique_ptr<ServerProcess> start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--data-dir", data(), "--stats-interval", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<ServerProcess>(args, log());
  }

  struct Watched {
    std::vector<v1::ProfileFrame> frames;
    std::vector<v1::Progress> progress;
    std::vector<v1::Job> jobs;
    grpc::Status status;
  };
  static Watched watch(v1::Mesoshock::Stub& stub, const std::string& id) {
    Watched w;
    v1::WatchJobRequest req;
    req.set_id(id);
    auto ctx = context(120);
    auto reader = stub.WatchJob(ctx.get(), req);
    v1::WatchEvent ev;
    while (reader->Read(&ev)) {
      if (ev.has_frame()) w.frames.push_back(ev.frame());
      if (ev.has_progress()) w.progress.push_back(ev.progress());
      if (ev.has_job()) w.jobs.push_back(ev.job());
    }
    w.status = reader->Finish();
    return w;
  }
};

TEST_F(ServerTest, SubmitWatchToTheEndAndReadTheResult) {
  auto server = start({"--workers", "1"});
  auto stub = server->stub();
  auto spec = slab_spec();
  (*spec.mutable_labels())["campaign"] = "slab";
  const v1::Job job = submit(*stub, spec);
  ASSERT_FALSE(job.id().empty());
  EXPECT_EQ(job.state(), v1::JOB_STATE_QUEUED);  // acknowledged once stored, before running
  EXPECT_EQ(job.spec_hash().size(), 64u);        // SHA-256 hex

  const Watched w = watch(*stub, job.id());
  ASSERT_TRUE(w.status.ok()) << w.status.error_message();
  ASSERT_FALSE(w.jobs.empty());
  // The stream ends with the final job, succeeded, carrying its result.
  const v1::Job& last = w.jobs.back();
  EXPECT_EQ(last.state(), v1::JOB_STATE_SUCCEEDED);
  // run_slab records 10 frames; the watcher saw every one, in time order.
  ASSERT_EQ(w.frames.size(), 10u);
  for (size_t i = 1; i < w.frames.size(); ++i) {
    EXPECT_GT(w.frames[i].time_us(), w.frames[i - 1].time_us());
  }
  // Units reach the client in GPa and km/s: the solid Hugoniot of Table 1's steel at
  // up = 1 km/s is Us = C0 + S1 up = 4.57 + 1.49 = 6.06 km/s, P = rho0 Us up = 47.1 GPa.
  // The run is within 10 % of it (a unit slip would be off by 10^3 or more).
  EXPECT_NEAR(last.result().p_cal_gpa(), 47.1, 4.7);
  EXPECT_NEAR(last.result().us_km_s(), 6.06, 0.61);
  EXPECT_GT(last.result().stats().steps(), 0);

  const v1::Job got = get(*stub, job.id());
  EXPECT_EQ(got.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(got.result().p_cal_gpa(), last.result().p_cal_gpa());
  EXPECT_EQ(got.spec().labels().at("campaign"), "slab");
  EXPECT_TRUE(got.has_finished());
  // The HDF5 file of the job is where the result says, in data-dir/jobs/<id>.h5.
  EXPECT_EQ(got.result().hdf5_path(), data() + "/jobs/" + job.id() + ".h5");
  EXPECT_TRUE(std::filesystem::exists(got.result().hdf5_path()));

  // A late watcher gets the stored frames, then the final job at once.
  const Watched late = watch(*stub, job.id());
  EXPECT_TRUE(late.status.ok());
  EXPECT_EQ(late.frames.size(), 10u);
  ASSERT_EQ(late.jobs.size(), 1u);
  EXPECT_EQ(late.jobs[0].state(), v1::JOB_STATE_SUCCEEDED);

  // GetProfiles streams the same frames.
  v1::GetProfilesRequest preq;
  preq.set_id(job.id());
  auto ctx = context();
  auto reader = stub->GetProfiles(ctx.get(), preq);
  v1::ProfileFrame f;
  int n = 0;
  while (reader->Read(&f)) ++n;
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(n, 10);

  // The human columns of the database carry the result.
  EXPECT_EQ(sql(db(), "SELECT state || ' ' || material || ' ' || velocity_km_s FROM jobs"),
            "succeeded stainless-steel 1.0");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM profile_frames"), "10");
}

// The documented precedence through the binary itself (flag > MESOSHOCK_<KEY> > config file >
// default; docs/service.md): the file sets workers 3 and paused, the environment workers 2,
// then a flag workers 1. The start-up log line names what the server runs with.
TEST_F(ServerTest, FlagBeatsEnvironmentBeatsTheConfigFileInTheBinary) {
  const std::string conf = dir.file("server.conf");
  std::ofstream(conf) << "workers = 3\npaused = true\n";
  auto started_with = [&](std::vector<std::string> extra) {
    const std::string log_file = dir.file("precedence.log");
    std::filesystem::remove(log_file);
    std::vector<std::string> args = {"--data-dir", data(),     "--stats-interval",
                                     "0",          "--config", conf};
    args.insert(args.end(), extra.begin(), extra.end());
    { ServerProcess server(args, log_file); }
    const std::string log = read_text(log_file);
    const auto at = log.find("event=queue_loaded");
    return at == std::string::npos ? log : log.substr(at, log.find('\n', at) - at);
  };
  ::setenv("MESOSHOCK_WORKERS", "2", 1);
  const std::string env_over_file = started_with({});
  const std::string flag_over_env = started_with({"--workers", "1"});
  ::unsetenv("MESOSHOCK_WORKERS");
  EXPECT_NE(env_over_file.find("workers=2 "), std::string::npos) << env_over_file;
  EXPECT_NE(env_over_file.find("paused=true"), std::string::npos) << env_over_file;  // file
  EXPECT_NE(flag_over_env.find("workers=1 "), std::string::npos) << flag_over_env;
  const std::string file_alone = started_with({});
  EXPECT_NE(file_alone.find("workers=3 "), std::string::npos) << file_alone;
}

TEST_F(ServerTest, CancelARunningJob) {
  auto server = start({"--workers", "1"});
  auto stub = server->stub();
  const v1::Job job = submit(*stub, slab_spec(2000));  // several seconds of work
  wait_for(*stub, job.id(), v1::JOB_STATE_RUNNING, 30s);
  v1::CancelJobRequest req;
  req.set_id(job.id());
  v1::Job after;
  auto ctx = context();
  ASSERT_TRUE(stub->CancelJob(ctx.get(), req, &after).ok());
  // CancelJob waits for the worker to stop the engine: the answer is already final.
  EXPECT_EQ(after.state(), v1::JOB_STATE_CANCELLED);
  EXPECT_FALSE(after.has_result());
  const Watched w = watch(*stub, job.id());
  ASSERT_FALSE(w.jobs.empty());
  EXPECT_EQ(w.jobs.back().state(), v1::JOB_STATE_CANCELLED);
  // The worker is free again: the next job runs to the end.
  const v1::Job next = submit(*stub, slab_spec());
  EXPECT_EQ(wait_for(*stub, next.id(), v1::JOB_STATE_UNSPECIFIED).state(), v1::JOB_STATE_SUCCEEDED);
  // Cancelling a finished job changes nothing; an unknown id is NOT_FOUND.
  auto c2 = context();
  ASSERT_TRUE(stub->CancelJob(c2.get(), req, &after).ok());
  EXPECT_EQ(after.state(), v1::JOB_STATE_CANCELLED);
  req.set_id("j-nonexistent");
  auto c3 = context();
  EXPECT_EQ(stub->CancelJob(c3.get(), req, &after).error_code(), StatusCode::NOT_FOUND);
}

TEST_F(ServerTest, ListFiltersByLabelStateAndMaterialAndPages) {
  auto server = start({"--paused"});  // jobs stay queued: the states are ours to set
  auto stub = server->stub();
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) {
    auto s = tiny_powder(static_cast<std::uint64_t>(i + 1));
    if (i == 4) s.mutable_material()->set_name("stainless-steel");
    (*s.mutable_labels())["campaign"] = i < 3 ? "alpha" : "beta";
    ids.push_back(submit(*stub, s).id());
  }
  v1::CancelJobRequest creq;
  creq.set_id(ids[0]);
  v1::Job cancelled;
  auto cc = context();
  ASSERT_TRUE(stub->CancelJob(cc.get(), creq, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::JOB_STATE_CANCELLED);  // queued: cancelled at once

  auto list = [&](v1::ListJobsRequest req) {
    v1::ListJobsResponse resp;
    auto ctx = context();
    EXPECT_TRUE(stub->ListJobs(ctx.get(), req, &resp).ok());
    return resp;
  };
  v1::ListJobsRequest by_label;
  (*by_label.mutable_labels())["campaign"] = "alpha";
  EXPECT_EQ(list(by_label).jobs_size(), 3);  // jobs 0, 1, 2
  by_label.set_state(v1::JOB_STATE_QUEUED);
  EXPECT_EQ(list(by_label).jobs_size(), 2);  // job 0 is cancelled
  v1::ListJobsRequest by_state;
  by_state.set_state(v1::JOB_STATE_CANCELLED);
  auto c = list(by_state);
  ASSERT_EQ(c.jobs_size(), 1);
  EXPECT_EQ(c.jobs(0).id(), ids[0]);
  v1::ListJobsRequest by_material;
  by_material.set_material("stainless-steel");
  auto m = list(by_material);
  ASSERT_EQ(m.jobs_size(), 1);
  EXPECT_EQ(m.jobs(0).id(), ids[4]);
  v1::ListJobsRequest none;
  (*none.mutable_labels())["campaign"] = "gamma";
  EXPECT_EQ(list(none).jobs_size(), 0);

  // Two per page, newest first: 4 3 | 2 1 | 0, then no token.
  v1::ListJobsRequest page;
  page.set_page_size(2);
  std::vector<std::string> seen;
  for (int pages = 0; pages < 10; ++pages) {
    auto r = list(page);
    for (const auto& j : r.jobs()) seen.push_back(j.id());
    if (r.next_page_token().empty()) break;
    page.set_page_token(r.next_page_token());
  }
  EXPECT_EQ(seen, (std::vector<std::string>{ids[4], ids[3], ids[2], ids[1], ids[0]}));
}

TEST_F(ServerTest, KilledServerRerunsItsJobOnRestartWithoutLossOrDuplicates) {
  std::string long_id, small1, small2;
  {
    auto server = start({"--workers", "1"});
    auto stub = server->stub();
    long_id = submit(*stub, slab_spec(2000)).id();
    small1 = submit(*stub, slab_spec(100)).id();
    small2 = submit(*stub, tiny_powder()).id();
    wait_for(*stub, long_id, v1::JOB_STATE_RUNNING, 30s);
    // Let it store a frame or two, then kill it without warning.
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    while (sql(db(), "SELECT COUNT(*) FROM profile_frames") == "0" &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(50ms);
    }
    server->signal(SIGKILL);
    EXPECT_EQ(server->wait(), 128 + SIGKILL);
  }
  // Killed mid-run: the row still says running, with partial frames.
  EXPECT_EQ(sql(db(), "SELECT state FROM jobs WHERE id = '" + long_id + "'"), "running");

  auto server = start({"--workers", "1"});
  auto stub = server->stub();
  for (const auto& id : {long_id, small1, small2}) {
    EXPECT_EQ(wait_for(*stub, id, v1::JOB_STATE_UNSPECIFIED).state(), v1::JOB_STATE_SUCCEEDED)
        << id;
  }
  // Three jobs submitted, three rows, three results; none lost, none twice.
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs"), "3");
  EXPECT_EQ(sql(db(),
                "SELECT COUNT(*) FROM jobs WHERE state = 'succeeded' AND result_json IS "
                "NOT NULL"),
            "3");
  // The long job was started twice and finished once.
  EXPECT_EQ(sql(db(), "SELECT attempts FROM jobs WHERE id = '" + long_id + "'"), "2");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM job_events WHERE job_id = '" + long_id +
                          "' AND state = 'running'"),
            "2");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM job_events WHERE job_id = '" + long_id +
                          "' AND state = 'succeeded'"),
            "1");
  // Its frames are those of the complete second run only: 10, numbered 0..9.
  EXPECT_EQ(sql(db(),
                "SELECT COUNT(*) || ' ' || MIN(seq) || ' ' || MAX(seq) FROM "
                "profile_frames WHERE job_id = '" +
                    long_id + "'"),
            "10 0 9");
}

struct BadSubmit {
  const char* name;
  void (*mutate)(v1::JobSpec&);
  StatusCode code;
  const char* needle;  // must appear in the message: the field named
};

TEST_F(ServerTest, BadInputsAreRefusedWithTheFieldNamedAndTheServerStaysHealthy) {
  auto server = start({"--paused"});
  auto stub = server->stub();
  const std::vector<BadSubmit> cases = {
      {"porosity NaN",
       [](v1::JobSpec& s) { s.set_porosity(std::numeric_limits<double>::quiet_NaN()); },
       StatusCode::INVALID_ARGUMENT, "porosity must be a finite number in [0, 0.7] (got nan)"},
      {"porosity high", [](v1::JobSpec& s) { s.set_porosity(0.9); }, StatusCode::INVALID_ARGUMENT,
       "porosity must be in [0, 0.7] (got 0.9)"},
      {"velocity negative", [](v1::JobSpec& s) { s.set_velocity_km_s(-1); },
       StatusCode::INVALID_ARGUMENT, "velocity_km_s must be in [0.02, 5] (got -1)"},
      {"velocity inf",
       [](v1::JobSpec& s) { s.set_velocity_km_s(std::numeric_limits<double>::infinity()); },
       StatusCode::INVALID_ARGUMENT, "velocity_km_s must be a finite number"},
      {"d_min negative", [](v1::JobSpec& s) { s.mutable_sizes(0)->set_d_min_um(-5); },
       StatusCode::INVALID_ARGUMENT, "sizes[0].d_min_um must be in [0.1, 1000] (got -5)"},
      {"d_max huge", [](v1::JobSpec& s) { s.mutable_sizes(0)->set_d_max_um(1e9); },
       StatusCode::INVALID_ARGUMENT, "sizes[0].d_max_um"},
      {"across 0 < n < 2", [](v1::JobSpec& s) { s.set_particles_across(1); },
       StatusCode::INVALID_ARGUMENT, "particles_across"},
      {"along huge", [](v1::JobSpec& s) { s.set_particles_along(1000000); },
       StatusCode::INVALID_ARGUMENT, "particles_along"},
      {"cpd 1000", [](v1::JobSpec& s) { s.set_cells_per_diameter(1000); },
       StatusCode::INVALID_ARGUMENT, "cells_per_diameter"},
      {"frames negative", [](v1::JobSpec& s) { s.set_frames(-1); }, StatusCode::INVALID_ARGUMENT,
       "frames must be in [0, 1000] (got -1)"},
      {"end time NaN",
       [](v1::JobSpec& s) { s.set_end_time_us(std::numeric_limits<double>::quiet_NaN()); },
       StatusCode::INVALID_ARGUMENT, "end_time_us"},
      {"threads", [](v1::JobSpec& s) { s.set_threads(1000); }, StatusCode::INVALID_ARGUMENT,
       "threads must be in [0, 64] (got 1000)"},
      {"unknown material", [](v1::JobSpec& s) { s.mutable_material()->set_name("cheese"); },
       StatusCode::INVALID_ARGUMENT, "'cheese' is not a library material (known: ni-alloy-1"},
      {"no material", [](v1::JobSpec& s) { s.clear_material(); }, StatusCode::INVALID_ARGUMENT,
       "material must be set"},
      {"empty spec", [](v1::JobSpec& s) { s.Clear(); }, StatusCode::INVALID_ARGUMENT,
       "material must be set"},
      {"absurd size",
       [](v1::JobSpec& s) {
         s.set_particles_across(100);
         s.set_particles_along(100);
         s.set_cells_per_diameter(64);
       },
       StatusCode::RESOURCE_EXHAUSTED, "exceeds the limit of 4000000 cells per job"},
  };
  for (const auto& c : cases) {
    auto s = tiny_powder();
    c.mutate(s);
    grpc::Status st;
    submit(*stub, s, &st);
    EXPECT_EQ(st.error_code(), c.code) << c.name << ": " << st.error_message();
    EXPECT_NE(st.error_message().find(c.needle), std::string::npos)
        << c.name << ": " << st.error_message();
  }
  // A slab run length outside [0.1, 20] transits is refused, naming the field.
  {
    auto s = slab_spec();
    s.set_slab_transits(50);
    grpc::Status st;
    submit(*stub, s, &st);
    EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT) << st.error_message();
    EXPECT_NE(st.error_message().find("slab_transits"), std::string::npos) << st.error_message();
  }
  // A request without a spec at all.
  {
    v1::SubmitJobRequest empty;
    v1::Job j;
    auto ctx = context();
    const grpc::Status st = stub->SubmitJob(ctx.get(), empty, &j);
    EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(st.error_message(), "spec is required (SubmitJobRequest.spec)");
  }
  // A message above the 4 MiB limit is refused by gRPC before it is parsed.
  {
    auto s = tiny_powder();
    (*s.mutable_labels())["blob"] = std::string(5 * 1024 * 1024, 'x');
    grpc::Status st;
    submit(*stub, s, &st);
    EXPECT_EQ(st.error_code(), StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  }
  // Unknown and missing ids.
  {
    v1::GetJobRequest req;
    v1::Job j;
    auto c1 = context();
    EXPECT_EQ(stub->GetJob(c1.get(), req, &j).error_code(), StatusCode::INVALID_ARGUMENT);
    req.set_id("j-000000000000");
    auto c2 = context();
    const grpc::Status st = stub->GetJob(c2.get(), req, &j);
    EXPECT_EQ(st.error_code(), StatusCode::NOT_FOUND);
    EXPECT_EQ(st.error_message(), "job 'j-000000000000' not found");
    v1::WatchJobRequest w;
    w.set_id("j-000000000000");
    auto c3 = context();
    auto reader = stub->WatchJob(c3.get(), w);
    v1::WatchEvent ev;
    EXPECT_FALSE(reader->Read(&ev));
    EXPECT_EQ(reader->Finish().error_code(), StatusCode::NOT_FOUND);
    v1::ListJobsRequest l;
    l.set_page_size(-1);
    v1::ListJobsResponse lr;
    auto c4 = context();
    EXPECT_EQ(stub->ListJobs(c4.get(), l, &lr).error_code(), StatusCode::INVALID_ARGUMENT);
  }
  // Nothing bad was stored, and the server still serves.
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs"), "0");
  EXPECT_EQ(health_status(server->channel()), 1);  // SERVING
  grpc::Status ok;
  submit(*stub, tiny_powder(), &ok);
  EXPECT_TRUE(ok.ok()) << ok.error_message();
}

TEST_F(ServerTest, TwoHundredConcurrentSubmissionsAllLand) {
  auto server = start({"--workers", "1"});
  constexpr int kThreads = 4, kPerThread = 50;
  std::vector<std::vector<std::string>> ids(kThreads);
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      auto stub = server->stub();  // a channel per client thread
      for (int i = 0; i < kPerThread; ++i) {
        v1::SubmitJobRequest req;
        *req.mutable_spec() = tiny_powder(static_cast<std::uint64_t>(1 + t * kPerThread + i));
        v1::Job job;
        auto ctx = context();
        const grpc::Status st = stub->SubmitJob(ctx.get(), req, &job);
        if (!st.ok()) {
          ++failures;
        } else {
          ids[t].push_back(job.id());
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
  std::set<std::string> all;
  for (const auto& v : ids) all.insert(v.begin(), v.end());
  EXPECT_EQ(all.size(), 200u);  // 200 acknowledged, 200 distinct ids
  // Every acknowledged job is a committed row, whatever its state by now.
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs"), "200");
  EXPECT_EQ(sql(db(), "SELECT COUNT(DISTINCT seq) FROM jobs"), "200");
  // A graceful stop requeues the running job; nothing fails or is cancelled.
  server->signal(SIGTERM);
  EXPECT_EQ(server->wait(), 0);
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs WHERE state IN ('succeeded', 'queued')"), "200");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs WHERE state = 'running'"), "0");
}

TEST_F(ServerTest, TokenAuthentication) {
  { std::ofstream(dir.file("token")) << "s3cret-token\n"; }
  auto server = start({"--token-file", dir.file("token"), "--paused"});
  auto stub = server->stub();
  grpc::Status st;
  submit(*stub, tiny_powder(), &st);  // no authorization header
  EXPECT_EQ(st.error_code(), StatusCode::UNAUTHENTICATED);
  submit(*stub, tiny_powder(), &st, "wrong-token");
  EXPECT_EQ(st.error_code(), StatusCode::UNAUTHENTICATED);
  submit(*stub, tiny_powder(), &st, "s3cret-token-but-longer");  // a prefix is not enough
  EXPECT_EQ(st.error_code(), StatusCode::UNAUTHENTICATED);
  const v1::Job job = submit(*stub, tiny_powder(), &st, "s3cret-token");
  EXPECT_TRUE(st.ok()) << st.error_message();
  // Reads need the token too.
  v1::GetJobRequest req;
  req.set_id(job.id());
  v1::Job j;
  auto c1 = context();
  EXPECT_EQ(stub->GetJob(c1.get(), req, &j).error_code(), StatusCode::UNAUTHENTICATED);
  auto c2 = context(30, "s3cret-token");
  EXPECT_TRUE(stub->GetJob(c2.get(), req, &j).ok());
  EXPECT_EQ(j.id(), job.id());
  // The health check stays open, for load balancers.
  EXPECT_EQ(health_status(server->channel()), 1);
}

TEST_F(ServerTest, RateLimitAndQueueBound) {
  auto server =
      start({"--paused", "--rate-limit", "0.5", "--rate-burst", "3", "--max-queued", "2"});
  auto stub = server->stub();
  grpc::Status st;
  submit(*stub, tiny_powder(1), &st);
  EXPECT_TRUE(st.ok());
  submit(*stub, tiny_powder(2), &st);
  EXPECT_TRUE(st.ok());
  // Two queued: the bound of 2 is reached.
  submit(*stub, tiny_powder(3), &st);
  EXPECT_EQ(st.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(st.error_message().find("queue is full"), std::string::npos) << st.error_message();
  // The burst of 3 is spent (the refused one counted); at 0.5/s the next token is 2 s away.
  submit(*stub, tiny_powder(4), &st);
  EXPECT_EQ(st.error_code(), StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(st.error_message().find("rate limit"), std::string::npos) << st.error_message();
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs"), "2");
}

TEST_F(ServerTest, IdenticalSpecIsAnsweredFromTheCacheUnlessFresh) {
  auto server = start({"--workers", "1"});
  auto stub = server->stub();
  const v1::Job first = submit(*stub, slab_spec());
  const v1::Job done = wait_for(*stub, first.id(), v1::JOB_STATE_SUCCEEDED);
  auto again = slab_spec();
  (*again.mutable_labels())["campaign"] = "repeat";  // labels do not change the result
  again.set_priority(7);
  const v1::Job cached = submit(*stub, again);
  EXPECT_NE(cached.id(), first.id());                  // a job of its own
  EXPECT_EQ(cached.state(), v1::JOB_STATE_SUCCEEDED);  // at once
  EXPECT_TRUE(cached.result().from_cache());
  EXPECT_EQ(cached.cached_from(), first.id());
  EXPECT_EQ(cached.result().p_cal_gpa(), done.result().p_cal_gpa());
  EXPECT_EQ(cached.spec_hash(), first.spec_hash());
  // Late watchers of the cached job get the frames too.
  EXPECT_EQ(watch(*stub, cached.id()).frames.size(), 10u);
  again.set_fresh(true);
  const v1::Job fresh = submit(*stub, again);
  EXPECT_EQ(fresh.state(), v1::JOB_STATE_QUEUED);
  EXPECT_FALSE(fresh.result().from_cache());
}

// An identical spec submitted while the first runs joins it: its own id, joined_to naming the
// first; its watcher sees the running state and the first's frames, and the stream ends with
// the same result. One run in the database.
TEST_F(ServerTest, IdenticalSpecInFlightJoinsTheRunningJobAndStreamsItsFrames) {
  auto server = start({"--workers", "1"});
  auto stub = server->stub();
  const v1::Job first = submit(*stub, slab_spec(1500));
  wait_for(*stub, first.id(), v1::JOB_STATE_RUNNING, 30s);
  auto again = slab_spec(1500);
  (*again.mutable_labels())["campaign"] = "again";  // labels do not change the result
  const v1::Job second = submit(*stub, again);
  EXPECT_NE(second.id(), first.id());
  EXPECT_EQ(second.joined_to(), first.id());
  // Running from its submission, in its row too (the first already runs).
  EXPECT_EQ(second.state(), v1::JOB_STATE_RUNNING);
  EXPECT_EQ(sql(db(), "SELECT state FROM jobs WHERE id = '" + second.id() + "'"), "running");
  EXPECT_GT(second.estimated_cell_updates(), 0);
  EXPECT_EQ(second.estimated_cell_updates(), first.estimated_cell_updates());
  EXPECT_EQ(get(*stub, second.id()).state(), v1::JOB_STATE_RUNNING);  // while the first runs
  const Watched w = watch(*stub, second.id());
  ASSERT_TRUE(w.status.ok()) << w.status.error_message();
  ASSERT_FALSE(w.jobs.empty());
  const v1::Job last = w.jobs.back();
  EXPECT_EQ(last.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(w.frames.size(), 10u);  // run_slab's 10 frames, from the job it joined
  const v1::Job done = get(*stub, first.id());
  EXPECT_EQ(last.result().p_cal_gpa(), done.result().p_cal_gpa());
  EXPECT_TRUE(last.result().from_cache());
  EXPECT_EQ(last.cached_from(), first.id());
  EXPECT_EQ(last.result().hdf5_path(), done.result().hdf5_path());
  EXPECT_EQ(last.spec().labels().at("campaign"), "again");
  // One run: one "started"; the joined job's running event names the job it runs with.
  EXPECT_EQ(sql(db(),
                "SELECT COUNT(*) FROM job_events WHERE state = 'running' AND message = "
                "'started'"),
            "1");
  EXPECT_EQ(sql(db(), "SELECT joined_to FROM jobs WHERE id = '" + second.id() + "'"), first.id());
}

TEST_F(ServerTest, HigherPriorityRunsFirst) {
  auto server = start({"--workers", "1"});
  auto stub = server->stub();
  const v1::Job blocker = submit(*stub, slab_spec(1000));  // holds the only worker
  wait_for(*stub, blocker.id(), v1::JOB_STATE_RUNNING, 30s);
  auto low = slab_spec(100);
  const v1::Job a = submit(*stub, low);
  auto high = slab_spec(120);
  high.set_priority(5);
  const v1::Job b = submit(*stub, high);
  const v1::Job da = wait_for(*stub, a.id(), v1::JOB_STATE_SUCCEEDED);
  const v1::Job db_ = wait_for(*stub, b.id(), v1::JOB_STATE_SUCCEEDED);
  // b was submitted after a but has the higher priority, so it started first.
  EXPECT_LT(google::protobuf::util::TimeUtil::TimestampToNanoseconds(db_.started()),
            google::protobuf::util::TimeUtil::TimestampToNanoseconds(da.started()));
}

TEST_F(ServerTest, GracefulShutdownRequeuesTheRunningJobAndStopsAccepting) {
  std::string id;
  {
    auto server = start({"--workers", "1"});
    auto stub = server->stub();
    id = submit(*stub, slab_spec(2000)).id();
    wait_for(*stub, id, v1::JOB_STATE_RUNNING, 30s);
    server->signal(SIGTERM);
    EXPECT_EQ(server->wait(), 0);  // a clean exit
  }
  // Back in the queue, with no partial frames, to run after the restart.
  EXPECT_EQ(sql(db(), "SELECT state FROM jobs WHERE id = '" + id + "'"), "queued");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM profile_frames"), "0");
  const std::string log_text = read_text(log());
  EXPECT_NE(log_text.find("event=shutdown signal=SIGTERM on_shutdown=requeue"), std::string::npos);
  EXPECT_NE(log_text.find("job=" + id + " state=queued reason=shutdown"), std::string::npos);
}

TEST_F(ServerTest, RefusesARemoteAddressWithoutTlsAndToken) {
  ServerProcess server({"--listen", "0.0.0.0:0", "--data-dir", data()}, log(), false);
  EXPECT_EQ(server.wait(), 2);  // bad configuration
  EXPECT_NE(read_text(log()).find("refusing to listen on non-loopback address 0.0.0.0:0"),
            std::string::npos);
}

}  // namespace
}  // namespace mesoshock::test
