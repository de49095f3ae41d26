// Mie-Grueneisen EOS of eqs (24)-(29), its cold energy (27), temperature (25) and melt (22)-(23),
// and the ideal gas.
#include "mesoshock/eos.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mesoshock/material.hpp"

using mesoshock::find_material;
using mesoshock::MaterialParams;
using mesoshock::MieGruneisenEos;

namespace {

MaterialParams get(const std::string& name) {
  return *find_material(name);
}

double theta(const MaterialParams& m, double eta) {
  return std::exp(m.a * (1.0 - 1.0 / eta)) * std::pow(eta, m.gamma0 - m.a);
}

// Reference isentrope by an independent, 100x finer RK4 than the EOS table, using only the
// public pressure: dE/deta = P(rho0 eta, E / rho0) / eta^2 from (1, 0).
double fine_isentrope(const MieGruneisenEos& eos, double eta_end) {
  const auto& m = eos.params();
  auto f = [&](double eta, double E) {
    return eos.pressure(m.rho0 * eta, E / m.rho0) / (eta * eta);
  };
  const int steps = static_cast<int>(std::ceil(std::abs(eta_end - 1.0) / 1e-5));
  const double h = (eta_end - 1.0) / steps;
  double eta = 1.0, E = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double k1 = f(eta, E);
    const double k2 = f(eta + 0.5 * h, E + 0.5 * h * k1);
    const double k3 = f(eta + 0.5 * h, E + 0.5 * h * k2);
    const double k4 = f(eta + h, E + h * k3);
    E += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
    eta += h;
  }
  return E;
}

const std::vector<std::string> kTable1 = {"ni-alloy-1", "stainless-steel"};

}  // namespace

// Required: the Us = C0 + S1 up Hugoniot lies on the EOS surface. With the squared denominator
// of eq (28) this holds identically; 1e-9 relative leaves room only for rounding (the terms are
// O(P) and cancel to ~1e-15), so the unsquared printed form (off by 1-50% here) fails.
TEST(MieGruneisen, HugoniotConsistency) {
  for (const auto& name : kTable1) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    for (double up_km_s = 0.05; up_km_s <= 5.0 + 1e-12; up_km_s += 0.05) {
      const double up = up_km_s * 1e3;
      const double us = m.c0 + m.s1 * up;
      const double eta = us / (us - up);
      const double p_h = m.rho0 * us * up;
      const double e_h = 0.5 * up * up;
      EXPECT_NEAR(eos.pressure(m.rho0 * eta, e_h), p_h, 1e-9 * p_h) << name << " up=" << up;
    }
  }
}

TEST(MieGruneisen, ReferenceStateAndTensionBranch) {
  const auto m = get("ni-alloy-1");
  const MieGruneisenEos eos(m);
  EXPECT_EQ(eos.pressure(m.rho0, 0.0), 0.0);
  // Eq (29) exactly: P = rho0 C0^2 mu + gamma0 rho0 e (a few roundings: 1e-14 relative).
  const double mu = -0.1, e = 2.0e4;
  const double want = m.rho0 * m.c0 * m.c0 * mu + m.gamma0 * m.rho0 * e;
  EXPECT_NEAR(eos.pressure(m.rho0 * (1 + mu), e), want, 1e-14 * std::abs(want));
  // Grueneisen coefficient at the reference density: dP/de = gamma0 rho0 on both sides of mu = 0.
  const double de = 1e4;
  for (double eta : {1.0 - 1e-9, 1.0 + 1e-9}) {
    const double slope = (eos.pressure(m.rho0 * eta, de) - eos.pressure(m.rho0 * eta, 0)) / de;
    EXPECT_NEAR(slope, m.gamma0 * m.rho0, 1e-6 * m.gamma0 * m.rho0);  // O(mu) = 1e-9 + rounding
  }
  // Continuity across mu = 0: both branches give rho0 C0^2 mu to first order; at |mu| = 1e-8
  // the second-order difference is ~1e-16 of rho0 C0^2, checked to 1e-12 of the bulk modulus.
  const double k = m.rho0 * m.c0 * m.c0;
  EXPECT_NEAR(eos.pressure(m.rho0 * (1 + 1e-8), 0) + eos.pressure(m.rho0 * (1 - 1e-8), 0), 0.0,
              1e-12 * k);
}

