// Shock theory: Hugoniots, eq (38), Nesterenko's criterion (eqs 1-13) and the regime classifier
// against every row of the paper's Tables 10-17.
#include "mesoshock/theory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mesoshock/eos.hpp"
#include "mesoshock/material.hpp"

using mesoshock::find_material;
using mesoshock::MaterialParams;
using mesoshock::PorousModel;
using mesoshock::Regime;

namespace {
MaterialParams get(const std::string& name) {
  return *find_material(name);
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

TEST(Theory, RegimeNames) {
  EXPECT_EQ(mesoshock::regime_name(Regime::kQuasistatic), "quasistatic");
  EXPECT_EQ(mesoshock::regime_name(Regime::kQuasistaticDynamicLocally), "transitional");
  EXPECT_EQ(mesoshock::regime_name(Regime::kDynamic), "dynamic");
  // No label holds another, so that a substring filter (SQL LIKE '%dynamic%') finds one regime.
  const std::string labels[] = {"quasistatic", "transitional", "dynamic"};
  for (const auto& a : labels)
    for (const auto& b : labels) {
      if (a != b) {
        EXPECT_EQ(a.find(b), std::string::npos) << a << " holds " << b;
      }
    }
}

TEST(Theory, SolidHugoniotNiAlloy1At1KmS) {
  const auto m = get("ni-alloy-1");
  const auto h = mesoshock::solid_hugoniot(m, 1000.0);
  // Us = 4.65 + 1.445 * 1 km/s; P = 8260 * 6095 * 1000 Pa = 50.3447 GPa. Closed forms: 1e-12.
  EXPECT_NEAR(h.us, 6095.0, 1e-12 * 6095.0);
  EXPECT_NEAR(h.p, 8260.0 * 6095.0 * 1000.0, 1e-12 * h.p);
  EXPECT_NEAR(h.rho, 8260.0 * 6095.0 / 5095.0, 1e-12 * h.rho);
  EXPECT_EQ(h.e, 5.0e5);
  EXPECT_EQ(h.up, 1000.0);
  // The state lies on the EOS (Hugoniot consistency) ...
  const mesoshock::MieGruneisenEos eos(m);
  EXPECT_NEAR(eos.pressure(h.rho, h.e), h.p, 1e-9 * h.p);
  // ... and is hotter than the isentrope at that density: shock heating (T > 300 theta).
  EXPECT_GT(
      h.t, 300.0 * std::exp(m.a * (1 - m.rho0 / h.rho)) * std::pow(h.rho / m.rho0, m.gamma0 - m.a));
  // At rest: the reference state, T = 300 K exactly.
  const auto rest = mesoshock::solid_hugoniot(m, 0.0);
  EXPECT_EQ(rest.us, m.c0);
  EXPECT_EQ(rest.p, 0.0);
  EXPECT_EQ(rest.t, 300.0);
}

TEST(Theory, SolidHugoniotWithS2S3SolvesEq30) {
  auto m = get("stainless-steel");
  m.s2 = 0.4;
  m.s3 = 0.2;
  const double up = 2000.0;
  const auto h = mesoshock::solid_hugoniot(m, up);
  const double x = up / h.us;
  const double residual = h.us - (m.c0 + m.s1 * up + m.s2 * x * up + m.s3 * x * x * up);
  EXPECT_NEAR(residual, 0.0, 1e-10 * h.us);  // iteration stops at 1e-14 relative change
  EXPECT_NEAR(mesoshock::MieGruneisenEos(m).pressure(h.rho, h.e), h.p, 1e-9 * h.p);
}

TEST(Theory, SnowplowPorousHugoniotIsEq38) {
  const auto m = get("ni-alloy-1");
  const auto h = mesoshock::porous_hugoniot(m, 0.4, 1000.0, PorousModel::kSnowplow);
  // rho00 = 0.6 rho_s; Us = up / 0.4 = 2500 m/s; P = 0.6 * 8260 * 2500 * 1000 = 12.39 GPa.
  EXPECT_NEAR(h.us, 2500.0, 1e-12 * 2500.0);
  EXPECT_NEAR(h.p, 12.39e9, 1e-12 * 12.39e9);
  EXPECT_EQ(h.rho, m.rho0);
  EXPECT_EQ(h.e, 5.0e5);
  EXPECT_NEAR(mesoshock::stationary_shock_pressure(m.rho0, 0.6 * m.rho0, 1000.0), h.p, 1e-12 * h.p);
  // T from eq (25) at (rho_s, up^2/2): all of E is thermal at eta = 1 -> 300 + E / c_p.
  EXPECT_NEAR(h.t, 300.0 + m.rho0 * 5e5 / m.cp_volumetric, 1e-9 * h.t);
  // Porosity 0 is the solid Hugoniot.
  EXPECT_EQ(mesoshock::porous_hugoniot(m, 0.0, 1000.0).us, 6095.0);
  EXPECT_THROW(mesoshock::porous_hugoniot(m, 1.0, 1000.0), std::invalid_argument);
}

// The P_st column of Tables 2-17 where the computed final density is the solid density: the
// paper prints 1-2 significant digits, hence 0.05 GPa (half of the last printed digit of 0.6)
// and 0.1 GPa for 6.9 GPa (final density 8.3 vs 8.26 in the paper).
TEST(Theory, StationaryShockPressureMatchesPaperTables) {
  struct Row {
    const char* material;
    double porosity, u_km_s, p_st_gpa, tol_gpa;
  };
  const std::vector<Row> rows = {
      {"ni-alloy-1", 0.4, 0.22, 0.6, 0.05},          // Table 10 row 1
      {"ni-alloy-1", 0.4, 0.75, 6.9, 0.1},           // Table 10 row 3
      {"stainless-steel", 0.4, 0.7, 5.7, 0.05},      // Table 14 row 1
      {"ni-alloy-1-heavy", 0.4, 0.14, 0.57, 0.005},  // Table 17 row 1
  };
  for (const auto& r : rows) {
    const auto m = get(r.material);
    // The tables' P_st is eq (38) at the computed density, about rho_s: the snowplow.
    const auto h =
        mesoshock::porous_hugoniot(m, r.porosity, r.u_km_s * 1e3, PorousModel::kSnowplow);
    EXPECT_NEAR(h.p / 1e9, r.p_st_gpa, r.tol_gpa) << r.material << " u=" << r.u_km_s;
  }
}

TEST(Theory, HFunction) {
  EXPECT_EQ(mesoshock::h_function(1.0), 0.0);
  EXPECT_NEAR(mesoshock::h_function(2.0), 2.0 * std::log(2.0), 1e-15);
  EXPECT_NEAR(mesoshock::h_function(1.5), 0.9547712524422192, 1e-15);  // 1.5 ln 1.5 + 0.5 ln 2
  EXPECT_THROW(mesoshock::h_function(0.99), std::invalid_argument);
  EXPECT_NEAR(mesoshock::distension(0.4), 1.0 / 0.6, 1e-15);
  EXPECT_EQ(mesoshock::distension(0.0), 1.0);
}

// IN718 (ni-alloy-1, Y0 = 0.7136 GPa), porosity 0.4: the paper quotes P_c1 = 3.2 GPa for the
// Carroll-Holt model (with Y0 rounded to 0.714 GPa) from eq (13), which reads the pressure on the
// snowplow Hugoniot. 0.05 GPa is half the printed last digit.
TEST(Theory, NesterenkoCriterionIn718) {
  const auto m = get("ni-alloy-1");
  const auto pr = mesoshock::predict(m, 0.4, kNaN, PorousModel::kSnowplow);
  EXPECT_EQ(pr.porous_model, PorousModel::kSnowplow);
  EXPECT_NEAR(pr.p_c1 / 1e9, 3.2, 0.05);
  // Stored reference (computed once, closed form): 1e-12 relative guards against regressions.
  EXPECT_NEAR(pr.e_ds, 64603.32601261843, 1e-12 * 64603.3);
  EXPECT_NEAR(pr.p_c1, 3201740837.185369, 1e-12 * 3.2e9);
  EXPECT_NEAR(pr.p_c2, 2.0 * pr.p_c1, 1e-12 * pr.p_c2);         // K = 0.25 vs 0.5
  EXPECT_NEAR(pr.e_dc / pr.e_ds, std::sqrt(3.0) / 2.0, 1e-12);  // eq (11)
  EXPECT_FALSE(pr.has_velocity);
}

// Eq (10) redone: integrate eq (8) numerically, independently of the closed form H(alpha0).
TEST(Theory, CylinderEnergyIsTheIntegralOfEq8) {
  const double y = 1e9, rho_s = 8000, phi = 0.3;
  const double alpha0 = 1.0 / (1.0 - phi);
  // R1 = 1, R0^2 = alpha0 - 1 (eq 9). E_dc = 2Y/(sqrt3 R1^2 rho_s) Int_0^1 ln(1 + R0^2/r^2) r dr.
  // With r = exp(-z): Int_0^inf ln(1 + c e^{2z}) e^{-2z} dz, smooth and decaying; trapezoid on
  // z in [0, 40] with 4e5 steps: end-correction error dz^2/12 |f'(0)| ~ 1e-9 of the integral
  // (~0.44), so 1e-8 relative is safe; the printed eq (10) bracket, ln(alpha0) - 1, is even
  // negative here.
  const double c = alpha0 - 1.0;
  const int n = 400000;
  const double zmax = 40.0, dz = zmax / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double z = i * dz;
    const double f = std::log1p(c * std::exp(2 * z)) * std::exp(-2 * z);
    sum += (i == 0 || i == n) ? 0.5 * f : f;
  }
  const double integral = sum * dz;
  const double e_dc_numeric = 2.0 * y / (std::sqrt(3.0) * rho_s) * integral;
  EXPECT_NEAR(mesoshock::e_dc_cylinder(y, rho_s, phi), e_dc_numeric, 1e-8 * e_dc_numeric);
}

TEST(Theory, TransitionPressureIsEq13) {
  // P_c = 2 rho_s E_d / (K (alpha0 - 1)); phi = 0.5: alpha0 - 1 = 1.
  EXPECT_NEAR(mesoshock::transition_pressure(1e5, 8000, 0.5, 0.5), 3.2e9, 1e-12 * 3.2e9);
  EXPECT_THROW(mesoshock::transition_pressure(1e5, 8000, 0.0, 0.5), std::invalid_argument);
}

TEST(Theory, PredictWithVelocity) {
  const auto m = get("ni-alloy-1");
  // u = 0.22 km/s: E = 24.2 kJ/kg, E_ds/E = 2.67 -> quasistatic.
  auto pr = mesoshock::predict(m, 0.4, 220.0, PorousModel::kSnowplow);
  EXPECT_TRUE(pr.has_velocity);
  EXPECT_NEAR(pr.e_int, 24200.0, 1e-9);
  EXPECT_NEAR(pr.p_st, 0.6 * 8260 * 550 * 220, 1e-12 * pr.p_st);  // eq (38), full density
  EXPECT_EQ(pr.rho_st, m.rho0);
  EXPECT_EQ(pr.regime, Regime::kQuasistatic);
  // u = 0.6 km/s: E = 180 kJ/kg, ratio 0.359 in [0.25, 0.5).
  EXPECT_EQ(mesoshock::predict(m, 0.4, 600.0).regime, Regime::kQuasistaticDynamicLocally);
  // u = 0.75 km/s: E = 281 kJ/kg, ratio 0.23 < 0.25.
  EXPECT_EQ(mesoshock::predict(m, 0.4, 750.0).regime, Regime::kDynamic);
  // Consistency of eqs (12)-(13): at the velocity where E_ds/E = K, P_st equals P_c(K).
  // Either Hugoniot: P_c is the Hugoniot's pressure at that velocity.
  for (PorousModel model : {PorousModel::kSnowplow, PorousModel::kConsistent})
    for (double k : {0.5, 0.25}) {
      const double u = std::sqrt(2.0 * pr.e_ds / k);
      const auto at = mesoshock::predict(m, 0.4, u, model);
      EXPECT_NEAR(at.p_st, k == 0.5 ? at.p_c1 : at.p_c2, 1e-12 * at.p_st);
    }
  // A fluid is dynamic at any velocity.
  EXPECT_EQ(mesoshock::predict(get("ni-alloy-1-fluid"), 0.4, 10.0).regime, Regime::kDynamic);
  EXPECT_THROW(mesoshock::predict(m, 0.0, kNaN), std::invalid_argument);
  EXPECT_THROW(mesoshock::predict(m, 0.4, -1.0), std::invalid_argument);
}

// Required: every row of Tables 10-17 (material, porosity, peak E_mkin) is classified as the
// paper labels it. Ratios E_mkin/E_ds lie 0.056-0.245 (QS), 0.556-0.692 (QDL), >= 0.746 (D);
// the nearest row to a threshold (0.245 vs 0.37) has a margin of 34%, far above the rounding
// of the printed E_mkin (one decimal).
TEST(RegimeTables, EveryRowOfTables10To17) {
  struct Row {
    const char* table;
    const char* material;
    double porosity, e_mkin_kj_kg;
    Regime want;
  };
  const Regime QS = Regime::kQuasistatic, QDL = Regime::kQuasistaticDynamicLocally,
               D = Regime::kDynamic;
  const std::vector<Row> rows = {
      {"10", "ni-alloy-1", 0.4, 6.0, QS},           {"10", "ni-alloy-1", 0.4, 4.8, QS},
      {"10", "ni-alloy-1", 0.4, 66.3, D},           {"10", "ni-alloy-1", 0.4, 157.3, D},
      {"11", "ni-alloy-1", 0.4, 3.6, QS},           {"11", "ni-alloy-1", 0.4, 48.2, D},
      {"11", "ni-alloy-1", 0.4, 93.0, D},           {"12", "ni-alloy-2", 0.19, 2.1, QS},
      {"12", "ni-alloy-2", 0.19, 19.6, QDL},        {"12", "ni-alloy-2", 0.19, 50.7, D},
      {"13", "ni-alloy-2", 0.19, 22.2, QDL},        {"13", "ni-alloy-2", 0.19, 45.0, D},
      {"14", "stainless-steel", 0.4, 48.4, QS},     {"14", "stainless-steel", 0.4, 164.5, D},
      {"14", "stainless-steel-weak", 0.4, 78.7, D}, {"14", "stainless-steel-weak", 0.4, 221.9, D},
      {"15", "ni-alloy-1-fluid", 0.4, 4.3, D},      {"16", "ni-alloy-1", 0.18, 18.4, QDL},
      {"16", "ni-alloy-1", 0.18, 32.1, D},          {"17", "ni-alloy-1-heavy", 0.4, 2.8, QS},
      {"17", "ni-alloy-1-heavy", 0.4, 32.9, D},     {"17", "ni-alloy-1-heavy", 0.4, 77.4, D},
  };
  EXPECT_EQ(rows.size(), 22u);
  for (const auto& r : rows) {
    const auto got = mesoshock::classify_regime(r.e_mkin_kj_kg * 1e3, get(r.material), r.porosity);
    EXPECT_EQ(mesoshock::regime_name(got), mesoshock::regime_name(r.want))
        << "Table " << r.table << " " << r.material << " phi=" << r.porosity
        << " E_mkin=" << r.e_mkin_kj_kg << " kJ/kg";
  }
}

TEST(RegimeTables, ThresholdsAreGeometricMidpoints) {
  const mesoshock::RegimeThresholds t;
  EXPECT_NEAR(t.quasistatic_below, std::sqrt(0.245 * 0.556), 0.01);  // 0.369
  EXPECT_NEAR(t.dynamic_from, std::sqrt(0.692 * 0.746), 0.01);       // 0.7185
  // Custom thresholds are honoured: Table 14's QS row (ratio 0.245) becomes dynamic at 0.2.
  const auto ss = get("stainless-steel");
  EXPECT_EQ(mesoshock::classify_regime(48.4e3, ss, 0.4, {0.1, 0.2}), Regime::kDynamic);
}
