// Shock theory of the seed paper: solid and porous Hugoniots, the stationary-shock pressure of
// eq (38), Nesterenko's geometrically necessary energies (eqs 2-10), the transition pressure of
// eq (13) and the regime classifier fitted to Tables 10-17.
#include "mesoshock/theory.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mesoshock/eos.hpp"

namespace mesoshock {
namespace {

void require_mie_gruneisen(const MaterialParams& m, const char* who) {
  if (m.eos != EosKind::kMieGruneisen) {
    throw std::invalid_argument(std::string(who) + ": material '" + m.name +
                                "' has no Mie-Grueneisen EOS");
  }
}

void require_porosity(double phi, const char* who) {
  if (!(phi > 0.0 && phi < 1.0)) {
    throw std::invalid_argument(std::string(who) + ": porosity must be in (0, 1) (got " +
                                std::to_string(phi) + ")");
  }
}

}  // namespace

std::string regime_name(Regime r) {
  switch (r) {
    case Regime::kQuasistatic:
      return "quasistatic";
    case Regime::kQuasistaticDynamicLocally:
      return "transitional";
    case Regime::kDynamic:
      return "dynamic";
  }
  return "unspecified";
}

HugoniotState solid_hugoniot(const MaterialParams& m, double up) {
  require_mie_gruneisen(m, "solid_hugoniot");
  if (!(up >= 0.0) || !std::isfinite(up)) {
    throw std::invalid_argument("solid_hugoniot: particle velocity must be >= 0");
  }
  // Eq (30): Us = C0 + S1 up + S2 (up/Us) up + S3 (up/Us)^2 up. Linear (S2 = S3 = 0) is explicit;
  // otherwise fixed-point iteration from the linear value (a contraction for the small S2, S3
  // of metals; non-convergence is reported rather than returned).
  double us = m.c0 + m.s1 * up;
  if (m.s2 != 0.0 || m.s3 != 0.0) {
    bool converged = false;
    for (int it = 0; it < 200; ++it) {
      const double x = up / us;
      const double next = m.c0 + m.s1 * up + m.s2 * x * up + m.s3 * x * x * up;
      if (std::abs(next - us) <= 1e-14 * next) {
        us = next;
        converged = true;
        break;
      }
      us = next;
    }
    if (!converged || !(us > up)) {
      throw std::invalid_argument("solid_hugoniot: eq (30) has no shock speed for up = " +
                                  std::to_string(up) + " m/s with these S1, S2, S3");
    }
  }
  HugoniotState h;
  h.us = us;
  h.up = up;
  h.rho = m.rho0 * us / (us - up);  // mass
  h.p = m.rho0 * us * up;           // momentum
  h.e = 0.5 * up * up;              // energy (from p0 = 0, e0 = 0)
  h.t = MieGruneisenEos(m).temperature(h.rho, h.e);
  return h;
}

std::string porous_model_name(PorousModel m) {
  return m == PorousModel::kSnowplow ? "snowplow" : "consistent";
}

PorousModel parse_porous_model(const std::string& name, const std::string& field) {
  if (name == "consistent") return PorousModel::kConsistent;
  if (name == "snowplow") return PorousModel::kSnowplow;
  throw std::invalid_argument(field + " must be consistent or snowplow (got '" + name + "')");
}

namespace {

// Full densification: rho = rho_s (eqs 12 and 38).
HugoniotState snowplow_hugoniot(const MaterialParams& m, double porosity, double up) {
  const double rho_f = m.rho0;
  const double rho00 = (1.0 - porosity) * m.rho0;
  HugoniotState h;
  h.up = up;
  h.us = up * rho_f / (rho_f - rho00);
  h.rho = rho_f;
  h.p = rho00 * h.us * up;  // = stationary_shock_pressure(rho_f, rho00, up), eq (38)
  h.e = 0.5 * up * up;      // eq (12)
  h.t = MieGruneisenEos(m).temperature(h.rho, h.e);
  return h;
}

// The final density rho solves P(rho, up^2/2) = rho_00 rho up^2 / (rho - rho_00): the EOS
// (eqs 27-29) against mass and momentum at the given up. As rho falls to rho_00 the right side
// grows without bound while the EOS stays finite, so the difference is negative there and
// positive once the EOS has grown past rho_00 up^2; the first sign change above rho_00, found
// by stepping out in rho and narrowing by bisection, is the shock state.
HugoniotState consistent_porous_hugoniot(const MaterialParams& m, double porosity, double up) {
  const MieGruneisenEos eos(m);
  const double rho00 = (1.0 - porosity) * m.rho0;
  const double e = 0.5 * up * up;
  auto f = [&](double rho) { return eos.pressure(rho, e) - rho00 * rho * up * up / (rho - rho00); };
  HugoniotState h;
  h.up = up;
  h.e = e;
  if (up == 0.0) {
    h.rho = rho00;
    h.us = 0;  // no shock; the sound speed of a powder without strength is zero
    h.t = eos.temperature(m.rho0, 0.0);
    return h;
  }
  double lo = rho00 * (1 + 1e-9), hi = lo;
  double flo = f(lo), fhi = flo;
  for (int it = 0; it < 400 && fhi <= 0; ++it) {
    lo = hi, flo = fhi;
    hi = hi * 1.01;
    fhi = f(hi);
  }
  if (!(flo <= 0 && fhi > 0)) {
    throw std::invalid_argument(
        "porous_hugoniot: no consistent shock state for up = " + std::to_string(up) +
        " m/s at porosity " + std::to_string(porosity));
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? hi : lo) = mid;
  }
  h.rho = 0.5 * (lo + hi);
  h.us = up * h.rho / (h.rho - rho00);  // mass
  h.p = rho00 * h.us * up;              // momentum
  h.t = eos.temperature(h.rho, h.e);
  return h;
}

}  // namespace

