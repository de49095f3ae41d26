#pragma once
// Shock theory: Rankine-Hugoniot relations for the solid and the porous powder, Nesterenko's
// criterion (eqs 1-13 of the seed paper) and the regime classifier.
#include <string>

#include "mesoshock/material.hpp"

namespace mesoshock {

enum class Regime { kQuasistatic, kQuasistaticDynamicLocally, kDynamic };
// The one spelling of a regime in tables, JSON and SQL: "quasistatic", "transitional" (the paper's
// "quasistatic, dynamic locally": E_mkin between E_ds and E_dc) and "dynamic". No label is
// contained in another, so that a filter such as LIKE '%dynamic%' finds the dynamic runs only.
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
// Which porous Hugoniot (the powder at rho_00 = (1-phi) rho_s, p = 0, e = 0, shocked to up).
// kConsistent: the final state lies on the solid's Mie-Grueneisen EOS, p = P(rho, e), with
//   the Hugoniot energy equation from the porous initial state, e = p (1/rho_00 - 1/rho) / 2
//   = up^2/2, and mass and momentum, p = rho_00 Us up, rho_00 Us = rho (Us - up). The heat of
//   compaction is then in the state: its thermal pressure holds rho above rho_s by less than
//   the solid's own Hugoniot would, and at high up (large porosity) below rho_s.
// kSnowplow: full densification to rho = rho_s whatever the pressure (eq 12 and eq 38 with
//   rho_f = rho_s): Us = up rho_s / (rho_s - rho_00), P = rho_00 Us up. The paper's estimate;
//   for ni-alloy-1 at porosity 0.4 it overstates P by 0.9% at 0.5 km/s, 3.2% at 1, 9.5% at 2
//   and 24% at 5 km/s (docs/accuracy.md).
enum class PorousModel { kConsistent, kSnowplow };
// "consistent", "snowplow" (the CLI flag --porous-model and the JSON key porous_model).
std::string porous_model_name(PorousModel m);
// Parses a name of porous_model_name; throws std::invalid_argument naming `field` otherwise.
PorousModel parse_porous_model(const std::string& name, const std::string& field);

// Porous powder of porosity phi driven at up, by the model asked for (see PorousModel); the
// temperature from eq (25) at the final state. Porosity 0 is the solid Hugoniot.
HugoniotState porous_hugoniot(const MaterialParams& m, double porosity, double up,
                              PorousModel model = PorousModel::kConsistent);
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

// The piston velocity of eq (1)'s boundary K: E = u^2/2 = E_d / K, so u = sqrt(2 E_d / K) (SI).
double transition_velocity(double e_d, double k);

struct Prediction {
  PorousModel porous_model = PorousModel::kConsistent;  // the Hugoniot of p_c1, p_c2, p_st
  double e_ds = 0, e_dc = 0;                            // J/kg
  // Pa, K = 0.5 and K = 0.25, from the Carroll-Holt E_ds: the pressure on the porous Hugoniot
  // where E = u^2/2 = E_ds / K (eq 13 for the snowplow).
  double p_c1 = 0, p_c2 = 0;
  bool has_velocity = false;
  double p_st = 0;    // Pa, on the porous Hugoniot at the velocity
  double rho_st = 0;  // kg/m^3, the density behind that shock (rho_s for the snowplow)
  double e_int = 0;   // J/kg, = u^2/2 (eq 12; the energy equation from rest, either model)
  Regime regime = Regime::kQuasistatic;
};
// The analytic criterion: E_d/E = K (eq 1) with E = u^2/2; E_d/E >= 0.5 quasistatic,
// 0.25 <= E_d/E < 0.5 quasistatic-dynamic-locally (beginning of the dynamic regime, P_c1),
// E_d/E < 0.25 dynamic (developed, P_c2). The regime depends on E only, not on the model.
Prediction predict(const MaterialParams& m, double porosity, double velocity_or_nan,
                   PorousModel model = PorousModel::kConsistent);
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
// The number the classifier reads: E_mkin / E_ds(Y0, porosity). NaN for a material without
// strength (E_ds = 0: classify_regime calls every such run dynamic).
double classifier_ratio(double e_mkin_peak, const MaterialParams& m, double porosity);
// The label of a classifier ratio (a material with strength).
Regime regime_of_ratio(double ratio, const RegimeThresholds& t = {});

// How sure one run's label is: the signed distance of its classifier ratio from the nearest
// threshold on a log scale, ln(ratio / threshold) (> 0 above it; the ratio grows as a power of
// the velocity, so equal log distances are equal velocity factors).
// The label is "near the threshold" when |margin| is inside the packings' spread: a different
// packing of the same condition could carry the ratio across. kPackingSpreadLog is that spread
// as measured in the default bed (5 particles along, between deposition walls, standard): over
// 8 packings the three threshold rows of Tables 12, 13 and 16 give E_mkin/E_ds 0.90-1.23,
// 0.91-1.73 and 0.88-1.21 (docs/validation-notes.md), half log ranges 0.16, 0.32 and 0.16;
// their median 0.16 is taken.
inline constexpr double kPackingSpreadLog = 0.16;
struct RegimeMargin {
  double threshold = 0;   // the nearest of RegimeThresholds' two
  double log_margin = 0;  // ln(ratio / threshold)
  bool near_threshold = false;
};
// Throws std::invalid_argument unless the ratio is > 0 and finite.
RegimeMargin regime_margin(double ratio, const RegimeThresholds& t = {});
// The plain word for a margin: "near the threshold" or "clear of the threshold".
const char* regime_certainty(const RegimeMargin& m);

}  // namespace mesoshock
