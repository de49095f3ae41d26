// Planar impacts into solid slabs: the shock of the fluid variant against the Us-up Hugoniot,
// the elastic precursor of the material with strength against the Hugoniot elastic limit.
#include <gtest/gtest.h>

#include <cmath>

#include "mesoshock/general_scene.hpp"

namespace mesoshock {
namespace {

void expect_fluid_hugoniot(double up) {
  const MaterialParams m = *find_material("ni-alloy-1-fluid");
  const SlabRunResult r = run_slab(m, up, 800, nullptr, nullptr);
  const double us = m.c0 + m.s1 * up;  // eq (30), linear
  const double p = m.rho0 * us * up;   // momentum jump
  // 2% is the requirement; a conservative scheme with a Hugoniot-consistent EOS lands far
  // closer (0.1% measured), so this also catches a small loss of conservation.
  EXPECT_NEAR(r.us, us, 0.02 * us) << "up = " << up;
  EXPECT_NEAR(r.p_cal, p, 0.02 * p) << "up = " << up;
  // Mass to round-off; energy (relative to the piston's work) to round-off as well, since
  // the remap's kinetic-energy loss is returned as heat.
  EXPECT_LT(r.run.stats.mass_error, 1e-10);
  EXPECT_LT(r.run.stats.energy_error, 1e-3);
  // A slab runs as one column, and cells the wave has not reached are skipped.
  EXPECT_EQ(r.run.final_fields.nx, 1);
  EXPECT_LT(r.run.stats.cells_advanced_fraction, 0.8);
  for (float rho : r.run.final_fields.values[0]) ASSERT_TRUE(std::isfinite(rho) && rho > 0);
}

TEST(SlabImpact, FluidShockOnHugoniotAtHalfKmPerS) {
  expect_fluid_hugoniot(500.0);
}
TEST(SlabImpact, FluidShockOnHugoniotAtTwoKmPerS) {
  expect_fluid_hugoniot(2000.0);
}

TEST(SlabImpact, SkippingQuietRowsChangesNoResult) {
  // The slab through run_scene with and without skipping the rows ahead of the shock: the same
  // fields bit for bit, less work. The shock crosses about 80% of the slab; the active region
  // (up to the highest moving node, plus the 8-row margin of step.cpp) averages 0.71 of the rows
  // over the run as measured, so 0.75 leaves a margin and still fails if nothing is skipped.
  GeneralSceneConfig c;
  c.materials = {*find_material("ni-alloy-1-fluid")};
  c.width = 2.5e-6;
  c.height = 1e-3;
  c.nx = 1;
  c.ny = 400;
  c.background = {0, c.materials[0].rho0, 0.0, 0.0, 0.0};
  c.bottom = Boundary::kPiston;
  c.top = Boundary::kTransmitting;
  c.piston_velocity = 500;
  c.ramp_time = 3e-9;
  c.end_time = 1.5e-7;
  c.subsamples = 1;
  const SceneRunResult skip = run_scene(c, nullptr, nullptr);
  c.skip_quiet = false;
  const SceneRunResult full = run_scene(c, nullptr, nullptr);
  EXPECT_EQ(skip.final_fields.values, full.final_fields.values);
  EXPECT_EQ(skip.stats.steps, full.stats.steps);
  EXPECT_LT(skip.stats.cell_updates, 0.75 * full.stats.cell_updates);
}

TEST(SlabImpact, ElasticPrecursorAtHugoniotElasticLimit) {
  const MaterialParams m = *find_material("ni-alloy-1");
  // 0.3 km/s: the plastic wave (about 5.1 km/s) trails the elastic one (5.9 km/s) far enough
  // to leave a clear precursor plateau on 2000 cells.
  const SlabRunResult r = run_slab(m, 300.0, 2000, nullptr, nullptr);
  const double k_bulk = m.rho0 * m.c0 * m.c0;
  const double hel = (k_bulk + 4.0 * m.g0 / 3.0) * m.y0 / (2.0 * m.g0);
  // 5% is the requirement; G and Y rise by about 1% at the HEL pressure (A, A' of eqs 19-20),
  // which the formula with G0, Y0 leaves out.
  EXPECT_NEAR(r.hel, hel, 0.05 * hel);
  // The plastic wave follows, close to the solid Hugoniot (strength shifts it slightly).
  const double us = m.c0 + m.s1 * 300.0;
  EXPECT_NEAR(r.us, us, 0.02 * us);
  EXPECT_LT(r.run.stats.energy_error, 1e-3);
}

}  // namespace
}  // namespace mesoshock
