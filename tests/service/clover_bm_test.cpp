// CloverLeaf's benchmark problem clover_bm_short (tests/scenes/clover_bm_short.json) as a
// general scene, at 200 x 200 cells instead of its 960 x 960 so that it runs in a fraction of a
// second. The problem: a 10 x 10 mm box with reflective walls, ideal gas gamma 1.4, rho 0.2
// g/cm^3 and e 1 kJ/kg everywhere but rho 1.0, e 2.5 in [0, 5] x [0, 2] mm, to t = 15.905 us
// (CloverLeaf's t = 0.50297 in units of 1 mm, 1 g/cm^3 and 1 kJ/kg, whose time unit is
// 1 mm / sqrt(1 kJ/kg) = 31.62 us). In those units a field-summary energy of 1 is 1 J per metre
// of depth and a mass of 1 is 1e-3 kg per metre, so CloverLeaf's summary (mass 28, internal
// energy 41.79, kinetic energy 1.193, volume 100) reads here as 0.028 kg/m, 41.79 J/m,
// 1.193 J/m, 1e-4 m^2.
#include <gtest/gtest.h>

#include <string>

#include "mesoshock/general_scene.hpp"
#include "spec.hpp"

namespace mesoshock::service {
namespace {

TEST(CloverBmShort, FieldSummaryAtAFifthOfTheResolution) {
  const EngineJob job = spec_to_engine(spec_from_json_file(std::string(MESOSHOCK_SOURCE_DIR) +
                                                           "/tests/scenes/clover_bm_short.json"));
  ASSERT_EQ(job.kind, EngineJob::Kind::kScene);
  GeneralSceneConfig c = job.scene;
  // The scene file is the benchmark's full size.
  EXPECT_EQ(c.nx, 960);
  EXPECT_EQ(c.ny, 960);
  // 200 cells: the high-pressure block's edges (5 and 2 mm) still fall on cell faces, so the
  // initial state is the same mass and energy as at 960 (no mixed cells).
  c.nx = c.ny = 200;
  const SceneRunResult r = run_scene(c, nullptr, nullptr);
  const FieldSummary& fs = r.field_summary;
  EXPECT_NEAR(r.time, 15.905e-6, 1e-15);
  EXPECT_NEAR(fs.volume, 1e-4, 1e-16);
  // Mass: 0.2 x 90 + 1.0 x 10 (CloverLeaf's 28) in a closed box, exact but for round-off
  // (the remap moves mass between cells conservatively); 1e-12 relative is the round-off of
  // 40 steps on 40 000 cells, measured 5e-13.
  EXPECT_NEAR(fs.mass, 0.028, 1e-12 * 0.028);
  // Total energy: 0.2 x 1 x 90 + 1.0 x 2.5 x 10 = 43 J/m, kept to round-off as well (the
  // Lagrange step's work matches its forces and the remap returns the kinetic energy it
  // dissipates as heat; CloverLeaf, which does not, ends at 41.79 + 1.193 = 42.98).
  EXPECT_NEAR(fs.total_energy, 43.0, 1e-11 * 43.0);
  // Kinetic energy: on a coarse mesh the shock and the rarefaction are smeared and the remap
  // dissipates more, so less of the energy is kinetic. Measured: 1.1260 at 100 cells (-5.6%),
  // 1.1613 at 200 (-2.7%), 1.1906 at 960 (-0.2%): first order, as a shock limits it. 3.5%
  // holds 200 cells with a margin and fails if the scheme gets more dissipative than that.
  EXPECT_NEAR(fs.kinetic_energy, 1.193, 0.035 * 1.193);
  // Internal energy, the rest: CloverLeaf's 41.79 within 0.2% (measured 41.839, +0.12%).
  EXPECT_NEAR(fs.internal_energy, 41.79, 0.002 * 41.79);
}

}  // namespace
}  // namespace mesoshock::service