// Compression with e = 0 along the printed coefficients, independently of the EOS code.
TEST(MieGruneisen, CompressionBranchFormula) {
  const auto m = get("stainless-steel");
  const MieGruneisenEos eos(m);
  const double mu = 0.3, e = 1.0e5;
  const double d = 1.0 - (m.s1 - 1.0) * mu;
  const double want = m.rho0 * m.c0 * m.c0 * mu *
                          (2.0 + (2.0 - m.gamma0) * mu - (m.gamma0 - m.a) * mu * mu) /
                          (2.0 * d * d) +
                      (m.gamma0 + (m.gamma0 - m.a) * mu) * m.rho0 * e;
  EXPECT_NEAR(eos.pressure(m.rho0 * (1 + mu), e), want, 1e-13 * want);
}

// Nonzero S2, S3: the general eq (30) Hugoniot, solved by iteration here, still lies on eq (28).
TEST(MieGruneisen, HugoniotConsistencyWithS2S3) {
  auto m = get("ni-alloy-1");
  m.s2 = 0.3;
  m.s3 = -0.2;
  const MieGruneisenEos eos(m);
  for (double up : {100.0, 1000.0, 3000.0}) {
    double us = m.c0 + m.s1 * up;
    for (int i = 0; i < 200; ++i) {
      const double x = up / us;
      us = m.c0 + m.s1 * up + m.s2 * x * up + m.s3 * x * x * up;
    }
    const double eta = us / (us - up), p_h = m.rho0 * us * up;
    EXPECT_NEAR(eos.pressure(m.rho0 * eta, 0.5 * up * up), p_h, 1e-9 * p_h) << up;
  }
}

// c^2 = dP/drho at constant entropy: compare with a centred difference along de = P/rho^2 drho.
// The difference has O(h^2) truncation ~1e-10 at h = 1e-5 rho plus rounding ~1e-16 P/h:
// 1e-6 relative is safe and still far below any missing term (the P/rho^2 term is ~1-30%).
TEST(MieGruneisen, SoundSpeedIsIsentropicDerivative) {
  for (const auto& name : kTable1) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    for (double eta : {0.97, 1.05, 1.3, 1.7}) {
      for (double e : {0.0, 2e5, 1e6}) {
        const double rho = m.rho0 * eta;
        const double p = eos.pressure(rho, e);
        const double h = 1e-5 * rho;
        const double dedrho = p / (rho * rho);
        const double c2_fd =
            (eos.pressure(rho + h, e + dedrho * h) - eos.pressure(rho - h, e - dedrho * h)) /
            (2 * h);
        const double c = eos.sound_speed(rho, e);
        EXPECT_NEAR(c * c, c2_fd, 1e-6 * c2_fd) << name << " eta=" << eta << " e=" << e;
      }
    }
    // At the reference state the sound speed is the bulk sound speed C0 (to rounding).
    EXPECT_NEAR(eos.sound_speed(m.rho0, 0.0), m.c0, 1e-12 * m.c0);
  }
}

// Strong tension: c^2 from the formula goes negative; the floor (0.1 C0)^2 keeps it finite.
TEST(MieGruneisen, SoundSpeedFloorInTension) {
  const auto m = get("ni-alloy-1");
  const MieGruneisenEos eos(m);
  for (double eta : {0.5, 0.3, 0.05, 0.0}) {
    const double c = eos.sound_speed(m.rho0 * eta, -1e5);
    EXPECT_TRUE(std::isfinite(c));
    EXPECT_GE(c, 0.1 * m.c0 * (1 - 1e-15));
  }
  EXPECT_DOUBLE_EQ(eos.sound_speed(m.rho0 * 0.3, 0.0), 0.1 * m.c0);  // c^2 < 0 there
}

