#pragma once
// Scenes and helpers shared by the benchmarks and the bench program's extra modes
// (--run, --determinism, --memory-probe, --large; see main.cpp).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mesoshock/general_scene.hpp"
#include "mesoshock/run.hpp"
#include "run/scene_solver.hpp"
#include "solver/solver.hpp"
#include "solver/state_compare.hpp"

namespace mesoshock::bench {

// Single ideal gas (gamma 1.4) on the unit square, n x n cells: a cylindrical Sod-like blast
// (rho 1, p 1 inside r = 0.3; rho 0.125, p 0.1 outside), symmetry on all sides, every cell
// advanced (skip_quiet off), CFL 0.5, a fixed number of steps.
// kBlastAtRest starts at rest: over 20 steps only a ring of cells around the blast's edge moves
// (4 % of a 960^2 mesh), and cells at rest take the short paths of a zero face flux.
// kMovingEverywhere gives the gas (0.3, 0.2) outside and (-0.2, 0.1) inside, so every face
// carries volume, the work a disturbed mesh does everywhere: the throughput target is measured
// on it.
enum class GasFlow { kBlastAtRest, kMovingEverywhere };
GeneralSceneConfig gas_scene(int n, int threads, std::int64_t steps,
                             GasFlow flow = GasFlow::kMovingEverywhere);

// CloverLeaf's benchmark problem clover_bm_short, as tests/scenes/clover_bm_short.json holds it
// (in SI here: 10 x 10 mm, 960 x 960 cells, reflective walls, ideal gas gamma 1.4, rho 200
// kg/m^3 and e 1 kJ/kg but 1000 kg/m^3 and 2.5 kJ/kg in [0, 5] x [0, 2] mm, to 15.905 us),
// with n x n cells; skip_quiet as GeneralSceneConfig's.
GeneralSceneConfig clover_bm_short(int n, int threads, bool skip_quiet);

// The standard paper scene: ni-alloy-1, porosity 0.4, d in [0.74, 0.88] um, piston 750 m/s,
// 10 x 5 particles, fidelity standard (10 cells per diameter).
PowderRunConfig paper_scene(int threads);

// The large scene: 40 x 25 particles (1000) at 20 cells per diameter, otherwise as the paper.
PowderRunConfig large_scene(int threads);

// The solver run_powder() steps (run::build_powder_setup), to be stepped on its own.
struct PowderBuild {
  std::unique_ptr<solver::Solver> solver;
  double end_time = 0;  // what run_powder would use with end_time 0 (3 t_cross)
  int nx = 0, ny = 0, slots = 0;
};
PowderBuild build_powder_solver(const PowderRunConfig& c);

// Bytes held by every array of the solver (sum of the vectors' capacities).
std::size_t solver_array_bytes(const solver::Solver& s);

// Bit-for-bit comparison of the complete solver state (solver/state_compare.hpp).
using solver::compare_state;

// Number of values that differ bit for bit between two snapshots (different shapes count all).
std::int64_t compare_snapshots(const FieldSnapshot& a, const FieldSnapshot& b, std::string* first);

// Peak resident set (VmHWM) and current resident set (VmRSS) of this process, bytes.
std::int64_t peak_rss_bytes();
std::int64_t current_rss_bytes();
// Resets VmHWM to the current RSS (Linux /proc/self/clear_refs "5"); false where refused.
bool reset_peak_rss();

// The determinism checks: the same scene with 1 and 2 threads, compared bit for bit.
struct DeterminismResult {
  std::string name;
  std::int64_t mismatches = 0;  // values that differ
  std::int64_t values = 0;      // values compared
  std::string first;            // first differing array or field
  std::string detail;           // the differing scalars' values, thread 1 vs 2
};
std::vector<DeterminismResult> run_determinism_checks(bool include_paper_scene);

}  // namespace mesoshock::bench
