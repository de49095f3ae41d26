// Powder scenes through the engine: conservation and sanity, skipping quiet rows changes no
// result, threads change no bit, the stationary-shock relation of section 3.3.1, and the
// scale invariance of section 3.3.3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mesoshock/run.hpp"

namespace mesoshock {
namespace {

PowderRunConfig small_scene(double u_km_s, double d_um = 0.81) {
  PowderRunConfig c;
  c.material = *find_material("ni-alloy-1");
  c.porosity = 0.4;
  c.sizes = {{0.9 * d_um * 1e-6, 1.1 * d_um * 1e-6, 1.0}};
  c.piston_velocity = u_km_s * 1e3;
  c.particles_across = 6;
  c.particles_along = 4;
  c.fidelity = Fidelity::kFast;
  return c;
}

void expect_sane_fields(const PowderRunResult& r) {
  const auto& f = r.final_fields;
  for (std::size_t q = 0; q < f.names.size(); ++q)
    for (float v : f.values[q]) ASSERT_TRUE(std::isfinite(v)) << f.names[q];
  for (float rho : f.values[0]) ASSERT_GE(rho, 0.f);
  for (std::size_t q = 0; q < f.names.size(); ++q) {
    if (f.names[q].rfind("volume_fraction_", 0) != 0 && f.names[q] != "void_fraction") continue;
    for (float v : f.values[q]) {
      ASSERT_GE(v, 0.f) << f.names[q];
      ASSERT_LE(v, 1.f + 1e-6f) << f.names[q];
    }
  }
}

TEST(Powder, ConservesMassAndEnergyWithFiniteFields) {
  const PowderRunResult r = run_powder(small_scene(0.75), nullptr, nullptr);
  // Mass: the remap moves mass between cells exactly; what enters is counted at the piston.
  EXPECT_LT(r.stats.mass_error, 1e-10);
  // Energy relative to the piston's work: the Lagrange step is exact and the remap returns the
  // kinetic energy it dissipates as heat, so only round-off and the rare removed sliver remain.
  EXPECT_LT(r.stats.energy_error, 1e-3);
  EXPECT_NEAR(r.achieved_porosity, 0.4, 0.005);
  expect_sane_fields(r);
  // The mesh as built: `fast` asks 8 cells per mean diameter; the cell count across is rounded
  // to a whole number (about 6 x 8 = 48 cells), so the built value is within half a cell of 48.
  EXPECT_NEAR(r.cells_per_diameter, 8.0, 8.0 * 0.5 / 48.0);
}

TEST(Powder, SkippingQuietRowsChangesNoResult) {
  PowderRunConfig c = small_scene(0.75);
  const PowderRunResult skip = run_powder(c, nullptr, nullptr);
  c.skip_quiet = false;
  const PowderRunResult full = run_powder(c, nullptr, nullptr);
  // Rows no wave has reached are exactly at rest with zero stress; advancing them changes
  // nothing, so the results agree bit for bit.
  EXPECT_EQ(skip.e_mkin, full.e_mkin);
  EXPECT_EQ(skip.e_int, full.e_int);
  EXPECT_EQ(skip.p_cal, full.p_cal);
  EXPECT_EQ(skip.final_fields.values, full.final_fields.values);
  // ...while the work falls. In a powder the elastic precursor runs through the particle
  // contacts ahead of the compaction front, so only the rows ahead of it are saved (a few %
  // here; the slab test, with no precursor ahead of a fluid shock, saves about half).
  EXPECT_LT(skip.stats.cell_updates, full.stats.cell_updates);
  EXPECT_LT(skip.stats.cells_advanced_fraction, 1.0);
  EXPECT_DOUBLE_EQ(full.stats.cells_advanced_fraction, 1.0);
}

TEST(Powder, ThreadCountChangesNoBit) {
  PowderRunConfig c = small_scene(1.1);
  c.threads = 1;
  const PowderRunResult one = run_powder(c, nullptr, nullptr);
  c.threads = 2;
  const PowderRunResult two = run_powder(c, nullptr, nullptr);
  // Every parallel loop writes disjoint cells and the only reduction is a minimum. Which
  // thread takes which rows follows the threads' measured speeds (RowBalance), so the two-
  // and three-thread runs each split the rows their own way, which changes no bit either.
  EXPECT_EQ(one.final_fields.values, two.final_fields.values);
  EXPECT_EQ(one.e_mkin, two.e_mkin);
  c.threads = 3;
  const PowderRunResult three = run_powder(c, nullptr, nullptr);
  EXPECT_EQ(one.final_fields.values, three.final_fields.values);
  EXPECT_EQ(one.e_mkin, three.e_mkin);
}

TEST(Powder, StationaryShockInternalEnergyIsHalfUSquared) {
  PowderRunConfig c = small_scene(0.75);
  c.particles_across = 10;
  c.particles_along = 5;
  c.fidelity = Fidelity::kStandard;
  const PowderRunResult r = run_powder(c, nullptr, nullptr);
  const double half_u2 = 0.5 * 750.0 * 750.0;
  // Section 3.3.1: behind a stationary front the specific internal energy equals the
  // macrokinetic energy u^2/2. The paper's own profiles (Fig. 3) sit within about 10-15% of
  // it a few diameters from the piston; 15% is that spread.
  EXPECT_NEAR(r.e_int_behind, half_u2, 0.15 * half_u2);
  expect_sane_fields(r);
  // The reported peak E_mkin is the mean of the counted frames' peaks, which are kept one per
  // frame (the JSON's e_mkin_frames_kj_kg), summed here in the order the engine sums them: the
  // same to the last bits (4 ulps allowed). The front moves through a random bed, so the single
  // frames must differ; several frames count once two diameters are compacted.
  const auto& peaks = r.e_mkin_frame_peaks;
  ASSERT_GE(peaks.size(), 5u);
  double sum = 0, lo = peaks[0], hi = peaks[0];
  for (double p : peaks) {
    sum += p;
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
  EXPECT_DOUBLE_EQ(sum / static_cast<double>(peaks.size()), r.e_mkin);
  EXPECT_GT(hi, 1.05 * lo);
  const nlohmann::json j = result_to_json(r).at("e_mkin_frames_kj_kg");
  EXPECT_EQ(j.at("frames").get<std::size_t>(), peaks.size());
  EXPECT_DOUBLE_EQ(j.at("min").get<double>(), lo / 1e3);  // J/kg to kJ/kg
  EXPECT_DOUBLE_EQ(j.at("max").get<double>(), hi / 1e3);
  EXPECT_LE(j.at("p25").get<double>(), j.at("median").get<double>());
  EXPECT_LE(j.at("median").get<double>(), j.at("p75").get<double>());
}

// The 100x-larger run against the small one (Powder.ScaleInvariance says why 5%).
void expect_same_non_dimensional_run(const PowderRunResult& small, const PowderRunResult& large) {
  EXPECT_EQ(small.regime, large.regime)
      << "e_mkin / E_d: " << small.e_mkin / small.e_d << " vs " << large.e_mkin / large.e_d;
  EXPECT_NEAR(large.e_mkin, small.e_mkin, 0.05 * small.e_mkin);
  EXPECT_NEAR(large.e_int, small.e_int, 0.05 * small.e_int);
  EXPECT_NEAR(large.p_cal, small.p_cal, 0.05 * small.p_cal);
  EXPECT_NEAR(large.rho_final, small.rho_final, 0.05 * small.rho_final);
  EXPECT_NEAR(large.shock_width_over_d, small.shock_width_over_d, 0.1);
  // Non-dimensional profiles: a frame at the same scaled time has the same energy content
  // (sum over y of the profiles, eq 31-33) to the same tolerance; rows right at the front
  // differ more, since the front's position within a cell is where round-off shows first.
  ASSERT_EQ(small.frames.size(), large.frames.size());
  const std::size_t mid = small.frames.size() / 2;
  const auto& fs = small.frames[mid];
  const auto& fl = large.frames[mid];
  ASSERT_EQ(fs.y_m.size(), fl.y_m.size());
  EXPECT_NEAR(fl.time_s / 100, fs.time_s, 1e-9 * fs.time_s);
  double is = 0, il = 0, ks = 0, kl = 0;
  for (std::size_t k = 0; k < fs.y_m.size(); ++k) {
    is += fs.e_int[k];
    il += fl.e_int[k];
    ks += fs.e_tkin[k];
    kl += fl.e_tkin[k];
  }
  EXPECT_NEAR(il, is, 0.05 * is);
  EXPECT_NEAR(kl, ks, 0.05 * ks);
}

TEST(Powder, ScaleInvariance) {
  // Section 3.3.3: without a rate-dependent model nothing sets a length scale, so multiplying
  // every size by 100 gives the same non-dimensional answer. The packing scales exactly (same
  // seed: positions agree to 1e-12 of a radius). The runs are made at one reference size and
  // scaled back (engine/src/run/similarity.hpp), so they agree bit for bit, which
  // tests/extremes/scale_extremes_test.cpp asserts; the bounds here (5%, the paper's own spread
  // between scenes that should scale is up to 40%) check the non-dimensional profiles and the
  // scaled frame times, in the quasistatic regime at 0.22 km/s, between walls and cut sides.
  for (BedSides sides : {BedSides::kWalls, BedSides::kCut}) {
    SCOPED_TRACE(sides == BedSides::kCut ? "cut sides" : "walls");
    PackingRequest req;
    req.sizes = small_scene(0.75, 0.81).sizes;
    req.particles_across = 6;
    req.particles_along = 4;
    req.sides = sides;
    const Packing p_small = generate_packing(req);
    req.sizes = small_scene(0.75, 81.0).sizes;
    const Packing p_large = generate_packing(req);
    ASSERT_EQ(p_small.disks.size(), p_large.disks.size());
    for (std::size_t k = 0; k < p_small.disks.size(); ++k) {
      EXPECT_NEAR(p_large.disks[k].x / 100, p_small.disks[k].x, 1e-12 * p_small.disks[k].r);
      EXPECT_NEAR(p_large.disks[k].y / 100, p_small.disks[k].y, 1e-12 * p_small.disks[k].r);
    }
    PowderRunConfig c_small = small_scene(0.22, 0.81), c_large = small_scene(0.22, 81.0);
    c_small.bed_sides = c_large.bed_sides = sides;
    expect_same_non_dimensional_run(run_powder(c_small, nullptr, nullptr),
                                    run_powder(c_large, nullptr, nullptr));
  }
}

}  // namespace
}  // namespace mesoshock
