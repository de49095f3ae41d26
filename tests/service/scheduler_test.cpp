// The scheduler in-process, over a real store in a temporary directory: identical specs in
// flight run once (the others join and take the same result), a cancelled leader hands its
// followers on, and every spec's cost is estimated and bounded before it is queued.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>

#include "cost_estimate.hpp"
#include "log.hpp"
#include "queue.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::service {
namespace {

using namespace std::chrono_literals;
using test::TempDir;
using test::tiny_powder;

// A slab of stainless steel (Table 1) at 1 km/s: one column of cells; 1000 cells take about a
// second, long enough to hold the only worker while the test submits.
v1::JobSpec slab(int cells) {
  v1::JobSpec s;
  s.mutable_material()->set_name("stainless-steel");
  s.set_slab(true);
  s.set_cells(cells);
  s.set_velocity_km_s(1.0);
  return s;
}

class SchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override { set_log_enabled(false); }
  void TearDown() override { set_log_enabled(true); }

  TempDir dir;
  Store store{dir.file("jobs.db")};

  SchedulerOptions options(int workers = 1) {
    SchedulerOptions o;
    o.workers = workers;
    o.data_dir = dir.file("data");
    o.write_hdf5 = false;
    o.progress_interval_s = 0.05;
    o.min_free_bytes = 0;  // the temporary directory's disk is not under test here
    return o;
  }

  JobRecord wait_terminal(const std::string& id, std::chrono::seconds timeout = 120s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      auto r = store.get(id);
      if (r && is_terminal(r->state)) return *r;
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << id << " did not finish";
        return r.value_or(JobRecord{});
      }
      std::this_thread::sleep_for(20ms);
    }
  }
  // Times the job was started (its 'running' events).
  // Runs of its own: its "started" events (a joined job's row goes to running with its
  // leader's start, under another message, and runs nothing).
  int runs(const std::string& id) {
    int n = 0;
    for (const auto& e : store.events(id))
      n += e.state == JobState::kRunning && e.message == "started";
    return n;
  }
};

// The case: 2 x 50 concurrent identical submissions while the first is in flight. One
// runs; 99 join it (each with its own id) and take exactly its result.
TEST_F(SchedulerTest, IdenticalSpecsSubmittedInFlightRunOnce) {
  Scheduler sched(store, options(1));
  sched.start();
  const std::string blocker = sched.submit(slab(1000)).id;  // holds the only worker
  std::vector<std::string> ids(100);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 50; ++k)
        ids[static_cast<size_t>(t * 50 + k)] = sched.submit(tiny_powder(7)).id;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), 100u);  // 100 jobs of their own
  // The first submission is the leader; every later one joined it while it was in flight (or,
  // had it already finished, was answered from its stored result).
  const std::string leader = store.get(ids[0])->seq < store.get(ids[50])->seq ? ids[0] : ids[50];
  int joined = 0;
  for (const auto& id : ids) joined += store.get(id)->joined_to == leader;
  EXPECT_GE(joined, 90);  // the blocker holds the worker for about a second: nearly all join

  const JobRecord lead = wait_terminal(leader);
  ASSERT_EQ(lead.state, JobState::kSucceeded) << lead.error;
  int total_runs = 0;
  for (const auto& id : ids) {
    const JobRecord r = wait_terminal(id);
    ASSERT_EQ(r.state, JobState::kSucceeded) << id << ": " << r.error;
    total_runs += runs(id);
    // The same result to the bit: it is the leader's, copied.
    EXPECT_EQ(r.result.e_mkin_kj_kg(), lead.result.e_mkin_kj_kg()) << id;
    EXPECT_EQ(r.result.stats().steps(), lead.result.stats().steps()) << id;
    EXPECT_EQ(store.frames(id).size(), store.frames(leader).size()) << id;
    if (id != leader) {
      EXPECT_TRUE(r.from_cache) << id;
      EXPECT_EQ(r.cached_from, leader) << id;
    }
  }
  EXPECT_EQ(total_runs, 1);  // 100 submissions, one run
  EXPECT_EQ(wait_terminal(blocker).state, JobState::kSucceeded);
  // A fresh spec asks for its own run even with an identical one in flight.
  const std::string a = sched.submit(slab(1200)).id;
  v1::JobSpec fresh = slab(1200);
  fresh.set_fresh(true);
  const JobRecord f = sched.submit(fresh);
  EXPECT_EQ(f.joined_to, "");
  EXPECT_EQ(store.get(a)->joined_to, "");
  wait_terminal(a);
  wait_terminal(f.id);
  EXPECT_EQ(runs(f.id), 1);
  sched.shutdown(ShutdownMode::kRequeue);
}

