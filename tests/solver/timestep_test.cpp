// The time-step controller (and the end of a run): a step cut short by the caller (to land on an
// output time) must not cap the steps after it. The growth limit (10% a step) counts from the step
// the controller allowed; before that rule a 1e-18 s remainder before a frame held every later step
// to 1.1x its size and a 24-cells-per-diameter powder run was stopped as unstable.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "mesoshock/general_scene.hpp"
#include "mesoshock/material.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {

// A uniform ideal gas at rest (rho 1 kg/m^3, e 2.5 J/kg: p 1 Pa) in a closed column: its
// stable step is the same every step, cfl h / c.
Solver uniform_gas_column(TimestepControl control = TimestepControl::summed(0.5),
                          float velocity = 0.0f) {
  Grid g;
  g.nx = 1;
  g.ny = 40;
  g.dx = g.dy = 0.025;
  Solver::SlotInit gas;
  gas.params = ideal_gas(1.4);
  gas.vf.assign(40, 1.0f);
  gas.density.assign(40, 1.0f);
  gas.energy.assign(40, 2.5f);
  const std::vector<float> rest(40, 0.0f), moving(40, velocity);
  // Moving: open sides, so that no side holds the motion along x (a symmetry plane would).
  const Boundary side = velocity != 0 ? Boundary::kTransmitting : Boundary::kSymmetry;
  return Solver(g, {gas}, moving, rest, side, side, Boundary::kSymmetry, Boundary::kSymmetry, 0.0,
                0.0, control);
}

TEST(TimeStep, ACutStepDoesNotCapTheNextOne) {
  Solver s = uniform_gas_column();
  const double stable = s.step(1e30);
  ASSERT_GT(stable, 0);
  // cfl h / c with c = sqrt(gamma p / rho) = sqrt(1.4): the controller's own step.
  EXPECT_NEAR(stable, 0.5 * 0.025 / std::sqrt(1.4), 1e-12);
  EXPECT_DOUBLE_EQ(s.step(1e-18), 1e-18);
  // The state has not changed (uniform gas at rest), so the next step is the stable one again:
  // not 1.1e-18 s. Tolerance: round-off of the sound speed.
  const double after = s.step(1e30);
  EXPECT_NEAR(after, stable, 1e-12 * stable);
}

// The separate limits: sound and flow bound the step apart, each with its own safety factor.
// The column moves along x, uniformly through its open sides (nothing is compressed, so no
// viscosity): at rest the sound
// limit 0.7 h / c holds; moving at 3 m/s (> c = 1.18 m/s) the flow limit 0.5 h / |u| does; the
// summed limit would give 0.5 h / (c + |u|) for both. Tolerance: round-off of the sound speed.
TEST(TimeStep, SeparateLimitsBoundSoundAndFlowApart) {
  const double h = 0.025, c = std::sqrt(1.4);
  Solver at_rest = uniform_gas_column(TimestepControl::separate(0.7, 0.5));
  EXPECT_NEAR(at_rest.step(1e30), 0.7 * h / c, 1e-12);
  Solver moving = uniform_gas_column(TimestepControl::separate(0.7, 0.5), 3.0f);
  EXPECT_NEAR(moving.step(1e30), 0.5 * h / 3.0, 1e-12);
  Solver summed = uniform_gas_column(TimestepControl::summed(0.5), 3.0f);
  EXPECT_NEAR(summed.step(1e30), 0.5 * h / (c + 3.0), 1e-12);
}

// A scene's kind chooses its control unless it sets one: separate for gases and fluids, summed
// where a material has strength (mesoshock/timestep_control.hpp gives the measurements).
TEST(TimeStep, ASceneWithoutStrengthTakesTheSeparateLimits) {
  GeneralSceneConfig gas;
  gas.materials = {ideal_gas(1.4)};
  EXPECT_EQ(scene_timestep(gas).limit, TimestepControl::Limit::kSeparate);
  EXPECT_EQ(scene_timestep(gas).sound, kSeparateSoundSafety);
  GeneralSceneConfig solid;
  solid.materials = {ideal_gas(1.4), *find_material("ni-alloy-1")};
  EXPECT_EQ(scene_timestep(solid).limit, TimestepControl::Limit::kSummed);
  EXPECT_EQ(scene_timestep(solid).sound, kSummedSafety);
  solid.timestep = TimestepControl::separate(0.6, 0.4);
  EXPECT_EQ(scene_timestep(solid).sound, 0.6);
}

// A finished run frees the step's scratch before it builds its result (peak memory): the state
// stays readable and unchanged, and stepping on is refused rather than reading freed arrays.
TEST(TimeStep, ReleasedScratchKeepsTheStateAndRefusesToStep) {
  Solver s = uniform_gas_column();
  s.step(1e30);
  const Balance before = s.balance();
  s.release_scratch();
  const Balance after = s.balance();
  EXPECT_EQ(after.mass, before.mass);
  EXPECT_EQ(after.internal, before.internal);
  EXPECT_THROW(s.step(1e30), std::logic_error);
}

}  // namespace
}  // namespace mesoshock::solver
