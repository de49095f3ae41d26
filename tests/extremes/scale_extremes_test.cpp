// The envelope in particle size (ctest label `extremes`): equal-sized (monodisperse) beds at the
// smallest and largest diameters, results that do not depend on the size, the two measures of
// the internal energy, and scenes refused before anything is allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "mesoshock/run.hpp"
#include "mesoshock/scene.hpp"

namespace mesoshock {
namespace {

PowderRunConfig bed(double d_min_um, double d_max_um, double porosity, double u_km_s,
                    std::uint64_t seed) {
  PowderRunConfig c;
  c.material = *find_material("ni-alloy-1");
  c.porosity = porosity;
  c.sizes = {{d_min_um * 1e-6, d_max_um * 1e-6, 1.0}};
  c.piston_velocity = u_km_s * 1e3;
  c.fidelity = Fidelity::kFast;
  c.particles_across = 10;
  c.particles_along = 5;
  c.seed = seed;
  return c;
}

// An equal-sized bed deposits as a near-crystal in which every disk lands on two supports at
// once; none may come to rest inside another, and its contact graph (a triangular lattice at
// most) colours with a handful of slots.
TEST(ScaleExtremes, MonodispersePackingsColourWithAHandfulOfSlots) {
  for (double d_um : {0.1, 10.0, 1000.0})
    for (double phi : {0.05, 0.4, 0.7})
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        SCOPED_TRACE(std::to_string(d_um) + " um, porosity " + std::to_string(phi) + ", seed " +
                     std::to_string(seed));
        PackingRequest req;
        req.sizes = {{d_um * 1e-6, d_um * 1e-6, 1.0}};
        req.porosity = phi;
        req.seed = seed;
        const Packing p = generate_packing(req);
        // A triangular lattice needs 3 colours; the 5% contact gap and the deposited frame add
        // near-contacts, so at most 5 (measured: 3-4).
        EXPECT_LE(p.n_slots, 5);
        // About 10 x 5 disks at 80% area fraction in the deposited packing (measured 51-57);
        // the cap of the deposition (4 x 10 x 8 + 100) would mean disks stacked in each other.
        EXPECT_LT(p.disks.size(), 80u);
        EXPECT_NEAR(p.achieved_porosity, phi, 0.005);
        // No two deposited disks overlap by more than round-off (1e-9 of a diameter; overlaps
        // are legitimate only below the packing's own porosity, where S < 1 closes the gaps).
        const double s = p.scale_factor >= 1 ? p.scale_factor : 1.0;
        for (std::size_t i = 0; i < p.disks.size(); ++i)
          for (std::size_t j = i + 1; j < p.disks.size(); ++j) {
            const Disk &a = p.disks[i], &b = p.disks[j];
            const double gap = std::hypot(a.x - b.x, a.y - b.y) / s - a.r - b.r;
            if (p.scale_factor >= 1) EXPECT_GT(gap, -1e-9 * 2 * a.r) << i << " " << j;
          }
      }
}

// Monodisperse beds at both ends of the diameter range run to the end, conserve within the
// extremes suite's bounds and keep a handful of slots.
TEST(ScaleExtremes, MonodisperseBedsRun) {
  for (double d_um : {0.1, 1000.0})
    for (double phi : {0.4, 0.7})
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        SCOPED_TRACE(std::to_string(d_um) + " um, porosity " + std::to_string(phi) + ", seed " +
                     std::to_string(seed));
        const PowderRunResult r = run_powder(bed(d_um, d_um, phi, 1.0, seed), nullptr, nullptr);
        EXPECT_FALSE(r.cancelled);
        EXPECT_LE(r.stats.material_slots, 6);  // the piston and at most 5 colours
        EXPECT_NEAR(r.achieved_porosity, phi, 0.005);
        // The solver's bounds of the extremes suite: mass to 1e-10, energy to 1e-3 of the work.
        EXPECT_LT(r.stats.mass_error, 1e-10);
        EXPECT_LT(r.stats.energy_error, 1e-3);
        EXPECT_GT(r.rho_final, (1 - phi) * r.rho_solid);  // compacted
        // Measured on at least one frame. At porosity 0.7 a 5-diameter bed compacts to a layer
        // of about two diameters, so only 1-2 frames reach the measures' minimum length and
        // the front speed (a fit over two or more frames) can be missing: not asserted.
        EXPECT_FALSE(r.e_mkin_frame_peaks.empty());
        EXPECT_GT(r.e_mkin, 0);
      }
}

