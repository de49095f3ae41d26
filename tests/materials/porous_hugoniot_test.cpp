// The Mie-Grueneisen-consistent porous Hugoniot against an independent solution written here
// from the equations, not from the engine's EOS: a powder of porosity phi at rest (rho_00 =
// (1 - phi) rho_s, p = 0, e = 0) shocked to particle velocity up reaches the state with
//   mass and momentum   p = rho_00 Us up,  rho_00 Us = rho (Us - up),
//   energy              e = p (1/rho_00 - 1/rho) / 2 = up^2 / 2,
//   and the solid's EOS p = P_H(mu) + g(mu) rho_s (e - e_H(mu)), mu = rho/rho_s - 1,
// with the linear Us-up reference P_H = rho_s C0^2 mu (1 + mu) / (1 - (S1 - 1) mu)^2,
// e_H = P_H mu / (2 rho_s (1 + mu)) and g = gamma0 + (gamma0 - a) mu (eqs 24 and 28, the
// squared denominator; tension eq 29: P = rho_s C0^2 mu + gamma0 rho_s e).
#include <gtest/gtest.h>

#include <cmath>

#include "mesoshock/eos.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/theory.hpp"

namespace {

using mesoshock::MaterialParams;
using mesoshock::PorousModel;

// Table 1 for ni-alloy-1 (IN718), SI, typed in here rather than read from the library.
constexpr double kRho = 8260, kC0 = 4650, kS1 = 1.445, kGamma0 = 1.93, kA = 1.4;

double independent_eos(double rho, double e) {
  const double mu = rho / kRho - 1;
  if (mu < 0) return kRho * kC0 * kC0 * mu + kGamma0 * kRho * e;
  const double d = 1 - (kS1 - 1) * mu;
  const double ph = kRho * kC0 * kC0 * mu * (1 + mu) / (d * d);
  const double eh = ph * mu / (2 * kRho * (1 + mu));
  return ph + (kGamma0 + (kGamma0 - kA) * mu) * kRho * (e - eh);
}

struct State {
  double rho, p, us;
};

// Bisection on rho in (rho_00, 2 rho_s) of EOS(rho, up^2/2) - rho_00 rho up^2 / (rho - rho_00),
// negative near rho_00 and positive at 2 rho_s for these velocities; 200 halvings reach the
// double's resolution.
State independent_porous_hugoniot(double phi, double up) {
  const double r00 = (1 - phi) * kRho, e = 0.5 * up * up;
  auto f = [&](double r) { return independent_eos(r, e) - r00 * r * up * up / (r - r00); };
  double lo = r00 * (1 + 1e-12), hi = 2 * kRho;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  const double rho = 0.5 * (lo + hi), us = up * rho / (rho - r00);
  return {rho, r00 * us * up, us};
}

MaterialParams ni() {
  return *mesoshock::find_material("ni-alloy-1");
}

TEST(PorousHugoniot, ConsistentMatchesAnIndependentSolution) {
  const MaterialParams m = ni();
  ASSERT_EQ(m.rho0, kRho);
  ASSERT_EQ(m.c0, kC0);
  for (double up : {100.0, 500.0, 1000.0, 2000.0, 5000.0}) {
    SCOPED_TRACE(up);
    const auto h = mesoshock::porous_hugoniot(m, 0.4, up);
    const State want = independent_porous_hugoniot(0.4, up);
    // Both solve the same equations to round-off; the engine's EOS evaluates them in another
    // order (and continues the reference curve only beyond D = 1/4, not reached here):
    // 1e-9 relative leaves room for that and for the engine's bisection tolerance.
    EXPECT_NEAR(h.rho, want.rho, 1e-9 * want.rho);
    EXPECT_NEAR(h.p, want.p, 1e-9 * want.p);
    EXPECT_NEAR(h.us, want.us, 1e-9 * want.us);
    EXPECT_EQ(h.e, 0.5 * up * up);
    // The state is on the engine's own EOS surface.
    EXPECT_NEAR(mesoshock::MieGruneisenEos(m).pressure(h.rho, h.e), h.p, 1e-9 * h.p);
  }
}

// The figures the consistent Hugoniot gives for ni-alloy-1 at porosity 0.4 (12.00, 45.27,
// 250.0 GPa at 1, 2, 5 km/s), to the digits printed: half a unit of the last digit.
TEST(PorousHugoniot, FiguresAtPorosity04) {
  const MaterialParams m = ni();
  EXPECT_NEAR(mesoshock::porous_hugoniot(m, 0.4, 1000).p / 1e9, 12.00, 0.005);
  EXPECT_NEAR(mesoshock::porous_hugoniot(m, 0.4, 2000).p / 1e9, 45.27, 0.005);
  EXPECT_NEAR(mesoshock::porous_hugoniot(m, 0.4, 5000).p / 1e9, 250.0, 0.05);
  // The snowplow overstates it by 0.9%, 3.2%, 9.5% and 24% (rounded to 0.1 point: 0.05 of a
  // per cent either way), and its density is the solid's where the consistent one is above it.
  const double up[] = {500, 1000, 2000, 5000}, excess[] = {0.9, 3.2, 9.5, 23.9};
  for (int k = 0; k < 4; ++k) {
    const auto c = mesoshock::porous_hugoniot(m, 0.4, up[k]);
    const auto s = mesoshock::porous_hugoniot(m, 0.4, up[k], PorousModel::kSnowplow);
    EXPECT_NEAR(100 * (s.p / c.p - 1), excess[k], 0.05) << up[k];
    EXPECT_EQ(s.rho, kRho);
    EXPECT_GT(c.rho, kRho);
  }
}

// At high porosity the heat of compaction is large enough that the shocked state expands below
// the solid density (the anomalous porous Hugoniot): the solver must find it on eq (29)'s side.
TEST(PorousHugoniot, HighPorosityExpandsBelowTheSolidDensity) {
  const MaterialParams m = ni();
  const auto h = mesoshock::porous_hugoniot(m, 0.9, 5000);
  const State want = independent_porous_hugoniot(0.9, 5000);
  EXPECT_NEAR(h.rho, want.rho, 1e-9 * want.rho);
  EXPECT_NEAR(h.p, want.p, 1e-9 * want.p);
  EXPECT_GT(h.rho, 0.1 * kRho);
}

TEST(PorousHugoniot, PredictSaysWhichAndReadsPcOnIt) {
  const MaterialParams m = ni();
  const auto c = mesoshock::predict(m, 0.4, 1000);
  EXPECT_EQ(c.porous_model, PorousModel::kConsistent);
  EXPECT_EQ(mesoshock::porous_model_name(c.porous_model), "consistent");
  EXPECT_NEAR(c.p_st, independent_porous_hugoniot(0.4, 1000).p, 1e-9 * c.p_st);
  EXPECT_NEAR(c.rho_st, independent_porous_hugoniot(0.4, 1000).rho, 1e-9 * c.rho_st);
  // P_c1 on the consistent Hugoniot: at u = sqrt(2 E_ds / 0.5) = 0.508 km/s, 1% below eq (13)'s
  // snowplow 3.2017 GPa.
  const double u1 = std::sqrt(2 * c.e_ds / 0.5);
  EXPECT_NEAR(c.p_c1, independent_porous_hugoniot(0.4, u1).p, 1e-9 * c.p_c1);
  const auto s = mesoshock::predict(m, 0.4, 1000, PorousModel::kSnowplow);
  EXPECT_LT(c.p_c1, s.p_c1);
  EXPECT_GT(c.p_c1, 0.98 * s.p_c1);
  EXPECT_EQ(mesoshock::parse_porous_model("snowplow", "porous_model"), PorousModel::kSnowplow);
  EXPECT_THROW(mesoshock::parse_porous_model("Snowplow", "porous_model"), std::invalid_argument);
}

}  // namespace
