// Steinberg-Guinan G and Y, eqs (19)-(22), and the radial return of eqs (16)-(18).
#include "mesoshock/strength.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "mesoshock/eos.hpp"
#include "mesoshock/material.hpp"

using mesoshock::Deviator;
using mesoshock::find_material;
using mesoshock::MaterialParams;
using mesoshock::radial_return;
using mesoshock::SteinbergGuinan;

namespace {
MaterialParams get(const std::string& name) {
  return *find_material(name);
}
constexpr double kRel = 1e-12;  // closed-form expressions, a few roundings
}  // namespace

TEST(SteinbergGuinan, ReferenceStateGivesG0Y0) {
  for (const char* name : {"ni-alloy-1", "stainless-steel"}) {
    const auto m = get(name);
    const mesoshock::MieGruneisenEos eos(m);
    const SteinbergGuinan sg(m, eos);
    const auto s = sg.evaluate(m.rho0, 0.0, 0.0, 0.0);
    // T = 300 K exactly, E = 0 so the softening factor is exp(0) = 1: exact.
    EXPECT_EQ(s.shear_modulus, m.g0) << name;
    EXPECT_EQ(s.yield, m.y0) << name;
  }
}

TEST(SteinbergGuinan, PressureHardening) {
  const auto m = get("ni-alloy-1");
  const mesoshock::MieGruneisenEos eos(m);
  const SteinbergGuinan sg(m, eos);
  const double p = 10e9;
  const auto s = sg.evaluate(m.rho0, 0.0, p, 0.0);
  // Eq (19) at eta = 1: G0 (1 + A P); A = 1.63 / Mbar, P = 0.1 Mbar: G = 0.85 * 1.163 Mbar.
  EXPECT_NEAR(s.shear_modulus, 85e9 * 1.163, kRel * 85e9);
  EXPECT_NEAR(s.yield, 0.7136e9 * 1.1, kRel * 0.7136e9);  // A' = 1 / Mbar
  // At eta = 1.2 the pressure term is divided by eta^(1/3); thermal terms enter through T.
  const double rho = 1.2 * m.rho0, e = 3e4;
  const double t = eos.temperature(rho, e);
  const auto s2 = sg.evaluate(rho, e, p, 0.0);
  const double soft = std::exp(-m.f * m.rho0 * e / (eos.melt_energy_volumetric(1.2) - m.rho0 * e));
  const double g_want = m.g0 * (1 + m.a_g * p / std::cbrt(1.2) - m.b * (t - 300)) * soft;
  EXPECT_NEAR(s2.shear_modulus, g_want, kRel * g_want);
}

TEST(SteinbergGuinan, WorkHardeningAndCap) {
  const auto m = get("ni-alloy-1");
  const mesoshock::MieGruneisenEos eos(m);
  const SteinbergGuinan sg(m, eos);
  // Eq (21): Y0 (1 + 2.75 * 0.1)^0.475 = 0.7136 GPa * 1.1223... below Y_max = 1.2 GPa.
  const double want = 0.7136e9 * std::pow(1.275, 0.475);
  EXPECT_NEAR(sg.evaluate(m.rho0, 0.0, 0.0, 0.1).yield, want, kRel * want);
  // Large strain: (1 + 27.5)^0.475 = 4.9 would give 3.5 GPa; capped at Y_max.
  EXPECT_EQ(sg.evaluate(m.rho0, 0.0, 0.0, 10.0).yield, m.y_max);
  // The shear modulus does not harden.
  EXPECT_EQ(sg.evaluate(m.rho0, 0.0, 0.0, 10.0).shear_modulus, m.g0);
}

// Eq (21) is read from a Hermite table between zero strain and saturation: at the reference
// state (T = 300 K, E = 0, P = 0: no pressure, thermal or softening factor) the yield is the
// work-hardening term itself, and must match the formula to 1e-12 relative at strains off the
// table's nodes (the table's error bound is 4e-14 for IN-718; a slope of the wrong sign or an
// index off by one errs by 1e-6 or more), and be at the cap beyond saturation.
TEST(SteinbergGuinan, WorkHardeningTableMatchesEq21) {
  for (const char* name : {"ni-alloy-1", "stainless-steel"}) {
    const auto m = get(name);
    const mesoshock::MieGruneisenEos eos(m);
    const SteinbergGuinan sg(m, eos);
    for (double eps = 1.37e-5; eps < 1.0; eps *= 1.0731) {
      const double want = std::min(m.y0 * std::pow(1.0 + m.beta * (m.eps_i + eps), m.n), m.y_max);
      ASSERT_NEAR(sg.evaluate(m.rho0, 0.0, 0.0, eps).yield, want, kRel * want)
          << name << " eps " << eps;
    }
  }
}

