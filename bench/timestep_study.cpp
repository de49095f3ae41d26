// The time-step study: every problem run under each control, its error measured against an
// exact solution (Sod, planar Noh) or against the same problem at a small step (separate limits
// at 0.2: the time-converged answer on the same mesh), beside its number of steps.
#include "timestep_study.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../tests/solver/exact_riemann.hpp"
#include "bench_scenes.hpp"
#include "mesoshock/material.hpp"

namespace mesoshock::bench {
namespace {

struct Control {
  const char* name;
  TimestepControl control;
};

const std::vector<Control>& controls() {
  static const std::vector<Control> c = {
      {"summed 0.5", TimestepControl::summed(0.5)},
      {"separate 0.5/0.5", TimestepControl::separate(0.5, 0.5)},
      {"separate 0.7/0.5", TimestepControl::separate(0.7, 0.5)},
      {"separate 0.7/0.7", TimestepControl::separate(0.7, 0.7)},
      {"separate 0.2/0.2", TimestepControl::separate(0.2, 0.2)},
  };
  return c;
}

// Sod's tube along y on n cells (the problem of tests/solver/sod_test.cpp): L1(rho) against the
// exact Riemann solution.
double sod_l1(int n, const TimestepControl& tc, long long* steps) {
  GeneralSceneConfig c;
  c.materials = {ideal_gas(1.4)};
  c.width = 1.0 / n;
  c.height = 1.0;
  c.nx = 1;
  c.ny = n;
  c.background = {0, 0.125, 0.1 / (0.4 * 0.125), 0, 0};
  SceneShape left;
  left.kind = SceneShape::Kind::kRect;
  left.x1 = c.width;
  left.y1 = 0.5;
  left.state = {0, 1.0, 1.0 / 0.4, 0, 0};
  c.shapes = {left};
  c.left = c.right = c.bottom = c.top = Boundary::kSymmetry;
  c.end_time = 0.2;
  c.subsamples = 1;
  c.timestep = tc;
  const SceneRunResult r = run_scene(c, nullptr, nullptr);
  testing::ExactRiemann exact({1.0, 0, 1.0}, {0.125, 0, 0.1}, 1.4);
  double err = 0;
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) / n;
    err += std::abs(r.final_fields.values[0][k] - exact.sample((x - 0.5) / r.time).rho) / n;
  }
  *steps = r.stats.steps;
  return err;
}

// Planar Noh along y on n cells: gas (gamma 5/3, rho 1) at -1 m/s onto a wall; the exact
// solution is rho 4 behind a shock at y = t/3, rho 1 + t/y ahead (planar: 1). L1(rho).
double noh_l1(int n, const TimestepControl& tc, long long* steps) {
  GeneralSceneConfig c;
  c.materials = {ideal_gas(5.0 / 3.0)};
  c.width = 1.0 / n;
  c.height = 1.0;
  c.nx = 1;
  c.ny = n;
  c.background = {0, 1.0, 1e-9, 0, -1.0};
  c.left = c.right = c.bottom = Boundary::kSymmetry;
  c.top = Boundary::kTransmitting;
  c.end_time = 0.6;
  c.subsamples = 1;
  c.timestep = tc;
  const SceneRunResult r = run_scene(c, nullptr, nullptr);
  double err = 0;
  for (int k = 0; k < n; ++k) {
    const double y = (k + 0.5) / n;
    const double exact = y < r.time / 3 ? 4.0 : 1.0;
    err += std::abs(r.final_fields.values[0][k] - exact) / n;
  }
  *steps = r.stats.steps;
  return err;
}

// CloverLeaf's clover_bm_short on n x n cells: the kinetic energy at the end.
double clover_kinetic(int n, const TimestepControl& tc, long long* steps) {
  GeneralSceneConfig c = clover_bm_short(n, 1, true);
  c.timestep = tc;
  const SceneRunResult r = run_scene(c, nullptr, nullptr);
  *steps = r.stats.steps;
  return r.field_summary.kinetic_energy;
}

struct PowderCase {
  const char* name;
  double porosity, velocity;  // -, m/s
  std::uint64_t seed;
};

PowderRunResult run_bed(const PowderCase& pc, const TimestepControl& tc) {
  PowderRunConfig c = paper_scene(1);
  c.fidelity = Fidelity::kFast;
  c.porosity = pc.porosity;
  c.piston_velocity = pc.velocity;
  c.seed = pc.seed;
  c.timestep = tc;
  return run_powder(c, nullptr, nullptr);
}

}  // namespace

int timestep_study() {
  const auto& cs = controls();
  const TimestepControl& reference = cs.back().control;
  std::printf("| problem | measure |");
  for (const auto& c : cs) std::printf(" %s |", c.name);
  std::printf("\n|---|---|");
  for (std::size_t k = 0; k < cs.size(); ++k) std::printf("---|");
  std::printf("\n");
  // Exact solutions: the error itself.
  for (const int n : {100, 400}) {
    std::printf("| Sod, %d cells | L1(rho) (steps) |", n);
    for (const auto& c : cs) {
      long long steps = 0;
      const double e = sod_l1(n, c.control, &steps);
      std::printf(" %.3e (%lld) |", e, steps);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("| planar Noh, 200 cells | L1(rho) (steps) |");
  for (const auto& c : cs) {
    long long steps = 0;
    const double e = noh_l1(200, c.control, &steps);
    std::printf(" %.3e (%lld) |", e, steps);
  }
  std::printf("\n");
  // No exact solution: the relative difference from the small step on the same mesh.
  for (const int n : {240, 480}) {
    long long ref_steps = 0;
    const double ke_ref = clover_kinetic(n, reference, &ref_steps);
    std::printf("| clover_bm_short, %d^2 | KE vs small step (steps) |", n);
    for (const auto& c : cs) {
      long long steps = 0;
      const double ke = &c.control == &reference ? ke_ref : clover_kinetic(n, c.control, &steps);
      std::printf(" %+.2f%% (%lld) |", 100 * (ke / ke_ref - 1),
                  &c.control == &reference ? ref_steps : steps);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  const PowderCase beds[] = {
      {"ni-alloy-1, 0.4, 0.3 km/s, seed 1", 0.4, 300, 1},
      {"ni-alloy-1, 0.4, 0.75 km/s, seed 1", 0.4, 750, 1},
      {"ni-alloy-1, 0.4, 0.75 km/s, seed 2", 0.4, 750, 2},
      {"ni-alloy-1, 0.4, 2 km/s, seed 1", 0.4, 2000, 1},
  };
  for (const auto& b : beds) {
    const PowderRunResult ref = run_bed(b, reference);
    std::printf("| %s, fast | E_mkin, rho_f vs small step (steps) |", b.name);
    for (const auto& c : cs) {
      const PowderRunResult r = &c.control == &reference ? ref : run_bed(b, c.control);
      std::printf(" %+.1f%%, %+.2f%% (%lld) |", 100 * (r.e_mkin / ref.e_mkin - 1),
                  100 * (r.rho_final / ref.rho_final - 1), static_cast<long long>(r.stats.steps));
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace mesoshock::bench
