#include "bench_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mesoshock/material.hpp"
#include "mesoshock/scene.hpp"
#include "mesoshock/theory.hpp"
#include "run/fidelity.hpp"
#include "run/powder_setup.hpp"

namespace mesoshock::bench {

GeneralSceneConfig gas_scene(int n, int threads, std::int64_t steps, GasFlow flow) {
  GeneralSceneConfig c;
  c.width = c.height = 1.0;
  c.nx = c.ny = n;
  c.materials = {ideal_gas(1.4)};
  // p = (gamma - 1) rho e: 0.4 * 0.125 * 2 = 0.1 outside, 0.4 * 1 * 2.5 = 1 inside.
  c.background = RegionState{0, 0.125, 2.0, 0, 0};
  SceneShape blast;
  blast.kind = SceneShape::Kind::kDisk;
  blast.cx = blast.cy = 0.5;
  blast.r = 0.3;
  blast.state = RegionState{0, 1.0, 2.5, 0, 0};
  if (flow == GasFlow::kMovingEverywhere) {
    // Sound speed sqrt(1.4 p / rho): 1.06 outside, 1.18 inside; these velocities are
    // Mach 0.2-0.35, so every face sweeps volume from the first step on.
    c.background.vx = 0.3;
    c.background.vy = 0.2;
    blast.state.vx = -0.2;
    blast.state.vy = 0.1;
  }
  c.shapes = {blast};
  c.left = c.right = c.bottom = c.top = Boundary::kSymmetry;
  c.end_time = 0;
  c.max_steps = steps;
  c.frames = 0;
  c.threads = threads;
  c.skip_quiet = false;
  return c;
}

GeneralSceneConfig clover_bm_short(int n, int threads, bool skip_quiet) {
  GeneralSceneConfig c;
  c.width = c.height = 10e-3;
  c.nx = c.ny = n;
  c.materials = {ideal_gas(1.4)};
  c.background = RegionState{0, 200.0, 1e3, 0, 0};
  SceneShape block;
  block.kind = SceneShape::Kind::kRect;
  block.x0 = block.y0 = 0;
  block.x1 = 5e-3;
  block.y1 = 2e-3;
  block.state = RegionState{0, 1000.0, 2.5e3, 0, 0};
  c.shapes = {block};
  c.left = c.right = c.bottom = c.top = Boundary::kSymmetry;
  c.end_time = 15.905e-6;
  c.frames = 1;
  c.threads = threads;
  c.skip_quiet = skip_quiet;
  return c;
}

PowderRunConfig paper_scene(int threads) {
  PowderRunConfig c;
  c.material = *find_material("ni-alloy-1");
  c.porosity = 0.4;
  c.sizes = {{0.74e-6, 0.88e-6, 1}};
  c.piston_velocity = 750;
  c.particles_across = 10;
  c.particles_along = 5;
  c.cells_per_diameter = 0;
  c.fidelity = Fidelity::kStandard;
  c.threads = threads;
  return c;
}

PowderRunConfig large_scene(int threads) {
  PowderRunConfig c = paper_scene(threads);
  c.particles_across = 40;
  c.particles_along = 25;
  c.cells_per_diameter = 20;
  return c;
}

PowderBuild build_powder_solver(const PowderRunConfig& c) {
  run::PowderSetup ps = run::build_powder_setup(c);
  PowderBuild b;
  b.nx = ps.solver->grid().nx;
  b.ny = ps.solver->grid().ny;
  b.slots = static_cast<int>(ps.solver->slots().size());
  b.end_time = ps.end_time;
  b.solver = std::move(ps.solver);
  return b;
}

using solver::count_diff;
using solver::for_each_array;
using solver::same_bits;

std::size_t solver_array_bytes(const solver::Solver& s) {
  std::size_t bytes = 0;
  for_each_array(s, [&](const std::string&, const std::vector<double>& v) {
    bytes += v.capacity() * sizeof(double);
  });
  // The per-cell flags: open pore space, and the remap's purity flags and crossing masks.
  const auto& cf = s.cells();
  bytes += cf.open.capacity() + cf.pure_slot.capacity() +
           cf.flux_slots.capacity() * sizeof(std::uint16_t);
  return bytes;
}

std::int64_t compare_snapshots(const FieldSnapshot& a, const FieldSnapshot& b, std::string* first) {
  if (a.names != b.names || a.nx != b.nx || a.ny != b.ny) {
    if (first) *first = "snapshot shape";
    return static_cast<std::int64_t>(a.nx) * a.ny * std::max<std::size_t>(1, a.names.size());
  }
  std::int64_t diff = 0;
  for (std::size_t f = 0; f < a.values.size(); ++f) {
    const std::int64_t d = count_diff(a.values[f], b.values[f]);
    if (d > 0 && first && first->empty()) *first = a.names[f];
    diff += d;
  }
  return diff;
}

namespace {
std::int64_t status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, len, key) == 0) {
      std::istringstream is(line.substr(len + 1));
      std::int64_t kb = 0;
      is >> kb;
      return kb;
    }
  return -1;
}
}  // namespace