HugoniotState porous_hugoniot(const MaterialParams& m, double porosity, double up,
                              PorousModel model) {
  if (porosity == 0.0) return solid_hugoniot(m, up);
  require_mie_gruneisen(m, "porous_hugoniot");
  require_porosity(porosity, "porous_hugoniot");
  if (!(up >= 0.0) || !std::isfinite(up)) {
    throw std::invalid_argument("porous_hugoniot: particle velocity must be >= 0");
  }
  return model == PorousModel::kSnowplow ? snowplow_hugoniot(m, porosity, up)
                                         : consistent_porous_hugoniot(m, porosity, up);
}

double stationary_shock_pressure(double rho_final, double rho_initial, double up) {
  if (!(rho_initial > 0.0) || !(rho_final > rho_initial)) {
    throw std::invalid_argument(
        "stationary_shock_pressure: need rho_final > rho_initial > 0 (a compressive shock)");
  }
  // Eq (38) (Benson et al. 1996): P_st = rho_f u^2 / (rho_f / rho_0 - 1), from mass and
  // momentum conservation across a stationary shock into the powder of density rho_0.
  return rho_final * up * up / (rho_final / rho_initial - 1.0);
}

double h_function(double x) {
  if (!(x >= 1.0)) {
    throw std::invalid_argument("h_function: x must be >= 1 (got " + std::to_string(x) + ")");
  }
  // Eq (2): H(x) = x ln x - (x - 1) ln(x - 1), with (x - 1) ln(x - 1) -> 0 at x = 1.
  const double xm1 = x - 1.0;
  return x * std::log(x) - (xm1 > 0.0 ? xm1 * std::log(xm1) : 0.0);
}

double distension(double porosity) {
  if (!(porosity >= 0.0 && porosity < 1.0)) {
    throw std::invalid_argument("distension: porosity must be in [0, 1) (got " +
                                std::to_string(porosity) + ")");
  }
  return 1.0 / (1.0 - porosity);
}

double e_ds_carroll_holt(double yield, double rho_s, double porosity) {
  // Eq (2) for the traditional Carroll-Holt hollow sphere: H evaluated at the distensions
  // alpha0 (initial) and alpha1 = 1 (fully dense, H(1) = 0).
  return (2.0 / 3.0) * (yield / rho_s) * h_function(distension(porosity));
}

double e_dc_cylinder(double yield, double rho_s, double porosity) {
  // Hollow cylinder, eqs (7)-(9) redone. A point at final radius r started at
  // sqrt(r^2 + R0^2) (incompressible, pore of radius R0 closed), so
  //   w_c = (2/sqrt3) Y ln(sqrt(r^2 + R0^2)/r) = (Y/sqrt3) ln(1 + R0^2/r^2),
  // and averaging over the final section of radius R1,
  //   E_dc = (2 / (R1^2 rho_s)) Int_0^R1 w_c r dr = (Y / (sqrt3 R1^2 rho_s)) Int_0^L ln(1 + c/s) ds
  // with s = r^2, L = R1^2, c = R0^2. Int_0^L ln((s + c)/s) ds = (L + c) ln(L + c) - c ln c
  // - L ln L, and with alpha0 = 1 + c/L (eq 9) this is L [alpha0 ln alpha0 - (alpha0 - 1)
  // ln(alpha0 - 1)] = L H(alpha0). Hence E_dc = Y H(alpha0) / (sqrt3 rho_s): the printed
  // bracket of eq (10), alpha0 ln alpha0 - (alpha0 - 1) ln alpha0 - 1, is a typo, and only
  // H(alpha0) gives the ratio E_dc/E_ds = sqrt(3)/2 of eq (11).
  return yield / (std::sqrt(3.0) * rho_s) * h_function(distension(porosity));
}

double transition_pressure(double e_d, double rho_s, double porosity, double k) {
  require_porosity(porosity, "transition_pressure");
  if (!(k > 0.0)) throw std::invalid_argument("transition_pressure: K must be > 0");
  // Eq (13): P_c = 2 rho_s E_d / (K (alpha0 - 1)), from E_d/E = K and E = P (alpha0 - 1)/(2 rho_s).
  return 2.0 * rho_s * e_d / (k * (distension(porosity) - 1.0));
}

