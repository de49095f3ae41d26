// mesoshock-server --executor slurm against a real one-host Slurm cluster (slurm_cluster.hpp):
// results identical to the local pool's, Slurm's requeue and scancel, a server killed and
// restarted mid-campaign, slurmd stopped mid-job, and a partition Slurm does not know. One
// process (one cluster) for all of them: the cluster takes seconds to start and its ports are
// fixed.
#include "slurm_executor.hpp"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "job_server_fixture.hpp"
#include "server_process.hpp"
#include "slurm_cluster.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::test {
namespace {

using namespace std::chrono_literals;

SlurmCluster* g_cluster = nullptr;

// The ports of the servers these tests start (the range given to the Slurm tests).
constexpr int kSlurmServerPort = 51220;
constexpr int kLocalServerPort = 51221;

// A powder bed at the fast preset (3 x 2 particles, a fraction of a second each).
v1::JobSpec fast_powder(std::uint64_t seed) {
  v1::JobSpec s;
  s.mutable_material()->set_name("ni-alloy-1");
  s.set_porosity(0.4);
  auto* d = s.add_sizes();
  d->set_d_min_um(0.74);
  d->set_d_max_um(0.88);
  s.set_velocity_km_s(0.75);
  s.set_particles_across(3);
  s.set_particles_along(2);
  s.set_fidelity(v1::FIDELITY_FAST);
  s.set_seed(seed);
  return s;
}

// A bed that runs for several seconds (16 x 8 particles at the standard preset: about 8 s on
// one core of the reference machine), long enough to act on while it runs.
v1::JobSpec long_powder(std::uint64_t seed = 1) {
  v1::JobSpec s = fast_powder(seed);
  s.set_particles_across(16);
  s.set_particles_along(8);
  s.set_fidelity(v1::FIDELITY_STANDARD);
  return s;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

class SlurmExecutorTest : public JobServerTest {
 protected:
  void SetUp() override {
    if (!g_cluster) GTEST_SKIP() << SlurmCluster::unavailable();
  }

  std::string data(const std::string& name = "slurm") const { return dir.file(name); }
  std::string db(const std::string& name = "slurm") const {
    return dir.file(name + "/mesoshock.db");
  }

  std::unique_ptr<ServerProcess> start_slurm_server(const std::string& partition = "debug",
                                                    const std::string& name = "slurm",
                                                    const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{
        "--listen",          "127.0.0.1:" + std::to_string(kSlurmServerPort),
        "--data-dir",        data(name),
        "--stats-interval",  "0",
        "--executor",        "slurm",
        "--slurm-partition", partition,
        "--slurm-poll-min",  "0.5",
        "--slurm-poll-max",  "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<ServerProcess>(args, dir.file(name + ".log"));
  }
  std::unique_ptr<ServerProcess> start_local_server() {
    return std::make_unique<ServerProcess>(
        std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(kLocalServerPort),
                                 "--data-dir", data("local"), "--stats-interval", "0", "--workers",
                                 "2"},
        dir.file("local.log"));
  }

  static v1::Job wait_end(v1::Mesoshock::Stub& stub, const std::string& id,
                          std::chrono::seconds timeout = 120s) {
    return wait_job(
        stub, id, [](const v1::Job& j) { return j.state() >= v1::JOB_STATE_SUCCEEDED; }, timeout);
  }
  // Until Slurm runs the job's batch job and the worker has reported progress.
  static v1::Job wait_running(v1::Mesoshock::Stub& stub, const std::string& id) {
    return wait_job(stub, id, [](const v1::Job& j) {
      return (j.state() == v1::JOB_STATE_RUNNING && j.progress().steps() > 0) ||
             j.state() >= v1::JOB_STATE_SUCCEEDED;
    });
  }
  // The result without what depends on where and how fast it ran.
  static v1::JobResult physics(v1::JobResult r) {
    r.mutable_stats()->clear_wall_s();
    r.mutable_stats()->clear_cell_updates_per_s();
    r.clear_hdf5_path();
    return r;
  }
  // Slurm's state of a batch job, "" once it is no longer listed.
  // Every batch job and array task id Slurm has had.
  static std::set<std::string> batch_job_ids() {
    std::set<std::string> ids;
    std::istringstream in(shell("squeue -h -a -r -t all --me -o %i").out);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) ids.insert(trimmed(line));
    }
    return ids;
  }
  static std::string slurm_state(const std::string& slurm_id) {
    return trimmed(shell("squeue -h -t all -j " + slurm_id + " -o %T").out);
  }
  // Batch jobs (array tasks one by one) Slurm has had, per name (squeue keeps ended ones for
  // MinJobAge).
  static std::map<std::string, int> batch_jobs_by_name() {
    std::map<std::string, int> n;
    std::istringstream in(shell("squeue -h -a -r -t all --me -o %j").out);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) ++n[trimmed(line)];
    }
    return n;
  }
};

