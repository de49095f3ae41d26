#pragma once
// Shock theory: Rankine-Hugoniot relations for the solid and the porous powder, Nesterenko's
// criterion (eqs 1-13 of the seed paper) and the regime classifier.
#include <string>

#include "mesoshock/material.hpp"

namespace mesoshock {

enum class Regime { kQuasistatic, kQuasistaticDynamicLocally, kDynamic };
// REGIME_QUASISTATIC, REGIME_QUASISTATIC_DYNAMIC_LOCALLY, REGIME_DYNAMIC (protobuf enum names).
std::string regime_name(Regime r);

struct HugoniotState {
  double us = 0;   // shock speed, m/s
  double up = 0;   // particle velocity, m/s
  double p = 0;    // Pa
  double rho = 0;  // kg/m^3
  double e = 0;    // specific internal energy jump, J/kg (= up^2/2)
  double t = 0;    // temperature from eq (25), K
};

// Solid Hugoniot at particle velocity up: Us = C0 + S1 up (+S2, S3 of eq 30), P = rho0 Us up.
HugoniotState solid_hugoniot(const MaterialParams& m, double up);
// Porous powder of porosity phi driven at up, compacted to the solid density (eq 12 and the
// stationary-shock relations of eq 38 with rho_f = rho_s): rho_00 = (1-phi) rho_s,
// Us = up rho_f / (rho_f - rho_00), P = rho_00 Us up, E = up^2/2.
HugoniotState porous_hugoniot(const MaterialParams& m, double porosity, double up);
// Eq (38): stationary-shock pressure from the final density and piston velocity (SI).
double stationary_shock_pressure(double rho_final, double rho_initial, double up);

// H(x) = x ln x - (x-1) ln(x-1), eq (2); H(1) = 0.
double h_function(double x);
// Distension alpha = rho_s/rho_p = 1/(1-phi).
double distension(double porosity);
// Geometrically necessary energy, J/kg, with Y = Y0 (Nesterenko and Lazaridi):
// spherical Carroll-Holt, eq (2) with alpha0 and alpha1 = 1: E_ds = (2/3)(Y/rho_s) H(alpha0);
double e_ds_carroll_holt(double yield, double rho_s, double porosity);
// cylinder, eq (10) redone from (8)-(9): E_dc = Y/(sqrt(3) rho_s) H(alpha0).
double e_dc_cylinder(double yield, double rho_s, double porosity);
// Transition pressure, eq (13): P_c = 2 rho_s E_d / (K (alpha0 - 1)).
double transition_pressure(double e_d, double rho_s, double porosity, double k);

struct Prediction {
  double e_ds = 0, e_dc = 0;  // J/kg
  double p_c1 = 0, p_c2 = 0;  // Pa, K = 0.5 and K = 0.25, from the Carroll-Holt E_ds
  bool has_velocity = false;
  double p_st = 0;   // Pa, full densification assumed
  double e_int = 0;  // J/kg, = u^2/2 (eq 12)
  Regime regime = Regime::kQuasistatic;
};
// The analytic criterion: E_d/E = K (eq 1) with E = u^2/2; E_d/E >= 0.5 quasistatic,
// 0.25 <= E_d/E < 0.5 quasistatic-dynamic-locally (beginning of the dynamic regime, P_c1),
// E_d/E < 0.25 dynamic (developed, P_c2).
Prediction predict(const MaterialParams& m, double porosity, double velocity_or_nan);
// The porosities predict is offered for, (0, kPredictPorosityMax): below 1 with room, since
// alpha0 = 1/(1 - phi) grows without bound as phi -> 1; the CLI and the server quote it alike.
inline constexpr double kPredictPorosityMax = 0.95;

// Classifier of a run: the ratio of the run's peak microkinetic energy to the geometrically
// necessary energy E_ds(Y0, porosity). Thresholds are fitted to Tables 10-17 (see .cpp).
struct RegimeThresholds {
  double quasistatic_below = 0.37;
  double dynamic_from = 0.72;
};
Regime classify_regime(double e_mkin_peak, const MaterialParams& m, double porosity,
                       const RegimeThresholds& t = {});

}  // namespace mesoshock
