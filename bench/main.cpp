// mesoshock_bench: Google Benchmark entries (solver_bench.cpp) plus a few plain modes used by
// scripts/bench_large.sh, the profile and the determinism check:
//   mesoshock_bench --run gas N STEPS THREADS [rest]
//                                                  ideal gas N x N, STEPS steps of Solver::step
//                                                  (moving everywhere; rest: the blast at rest)
//   mesoshock_bench --run powder STEPS THREADS     paper powder solver, STEPS steps, all rows
//   mesoshock_bench --run paper THREADS            run_powder, the standard paper scene
//   mesoshock_bench --run large THREADS            run_powder, 40 x 25 particles at 20 cells/d
//   mesoshock_bench --determinism                  threads 1 vs 2, bit for bit (exit 1 if not)
//   mesoshock_bench --memory-probe A B CPD         peak RSS of building an A x B particle scene
//   mesoshock_bench --dt-trace A B CPD STEPS [MATERIAL DMIN DMAX U [PHI]]
//                                                  powder scene: time step and the cell limiting it
//   mesoshock_bench --powder-json MATERIAL PHI DMIN DMAX U [CPD] [ALONG] [SEED] [FIDELITY]
//                                                  one run_powder, result JSON on stdout
//   mesoshock_bench --timestep-study               accuracy against steps of the time-step controls
// Anything else goes to Google Benchmark (--benchmark_filter=..., --benchmark_repetitions=...).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "bench_scenes.hpp"
#include "timestep_study.hpp"

namespace {

using namespace mesoshock;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Progress on stderr every 30 s of wall time (the run loop reports every 250 ms).
class StderrProgress : public RunObserver {
 public:
  void on_progress(const Progress& p) override {
    const auto now = Clock::now();
    if (printed_ && now - last_ < std::chrono::seconds(30)) return;
    printed_ = true;
    last_ = now;
    std::fprintf(stderr,
                 "progress %5.1f%%  t=%.4g us  steps=%lld  %.3g cell updates/s  eta %.0f s\n",
                 100 * p.fraction, p.time_s * 1e6, static_cast<long long>(p.steps),
                 p.cell_updates_per_s, p.eta_s);
  }