// The model has no length scale, and the bed is run at one reference size and scaled back, so
// every intensive result is the same bit for bit at any size whose diameters have the same
// ratios (EXPECT_EQ, stricter than the 1e-8 asked for), and the dimensional ones scale by the
// size ratio k (to 1e-12: one rounding of the product). 0.75 km/s is dynamic: there the flow
// amplifies round-off most, so a run made at the user's size differs by per cent.
void expect_same_results(const PowderRunResult& ref, const PowderRunResult& r, double k) {
  EXPECT_EQ(r.regime, ref.regime);
  EXPECT_EQ(r.rho_final, ref.rho_final);
  EXPECT_EQ(r.p_st, ref.p_st);
  EXPECT_EQ(r.p_cal, ref.p_cal);
  EXPECT_EQ(r.e_int, ref.e_int);
  EXPECT_EQ(r.e_int_per_mass, ref.e_int_per_mass);
  EXPECT_EQ(r.e_mkin, ref.e_mkin);
  EXPECT_EQ(r.e_int_behind, ref.e_int_behind);
  EXPECT_EQ(r.e_mkin_frame_peaks, ref.e_mkin_frame_peaks);
  EXPECT_EQ(r.shock_width_over_d, ref.shock_width_over_d);
  EXPECT_EQ(r.achieved_porosity, ref.achieved_porosity);
  EXPECT_EQ(r.us, ref.us);
  EXPECT_EQ(r.stats.steps, ref.stats.steps);
  EXPECT_EQ(r.stats.energy_error, ref.stats.energy_error);
  EXPECT_EQ(r.cells_per_diameter, ref.cells_per_diameter);
  ASSERT_EQ(r.frames.size(), ref.frames.size());
  for (std::size_t f = 0; f < r.frames.size(); ++f) {
    EXPECT_NEAR(r.frames[f].time_s, k * ref.frames[f].time_s, 1e-12 * r.frames[f].time_s);
    EXPECT_EQ(r.frames[f].pressure_pa, ref.frames[f].pressure_pa);
  }
  EXPECT_NEAR(r.mean_diameter, k * ref.mean_diameter, 1e-12 * r.mean_diameter);
  EXPECT_NEAR(r.field_summary.mass, k * k * ref.field_summary.mass, 1e-12 * r.field_summary.mass);
}

TEST(ScaleExtremes, ResultsDoNotDependOnTheSize) {
  // Polydisperse: 0.1-0.11 um, and the same ratios at 1-1.1 and 909.09-1000 um.
  const PowderRunResult p1 = run_powder(bed(0.1, 0.11, 0.4, 0.75, 2), nullptr, nullptr);
  const PowderRunResult p10 = run_powder(bed(1.0, 1.1, 0.4, 0.75, 2), nullptr, nullptr);
  const PowderRunResult p9k =
      run_powder(bed(909.0909090909091, 1000.0, 0.4, 0.75, 2), nullptr, nullptr);
  EXPECT_EQ(p1.regime, Regime::kDynamic);
  {
    SCOPED_TRACE("1 um");
    expect_same_results(p1, p10, 10.0);
  }
  {
    SCOPED_TRACE("1000 um");
    expect_same_results(p1, p9k, 1000.0 / 0.11);
  }
  // Monodisperse and solid (porosity 0) at 5 km/s, where Us was size-dependent.
  for (double phi : {0.0, 0.7}) {
    SCOPED_TRACE(phi);
    const double u = phi > 0 ? 0.2 : 5.0;
    const PowderRunResult a = run_powder(bed(0.1, 0.1, phi, u, 1), nullptr, nullptr);
    const PowderRunResult b = run_powder(bed(1000.0, 1000.0, phi, u, 1), nullptr, nullptr);
    expect_same_results(a, b, 1e4);
  }
}

// Two measures of E_int at complete pore collapse: e_int, the tables' measure, is the energy per
// unit volume over the initial solid density rho_s; e_int_per_mass is the specific internal
// energy. A solid at 5 km/s is compressed to rho/rho_s = Us/(Us - up) = 11.875/6.875 = 1.727
// on its Hugoniot, where the specific energy is up^2/2 = 12.5 MJ/kg: e_int reads 1.7 times that.
TEST(ScaleExtremes, InternalEnergyPerMassAndPerSolidDensity) {
  const PowderRunResult r = run_powder(bed(0.9, 1.1, 0.0, 5.0, 1), nullptr, nullptr);
  const double half_u2 = 0.5 * 5000.0 * 5000.0;
  // The shock's artificial-viscosity heating and the piston's start-up make the row's energy
  // differ from the Hugoniot's by a few per cent (measured -2.3% and -1.1%); 5% bounds it.
  EXPECT_NEAR(r.e_int_per_mass, half_u2, 0.05 * half_u2);
  EXPECT_NEAR(r.e_int_behind, half_u2, 0.05 * half_u2);
  // The ratio of the two measures is the row's compression rho/rho_s (measured 1.711): within 5%
  // of the Hugoniot's 1.727, the row's density being read where e is.
  EXPECT_NEAR(r.e_int / r.e_int_per_mass, 11.875 / 6.875, 0.05 * 11.875 / 6.875);
  // A powder ends near the solid density: the two measures nearly agree (measured 1.025 at 1 km/s).
  const PowderRunResult p = run_powder(bed(0.9, 1.1, 0.4, 1.0, 1), nullptr, nullptr);
  EXPECT_GT(p.e_int / p.e_int_per_mass, 0.99);
  EXPECT_LT(p.e_int / p.e_int_per_mass, 1.1);
}

// A mesh whose solver state would not fit is refused before the solver or the rasterised bed
// is allocated, with the parameters the user set in the message.
TEST(ScaleExtremes, OversizedSceneIsRefusedNamingTheUsersParameters) {
  PowderRunConfig c = bed(0.9, 1.1, 0.4, 1.0, 1);
  c.particles_across = 100;
  c.particles_along = 100;
  c.cells_per_diameter = 36;  // 1.96e7 cells by the up-front estimate, 1.6e7 as built
  try {
    run_powder(c, nullptr, nullptr);
    FAIL() << "a 16+ GiB scene must be refused";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cells_per_diameter"), std::string::npos) << m;
    EXPECT_NE(m.find("particles_across"), std::string::npos) << m;
    EXPECT_NE(m.find("GiB"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace mesoshock