TEST(SteinbergGuinan, ThermalSofteningAndMelt) {
  const auto m = get("stainless-steel");
  const mesoshock::MieGruneisenEos eos(m);
  const SteinbergGuinan sg(m, eos);
  // Heat by 500 K at rho0: G = G0 (1 - B 500) exp(-f E / (E_m - E)), E = c_p 500.
  const double e = m.cp_specific() * 500.0;
  const double E = m.rho0 * e, em = eos.melt_energy_volumetric(1.0);
  const double g_want = m.g0 * (1 - m.b * 500.0) * std::exp(-m.f * E / (em - E));
  // T is 800 K to ~1e-13 K (rounding of e), so 1e-12 relative holds.
  EXPECT_NEAR(sg.evaluate(m.rho0, e, 0.0, 0.0).shear_modulus, g_want, kRel * g_want);
  // At and beyond the melt energy of eq (22) both vanish.
  const double e_melt = em / m.rho0;
  EXPECT_EQ(sg.evaluate(m.rho0, e_melt, 0.0, 0.0).yield, 0.0);
  EXPECT_EQ(sg.evaluate(m.rho0, e_melt * 1.01, 0.0, 0.0).shear_modulus, 0.0);
  // Just below melt the softening factor exp(-f E/(E_m - E)) = exp(-1000) drives G to ~0.
  EXPECT_LT(sg.evaluate(m.rho0, e_melt * (1 - 1e-6), 0.0, 0.0).shear_modulus, 1e-300);
  // B (T - 300) > 1 would make G negative (T ~ 2500 K is below melt only under compression):
  // clamped at zero.
  const double e_hot = m.cp_specific() * 2500.0;
  EXPECT_GE(sg.evaluate(1.5 * m.rho0, e_hot, 0.0, 0.0).shear_modulus, 0.0);
}

TEST(SteinbergGuinan, ColdTensionClampsSofteningFactorAtOne) {
  const auto m = get("ni-alloy-1");
  const mesoshock::MieGruneisenEos eos(m);
  const SteinbergGuinan sg(m, eos);
  // E < 0: the factor is clamped to 1, only the thermal term remains.
  const double rho = 0.95 * m.rho0, e = -2e4;
  const double t = eos.temperature(rho, e);
  const double p = eos.pressure(rho, e);
  const double want = m.g0 * (1 + m.a_g * p / std::cbrt(0.95) - m.b * (t - 300));
  EXPECT_NEAR(sg.evaluate(rho, e, p, 0).shear_modulus, want, kRel * m.g0);
  // Strong tension: 1 + A P / eta^(1/3) < 0 is clamped to zero rather than negative.
  EXPECT_EQ(sg.evaluate(m.rho0, 0.0, -1e12, 0.0).shear_modulus, 0.0);
  EXPECT_EQ(sg.evaluate(m.rho0, 0.0, -1e12, 0.0).yield, 0.0);
}

TEST(SteinbergGuinan, FluidAndIdealGasHaveNoStrength) {
  const auto fluid = get("ni-alloy-1-fluid");
  const mesoshock::MieGruneisenEos fluid_eos(fluid);
  const auto s = SteinbergGuinan(fluid, fluid_eos).evaluate(fluid.rho0, 0.0, 1e9, 0.0);
  EXPECT_EQ(s.shear_modulus, 0.0);
  EXPECT_EQ(s.yield, 0.0);
  const auto gas = mesoshock::ideal_gas(1.4);
  const auto gas_eos = mesoshock::make_eos(gas);
  const auto g = SteinbergGuinan(gas, *gas_eos).evaluate(1.0, 2.5, 1.0, 0.0);
  EXPECT_EQ(g.yield, 0.0);
}

namespace {
Deviator traceless(double xx, double yy, double xy) {
  return {xx, yy, xy, -(xx + yy)};
}
}  // namespace

TEST(Deviator, VonMises) {
  // Uniaxial stress sigma: deviator (2/3, -1/3, 0, -1/3) sigma -> von Mises = sigma.
  const Deviator s{2.0 / 3.0, -1.0 / 3.0, 0.0, -1.0 / 3.0};
  EXPECT_NEAR(s.von_mises(), 1.0, 1e-15);
  // Pure shear tau: von Mises = sqrt(3) tau.
  const Deviator t{0, 0, 2.0, 0};
  EXPECT_NEAR(t.von_mises(), 2.0 * std::sqrt(3.0), 1e-15);
}

TEST(RadialReturn, ElasticStaysUnchanged) {
  const auto trial = traceless(1e8, -3e8, 2e8);
  const auto r = radial_return(trial, 1e9, 80e9);
  EXPECT_FALSE(r.plastic);
  EXPECT_EQ(r.d_eps_p, 0.0);
  EXPECT_EQ(r.s.xx, trial.xx);
  EXPECT_EQ(r.s.yy, trial.yy);
  EXPECT_EQ(r.s.xy, trial.xy);
  EXPECT_EQ(r.s.zz, trial.zz);
}