 private:
  bool printed_ = false;
  Clock::time_point last_;
};

int run_mode(int argc, char** argv) {
  const std::string what = argc > 2 ? argv[2] : "";
  auto arg = [&](int k, int def) { return argc > k ? std::atoi(argv[k]) : def; };
  if (what == "gas") {
    const int n = arg(3, 240), steps = arg(4, 50), threads = arg(5, 1);
    const bool at_rest = argc > 6 && std::string(argv[6]) == "rest";
    auto t0 = Clock::now();
    solver::Solver s = run::build_scene_solver(bench::gas_scene(
        n, threads, steps,
        at_rest ? bench::GasFlow::kBlastAtRest : bench::GasFlow::kMovingEverywhere));
    s.set_threads(threads);
    s.set_skip_quiet_rows(false);
    const double setup = since(t0);
    t0 = Clock::now();
    for (int k = 0; k < steps; ++k) s.step(1e30);
    const double wall = since(t0);
    // Share of the interior nodes in motion at the end (what the blast at rest leaves still).
    const auto& g = s.grid();
    double moving = 0;
    for (int j = 0; j <= g.ny; ++j)
      for (int i = 0; i <= g.nx; ++i)
        moving += s.nodes().u[g.n(i, j)] != 0 || s.nodes().v[g.n(i, j)] != 0;
    // FNV-1a of the final state's bits: equal checksums before and after a change of the
    // solver's code mean bit-identical results.
    std::uint64_t hash = 1469598103934665603ull;
    auto mix = [&](const std::vector<double>& q) {
      for (double x : q) {
        std::uint64_t b;
        std::memcpy(&b, &x, sizeof b);
        hash = (hash ^ b) * 1099511628211ull;
      }
    };
    mix(s.nodes().u);
    mix(s.nodes().v);
    for (const auto& sl : s.slots()) {
      mix(sl.vol);
      mix(sl.rho);
      mix(sl.e);
    }
    std::printf(
        "gas %dx%d steps=%d threads=%d setup_s=%.3f step_wall_s=%.3f cell_updates_per_s=%.4g "
        "nodes_moving=%.3f time=%.17g checksum=%016llx\n",
        n, n, steps, threads, setup, wall, s.cell_updates() / wall,
        moving / ((g.nx + 1.0) * (g.ny + 1.0)), s.time(), static_cast<unsigned long long>(hash));
    return 0;
  }
  if (what == "powder") {
    const int steps = arg(3, 200), threads = arg(4, 1);
    PowderRunConfig c = bench::paper_scene(threads);
    c.skip_quiet = false;
    auto t0 = Clock::now();
    bench::PowderBuild b = bench::build_powder_solver(c);
    const double setup = since(t0);
    t0 = Clock::now();
    for (int k = 0; k < steps; ++k) b.solver->step(b.end_time - b.solver->time());
    const double wall = since(t0);
    // Slots present per interior cell at the end (the EOS pass evaluates all of them).
    double present = 0;
    const auto& g = b.solver->grid();
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        for (const auto& sl : b.solver->slots()) present += sl.vol[g.c(i, j)] > 0;
    std::printf(
        "powder %dx%d slots=%d steps=%d threads=%d setup_s=%.3f step_wall_s=%.3f "
        "cell_updates_per_s=%.4g slots_present_per_cell=%.3f\n",
        b.nx, b.ny, b.slots, steps, threads, setup, wall, b.solver->cell_updates() / wall,
        present / (static_cast<double>(g.nx) * g.ny));
    return 0;
  }
  if (what == "paper" || what == "large") {
    const int threads = arg(3, 1);
    const PowderRunConfig c =
        what == "paper" ? bench::paper_scene(threads) : bench::large_scene(threads);
    const auto t0 = Clock::now();
    StderrProgress progress;
    const PowderRunResult r = run_powder(c, &progress, nullptr);
    nlohmann::json j = result_to_json(r);
    j["bench_total_wall_s"] = since(t0);
    j["mesh"] = {{"nx", r.final_fields.nx}, {"ny", r.final_fields.ny}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::fprintf(stderr, "--run gas|powder|paper|large ...\n");
  return 2;
}

int memory_probe(int argc, char** argv) {
  PowderRunConfig c = bench::large_scene(1);
  if (argc > 4) {
    c.particles_across = std::atoi(argv[2]);
    c.particles_along = std::atoi(argv[3]);
    c.cells_per_diameter = std::atof(argv[4]);
  }
  const std::int64_t base = bench::current_rss_bytes();
  const bool reset = bench::reset_peak_rss();
  bench::PowderBuild b = bench::build_powder_solver(c);
  // Two steps, so scratch allocated by the step is counted as well.
  for (int k = 0; k < 2; ++k) b.solver->step(b.end_time - b.solver->time());
  const std::int64_t peak = bench::peak_rss_bytes();
  const std::int64_t after = bench::current_rss_bytes();
  const std::int64_t cells = static_cast<std::int64_t>(b.nx) * b.ny;
  std::printf("cells=%lld slots=%d base_rss=%lld peak_rss=%lld solver_arrays=%zu\n",
              static_cast<long long>(cells), b.slots, static_cast<long long>(base),
              static_cast<long long>(peak), bench::solver_array_bytes(*b.solver));
  std::printf(
      "# mesh %dx%d, hwm reset %s, resident after build %lld bytes (%.0f B/cell), "
      "peak %.0f B/cell, solver arrays %.0f B/cell\n",
      b.nx, b.ny, reset ? "yes" : "no (peak includes process start)", static_cast<long long>(after),
      double(after - base) / cells, double(peak - base) / cells,
      double(bench::solver_array_bytes(*b.solver)) / cells);
  return 0;
}

// Steps a powder scene (A x B particles at CPD cells per diameter, otherwise the paper scene)
// and prints, every 100 steps and whenever the step falls below a fifth of its running
// maximum, the step size and the state of the cell that limits it (the same signal speed as
// Solver::compute_timestep: sound, shear stiffening, viscosity, cell velocity).
int dt_trace(int argc, char** argv) {
  PowderRunConfig c = bench::paper_scene(1);
  if (argc > 4) {
    c.particles_across = std::atoi(argv[2]);
    c.particles_along = std::atoi(argv[3]);
    c.cells_per_diameter = std::atof(argv[4]);
  }
  const int steps = argc > 5 ? std::atoi(argv[5]) : 3000;
  // Optional: MATERIAL D_MIN_UM D_MAX_UM U_KM_S [POROSITY].
  if (argc > 9) {
    c.material = *find_material(argv[6]);
    c.sizes = {{std::atof(argv[7]) * 1e-6, std::atof(argv[8]) * 1e-6, 1}};
    c.piston_velocity = std::atof(argv[9]) * 1e3;
  }
  if (argc > 10) c.porosity = std::atof(argv[10]);
  bench::PowderBuild b = bench::build_powder_solver(c);
  solver::Solver& s = *b.solver;
  const auto& g = s.grid();
  const double vcell = g.cell_volume(), h = std::min(g.dx, g.dy);
  std::printf("mesh %dx%d slots=%d end_time=%.4g us\n", b.nx, b.ny, b.slots, b.end_time * 1e6);
  double dt_max_seen = 0;
  int reported = 0;
  for (int k = 0; k < steps && s.time() < b.end_time; ++k) {
    const double dt = s.step(b.end_time - s.time());
    dt_max_seen = std::max(dt_max_seen, dt);
    const bool small = dt < 0.2 * dt_max_seen;
    if (k % 100 != 0 && !(small && reported < 20)) continue;
    if (small) ++reported;
    // The limiting cell, from the state the next step will see.
    const auto& cf = s.cells();
    double best = 1e300;
    int bi = -1, bj = -1;
    for (int j = 0; j < std::min(g.ny, s.active_rows()); ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t cc = g.c(i, j);
        if (cf.mass[cc] <= 0) continue;
        const double rho = cf.mass[cc] / vcell;
        const double c2 = cf.cs[cc] * cf.cs[cc] + cf.shear_speed2[cc] + 2.0 * cf.q[cc] / rho;
        double uc, vc;
        s.cell_velocity(i, j, uc, vc);
        const double speed = std::sqrt(c2) + std::sqrt(uc * uc + vc * vc);
        if (speed > 0 && h / speed < best) best = h / speed, bi = i, bj = j;
      }
    if (bi < 0) continue;
    const std::size_t cc = g.c(bi, bj);
    const double rho = cf.mass[cc] / vcell;
    double uc, vc;
    s.cell_velocity(bi, bj, uc, vc);
    std::printf(
        "step %6lld t=%.5g us dt=%.3g s (max %.3g)  limiting cell (%d,%d): rho=%.4g kg/m3 "
        "void=%.3g cs=%.4g q=%.4g Pa u=(%.4g,%.4g) m/s",
        static_cast<long long>(s.steps()), s.time() * 1e6, dt, dt_max_seen, bi, bj, rho,
        cf.void_vol[cc] / vcell, cf.cs[cc], cf.q[cc], uc, vc);
    for (std::size_t m = 0; m < s.slots().size(); ++m) {
      const auto& sl = s.slots()[m];
      if (sl.vol[cc] > 0)
        std::printf("  slot%zu: vf=%.3g rho=%.4g e=%.4g p=%.4g", m, sl.vol[cc] / vcell, sl.rho[cc],
                    sl.e[cc], sl.p[cc]);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}

// One powder run through run_powder, result as JSON on stdout:
//   --powder-json MATERIAL PHI DMIN_UM DMAX_UM U_KM_S [CPD] [ALONG] [SEED] [FIDELITY]
int powder_json(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr,
                 "usage: --powder-json MATERIAL PHI DMIN DMAX U [CPD] [ALONG] [SEED] [FIDELITY]\n");
    return 2;
  }
  PowderRunConfig c = bench::paper_scene(1);
  c.material = *find_material(argv[2]);
  c.porosity = std::atof(argv[3]);
  c.sizes = {{std::atof(argv[4]) * 1e-6, std::atof(argv[5]) * 1e-6, 1}};
  c.piston_velocity = std::atof(argv[6]) * 1e3;
  if (argc > 7) c.cells_per_diameter = std::atof(argv[7]);
  if (argc > 8) c.particles_along = std::atoi(argv[8]);
  if (argc > 9) c.seed = std::strtoull(argv[9], nullptr, 10);
  if (argc > 10) {
    const std::string f = argv[10];
    c.fidelity = f == "fast"   ? Fidelity::kFast
                 : f == "fine" ? Fidelity::kFine
                               : Fidelity::kStandard;
  }
  try {
    const PowderRunResult r = run_powder(c, nullptr, nullptr);
    std::printf("%s\n", result_to_json(r).dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run failed: %s\n", e.what());
    return 1;
  }
  return 0;
}

int determinism() {
  const auto rs = bench::run_determinism_checks(true);
  std::int64_t total = 0;
  for (const auto& r : rs) {
    std::printf("%-48s %s: %lld of %lld values differ%s%s\n", r.name.c_str(),
                r.mismatches == 0 ? "IDENTICAL" : "DIFFERENT", static_cast<long long>(r.mismatches),
                static_cast<long long>(r.values),
                r.first.empty() ? "" : ", first: ", r.first.c_str());
    if (!r.detail.empty()) std::printf("    %s\n", r.detail.c_str());
    total += r.mismatches;
  }
  return total == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {
    const std::string mode = argv[1];
    if (mode == "--run") return run_mode(argc, argv);
    if (mode == "--memory-probe") return memory_probe(argc, argv);
    if (mode == "--determinism") return determinism();
    if (mode == "--dt-trace") return dt_trace(argc, argv);
    if (mode == "--powder-json") return powder_json(argc, argv);
    if (mode == "--timestep-study") return mesoshock::bench::timestep_study();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