// Cancelling the job others joined cancels only it: the oldest follower runs, the rest join
// that one and take its result.
TEST_F(SchedulerTest, CancellingTheLeaderLetsTheJobsThatJoinedItRun) {
  Scheduler sched(store, options(1));
  sched.start();
  const std::string blocker = sched.submit(slab(1000)).id;
  const std::string a = sched.submit(tiny_powder(3)).id;
  const std::string b = sched.submit(tiny_powder(3)).id;
  const std::string c = sched.submit(tiny_powder(3)).id;
  EXPECT_EQ(store.get(b)->joined_to, a);
  EXPECT_EQ(store.get(c)->joined_to, a);
  ASSERT_EQ(sched.cancel(a)->state, JobState::kCancelled);
  EXPECT_EQ(store.get(b)->joined_to, "");
  EXPECT_EQ(store.get(c)->joined_to, b);
  const JobRecord rb = wait_terminal(b);
  const JobRecord rc = wait_terminal(c);
  EXPECT_EQ(rb.state, JobState::kSucceeded) << rb.error;
  EXPECT_EQ(rc.state, JobState::kSucceeded) << rc.error;
  EXPECT_EQ(runs(a), 0);
  EXPECT_EQ(runs(b), 1);
  EXPECT_EQ(runs(c), 0);
  EXPECT_EQ(rc.cached_from, b);
  EXPECT_EQ(rc.result.e_mkin_kj_kg(), rb.result.e_mkin_kj_kg());
  // A joined job cancelled alone leaves its leader be.
  const std::string d = sched.submit(slab(1100)).id;
  const std::string e = sched.submit(slab(1100)).id;
  EXPECT_EQ(store.get(e)->joined_to, d);
  EXPECT_EQ(sched.cancel(e)->state, JobState::kCancelled);
  EXPECT_EQ(wait_terminal(d).state, JobState::kSucceeded);
  EXPECT_EQ(store.get(e)->state, JobState::kCancelled);
  wait_terminal(blocker);
  sched.shutdown(ShutdownMode::kRequeue);
}

// Joined jobs survive a restart: they wait for their leader again and take its result.
TEST_F(SchedulerTest, JoinedJobsWaitForTheirLeaderAcrossARestart) {
  std::string a, b;
  {
    SchedulerOptions o = options(1);
    o.paused = true;  // accept and store, start none
    Scheduler sched(store, o);
    sched.start();
    a = sched.submit(tiny_powder(5)).id;
    b = sched.submit(tiny_powder(5)).id;
    sched.shutdown(ShutdownMode::kRequeue);
  }
  EXPECT_EQ(store.get(b)->joined_to, a);
  Scheduler sched(store, options(1));
  sched.start();
  const JobRecord rb = wait_terminal(b);
  EXPECT_EQ(rb.state, JobState::kSucceeded) << rb.error;
  EXPECT_EQ(rb.cached_from, a);
  EXPECT_EQ(runs(b), 0);
  sched.shutdown(ShutdownMode::kRequeue);
}

// The case: end_time_us 1e6 on a default powder bed. Refused before anything is stored,
// RESOURCE_EXHAUSTED (kTooLarge), with the estimate, its factors and the limit in the message.
// A result the store refuses for a reason other than a full disk (here a column the file lacks)
// would be refused again on every rerun: the job fails once, with the reason, and the worker
// goes on to the next job instead of running this one again and again.
TEST_F(SchedulerTest, AResultTheStoreRefusesFailsTheJobOnceWithTheReason) {
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(dir.file("jobs.db").c_str(), &raw), SQLITE_OK);
    char* err = nullptr;
    const int rc = sqlite3_exec(raw, "ALTER TABLE jobs DROP COLUMN e_int_per_mass_kj_kg", nullptr,
                                nullptr, &err);
    const std::string why = err ? err : "";
    sqlite3_free(err);
    sqlite3_close(raw);
    ASSERT_EQ(rc, SQLITE_OK) << why;
  }
  Scheduler sched(store, options(1));
  sched.start();
  const std::string a = sched.submit(slab(200)).id;
  const std::string b = sched.submit(slab(240)).id;
  const JobRecord ra = wait_terminal(a, 60s);
  EXPECT_EQ(ra.state, JobState::kFailed);
  EXPECT_NE(ra.error.find("could not be recorded"), std::string::npos) << ra.error;
  EXPECT_NE(ra.error.find("e_int_per_mass_kj_kg"), std::string::npos) << ra.error;
  EXPECT_EQ(runs(a), 1);
  // The worker took the next job: it ends the same way, after one run.
  EXPECT_EQ(wait_terminal(b, 60s).state, JobState::kFailed);
  EXPECT_EQ(runs(b), 1);
  sched.shutdown(ShutdownMode::kRequeue);
}