std::int64_t peak_rss_bytes() {
  return status_kb("VmHWM") * 1024;
}
std::int64_t current_rss_bytes() {
  return status_kb("VmRSS") * 1024;
}
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

std::vector<DeterminismResult> run_determinism_checks(bool include_paper_scene) {
  std::vector<DeterminismResult> out;
  auto count_values = [](const solver::Solver& s) {
    std::int64_t n = 0;
    for_each_array(s, [&](const std::string&, const std::vector<double>& v) {
      n += static_cast<std::int64_t>(v.size());
    });
    return n;
  };
  {
    // Ideal gas 240 x 240, 50 steps: the full solver state after the steps.
    const GeneralSceneConfig c = gas_scene(240, 1, 50);
    solver::Solver a = run::build_scene_solver(c), b = run::build_scene_solver(c);
    a.set_threads(1);
    b.set_threads(2);
    a.set_skip_quiet_rows(false);
    b.set_skip_quiet_rows(false);
    for (int k = 0; k < 50; ++k) {
      a.step(1e30);
      b.step(1e30);
    }
    DeterminismResult r;
    r.name = "gas 240x240, 50 steps, solver state";
    r.mismatches = compare_state(a, b, &r.first);
    r.values = count_values(a);
    out.push_back(r);
  }
  {
    // Paper powder scene, 600 steps (past the ramp, the compaction front inside the bed).
    PowderBuild a = build_powder_solver(paper_scene(1));
    PowderBuild b = build_powder_solver(paper_scene(2));
    for (int k = 0; k < 600; ++k) {
      a.solver->step(a.end_time - a.solver->time());
      b.solver->step(b.end_time - b.solver->time());
    }
    DeterminismResult r;
    r.name = "paper powder scene, 600 steps, solver state";
    r.mismatches = compare_state(*a.solver, *b.solver, &r.first);
    r.values = count_values(*a.solver);
    out.push_back(r);
  }
  if (include_paper_scene) {
    // run_powder end to end: final fields (float snapshot), step count, measures and balances.
    const PowderRunResult a = run_powder(paper_scene(1), nullptr, nullptr);
    const PowderRunResult b = run_powder(paper_scene(2), nullptr, nullptr);
    DeterminismResult r;
    r.name = "paper powder scene, run_powder end to end";
    r.mismatches = compare_snapshots(a.final_fields, b.final_fields, &r.first);
    for (const auto& v : a.final_fields.values) r.values += static_cast<std::int64_t>(v.size());
    const std::pair<const char*, std::pair<double, double>> scalars[] = {
        {"stats.steps", {double(a.stats.steps), double(b.stats.steps)}},
        {"stats.cell_updates", {a.stats.cell_updates, b.stats.cell_updates}},
        {"stats.mass_error", {a.stats.mass_error, b.stats.mass_error}},
        {"stats.energy_error", {a.stats.energy_error, b.stats.energy_error}},
        {"rho_final", {a.rho_final, b.rho_final}},
        {"p_cal", {a.p_cal, b.p_cal}},
        {"e_int", {a.e_int, b.e_int}},
        {"e_mkin", {a.e_mkin, b.e_mkin}},
        {"us", {a.us, b.us}},
        {"field_summary.total_energy",
         {a.field_summary.total_energy, b.field_summary.total_energy}},
    };
    for (const auto& [name, ab] : scalars) {
      ++r.values;
      if (!same_bits(ab.first, ab.second)) {
        ++r.mismatches;
        if (r.first.empty()) r.first = name;
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s%s %.17g vs %.17g", r.detail.empty() ? "" : "; ", name,
                      ab.first, ab.second);
        r.detail += buf;
      }
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace mesoshock::bench