// Near mu = 1/(S1 - 1) the eq (28) denominator vanishes; beyond D = 1/4 the reference curve is
// continued linearly, so pressure and sound speed stay finite and increasing.
TEST(MieGruneisen, DenominatorGuard) {
  const auto m = get("stainless-steel");  // 1/(S1 - 1) = 2.04: eta = 3.04
  const MieGruneisenEos eos(m);
  double last = 0;
  for (double eta = 1.1; eta <= 6.0; eta += 0.1) {
    const double p = eos.pressure(m.rho0 * eta, 0.0);
    const double c = eos.sound_speed(m.rho0 * eta, 0.0);
    EXPECT_TRUE(std::isfinite(p) && std::isfinite(c)) << eta;
    EXPECT_GT(p, last) << eta;
    last = p;
  }
}

TEST(MieGruneisen, BatchedEqualsScalar) {
  const auto m = get("ni-alloy-1");
  const MieGruneisenEos eos(m);
  const std::vector<double> rho = {4000, 8260, 9000, 12000, 15000};
  const std::vector<double> e = {-1e4, 0, 5e4, 4e5, 2e6};
  std::vector<double> p(rho.size()), c(rho.size());
  eos.pressure_soundspeed(rho.size(), rho.data(), e.data(), p.data(), c.data());
  for (std::size_t i = 0; i < rho.size(); ++i) {
    EXPECT_EQ(p[i], eos.pressure(rho[i], e[i]));  // the same arithmetic: bitwise equal
    EXPECT_EQ(c[i], eos.sound_speed(rho[i], e[i]));
  }
}

// Eq (27): E_c(1) = -300 c_p; the isentrope part E_s = E_c + 300 c_p theta matches an
// independent integration 100x finer. Both RK4 errors are ~1e-12 relative and the Hermite
// interpolation error ~1e-13: 1e-8 relative is the stated accuracy target with margin.
TEST(MieGruneisen, ColdEnergyIsentrope) {
  for (const auto& name : kTable1) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    EXPECT_NEAR(eos.cold_energy_volumetric(1.0), -300.0 * m.cp_volumetric,
                1e-15 * 300.0 * m.cp_volumetric);
    for (double eta : {0.6, 0.8, 0.95, 1.05, 1.2345, 1.6, 2.2, 2.9}) {
      const double es = eos.cold_energy_volumetric(eta) + 300.0 * m.cp_volumetric * theta(m, eta);
      const double want = fine_isentrope(eos, eta);
      // Below eta ~ 0.9 the isentrope has crossed the tension cutoff, whose kink in P(eta)
      // costs RK4 its order on the one step that holds it (measured 2.5e-7): 1e-6 there.
      const double tol = eta < 0.92 ? 1e-6 : 1e-8;
      EXPECT_NEAR(es, want, tol * std::abs(want)) << name << " eta=" << eta;
    }
  }
}

TEST(MieGruneisen, TemperatureReferenceAndIsentrope) {
  for (const auto& name : kTable1) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    EXPECT_EQ(eos.temperature(m.rho0, 0.0), 300.0);  // exactly, by construction
    // Along the isentrope through (rho0, 300 K), T = 300 theta(eta) (dT/T = -gamma dV/V).
    // E on the isentrope is rebuilt from E_c, so rounding of ~1e-16 E / c_p ~ 1e-12 K enters.
    for (double eta : {0.7, 0.9, 1.1, 1.5, 2.0}) {
      const double es = eos.cold_energy_volumetric(eta) + 300.0 * m.cp_volumetric * theta(m, eta);
      const double t = eos.temperature(m.rho0 * eta, es / m.rho0);
      EXPECT_NEAR(t, 300.0 * theta(m, eta), 1e-9 * 300.0 * theta(m, eta)) << eta;
    }
    // Eq (25) with constant c_p: T is linear in e with slope 1/c_p,specific = rho0/c_p,vol.
    const double rho = 1.3 * m.rho0;
    const double slope = (eos.temperature(rho, 5e5) - eos.temperature(rho, 1e5)) / 4e5;
    EXPECT_NEAR(slope, m.rho0 / m.cp_volumetric, 1e-9 * m.rho0 / m.cp_volumetric);
  }
}