// The same 20 powder specs through Slurm and through the local pool: every number of the result
// and every profile frame identical to the bit (the same engine code on the same machine is
// deterministic; only the wall time and the rate differ), and every job has its own Slurm id,
// in its Job message and in the jobs table.
TEST_F(SlurmExecutorTest, ResultsThroughSlurmAreIdenticalToTheLocalPool) {
  constexpr int kJobs = 20;
  auto slurm = start_slurm_server();
  auto local = start_local_server();
  auto ss = slurm->stub();
  auto ls = local->stub();
  std::vector<std::string> sid, lid;
  for (int i = 0; i < kJobs; ++i) {
    sid.push_back(submit(*ss, fast_powder(100 + i)).id());
    lid.push_back(submit(*ls, fast_powder(100 + i)).id());
  }
  std::set<std::string> slurm_ids;
  for (int i = 0; i < kJobs; ++i) {
    const v1::Job a = wait_end(*ss, sid[i]);
    const v1::Job b = wait_end(*ls, lid[i]);
    ASSERT_EQ(a.state(), v1::JOB_STATE_SUCCEEDED) << a.error();
    ASSERT_EQ(b.state(), v1::JOB_STATE_SUCCEEDED) << b.error();
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(physics(a.result()),
                                                                   physics(b.result())))
        << "seed " << 100 + i << "\nslurm: " << physics(a.result()).ShortDebugString()
        << "\nlocal: " << physics(b.result()).ShortDebugString();
    const auto fa = profiles(*ss, sid[i]);
    const auto fb = profiles(*ls, lid[i]);
    ASSERT_EQ(fa.size(), fb.size());
    ASSERT_GT(fa.size(), 0u);
    for (size_t k = 0; k < fa.size(); ++k) {
      EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(fa[k], fb[k]))
          << "frame " << k << " of seed " << 100 + i;
    }
    EXPECT_FALSE(a.slurm_job_id().empty());
    EXPECT_TRUE(b.slurm_job_id().empty());  // the local pool has none
    EXPECT_EQ(sql(db(), "SELECT slurm_job_id FROM jobs WHERE id = '" + sid[i] + "'"),
              a.slurm_job_id());
    slurm_ids.insert(a.slurm_job_id());
    // The fields file came back through the shared data directory.
    EXPECT_TRUE(std::filesystem::exists(a.result().hdf5_path())) << a.result().hdf5_path();
  }
  EXPECT_EQ(slurm_ids.size(), static_cast<size_t>(kJobs));
  // Submitted in a burst, they went in as job arrays (ids ARRAY_TASK): fewer sbatch calls than
  // jobs.
  std::set<std::string> submissions;
  for (const auto& s : slurm_ids) submissions.insert(s.substr(0, s.find('_')));
  EXPECT_LT(submissions.size(), static_cast<size_t>(kJobs));
}