double transition_velocity(double e_d, double k) {
  if (!(k > 0.0)) throw std::invalid_argument("transition_velocity: K must be > 0");
  return std::sqrt(2.0 * e_d / k);  // eq (1) with E = u^2/2 (eq 12)
}

Prediction predict(const MaterialParams& m, double porosity, double velocity_or_nan,
                   PorousModel model) {
  require_porosity(porosity, "predict");
  Prediction r;
  r.porous_model = model;
  // Nesterenko and Lazaridi: the mean yield is taken as Y0.
  r.e_ds = e_ds_carroll_holt(m.y0, m.rho0, porosity);
  r.e_dc = e_dc_cylinder(m.y0, m.rho0, porosity);
  if (model == PorousModel::kSnowplow) {
    r.p_c1 = transition_pressure(r.e_ds, m.rho0, porosity, 0.5);
    r.p_c2 = transition_pressure(r.e_ds, m.rho0, porosity, 0.25);
  } else {
    // Eq (1) fixes E = u^2/2 = E_ds / K, so u; the pressure is the Hugoniot's at that u (eq 13
    // is this with the snowplow's P = 2 rho_s E / (alpha0 - 1)). A fluid has E_ds = 0: P_c = 0.
    auto p_at = [&](double k) {
      return r.e_ds > 0 ? porous_hugoniot(m, porosity, transition_velocity(r.e_ds, k), model).p
                        : 0.0;
    };
    r.p_c1 = p_at(0.5);
    r.p_c2 = p_at(0.25);
  }
  if (std::isnan(velocity_or_nan)) return r;
  if (!(velocity_or_nan > 0.0) || !std::isfinite(velocity_or_nan)) {
    throw std::invalid_argument("predict: velocity must be > 0 and finite");
  }
  const double u = velocity_or_nan;
  r.has_velocity = true;
  const HugoniotState h = porous_hugoniot(m, porosity, u, model);
  r.p_st = h.p;
  r.rho_st = h.rho;
  r.e_int = 0.5 * u * u;  // eq (12)
  // Eq (1): E_d/E compared with K = 0.5 (P_c1) and K = 0.25 (P_c2). A fluid (Y0 = 0) has
  // E_d = 0 and is dynamic at any velocity.
  const double ratio = r.e_ds / r.e_int;
  if (!m.has_strength() || ratio < 0.25) {
    r.regime = Regime::kDynamic;
  } else if (ratio < 0.5) {
    r.regime = Regime::kQuasistaticDynamicLocally;
  } else {
    r.regime = Regime::kQuasistatic;
  }
  return r;
}

// Classifier of a computed run from its peak microkinetic energy (eq 36, per unit mass of the
// consolidated material, as in Tables 10-17) relative to E_ds of eq (2) with Y = Y0.
// The paper's Tables 10-17 give, with E_d from Y0, ratios E_mkin/E_ds of
//   quasistatic:                      0.056 - 0.245,
//   quasistatic, dynamic locally:     0.556 - 0.692,
//   dynamic:                          >= 0.746,
// (and every Y0 = 0 run is dynamic). The default thresholds are the geometric midpoints of
// the bracketing rows: sqrt(0.245 * 0.556) = 0.37 and sqrt(0.692 * 0.746) = 0.72. The test
// suite holds every row of Tables 10-17 and checks that all are reproduced.
Regime classify_regime(double e_mkin_peak, const MaterialParams& m, double porosity,
                       const RegimeThresholds& t) {
  require_porosity(porosity, "classify_regime");
  if (!m.has_strength()) return Regime::kDynamic;
  return regime_of_ratio(classifier_ratio(e_mkin_peak, m, porosity), t);
}

double classifier_ratio(double e_mkin_peak, const MaterialParams& m, double porosity) {
  require_porosity(porosity, "classifier_ratio");
  if (!m.has_strength()) return std::numeric_limits<double>::quiet_NaN();
  return e_mkin_peak / e_ds_carroll_holt(m.y0, m.rho0, porosity);
}

Regime regime_of_ratio(double ratio, const RegimeThresholds& t) {
  if (ratio < t.quasistatic_below) return Regime::kQuasistatic;
  if (ratio < t.dynamic_from) return Regime::kQuasistaticDynamicLocally;
  return Regime::kDynamic;
}

RegimeMargin regime_margin(double ratio, const RegimeThresholds& t) {
  if (!(ratio > 0.0) || !std::isfinite(ratio))
    throw std::invalid_argument("regime_margin: the classifier ratio must be > 0 and finite");
  const double m1 = std::log(ratio / t.quasistatic_below);
  const double m2 = std::log(ratio / t.dynamic_from);
  RegimeMargin m;
  const bool first = std::abs(m1) <= std::abs(m2);
  m.threshold = first ? t.quasistatic_below : t.dynamic_from;
  m.log_margin = first ? m1 : m2;
  m.near_threshold = std::abs(m.log_margin) < kPackingSpreadLog;
  return m;
}

const char* regime_certainty(const RegimeMargin& m) {
  return m.near_threshold ? "near the threshold" : "clear of the threshold";
}

}  // namespace mesoshock