TEST(RadialReturn, PlasticReturnsOntoSurface) {
  const double y = 0.7136e9, g = 85e9;
  const auto trial = traceless(2e9, -1.5e9, 0.8e9);
  const double vm = trial.von_mises();
  ASSERT_GT(vm, y);
  const auto r = radial_return(trial, y, g);
  EXPECT_TRUE(r.plastic);
  EXPECT_NEAR(r.s.von_mises(), y, 1e-12 * y);  // one scaling: rounding only
  EXPECT_NEAR(r.d_eps_p, (vm - y) / (3 * g), 1e-12 * (vm - y) / (3 * g));
  // Radial: the direction is kept, and the trace stays zero.
  EXPECT_NEAR(r.s.xx / trial.xx, y / vm, 1e-14);
  EXPECT_NEAR(r.s.xy / trial.xy, y / vm, 1e-14);
  EXPECT_NEAR(r.s.xx + r.s.yy + r.s.zz, 0.0, 1e-15 * y);
  // Idempotent: returning the returned deviator changes nothing.
  const auto again = radial_return(r.s, y, g);
  EXPECT_FALSE(again.plastic);
  EXPECT_EQ(again.d_eps_p, 0.0);
  EXPECT_EQ(again.s.xx, r.s.xx);
  EXPECT_EQ(again.s.xy, r.s.xy);
}

TEST(RadialReturn, ZeroYieldGivesZeroDeviator) {
  const auto trial = traceless(1e8, 2e8, -5e7);
  const auto r = radial_return(trial, 0.0, 0.0);
  EXPECT_EQ(r.s.xx, 0.0);
  EXPECT_EQ(r.s.yy, 0.0);
  EXPECT_EQ(r.s.xy, 0.0);
  EXPECT_EQ(r.s.zz, 0.0);
  EXPECT_EQ(r.d_eps_p, 0.0);  // no shear modulus: no meaningful plastic strain
  // A zero deviator with zero yield is elastic (nothing to return).
  EXPECT_FALSE(radial_return(Deviator{}, 0.0, 0.0).plastic);
}

// The row form of the model (evaluate_range, which the strength update calls) gives evaluate()'s
// bits for every wanted cell: states inside the isentrope tables and outside them, void, cold
// tension, near and beyond the melt energy, and strains unstrained, tabulated, saturated,
// negative and NaN. Cells not wanted may hold anything, here NaN.
TEST(SteinbergGuinan, RangeMatchesEvaluateBitForBit) {
  for (const char* name :
       {"ni-alloy-1", "stainless-steel", "ni-alloy-1-heavy", "ni-alloy-1-fluid"}) {
    const auto m = get(name);
    const mesoshock::MieGruneisenEos eos(m);
    const SteinbergGuinan sg(m, eos);
    std::vector<double> rho, e, p, eps;
    std::vector<std::uint8_t> wanted;
    const double nan = std::nan("");
    for (int i = 0; i <= 70; ++i)
      for (int k = 0; k <= 30; ++k)
        for (const double strain : {nan, -1.0, 0.0, 1e-4, 0.02, 0.3, 0.7, 0.75, 10.0}) {
          const double eta = 0.05 * i;  // 0 to 3.5: void, below and above the tables
          const double spec = -3e5 + 1e5 * k * (k < 25 ? 1 : 4);  // J/kg, up to beyond the melt
          rho.push_back(eta * m.rho0);
          e.push_back(spec);
          p.push_back(rho.back() > 0 ? eos.pressure(rho.back(), spec) : 0.0);
          eps.push_back(strain);
          wanted.push_back((i + k) % 13 == 0 ? 0 : 1);
          if (wanted.back() == 0) rho.back() = nan;  // not wanted: any value
        }
    const std::size_t n = rho.size();
    std::vector<double> shear(n), yield(n), melt_rows(3 * n);
    sg.evaluate_range(0, n, wanted.data(), rho.data(), e.data(), p.data(), eps.data(), shear.data(),
                      yield.data(),
                      {melt_rows.data(), melt_rows.data() + n, melt_rows.data() + 2 * n});
    std::size_t differ = 0, molten = 0, outside = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (wanted[i] == 0) continue;
      const auto s = sg.evaluate(rho[i], e[i], p[i], eps[i]);
      differ += std::memcmp(&s.shear_modulus, &shear[i], sizeof(double)) != 0;
      differ += std::memcmp(&s.yield, &yield[i], sizeof(double)) != 0;
      molten += s.shear_modulus == 0 && rho[i] > 0;
      outside += rho[i] > 3.0 * m.rho0 || (rho[i] > 0 && rho[i] < 0.5 * m.rho0);
    }
    EXPECT_EQ(differ, 0u) << name;
    // The grid reaches the branches the row form hands to evaluate().
    if (m.has_strength()) {
      EXPECT_GT(molten, 0u) << name;
      EXPECT_GT(outside, 0u) << name;
    }
  }
}
