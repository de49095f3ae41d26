// Every fast path of the solver computes its general loop's arithmetic to the bit, only faster
// (Solver::set_fast_paths). Each scene here is stepped twice from the same start, fast paths on
// and off, and the two complete states are compared bit for bit (memcmp of every value, no
// tolerance: the contract is identical bits, and any difference at all fails). The scenes are
// chosen so that between them every fast path is taken:
// - a gas in a closed box, moving everywhere: the one-slot bodies of the EOS, the Lagrange step
//   and the sweep, the predictor's and the corrector's row loops, the sweep's row update, its
//   runs of pure faces over whole rows, and the momentum remap's interior node fluxes;
// - a strength slab driven by a piston (one material with strength): the predictor's row loop
//   with deviators, the runs with the strength fluxes, the strength model's vector loop;
// - a small powder bed (several slots, void, strength): runs across particles in the general
//   body, mixed cells and void around them;
// - many-slot scenes: 16 gases (the general body's runs of pure faces with every slot in the
//   crossing mask) and 18 (two slots beyond the mask: no runs).
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "mesoshock/general_scene.hpp"
#include "mesoshock/run.hpp"
#include "run/powder_setup.hpp"
#include "run/scene_solver.hpp"
#include "solver/state_compare.hpp"

namespace mesoshock::solver {
namespace {

// Steps `fast` (fast paths on) and `general` (off) `steps` times with the same step limit and
// expects their states to agree bit for bit after every `check_every` steps: a difference is
// reported at the step it appears, with the first array that shows it.
void expect_same_bits(Solver fast, Solver general, int steps, int check_every, double end_time) {
  fast.set_fast_paths(true);
  general.set_fast_paths(false);
  ASSERT_TRUE(fast.fast_paths());
  ASSERT_FALSE(general.fast_paths());
  for (int k = 1; k <= steps; ++k) {
    fast.step(end_time - fast.time());
    general.step(end_time - general.time());
    if (k % check_every != 0 && k != steps) continue;
    std::string first;
    const std::int64_t diff = compare_state(fast, general, &first, FluxEntries::kDefined);
    ASSERT_EQ(diff, 0) << "after step " << k << ": " << diff << " values differ, first in "
                       << first;
  }
  // The run did something: it is not at rest (a comparison of two still states would hold
  // trivially).
  EXPECT_GT(fast.balance().kinetic, 0.0);
}

TEST(FastPaths, GasInAClosedBoxComputesTheGeneralLoopsBits) {
  // A Sod-like blast (rho 1, e 2.5 inside r = 0.3; rho 0.125, e 2 outside) in the unit box,
  // 64 x 64 cells, with the gas moving everywhere (Mach 0.2-0.35), so that every face carries
  // volume from the first step on.
  GeneralSceneConfig c;
  c.width = c.height = 1.0;
  c.nx = c.ny = 64;
  c.materials = {ideal_gas(1.4)};
  c.background = RegionState{0, 0.125, 2.0, 0.3, 0.2};
  SceneShape blast;
  blast.kind = SceneShape::Kind::kDisk;
  blast.cx = blast.cy = 0.5;
  blast.r = 0.3;
  blast.state = RegionState{0, 1.0, 2.5, -0.2, 0.1};
  c.shapes = {blast};
  c.left = c.right = c.bottom = c.top = Boundary::kSymmetry;
  c.max_steps = 1;  // (the scene's checks want an end; the test steps the solver itself)
  expect_same_bits(run::build_scene_solver(c), run::build_scene_solver(c), 60, 20, 1e30);
}

TEST(FastPaths, StrengthSlabComputesTheGeneralLoopsBits) {
  // ni-alloy-1 (strength) at rest, driven from the bottom at 300 m/s: below the Hugoniot
  // elastic limit's plastic wave, an elastic precursor and a plastic wave behind it. 16 columns
  // so that rows hold runs of pure faces (at least 8); a transmitting top.
  GeneralSceneConfig c;
  c.materials = {*find_material("ni-alloy-1")};
  c.nx = 16;
  c.ny = 120;
  c.width = 16 * 2.5e-6;
  c.height = 120 * 2.5e-6;
  c.background = RegionState{0, c.materials[0].rho0, 0.0, 0.0, 0.0};
  c.bottom = Boundary::kPiston;
  c.top = Boundary::kTransmitting;
  c.piston_velocity = 300;
  c.ramp_time = 3e-9;
  c.max_steps = 1;  // (the scene's checks want an end; the test steps the solver itself)
  expect_same_bits(run::build_scene_solver(c), run::build_scene_solver(c), 150, 50, 1e30);
}

TEST(FastPaths, PowderBedComputesTheGeneralLoopsBits) {
  // The powder test's small bed (ni-alloy-1, porosity 0.4, 6 x 4 particles of 0.73-0.89 um,
  // fast fidelity) at 750 m/s, 300 steps: the compaction front is inside the bed, particles
  // collide, and their cells mix with void.
  PowderRunConfig c;
  c.material = *find_material("ni-alloy-1");
  c.porosity = 0.4;
  c.sizes = {{0.9 * 0.81e-6, 1.1 * 0.81e-6, 1.0}};
  c.piston_velocity = 750;
  c.particles_across = 6;
  c.particles_along = 4;
  c.fidelity = Fidelity::kFast;
  run::PowderSetup a = run::build_powder_setup(c);
  run::PowderSetup b = run::build_powder_setup(c);
  ASSERT_GT(a.solver->slots().size(), 1u);
  expect_same_bits(std::move(*a.solver), std::move(*b.solver), 300, 100, a.end_time);
}

// Gases (gamma 1.30, 1.32, ...) in as many horizontal bands of a 72 x 72 box, a disk of the
// last one moving through them, so that faces carry one gas, two, or more.
GeneralSceneConfig gas_bands(int gases) {
  GeneralSceneConfig c;
  c.width = c.height = 1.0;
  c.nx = c.ny = 72;
  for (int m = 0; m < gases; ++m)
    c.materials.push_back(ideal_gas(1.30 + 0.02 * m, "gas-" + std::to_string(m)));
  c.background = RegionState{0, 1.0, 2.5, 0.1, 0.0};
  for (int m = 1; m < gases; ++m) {
    SceneShape band;
    band.kind = SceneShape::Kind::kRect;
    band.x0 = 0;
    band.x1 = 1;
    band.y0 = static_cast<double>(m) / gases;
    band.y1 = static_cast<double>(m + 1) / gases;
    band.state = RegionState{m, 1.0 + 0.05 * m, 2.5 - 0.05 * m, 0.1, 0.0};
    c.shapes.push_back(band);
  }
  SceneShape disk;
  disk.kind = SceneShape::Kind::kDisk;
  disk.cx = 0.4;
  disk.cy = 0.55;
  disk.r = 0.2;
  disk.state = RegionState{gases - 1, 0.5, 4.0, 0.4, -0.2};
  c.shapes.push_back(disk);
  c.left = c.right = c.bottom = c.top = Boundary::kSymmetry;
  c.max_steps = 1;  // (the scene's checks want an end; the test steps the solver itself)
  return c;
}

TEST(FastPaths, ManySlotSceneComputesTheGeneralLoopsBits) {
  // 16 gases, every slot with a bit in the crossing mask: the general body takes runs of pure
  // faces inside each band.
  static_assert(CellFields::kMaskedSlots == 16, "the slot counts below straddle the mask limit");
  const GeneralSceneConfig c = gas_bands(16);
  expect_same_bits(run::build_scene_solver(c), run::build_scene_solver(c), 40, 20, 1e30);
}

TEST(FastPaths, SlotsBeyondTheMaskComputeTheGeneralLoopsBits) {
  // 18 gases: slots 16 and 17 have no bit in the crossing mask, so the sweep takes no runs; the
  // momentum remap's interior node fluxes remain.
  const GeneralSceneConfig c = gas_bands(18);
  expect_same_bits(run::build_scene_solver(c), run::build_scene_solver(c), 40, 20, 1e30);
}

}  // namespace
}  // namespace mesoshock::solver
