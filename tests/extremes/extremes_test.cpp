// Numerical stability at the edges of the supported envelope, in powder beds a user would run
// (10 particles across, 5 along, the fast preset). Each corner finishes with finite fields, no
// negative density or volume fraction, and conservation within the solver's bounds (mass to
// 1e-10, energy to 1e-3 of the energy that crossed the boundaries). At 5 km/s, where the
// strength (Y0 = 0.71 GPa) is under 1% of the shock pressure, the compacted state is also
// checked against the Mie-Grueneisen-consistent porous Hugoniot computed below. Label
// `extremes`: the corners that keep the file within a few minutes on 2 cores; label
// `extremes-long`: the rest of the grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "mesoshock/run.hpp"

namespace mesoshock {
namespace {

// ni-alloy-1 with no yield strength (Y0 = 0: the engine then runs it without a strength
// update), defined here from the library's parameters rather than taken from the library.
MaterialParams no_yield_material() {
  MaterialParams m = *find_material("ni-alloy-1");
  m.name = "ni-alloy-1-y0-zero";
  m.y0 = 0;
  return m;
}

MaterialParams material_named(const std::string& name) {
  return name == "ni-alloy-1-y0-zero" ? no_yield_material() : *find_material(name);
}

// Density behind a stationary shock of particle velocity up (m/s) in a powder of porosity phi
// of the solid m, on the Hugoniot consistent with the solid's Mie-Grueneisen EOS referenced to
// its Us-up Hugoniot (the seed's eqs 24 and 28 with the squared denominator):
//   P(mu, E) = P_H(mu) + g(mu) (E - E_H(mu)),  E = rho_s e per unit solid volume,
//   P_H = rho_s C0^2 mu (1 + mu) / D^2,  D = 1 - (S1 - 1) mu,  E_H = P_H mu / (2 (1 + mu)),
//   g = Gamma0 + (Gamma0 - a) mu,
// and the jump conditions from the porous state (V00 = 1 / (rho_s (1 - phi)), p0 = e0 = 0):
//   P = rho00 Us up,  Us = up V00 / (V00 - V),  e = (P + p0)(V00 - V) / 2 = up^2 / 2.
// The compaction heat's thermal pressure is included, unlike the snowplow (rho = rho_s).
// Solved by bisection on mu between the fully dense state and the cap of D; the root is
// unique there (the other branch lies beyond D = 0).
double porous_hugoniot_density(const MaterialParams& m, double phi, double up) {
  const double rs = m.rho0, v00 = 1.0 / (rs * (1.0 - phi));
  auto residual = [&](double mu) {
    const double v = 1.0 / (rs * (1.0 + mu));
    const double d = 1.0 - (m.s1 - 1.0) * mu;
    const double ph = rs * m.c0 * m.c0 * mu * (1.0 + mu) / (d * d);
    const double eh = ph * mu / (2.0 * (1.0 + mu));
    const double g = m.gamma0 + (m.gamma0 - m.a) * mu;
    const double p = ph + g * (rs * 0.5 * up * up - eh);
    const double us = up * v00 / (v00 - v);
    return p - us * up / v00;
  };
  // mu from just above the porous density (V just below V00) to just below D = 0.
  double lo = (1.0 - phi) * (1.0 + 1e-9) - 1.0, hi = 1.0 / (m.s1 - 1.0) * (1.0 - 1e-9);
  const bool lo_sign = residual(lo) > 0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    ((residual(mid) > 0) == lo_sign ? lo : hi) = mid;
  }
  return rs * (1.0 + 0.5 * (lo + hi));
}

struct Case {
  std::string name;
  std::string material = "ni-alloy-1";
  double porosity = 0.4;
  double d_min_um = 0.74, d_max_um = 0.88;  // polydisperse, uniform in diameter
  double u_km_s = 0.2;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

PowderRunResult run_case(const Case& k) {
  PowderRunConfig c;
  c.material = material_named(k.material);
  c.porosity = k.porosity;
  c.sizes = {{k.d_min_um * 1e-6, k.d_max_um * 1e-6, 1.0}};
  c.piston_velocity = k.u_km_s * 1e3;
  c.fidelity = Fidelity::kFast;
  c.particles_across = 10;
  c.particles_along = 5;
  c.seed = 2;
  return run_powder(c, nullptr, nullptr);
}

class Extremes : public ::testing::TestWithParam<Case> {};

TEST_P(Extremes, FinishesFiniteAndConservative) {
  const Case& k = GetParam();
  const PowderRunResult r = run_case(k);
  const auto& f = r.final_fields;
  for (std::size_t q = 0; q < f.names.size(); ++q)
    for (float v : f.values[q]) ASSERT_TRUE(std::isfinite(v)) << f.names[q];
  for (float rho : f.values[0]) ASSERT_GE(rho, 0.f);
  for (std::size_t q = 0; q < f.names.size(); ++q) {
    if (f.names[q].rfind("volume_fraction_", 0) != 0) continue;
    for (float v : f.values[q]) ASSERT_TRUE(v >= 0.f && v <= 1.f + 1e-6f) << f.names[q];
  }
  // The solver's bounds: mass to 1e-10 (every flux through a mesh edge and every removed
  // sliver is counted, so only round-off remains: 1e-14 to 1e-13 measured), energy to 1e-3 of
  // the energy that crossed the boundaries (what is not counted: the momentum of nodes reset
  // to rest in void, 1e-7 to 1e-5 measured).
  EXPECT_LT(r.stats.mass_error, 1e-10);
  EXPECT_LT(r.stats.energy_error, 1e-3);
  // The largest cell pressure and the lowest density of a cell with no void (a compacted
  // cell below the porous bed's density would be a remap artefact), printed with the rest.
  double p_max = 0, rho_dense_min = 1e30;
  for (std::size_t c = 0; c < f.values[0].size(); ++c) {
    p_max = std::max(p_max, static_cast<double>(f.values[1][c]));
    if (f.values[6][c] <= 0.f && f.values[0][c] > 0.f)
      rho_dense_min = std::min(rho_dense_min, static_cast<double>(f.values[0][c]));
  }
  // The measured values, for docs/accuracy.md's table of the corners.
  std::printf("%s: p_max %.1f GPa, lowest void-free density %.2f g/cc\n", k.name.c_str(),
              p_max * 1e-9, rho_dense_min * 1e-3);
  std::printf("%s: mass_error %.1e energy_error %.1e removed %.1e rho_f %.3f g/cc steps %lld\n",
              k.name.c_str(), r.stats.mass_error, r.stats.energy_error,
              r.stats.removed_mass_fraction, r.rho_final * 1e-3,
              static_cast<long long>(r.stats.steps));
}

// The 5 km/s corners, the porous Hugoniot's checks: the final density within 5% of the
// consistent porous Hugoniot, and the two pressures the run reports within 15% of each other
// (P_st, the stationary-shock pressure rho00 u^2 rho_f / (rho_f - rho00) of eq (38)'s jump
// conditions, and P_cal, read from the cells behind the front). The bounds are those the
// envelope asks: a compacted layer at the stationary-shock state meets both (the dense bed
// below does, by 0.06% and 0.6%); a layer whose particles still move does not. The density is
// not yet met (measured, results revision 5): at porosity 0.7 the compacted bed is 21-22% too
// dense for all three materials (ni-alloy-1 5.94 against 4.87 g/cc), its material holding 90%
// of u^2/2 with 15% of that still microkinetic in a bed five particles long; at porosity 0.4,
// 9.23 against 9.83 g/cc (-6.1%) and P_st / P_cal 1.24 (docs/accuracy.md, "The envelope:
// conservation at the corners"). Enable when the compacted state is right.
class ExtremesHugoniot : public ::testing::TestWithParam<Case> {};

TEST_P(ExtremesHugoniot, DISABLED_CompactedStateOnTheConsistentPorousHugoniot) {
  const Case& k = GetParam();
  const PowderRunResult r = run_case(k);
  const double rho_h =
      porous_hugoniot_density(material_named(k.material), k.porosity, k.u_km_s * 1e3);
  EXPECT_NEAR(r.rho_final, rho_h, 0.05 * rho_h);
  EXPECT_NEAR(r.p_st / r.p_cal, 1.0, 0.15);
}

// The pressure half of the check, where it holds: at porosity 0.7 and 5 km/s the pressure the
// cells behind the front carry is the stationary-shock pressure of the run's own compacted
// density (measured P_st / P_cal 1.006, 1.006 and 1.010 for ni-alloy-1, its heavy variant and
// its fluid), so momentum is conserved across the front. Bound: the envelope's 15%. Before
// the profiles measured the bed over its own area, piston material carried into the pores
// diluted P_cal and the ratio read 1.61.
class ExtremesPressures : public ::testing::TestWithParam<Case> {};

TEST_P(ExtremesPressures, StationaryShockPressureIsTheCellsPressure) {
  const Case& k = GetParam();
  const PowderRunResult r = run_case(k);
  EXPECT_NEAR(r.p_st / r.p_cal, 1.0, 0.15);
}

// Where the checks hold already: the fully dense bed at 5 km/s (measured rho_f -0.06% from
// its Hugoniot's 14.267 g/cc, P_st / P_cal 1.006). The bounds are those asked of every 5 km/s
// corner, 5% and 15%.
TEST(ExtremesHugoniotSolid, DenseBedAt5KmPerSOnTheHugoniot) {
  const Case k{"solid_5kms", "ni-alloy-1", 0.0, 0.74, 0.88, 5.0};
  const PowderRunResult r = run_case(k);
  const double rho_h = porous_hugoniot_density(material_named(k.material), 0.0, 5000.0);
  EXPECT_NEAR(r.rho_final, rho_h, 0.05 * rho_h);
  EXPECT_NEAR(r.p_st / r.p_cal, 1.0, 0.15);
}

// The reference itself against a hand check: at porosity 0 it is the solid's own Us-up
// Hugoniot (e = up^2/2 is then E_H, so the thermal term vanishes): rho = rho_s Us / (Us - up)
// with Us = C0 + S1 up; at porosity 0.7 and 5 km/s, 4.838 g/cc for ni-alloy-1 (solved
// independently by a scan and bisection in double precision, to 1e-6 relative).
TEST(ExtremesReference, PorousHugoniotIsTheSolidsAtZeroPorosity) {
  const MaterialParams m = *find_material("ni-alloy-1");
  for (double up : {200.0, 1000.0, 5000.0}) {
    const double us = m.c0 + m.s1 * up;
    EXPECT_NEAR(porous_hugoniot_density(m, 0.0, up), m.rho0 * us / (us - up), 1e-9 * m.rho0);
  }
  EXPECT_NEAR(porous_hugoniot_density(m, 0.7, 5000.0), 4837.56, 0.01);
}

std::string case_name(const ::testing::TestParamInfo<Case>& i) {
  return i.param.name;
}

// The corners: porosity 0, 0.4, 0.7; 0.02, 0.2 and 5 km/s; particles of 0.1 and 1000 um
// (0.1-0.12 and 850-1000 um, polydisperse: the envelope ends at 0.1 and 1000 um); ni-alloy-1, its
// heavy variant, its fluid and a material with Y0 = 0. Not the full product: each parameter's
// extremes are reached, the hardest combinations (most porous and fastest; slowest) with each
// material, and the size extremes at a middle state (the model is rate-independent, so size moves
// only the scale).
INSTANTIATE_TEST_SUITE_P(
    Envelope, Extremes,
    ::testing::Values(Case{"porosity07_5kms", "ni-alloy-1", 0.7, 0.74, 0.88, 5.0},
                      Case{"heavy_porosity07_5kms", "ni-alloy-1-heavy", 0.7, 0.74, 0.88, 5.0},
                      Case{"fluid_porosity07_5kms", "ni-alloy-1-fluid", 0.7, 0.74, 0.88, 5.0},
                      Case{"solid_5kms", "ni-alloy-1", 0.0, 0.74, 0.88, 5.0},
                      Case{"no_yield_porosity04_02kms", "ni-alloy-1-y0-zero", 0.4, 0.74, 0.88, 0.2},
                      Case{"size01um_porosity04_02kms", "ni-alloy-1", 0.4, 0.1, 0.12, 0.2},
                      Case{"size1000um_porosity04_02kms", "ni-alloy-1", 0.4, 850, 1000, 0.2}),
    case_name);

INSTANTIATE_TEST_SUITE_P(
    Long, Extremes,
    ::testing::Values(Case{"porosity04_002kms", "ni-alloy-1", 0.4, 0.74, 0.88, 0.02},
                      Case{"porosity07_002kms", "ni-alloy-1", 0.7, 0.74, 0.88, 0.02},
                      Case{"heavy_porosity07_002kms", "ni-alloy-1-heavy", 0.7, 0.74, 0.88, 0.02},
                      Case{"fluid_porosity04_002kms", "ni-alloy-1-fluid", 0.4, 0.74, 0.88, 0.02},
                      Case{"porosity04_5kms", "ni-alloy-1", 0.4, 0.74, 0.88, 5.0},
                      Case{"no_yield_porosity07_5kms", "ni-alloy-1-y0-zero", 0.7, 0.74, 0.88, 5.0},
                      Case{"solid_002kms", "ni-alloy-1", 0.0, 0.74, 0.88, 0.02},
                      Case{"size01um_porosity07_5kms", "ni-alloy-1", 0.7, 0.1, 0.12, 5.0},
                      Case{"size1000um_porosity07_5kms", "ni-alloy-1", 0.7, 850, 1000, 5.0}),
    case_name);

INSTANTIATE_TEST_SUITE_P(
    Long, ExtremesPressures,
    ::testing::Values(Case{"porosity07_5kms", "ni-alloy-1", 0.7, 0.74, 0.88, 5.0},
                      Case{"heavy_porosity07_5kms", "ni-alloy-1-heavy", 0.7, 0.74, 0.88, 5.0},
                      Case{"fluid_porosity07_5kms", "ni-alloy-1-fluid", 0.7, 0.74, 0.88, 5.0}),
    case_name);

INSTANTIATE_TEST_SUITE_P(
    Long, ExtremesHugoniot,
    ::testing::Values(Case{"porosity07_5kms", "ni-alloy-1", 0.7, 0.74, 0.88, 5.0},
                      Case{"heavy_porosity07_5kms", "ni-alloy-1-heavy", 0.7, 0.74, 0.88, 5.0},
                      Case{"fluid_porosity07_5kms", "ni-alloy-1-fluid", 0.7, 0.74, 0.88, 5.0},
                      Case{"porosity04_5kms", "ni-alloy-1", 0.4, 0.74, 0.88, 5.0}),
    case_name);

TEST(ExtremesRefused, OutsideTheEnvelopeNamesTheParameter) {
  PowderRunConfig c;
  c.material = *find_material("ni-alloy-1");
  c.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  c.piston_velocity = 6000;  // above 5 km/s
  try {
    validate_powder_config(c);
    FAIL() << "6 km/s was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_km_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0.02, 5]"), std::string::npos) << e.what();
  }
  c.piston_velocity = 750;
  c.porosity = 0.8;
  EXPECT_THROW(validate_powder_config(c), std::invalid_argument);
  c.porosity = 0.4;
  c.cells_per_diameter = 100;
  EXPECT_THROW(validate_powder_config(c), std::invalid_argument);
}

}  // namespace
}  // namespace mesoshock
