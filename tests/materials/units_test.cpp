// Every conversion of units.hpp: its value against the definition of the unit, and the round
// trip. Conversions are single multiplications or divisions by exact-ish powers of ten, so the
// tolerance is a few ulps (1e-15 relative) except where the factor is exactly representable.
#include "mesoshock/units.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace u = mesoshock::units;

namespace {
constexpr double kUlps = 1e-15;  // relative: one rounding in each direction
void expect_rel(double got, double want) {
  EXPECT_NEAR(got, want, kUlps * std::abs(want));
}
}  // namespace

TEST(Units, ConstantsAreTheUnitDefinitions) {
  EXPECT_EQ(u::kPaPerGPa, 1e9);
  EXPECT_EQ(u::kPaPerMbar, 1e11);  // 1 Mbar = 1e6 bar = 1e11 Pa
  EXPECT_EQ(u::kMPerUm, 1e-6);
  EXPECT_EQ(u::kMPerS_PerKmPerS, 1e3);
  EXPECT_EQ(u::kMPerS_PerCmPerUs, 1e4);
  EXPECT_EQ(u::kKgM3_PerGCc, 1e3);
  EXPECT_EQ(u::kJkgPerKJkg, 1e3);
  // CODATA 2018 exact value of R.
  EXPECT_EQ(u::kGasConstant, 8.314462618);
}

TEST(Units, Pressure) {
  expect_rel(u::gpa_to_pa(0.714), 0.714e9);
  expect_rel(u::pa_to_gpa(50.34e9), 50.34);
  expect_rel(u::mbar_to_pa(0.007136), 0.7136e9);  // Table 1 Y0 of Ni-alloy 1 = 0.7136 GPa
  expect_rel(u::pa_to_mbar(85e9), 0.85);          // Table 1 G0 of Ni-alloy 1
  expect_rel(u::pa_to_gpa(u::mbar_to_pa(1.0)), 100.0);
}

TEST(Units, InversePressure) {
  expect_rel(u::per_mbar_to_per_pa(1.63), 1.63e-11);
  expect_rel(u::per_pa_to_per_mbar(2.6e-11), 2.6);
}

TEST(Units, Length) {
  expect_rel(u::um_to_m(0.74), 0.74e-6);
  expect_rel(u::m_to_um(2.64e-6), 2.64);
}

TEST(Units, Velocity) {
  expect_rel(u::km_s_to_m_s(0.22), 220.0);
  expect_rel(u::m_s_to_km_s(6095.0), 6.095);
  expect_rel(u::cm_us_to_m_s(0.465), 4650.0);  // Table 1 C0 of Ni-alloy 1 = 4.65 km/s
  expect_rel(u::m_s_to_cm_us(4570.0), 0.457);
  expect_rel(u::m_s_to_km_s(u::cm_us_to_m_s(1.0)), 10.0);  // 1 cm/us = 10 km/s
}

TEST(Units, Density) {
  expect_rel(u::g_cc_to_kg_m3(8.26), 8260.0);
  expect_rel(u::kg_m3_to_g_cc(19350.0), 19.35);
}

TEST(Units, SpecificEnergy) {
  expect_rel(u::kj_kg_to_j_kg(66.3), 66300.0);
  expect_rel(u::j_kg_to_kj_kg(24200.0), 24.2);
}

TEST(Units, VolumetricHeatCapacity) {
  // Table 1 c_p of Ni-alloy 1: 0.0000401 Mbar/K = 4.01e6 J/(m^3 K).
  expect_rel(u::mbar_per_k_to_pa_per_k(0.0000401), 4.01e6);
  expect_rel(u::pa_per_k_to_mbar_per_k(4.23e6), 0.0000423);
}

TEST(Units, RoundTrips) {
  for (double v : {1e-9, 0.3, 1.0, 7.77, 1234.5, 3e12}) {
    expect_rel(u::pa_to_gpa(u::gpa_to_pa(v)), v);
    expect_rel(u::pa_to_mbar(u::mbar_to_pa(v)), v);
    expect_rel(u::per_pa_to_per_mbar(u::per_mbar_to_per_pa(v)), v);
    expect_rel(u::m_to_um(u::um_to_m(v)), v);
    expect_rel(u::m_s_to_km_s(u::km_s_to_m_s(v)), v);
    expect_rel(u::m_s_to_cm_us(u::cm_us_to_m_s(v)), v);
    expect_rel(u::kg_m3_to_g_cc(u::g_cc_to_kg_m3(v)), v);
    expect_rel(u::j_kg_to_kj_kg(u::kj_kg_to_j_kg(v)), v);
    expect_rel(u::pa_per_k_to_mbar_per_k(u::mbar_per_k_to_pa_per_k(v)), v);
  }
}

// The conversions are usable in constant expressions (the library tables rely on it).
static_assert(u::gpa_to_pa(2.0) == 2e9);
static_assert(u::km_s_to_m_s(1.0) == 1e3);