// scontrol requeue of a running batch job: Slurm runs it again under the same id; the job is
// counted once (one row, one success, one Slurm id), its frames are those of one run only.
TEST_F(SlurmExecutorTest, ARequeuedBatchJobIsCountedOnceWithOneResult) {
  auto server = start_slurm_server();
  auto stub = server->stub();
  const std::string id = submit(*stub, long_powder()).id();
  const v1::Job running = wait_running(*stub, id);
  ASSERT_EQ(running.state(), v1::JOB_STATE_RUNNING);
  const std::string slurm_id = running.slurm_job_id();
  ASSERT_FALSE(slurm_id.empty());
  ASSERT_EQ(shell("scontrol requeue " + slurm_id).code, 0);
  // Slurm holds a requeued job back for a while (BeginTime); let it start again now.
  wait_job(
      *stub, id, [&](const v1::Job&) { return slurm_state(slurm_id) == "PENDING"; }, 30s);
  shell("scontrol update JobId=" + slurm_id + " StartTime=now");
  const v1::Job done = wait_end(*stub, id);
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.error();
  EXPECT_EQ(done.slurm_job_id(), slurm_id);  // the same batch job, not a second submission
  EXPECT_EQ(batch_jobs_by_name()["ms-" + id], 1);
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs"), "1");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM job_events WHERE job_id = '" + id +
                          "' AND state = 'succeeded'"),
            "1");
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM job_events WHERE job_id = '" + id +
                          "' AND message LIKE 'Slurm requeued batch job%'"),
            "1");
  // Frames of one run: as many as the spec's frames, numbered from 0 without a gap.
  const auto frames = profiles(*stub, id);
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM profile_frames WHERE job_id = '" + id + "'"),
            std::to_string(frames.size()));
  EXPECT_EQ(sql(db(), "SELECT MAX(seq) + 1 FROM profile_frames WHERE job_id = '" + id + "'"),
            std::to_string(frames.size()));
  for (size_t k = 1; k < frames.size(); ++k) {
    EXPECT_GT(frames[k].time_us(), frames[k - 1].time_us()) << "frame " << k;
  }
}

// mesoshock cancel of a running job: the batch job leaves squeue's pending and running ones
// (scancel), and the job is cancelled.
TEST_F(SlurmExecutorTest, CancelOfARunningJobCancelsItsBatchJob) {
  auto server = start_slurm_server();
  auto stub = server->stub();
  const std::string id = submit(*stub, long_powder(2)).id();
  const v1::Job running = wait_running(*stub, id);
  ASSERT_EQ(running.state(), v1::JOB_STATE_RUNNING);
  const std::string slurm_id = running.slurm_job_id();
  ASSERT_EQ(slurm_state(slurm_id), "RUNNING");
  const CliRun c = cli("cancel " + id + " --server " + server->address(), dir.file("cli.err"));
  EXPECT_EQ(c.code, 0) << read_text(dir.file("cli.err"));
  EXPECT_EQ(get(*stub, id).state(), v1::JOB_STATE_CANCELLED);
  // Gone from the pending and running batch jobs within seconds (scancel is asynchronous).
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline &&
         !trimmed(shell("squeue -h -t PD,R,CG -j " + slurm_id).out).empty()) {
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(trimmed(shell("squeue -h -t PD,R,CG -j " + slurm_id).out), "");
  EXPECT_EQ(slurm_state(slurm_id), "CANCELLED");
}

// The server SIGKILLed while a campaign runs in Slurm, then started again on the same data:
// it re-attaches to its batch jobs by their ids; every job succeeds once and Slurm has had
// exactly one batch job per job.
TEST_F(SlurmExecutorTest, AServerKilledMidCampaignLosesNothingAndSubmitsNothingTwice) {
  constexpr int kJobs = 6;
  std::vector<std::string> ids;
  const std::set<std::string> before = batch_job_ids();
  {
    auto server = start_slurm_server();
    auto stub = server->stub();
    for (int i = 0; i < kJobs; ++i) {
      v1::JobSpec s = long_powder(200 + i);
      s.set_particles_across(8);  // about 2 s each
      s.set_particles_along(4);
      ids.push_back(submit(*stub, s).id());
    }
    wait_running(*stub, ids.front());
    server->signal(SIGKILL);
    EXPECT_EQ(server->wait(), 128 + SIGKILL);
  }
  auto server = start_slurm_server();
  auto stub = server->stub();
  for (const auto& id : ids) {
    const v1::Job j = wait_end(*stub, id);
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << id << ": " << j.error();
    EXPECT_FALSE(j.slurm_job_id().empty());
  }
  // Slurm has had exactly one batch job (or array task) per job since the test began, and
  // they are the ones the jobs table names.
  std::set<std::string> added;
  for (const auto& b : batch_job_ids()) {
    if (!before.count(b)) added.insert(b);
  }
  std::set<std::string> recorded;
  for (const auto& id : ids) {
    recorded.insert(sql(db(), "SELECT slurm_job_id FROM jobs WHERE id = '" + id + "'"));
  }
  EXPECT_EQ(added, recorded);
  EXPECT_EQ(added.size(), static_cast<size_t>(kJobs));
  EXPECT_EQ(sql(db(), "SELECT COUNT(*) FROM jobs WHERE state = 'succeeded'"),
            std::to_string(kJobs));
}