// Heating at the reference density: e = c_p,specific * 700 K gives 1000 K (eq 25). Rounding only.
TEST(MieGruneisen, TemperatureFromHeating) {
  const auto m = get("ni-alloy-1");
  const MieGruneisenEos eos(m);
  EXPECT_NEAR(eos.temperature(m.rho0, m.cp_specific() * 700.0), 1000.0, 1e-10);
}

TEST(MieGruneisen, MeltTemperatureAndEnergy) {
  const auto m = get("ni-alloy-1");
  const MieGruneisenEos eos(m);
  EXPECT_DOUBLE_EQ(eos.melt_temperature(1.0), 2330.0);
  // Eq (23) at eta = 1.25: 2330 exp(2 * 1.4 * 0.2) 1.25^(2 (1.93 - 1.4 - 1/3)).
  const double want = 2330.0 * std::exp(0.56) * std::pow(1.25, 2.0 * (0.53 - 1.0 / 3.0));
  EXPECT_NEAR(eos.melt_temperature(1.25), want, 1e-12 * want);
  // Eq (22) at eta = 1: E_m = c_p (T_m0 - 300) = 4.01e6 * 2030 J/m^3 = 985.5 kJ/kg * rho0.
  EXPECT_NEAR(eos.melt_energy_volumetric(1.0), 4.01e6 * 2030.0, 1e-9 * 4.01e6 * 2030.0);
  // Melt energy is exactly where eq (25) gives T_m.
  for (double eta : {0.9, 1.0, 1.4}) {
    const double em = eos.melt_energy_volumetric(eta);
    EXPECT_NEAR(eos.temperature(m.rho0 * eta, em / m.rho0), eos.melt_temperature(eta),
                1e-9 * eos.melt_temperature(eta));
  }
}

// The strength model reads melt energy and temperature through the combined call; it must give
// the numbers of the two separate ones across compression, tension and hot states. The
// temperature shares their arithmetic and is equal bit for bit. The melt energy forms eq (23)
// as T_m0 theta^2 / eta^(2/3) with the tabulated theta in place of the formula's own exp and
// pow: equal to 1e-12 relative (theta's table is good to 1e-13, see the test below; a wrong
// exponent in the identity would be off by percents at eta = 0.8 or 1.5). eta_inv_cbrt is
// eta^(-1/3) from its own Hermite table, whose error bound is 1.8e-13 at eta = 0.5 (the
// tolerance, 3e-13 relative, is that bound plus rounding; a slope of the wrong sign gives 1e-7
// between nodes). The compressions include points between the table's nodes (1.0737, 2.2222).
TEST(MieGruneisen, MeltAndTemperatureMatchTheSeparateCalls) {
  for (const char* name : {"ni-alloy-1", "stainless-steel", "ni-alloy-1-heavy"}) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    for (double eta : {0.45, 0.5005, 0.8, 1.0, 1.07, 1.0737, 1.5, 2.2222, 3.2})
      for (double e : {-5e4, 0.0, 2e5, 1.5e6}) {
        const double rho = m.rho0 * eta;
        const auto both = eos.melt_and_temperature(rho, e);
        const double want = eos.melt_energy_volumetric(rho / m.rho0);
        EXPECT_NEAR(both.melt_energy_volumetric, want, 1e-12 * std::abs(want))
            << name << " eta " << eta << " e " << e;
        const double inv_cbrt = 1.0 / std::cbrt(rho / m.rho0);
        EXPECT_NEAR(both.eta_inv_cbrt, inv_cbrt, 3e-13 * inv_cbrt) << name << " eta " << eta;
        EXPECT_EQ(both.temperature, eos.temperature(rho, e)) << name << " eta " << eta;
      }
  }
}

