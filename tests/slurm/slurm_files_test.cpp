// The parts of the Slurm executor that need no cluster: the run directory's files (an events
// file read while it is being appended to, atomic writes), the derived limits and the reading
// of sbatch's failures.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cost_estimate.hpp"
#include "job_files.hpp"
#include "slurm_executor.hpp"
#include "temp_dir.hpp"

namespace mesoshock::service {
namespace {

using test::TempDir;

v1::WatchEvent progress_event(std::int64_t steps) {
  v1::WatchEvent ev;
  ev.mutable_progress()->set_steps(steps);
  return ev;
}

// A reader takes complete records only: a record cut short (the worker mid-write) is left for
// the next read, then read once, with nothing repeated or lost.
TEST(SlurmFilesTest, EventsAreReadWholeAndOnce) {
  TempDir dir;
  const std::string path = dir.file("events.0.bin");
  EventWriter w(path);
  EventTailer t(path);
  EXPECT_TRUE(t.read_new().empty());
  w.write(progress_event(1));
  w.write(progress_event(2));
  auto got = t.read_new();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].progress().steps(), 2);
  // Half of a third record, as a reader on another node may see it.
  std::string bytes;
  progress_event(3).SerializeToString(&bytes);
  {
    std::ofstream out(path, std::ios::binary | std::ios::app);
    const char len[4] = {static_cast<char>(bytes.size()), 0, 0, 0};
    out.write(len, 4);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  EXPECT_TRUE(t.read_new().empty());
  {
    std::ofstream out(path, std::ios::binary | std::ios::app);
    out.write(bytes.data() + bytes.size() / 2,
              static_cast<std::streamsize>(bytes.size() - bytes.size() / 2));
  }
  got = t.read_new();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].progress().steps(), 3);
  EXPECT_TRUE(t.read_new().empty());
}

TEST(SlurmFilesTest, RunDirectoryNamesAndAtomicWrites) {
  TempDir dir;
  const JobFiles f = job_files_of_run_dir(dir.file("jobs/j-abc.run"));
  EXPECT_EQ(f.id, "j-abc");
  EXPECT_EQ(f.fields(), dir.file("jobs/j-abc.h5"));
  EXPECT_THROW(job_files_of_run_dir(dir.file("jobs/j-abc")), std::invalid_argument);
  std::filesystem::create_directories(f.run_dir());
  EXPECT_EQ(latest_events_run(f), -1);
  EventWriter(f.events(0));
  EventWriter(f.events(2));
  EXPECT_EQ(latest_events_run(f), 2);
  EXPECT_FALSE(read_whole_file(f.result()));
  write_file_atomically(f.result(), "bytes");
  EXPECT_EQ(read_whole_file(f.result()).value_or(""), "bytes");
  EXPECT_FALSE(std::filesystem::exists(f.result() + ".tmp"));  // renamed, nothing left over
}

// Time: 1 min of start-up plus margin x cell updates / (5e5 per core-second), in whole
// minutes; memory: 256 MiB + 2 KiB per cell. Overrides replace them.
TEST(SlurmFilesTest, LimitsFromTheCostEstimate) {
  EngineJob job;
  job.kind = EngineJob::Kind::kPowder;
  job.powder.threads = 2;
  CostEstimate cost;
  cost.cells = 1.0e5;
  cost.cell_updates = 6.0e9;  // 6e9 / 5e5 / 2 cpus = 6000 s = 100 min; x 3 = 300 min
  SlurmOptions o;
  SlurmLimits l = slurm_limits(job, cost, o);
  EXPECT_EQ(l.cpus, 2);
  EXPECT_EQ(l.minutes, 301);
  EXPECT_EQ(l.mem_mb, 256 + 196);  // 2 x 1024 x 1e5 bytes = 195.3 MiB, rounded up
  o.time_limit_min = 30;
  o.mem_mb = 4000;
  l = slurm_limits(job, cost, o);
  EXPECT_EQ(l.minutes, 30);
  EXPECT_EQ(l.mem_mb, 4000);
}

// The controller out of reach is waited for; a refusal of the job is final.
TEST(SlurmFilesTest, UnreachableControllerIsToldFromARefusal) {
  EXPECT_TRUE(slurm_unreachable_message(
      "sbatch: error: Batch job submission failed: Unable to contact slurm controller "
      "(connect failure)"));
  EXPECT_TRUE(slurm_unreachable_message("squeue: error: Socket timed out on send/recv operation"));
  EXPECT_FALSE(slurm_unreachable_message(
      "sbatch: error: invalid partition specified: gpu\nsbatch: error: Batch job submission "
      "failed: Invalid partition name specified"));
  EXPECT_FALSE(slurm_unreachable_message(
      "sbatch: error: Batch job submission failed: Invalid account or account/partition "
      "combination specified"));
}

// sacct -n -P -X -j ID -o JobID,State,ExitCode,NodeList,Reason as Slurm 22.05 prints it: the
// line of the id asked for (an array's task by its own id), the first word of the state, the
// exit code as exit:signal; placeholders are no node and no reason.
TEST(SlurmFilesTest, SacctGivesTheFinalStateExitCodeAndNode) {
  const std::string out =
      "4100|OUT_OF_MEMORY|0:125|node7|None\n"
      "4101_3|CANCELLED by 0|0:15|node2|None\n"
      "4102|NODE_FAIL|1:0|node[1-2]|NodeDown\n"
      "4103|PENDING|0:0|None assigned|Priority\n";
  const auto oom = parse_sacct(out, "4100");
  ASSERT_TRUE(oom);
  EXPECT_EQ(oom->state, "OUT_OF_MEMORY");
  EXPECT_EQ(oom->exit_code, "0:125");
  EXPECT_EQ(oom->node, "node7");
  EXPECT_EQ(oom->reason, "");
  const auto task = parse_sacct(out, "4101_3");
  ASSERT_TRUE(task);
  EXPECT_EQ(task->state, "CANCELLED");
  const auto fail = parse_sacct(out, "4102");
  ASSERT_TRUE(fail);
  EXPECT_EQ(fail->state, "NODE_FAIL");
  EXPECT_EQ(fail->reason, "NodeDown");
  EXPECT_EQ(parse_sacct(out, "4103")->node, "");
  EXPECT_FALSE(parse_sacct(out, "41"));  // a prefix of an id is not that id
  EXPECT_FALSE(parse_sacct("", "4100"));
  // The words of a cluster without slurmdbd (checked against the real one in slurm_executor_test).
  EXPECT_TRUE(sacct_accounting_absent("sacct: error: Slurm accounting storage is disabled"));
  EXPECT_FALSE(sacct_accounting_absent("sacct: error: Problem talking to the database"));
}

}  // namespace
}  // namespace mesoshock::service
