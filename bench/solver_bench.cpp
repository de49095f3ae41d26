// Solver throughput, memory and determinism benchmarks. Run with repetitions on a shared
// machine and read the medians:
//   mesoshock_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Figures and their reading: docs/performance.md.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "bench_scenes.hpp"

namespace mesoshock::bench {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr std::int64_t kGasSteps = 20;

// Ideal gas n x n, kGasSteps steps of Solver::step per iteration on a freshly built solver; the
// build (rasterising the scene, constructing the solver) is outside the timed region and is
// reported as setup_s. flow 1: the gas moves everywhere (the target's measure); flow 0: the
// blast starts at rest and most of the mesh is still at rest after 20 steps (the figures quoted
// before the moving variant existed).
void BM_GasStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const GasFlow flow = state.range(2) ? GasFlow::kMovingEverywhere : GasFlow::kBlastAtRest;
  const GeneralSceneConfig cfg = gas_scene(n, threads, kGasSteps, flow);
  std::optional<solver::Solver> s;
  double updates = 0, setup = 0;
  for (auto _ : state) {
    state.PauseTiming();
    s.reset();
    const auto t0 = Clock::now();
    s.emplace(run::build_scene_solver(cfg));
    s->set_threads(threads);
    s->set_skip_quiet_rows(false);
    setup += seconds_since(t0);
    state.ResumeTiming();
    for (std::int64_t k = 0; k < kGasSteps; ++k) s->step(1e30);
    benchmark::DoNotOptimize(s->time());
    updates += s->cell_updates();
  }
  s.reset();  // the timed loop has ended
  state.counters["cell_updates_per_s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["setup_s"] = benchmark::Counter(setup, benchmark::Counter::kAvgIterations);
  state.counters["cells"] = static_cast<double>(n) * n;
}
BENCHMARK(BM_GasStep)
    ->ArgNames({"n", "threads", "flow"})
    ->Args({240, 1, 1})
    ->Args({240, 2, 1})
    ->Args({960, 1, 1})
    ->Args({960, 2, 1})
    ->Args({960, 1, 0})
    ->Args({960, 2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Two threads against one, as pairs: each iteration times kGasSteps steps of the moving gas on
// one thread and on two, each on a freshly built solver, and the counter two_over_one is the
// geometric mean over the iterations of the ratio of the two step times. The two runs of a
// pair are seconds apart; the one- and two-thread rows of BM_GasStep run minutes apart, and on
// a shared machine the speed moves in between. The iterations alternate which run goes first:
// on this host a run's speed depends on the run before it (docs/performance.md). With
// repetitions, read the median of two_over_one.
void BM_GasThreadRatio(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  double log_ratio_sum = 0;
  std::int64_t pairs = 0;
  auto step_time = [&](int threads) {
    solver::Solver s =
        run::build_scene_solver(gas_scene(n, threads, kGasSteps, GasFlow::kMovingEverywhere));
    s.set_threads(threads);
    s.set_skip_quiet_rows(false);
    const auto t0 = Clock::now();
    for (std::int64_t k = 0; k < kGasSteps; ++k) s.step(1e30);
    benchmark::DoNotOptimize(s.time());
    return seconds_since(t0);
  };
  for (auto _ : state) {
    double one = 0, two = 0;
    if (pairs % 2 == 0) {
      one = step_time(1);
      two = step_time(2);
    } else {
      two = step_time(2);
      one = step_time(1);
    }
    log_ratio_sum += std::log(one / two);
    ++pairs;
  }
  state.counters["two_over_one"] =
      pairs > 0 ? std::exp(log_ratio_sum / static_cast<double>(pairs)) : 0;
  state.counters["cells"] = static_cast<double>(n) * n;
}
BENCHMARK(BM_GasThreadRatio)
    ->ArgNames({"n"})
    ->Arg(960)
    ->Iterations(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// CloverLeaf's clover_bm_short at its full 960 x 960 through run_scene (build, run, summary
// all timed), skipping quiet rows (skip 1, the default) or advancing every cell every step
// (skip 0, the work CloverLeaf does). ns_per_cell_step is the loop's wall time per cell
// update; the field summary's kinetic energy (J/m, CloverLeaf's 1.193) and the step count
// (CloverLeaf's 87) are counters. The side-by-side with CloverLeaf: docs/performance.md.
void BM_CloverBmShort(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const bool skip = state.range(1) != 0;
  const GeneralSceneConfig cfg = clover_bm_short(960, threads, skip);
  double updates = 0, loop_wall = 0, kinetic = 0, steps = 0;
  for (auto _ : state) {
    const SceneRunResult r = run_scene(cfg, nullptr, nullptr);
    updates += r.stats.cell_updates;
    loop_wall += r.stats.wall_s;
    kinetic = r.field_summary.kinetic_energy;
    steps = static_cast<double>(r.stats.steps);
  }
  state.counters["ns_per_cell_step"] = updates > 0 ? 1e9 * loop_wall / updates : 0;
  state.counters["kinetic_energy"] = kinetic;
  state.counters["steps"] = steps;
}
BENCHMARK(BM_CloverBmShort)
    ->ArgNames({"threads", "skip"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same scene through the public run_scene(): build, run, summarise and snapshot, all timed.
void BM_GasRunScene(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const GeneralSceneConfig cfg = gas_scene(n, threads, kGasSteps);
  double updates = 0, loop_wall = 0;
  for (auto _ : state) {
    const SceneRunResult r = run_scene(cfg, nullptr, nullptr);
    updates += r.stats.cell_updates;
    loop_wall += r.stats.wall_s;
  }
  state.counters["cell_updates_per_s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["loop_cell_updates_per_s"] = loop_wall > 0 ? updates / loop_wall : 0;
}
BENCHMARK(BM_GasRunScene)
    ->ArgNames({"n", "threads"})
    ->Args({240, 1})
    ->Args({960, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The standard paper scene end to end through run_powder(): packing, rasterising, the run
// (rows no wave has reached are skipped, the default) and the diagnostics.
// cell_updates_per_s is the run's own figure (stats.cell_updates / stats.wall_s, the time loop);
// e2e_cell_updates_per_s divides by the whole call.
void BM_PowderPaper(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const PowderRunConfig cfg = paper_scene(threads);
  double updates = 0, loop_wall = 0, fraction = 0, steps = 0, cells = 0, slots = 0;
  for (auto _ : state) {
    const PowderRunResult r = run_powder(cfg, nullptr, nullptr);
    updates += r.stats.cell_updates;
    loop_wall += r.stats.wall_s;
    fraction = r.stats.cells_advanced_fraction;
    steps = static_cast<double>(r.stats.steps);
    cells = static_cast<double>(r.stats.cells);
    slots = r.stats.material_slots;
  }
  const double rate = loop_wall > 0 ? updates / loop_wall : 0;
  state.counters["cell_updates_per_s"] = rate;
  state.counters["cell_updates_per_s_per_core"] = rate / threads;
  state.counters["e2e_cell_updates_per_s"] =
      benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["cells_advanced_fraction"] = fraction;
  state.counters["steps"] = steps;
  state.counters["cells"] = cells;
  state.counters["slots"] = slots;
}
BENCHMARK(BM_PowderPaper)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The paper scene's solver stepped directly, every cell advanced: the multi-material per-cell
// cost without the skipping of quiet rows (compare BM_GasStep).
void BM_PowderStep(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  constexpr int kSteps = 200;
  PowderRunConfig cfg = paper_scene(threads);
  cfg.skip_quiet = false;
  double updates = 0, slots = 0;
  for (auto _ : state) {
    state.PauseTiming();
    PowderBuild b = build_powder_solver(cfg);
    slots = b.slots;
    state.ResumeTiming();
    for (int k = 0; k < kSteps; ++k) b.solver->step(b.end_time - b.solver->time());
    updates += b.solver->cell_updates();
    state.PauseTiming();
    b.solver.reset();
    state.ResumeTiming();
  }
  state.counters["cell_updates_per_s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["slots"] = slots;
}
BENCHMARK(BM_PowderStep)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Peak resident memory of building the large powder scene's solver (40 x 25 particles at 20
// cells per diameter), per cell, measured in a fresh process (this program's --memory-probe
// mode) so that earlier benchmarks' heap does not hide or inflate it.
void BM_MemoryPerCell(benchmark::State& state) {
  double per_cell = 0, arrays_per_cell = 0, cells = 0, slots = 0, peak = 0;
  for (auto _ : state) {
    // /proc/self/exe inside the popen shell would be the shell: resolve this program first.
    char exe[4096] = {0};
    const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0) {
      state.SkipWithError("readlink /proc/self/exe failed");
      return;
    }
    char cmd[4200];
    std::snprintf(cmd, sizeof cmd, "'%s' --memory-probe 40 25 20", exe);
    FILE* p = popen(cmd, "r");
    if (!p) {
      state.SkipWithError("popen failed");
      return;
    }
    char line[512] = {0};
    double c = 0, s = 0, hwm = 0, base = 0, arrays = 0;
    while (std::fgets(line, sizeof line, p))
      std::sscanf(line, "cells=%lf slots=%lf base_rss=%lf peak_rss=%lf solver_arrays=%lf", &c, &s,
                  &base, &hwm, &arrays);
    if (pclose(p) != 0 || c <= 0) {
      state.SkipWithError("memory probe failed");
      return;
    }
    cells = c;
    slots = s;
    peak = hwm;
    per_cell = (hwm - base) / c;
    arrays_per_cell = arrays / c;
  }
  state.counters["bytes_per_cell"] = per_cell;
  state.counters["solver_array_bytes_per_cell"] = arrays_per_cell;
  state.counters["peak_rss_mib"] = peak / (1024.0 * 1024.0);
  state.counters["cells"] = cells;
  state.counters["slots"] = slots;
}
BENCHMARK(BM_MemoryPerCell)->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);

// Threads 1 and 2 on the same scene, compared bit for bit (see run_determinism_checks).
void BM_Determinism(benchmark::State& state) {
  std::vector<DeterminismResult> rs;
  for (auto _ : state) rs = run_determinism_checks(true);
  std::int64_t total = 0;
  for (std::size_t k = 0; k < rs.size(); ++k) {
    state.counters["mismatches_" + std::to_string(k)] = static_cast<double>(rs[k].mismatches);
    total += rs[k].mismatches;
  }
  state.counters["mismatches"] = static_cast<double>(total);
  std::string label;
  for (const auto& r : rs)
    if (r.mismatches > 0) label += r.name + ": first " + r.first + "; ";
  state.SetLabel(label.empty() ? "bit-identical" : label);
}
BENCHMARK(BM_Determinism)->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mesoshock::bench