// theta(eta) = exp(a (1 - 1/eta)) eta^(gamma0 - a) is read from a cubic Hermite table with
// exact slopes on a 0.001 grid in eta: its error is O(h^4 theta'''') ~ 1e-14. The tolerance,
// 1e-12 relative, leaves room for rounding; slopes off by 0.1% give errors of 2e-8
// between nodes. Outside [0.5, 3] the formula itself is used.
TEST(MieGruneisen, TabulatedTemperatureFactorMatchesItsFormula) {
  for (const char* name : {"ni-alloy-1", "stainless-steel"}) {
    const auto m = get(name);
    const MieGruneisenEos eos(m);
    for (double eta = 0.3; eta <= 3.4; eta += 0.000737) {
      const double want = std::exp(m.a * (1.0 - 1.0 / eta)) * std::pow(eta, m.gamma0 - m.a);
      ASSERT_NEAR(eos.isentrope_temperature_factor(eta), want, 1e-12 * want)
          << name << " eta " << eta;
    }
  }
}

TEST(MieGruneisen, RejectsNonMieGruneisenOrInvalid) {
  EXPECT_THROW(MieGruneisenEos(mesoshock::ideal_gas(1.4)), std::invalid_argument);
  auto m = get("ni-alloy-1");
  m.rho0 = -1;
  EXPECT_THROW(MieGruneisenEos{m}, std::invalid_argument);
}

TEST(IdealGas, PressureSoundSpeedAndFactory) {
  const auto eos = mesoshock::make_eos(mesoshock::ideal_gas(1.4));
  ASSERT_NE(dynamic_cast<const mesoshock::IdealGasEos*>(eos.get()), nullptr);
  // Sod left state: rho = 1, p = 1 -> e = p / ((gamma - 1) rho) = 2.5, c = sqrt(1.4).
  EXPECT_NEAR(eos->pressure(1.0, 2.5), 1.0, 1e-15);
  EXPECT_NEAR(eos->sound_speed(1.0, 2.5), std::sqrt(1.4), 1e-15);
  EXPECT_NEAR(eos->pressure(0.125, 2.0), 0.1, 1e-15);  // Sod right state
  EXPECT_EQ(eos->sound_speed(1.0, -1.0), 0.0);         // no NaN for negative energy
  EXPECT_EQ(eos->temperature(1.0, 3.0), 3.0);          // cv = 1
  const auto mg = mesoshock::make_eos(get("ni-alloy-1"));
  EXPECT_NE(dynamic_cast<const MieGruneisenEos*>(mg.get()), nullptr);
  EXPECT_THROW(mesoshock::make_eos(mesoshock::ideal_gas(1.0)), std::invalid_argument);
}

// Tension: eq (29) down to the cutoff at -10% of rho0 C0^2, held there beyond (eos.cpp).
namespace mesoshock {
TEST(MieGruneisen, TensionFollowsEq29ThenHoldsTheCutoff) {
  const auto m = *find_material("ni-alloy-1");
  const MieGruneisenEos eos(m);
  const double k = m.rho0 * m.c0 * m.c0;
  // Mild tension (mu = -0.03, e = 0): eq (29), P = rho0 C0^2 mu, to rounding.
  EXPECT_NEAR(eos.pressure(0.97 * m.rho0, 0.0), -0.03 * k, 1e-12 * k);
  // Strong tension (mu = -0.5): eq (29) would give -0.5 rho0 C0^2; the cutoff holds -0.1.
  EXPECT_DOUBLE_EQ(eos.pressure(0.5 * m.rho0, 0.0), -0.1 * k);
  // A hot expanded state above the cutoff is untouched: mu = -0.2, e = 2 MJ/kg.
  EXPECT_NEAR(eos.pressure(0.8 * m.rho0, 2e6), -0.2 * k + m.gamma0 * m.rho0 * 2e6, 1e-12 * k);
}
}  // namespace mesoshock