// A batch job whose worker is killed ends FAILED without a result, and the job is submitted
// again; with at most one retry, the second such end fails it. The server is SIGKILLed
// between the two: the restarted one must still count the first batch job (and its node), or
// it would submit a third.
TEST_F(SlurmExecutorTest, ARestartedServerKeepsTheRetriesAndTheNodesFailedOn) {
  const std::vector<std::string> one_retry{"--slurm-max-retries", "1"};
  std::string id, first;
  {
    auto server = start_slurm_server("debug", "slurm", one_retry);
    auto stub = server->stub();
    // Both of its batch jobs are killed a few seconds in, so it may be as long as it likes:
    // 32 x 24 particles at standard run for 30 s or more, never ending before the kill even on
    // an idle machine (16 x 8 took 4 s there).
    v1::JobSpec spec = long_powder(7);
    spec.set_particles_across(32);
    spec.set_particles_along(24);
    id = submit(*stub, spec).id();
    first = wait_running(*stub, id).slurm_job_id();
    ASSERT_FALSE(first.empty());
    // A poll of squeue (every 2 s at most) has seen it RUNNING on its node by then.
    std::this_thread::sleep_for(3s);
    // SIGKILL to the batch step, which is the worker (job.sh execs it): no result, no error.
    {
      const ShellResult k = shell("scancel --batch --signal=KILL " + first);
      ASSERT_EQ(k.code, 0) << k.out;
    }
    const v1::Job again = wait_job(*stub, id, [&](const v1::Job& j) {
      return (!j.slurm_job_id().empty() && j.slurm_job_id() != first) ||
             j.state() >= v1::JOB_STATE_SUCCEEDED;
    });
    ASSERT_EQ(again.state(), v1::JOB_STATE_RUNNING) << again.error();
    server->signal(SIGKILL);
    EXPECT_EQ(server->wait(), 128 + SIGKILL);
  }
  // What the restarted server reads back: two batch jobs, the first failed on the one node.
  EXPECT_EQ(sql(db(), "SELECT slurm_submissions FROM jobs WHERE id = '" + id + "'"), "2");
  EXPECT_EQ(sql(db(), "SELECT node || ':' || failures FROM slurm_node_failures WHERE job_id = '" +
                          id + "'"),
            "localhost:1");
  auto server = start_slurm_server("debug", "slurm", one_retry);
  auto stub = server->stub();
  const v1::Job running = wait_running(*stub, id);
  ASSERT_EQ(running.state(), v1::JOB_STATE_RUNNING) << running.error();
  const std::string second = running.slurm_job_id();
  ASSERT_NE(second, first);
  std::this_thread::sleep_for(3s);
  {
    const ShellResult k = shell("scancel --batch --signal=KILL " + second);
    ASSERT_EQ(k.code, 0) << k.out;
  }
  const v1::Job done = wait_end(*stub, id);
  ASSERT_EQ(done.state(), v1::JOB_STATE_FAILED);
  // Both batch jobs named, in order, and no third submitted.
  EXPECT_NE(done.error().find("no result after 2 batch jobs (" + first), std::string::npos)
      << done.error();
  EXPECT_NE(done.error().find(second), std::string::npos) << done.error();
  EXPECT_EQ(batch_jobs_by_name()["ms-" + id], 2);
}

// The test cluster keeps no accounting (no slurmdbd, as many small clusters): sacct refuses in
// the words the server reads as "no accounting here", so it falls back to scontrol show job
// and does not ask sacct again.
TEST_F(SlurmExecutorTest, WithoutAccountingSacctSaysSoInTheWordsTheServerReads) {
  const ShellResult r = shell("sacct -n -P -X -o JobID");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_TRUE(service::sacct_accounting_absent(r.out)) << r.out;
}