TEST_F(SchedulerTest, ASpecAboveTheCostLimitIsRefusedWithItsEstimate) {
  SchedulerOptions o = options(1);
  o.max_cell_updates = 2e11;
  Scheduler sched(store, o);
  sched.start();
  v1::JobSpec huge = tiny_powder(1);
  huge.set_particles_across(10);
  huge.set_particles_along(5);
  huge.set_cells_per_diameter(0);
  huge.set_end_time_us(1e6);
  try {
    sched.submit(huge);
    FAIL() << "a spec of 1e6 us must be refused";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.kind(), SpecError::Kind::kTooLarge);
    EXPECT_EQ(e.field(), "end_time_us");
    const std::string m = e.what();
    const CostEstimate est = estimate_cost(spec_to_engine(huge));
    EXPECT_NE(m.find("estimated cost of " + format_number(est.cell_updates) + " cell updates"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("limit of 2e+11 cell updates per job (--max-cell-updates)"), std::string::npos)
        << m;
  }
  EXPECT_EQ(store.count_by_state()[JobState::kQueued], 0);
  // An ordinary spec passes and carries its estimate in its row.
  const JobRecord ok = sched.submit(tiny_powder(1));
  const CostEstimate est = estimate_cost(spec_to_engine(tiny_powder(1)));
  EXPECT_GT(est.cell_updates, 0);
  EXPECT_EQ(store.get(ok.id)->estimated_cell_updates, est.cell_updates);
  sched.shutdown(ShutdownMode::kRequeue);
}

// The estimate against the runs themselves: cells x steps of a powder bed, a slab and a scene
// within a factor of 2 of the run's own cells x steps. The estimate is meant to bound a run's
// cost to within a small factor, not to predict it; 2 is that factor (the CFL step follows the
// fastest signal of the moment, which the estimate takes from the Hugoniot, eq 12).
TEST_F(SchedulerTest, TheEstimateIsWithinAFactorOfTwoOfTheRun) {
  Scheduler sched(store, options(2));
  sched.start();
  v1::JobSpec bed = tiny_powder(2);
  bed.set_particles_across(4);
  bed.set_particles_along(2);
  bed.set_cells_per_diameter(8);
  v1::JobSpec scene;
  {
    auto* s = scene.mutable_scene();
    s->set_width_um(100);
    s->set_height_um(400);
    s->set_cells_x(10);
    s->set_cells_y(40);
    s->add_materials()->set_name("ni-alloy-1-fluid");
    auto* bg = s->mutable_background();
    bg->set_material(0);
    bg->set_density_g_cc(8.26);
    s->set_piston_velocity_km_s(1.0);
    s->set_bottom(v1::BOUNDARY_PISTON);
    s->set_end_time_us(0.02);
  }
  for (const v1::JobSpec& spec : {bed, slab(400), scene}) {
    const CostEstimate est = estimate_cost(spec_to_engine(spec));
    const JobRecord r = wait_terminal(sched.submit(spec).id);
    ASSERT_EQ(r.state, JobState::kSucceeded) << r.error;
    const double actual = static_cast<double>(r.result.stats().cells()) *
                          static_cast<double>(r.result.stats().steps());
    EXPECT_GT(est.cell_updates, actual / 2) << spec_to_json(spec);
    EXPECT_LT(est.cell_updates, actual * 2) << spec_to_json(spec);
  }
  sched.shutdown(ShutdownMode::kRequeue);
}

}  // namespace
}  // namespace mesoshock::service