// slurmd stopped while a job runs and started again: the job ends (succeeded, or failed with
// a reason), never left running.
TEST_F(SlurmExecutorTest, SlurmdStoppedMidJobNeverLeavesTheJobRunning) {
  auto server = start_slurm_server();
  auto stub = server->stub();
  const std::string id = submit(*stub, long_powder(3)).id();
  ASSERT_EQ(wait_running(*stub, id).state(), v1::JOB_STATE_RUNNING);
  g_cluster->stop_slurmd();
  std::this_thread::sleep_for(3s);
  // The server keeps serving meanwhile.
  EXPECT_EQ(health_status(server->channel()), 1);
  g_cluster->start_slurmd();
  const v1::Job j = wait_end(*stub, id, 150s);
  ASSERT_GE(j.state(), v1::JOB_STATE_SUCCEEDED) << "still " << v1::JobState_Name(j.state());
  if (j.state() != v1::JOB_STATE_SUCCEEDED) {
    EXPECT_FALSE(j.error().empty());
  } else {
    EXPECT_TRUE(j.has_result());
  }
}

// A partition Slurm does not know: the server starts and serves; the job fails with sbatch's
// own message; later calls are answered.
TEST_F(SlurmExecutorTest, ABadPartitionFailsTheJobWithSlurmsMessage) {
  auto server = start_slurm_server("no-such-partition", "badpart");
  auto stub = server->stub();
  const std::string id = submit(*stub, fast_powder(1)).id();
  const v1::Job j = wait_end(*stub, id, 30s);
  EXPECT_EQ(j.state(), v1::JOB_STATE_FAILED);
  // sbatch's words for it (Slurm 22.05: "invalid partition specified: no-such-partition").
  EXPECT_NE(j.error().find("nvalid partition"), std::string::npos) << j.error();
  EXPECT_EQ(health_status(server->channel()), 1);
  v1::ListMaterialsRequest req;
  v1::ListMaterialsResponse resp;
  auto ctx = context();
  EXPECT_TRUE(stub->ListMaterials(ctx.get(), req, &resp).ok());
  EXPECT_GT(resp.materials_size(), 0);
}

// The controller down: sbatch cannot reach it, so the job stays queued (with the reason in its
// events) and the server keeps serving; once the controller is back the job runs and succeeds.
TEST_F(SlurmExecutorTest, WithTheControllerDownJobsStayQueuedAndRunWhenItIsBack) {
  auto server = start_slurm_server();
  auto stub = server->stub();
  g_cluster->stop_slurmctld();
  const std::string id = submit(*stub, fast_powder(7)).id();
  const std::string requeued = "SELECT COUNT(*) FROM job_events WHERE job_id = '" + id +
                               "' AND message LIKE 'queued again: Slurm did not take the job%'";
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (std::chrono::steady_clock::now() < deadline && sql(db(), requeued) == "0") {
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_NE(sql(db(), requeued), "0");
  const v1::Job waiting = get(*stub, id);
  EXPECT_NE(waiting.state(), v1::JOB_STATE_FAILED) << waiting.error();
  EXPECT_TRUE(waiting.error().empty()) << waiting.error();
  EXPECT_EQ(health_status(server->channel()), 1);
  g_cluster->start_slurmctld();
  const v1::Job j = wait_end(*stub, id, 150s);
  EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.error();
  EXPECT_FALSE(j.slurm_job_id().empty());
}

}  // namespace
}  // namespace mesoshock::test

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  std::unique_ptr<mesoshock::test::SlurmCluster> cluster;
  const std::string why = mesoshock::test::SlurmCluster::unavailable();
  if (why.empty()) {
    cluster = std::make_unique<mesoshock::test::SlurmCluster>();
    mesoshock::test::g_cluster = cluster.get();
  } else {
    std::fprintf(stderr, "Slurm tests skipped: %s\n", why.c_str());
  }
  const int rc = RUN_ALL_TESTS();
  mesoshock::test::g_cluster = nullptr;
  cluster.reset();
  return rc;
}
