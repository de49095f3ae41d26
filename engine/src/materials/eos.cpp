// Equations of state: the ideal gas (verification scenes) and the Mie-Grueneisen form of the
// seed paper, eqs (24)-(29), with its principal-isentrope cold energy (27) and Lindemann melt (23).
#include "mesoshock/eos.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "hot_loops.hpp"

namespace mesoshock {

double Eos::pressure(double rho, double e) const {
  double p = 0, cs = 0;
  pressure_soundspeed(1, &rho, &e, &p, &cs);
  return p;
}

double Eos::sound_speed(double rho, double e) const {
  double p = 0, cs = 0;
  pressure_soundspeed(1, &rho, &e, &p, &cs);
  return cs;
}

MeltState Eos::melt_state(double, double) const {
  throw std::logic_error(
      "this equation of state has no melt curve (eq 22): the Steinberg-Guinan strength model "
      "cannot read a melt energy from it");
}

void Eos::melt_states(std::size_t n, const double* rho, const double* e,
                      const MeltStateArrays& out) const {
  for (std::size_t i = 0; i < n; ++i) {
    const MeltState s = melt_state(rho[i], e[i]);
    out.melt_energy_volumetric[i] = s.melt_energy_volumetric;
    out.temperature[i] = s.temperature;
    out.eta_inv_cbrt[i] = s.eta_inv_cbrt;
  }
}

// ---------------------------------------------------------------------------------------------
// Ideal gas: p = (gamma - 1) rho e, c^2 = gamma p / rho = gamma (gamma - 1) e.
void IdealGasEos::pressure_soundspeed(std::size_t n, const double* rho, const double* e, double* p,
                                      double* cs) const {
  const double gm1 = gamma_ - 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = gm1 * rho[i] * e[i];
    cs[i] = std::sqrt(std::max(gamma_ * gm1 * e[i], 0.0));
  }
}

// ---------------------------------------------------------------------------------------------
// Mie-Grueneisen.
//
// With mu = eta - 1 and E = rho0 e (energy per unit initial volume), both branches read
//   P(mu, E) = R(mu) + g(mu) E,
// compression (mu > 0), eq (28) with the squared denominator:
//   R = rho0 C0^2 mu [2 + (2 - gamma0) mu - (gamma0 - a) mu^2] / (2 D^2),
//   D = 1 - (S1 - 1) mu - S2 mu^2/(mu + 1) - S3 mu^3/(mu + 1)^2,
//   g = gamma0 + (gamma0 - a) mu.
// This is P_H - (gamma eta) E_H + (gamma eta) E with the Us-up Hugoniot
//   P_H = rho0 C0^2 mu (1 + mu) / D^2,  E_H = P_H mu / (2 (1 + mu)),
// and gamma eta = gamma0 + (gamma0 - a) mu from eq (24); the printed eq (28) lost the square
// on D, and only the squared form puts (rho0 Us up, up^2/2) on the EOS surface (tested).
// Tension (mu < 0), eq (29): R = rho0 C0^2 mu, g = gamma0.
namespace {

constexpr double kDenominatorCap = 0.25;     // D at which R is continued linearly (see header)
constexpr double kSoundFloorFraction = 0.1;  // c >= 0.1 C0 (strong tension gives c^2 < 0)
// Tension cutoff: eq (29) is linear in mu and pulls without bound. A hot jet stretched to a
// quarter of its density held -30 to -90 GPa, closed the cell around it and blew the run up
// (1.1 km/s at 20 cells per diameter, 0.75 km/s at 24-28). Beyond 10% of rho0 C0^2 (18-19 GPa
// for the library metals, 42 GPa for the heavy variant; reached at about 10% cold expansion)
// the material holds that tension, like a material cavitating at that stress. A physical spall
// strength (1-5 GPa for these metals, about 1% of rho0 C0^2) was tried and changes the paper
// scene's compacted state by 10% (P_cal +10%, E_int behind the front -13%); at 10% the results
// are those of eq (29) to 0.5%, so this is a guard, not a fracture model. Not in the seed
// paper, which does not say how its code treats tension beyond eq (29).
constexpr double kTensionCutoffFraction = 0.1;

struct MgCoeffs {
  double rho0, k, s1, s2, s3, gamma0, a, mu_cap, ref_cap, dref_cap, c2_floor;
  bool linear_us_up;  // S2 = S3 = 0: Us linear in up
};

double denominator(const MgCoeffs& c, double mu) {
  const double mp1 = mu + 1.0;
  return 1.0 - (c.s1 - 1.0) * mu - c.s2 * mu * mu / mp1 - c.s3 * mu * mu * mu / (mp1 * mp1);
}

// Reference curve R(mu) and its derivative for the compression branch, uncapped, from the
// denominator D(mu) and its derivative.
__attribute__((always_inline)) inline void reference_from_denominator(const MgCoeffs& c, double mu,
                                                                      double d, double dd,
                                                                      double& r, double& dr) {
  const double num = mu * (2.0 + (2.0 - c.gamma0) * mu - (c.gamma0 - c.a) * mu * mu);
  const double dnum = 2.0 + 2.0 * (2.0 - c.gamma0) * mu - 3.0 * (c.gamma0 - c.a) * mu * mu;
  const double d2 = d * d;
  r = 0.5 * c.k * num / d2;
  dr = 0.5 * c.k * (dnum / d2 - 2.0 * num * dd / (d2 * d));
}

// The same with D formed for the material: with S2 = S3 = 0 (kLinear, every library material)
// the S2 and S3 terms are +0 for mu >= 0, so dropping them gives the same bits and saves four
// divisions.
template <bool kLinear>
__attribute__((always_inline)) inline void reference_compression_of(const MgCoeffs& c, double mu,
                                                                    double& r, double& dr) {
  if constexpr (kLinear) {
    reference_from_denominator(c, mu, 1.0 - (c.s1 - 1.0) * mu, -(c.s1 - 1.0), r, dr);
  } else {
    const double mp1 = mu + 1.0;
    const double dd = -(c.s1 - 1.0) - c.s2 * mu * (mu + 2.0) / (mp1 * mp1) -
                      c.s3 * mu * mu * (mu + 3.0) / (mp1 * mp1 * mp1);
    reference_from_denominator(c, mu, denominator(c, mu), dd, r, dr);
  }
}

inline void reference_compression(const MgCoeffs& c, double mu, double& r, double& dr) {
  if (c.linear_us_up)
    reference_compression_of<true>(c, mu, r, dr);
  else
    reference_compression_of<false>(c, mu, r, dr);
}

// P, dP/dmu at fixed E, and g = (dP/dE) at fixed mu. Each branch (tension, compression, the
// reference curve continued beyond D = kDenominatorCap) is formed and the state's own is
// selected, so that a loop over states vectorises; every state gets its branch's arithmetic.
template <bool kLinear>
__attribute__((always_inline)) inline void mg_state_of(const MgCoeffs& c, double mu, double E,
                                                       double& p, double& dp_dmu, double& g) {
  double r_ref, dr_ref;
  reference_compression_of<kLinear>(c, mu, r_ref, dr_ref);
  const double r_cap = c.ref_cap + c.dref_cap * (mu - c.mu_cap);
  const bool tension = mu < 0.0, below_cap = mu <= c.mu_cap;
  const double r = tension ? c.k * mu : (below_cap ? r_ref : r_cap);
  const double dr = tension ? c.k : (below_cap ? dr_ref : c.dref_cap);
  g = tension ? c.gamma0 : c.gamma0 + (c.gamma0 - c.a) * mu;
  const double dg = tension ? 0.0 : c.gamma0 - c.a;
  p = r + g * E;
  dp_dmu = dr + dg * E;
}

inline void mg_state(const MgCoeffs& c, double mu, double E, double& p, double& dp_dmu, double& g) {
  if (c.linear_us_up)
    mg_state_of<true>(c, mu, E, p, dp_dmu, g);
  else
    mg_state_of<false>(c, mu, E, p, dp_dmu, g);
}

MgCoeffs coeffs_of(const MaterialParams& m, double mu_cap, double ref_cap, double dref_cap) {
  const double floor = kSoundFloorFraction * m.c0;
  MgCoeffs c{m.rho0,   m.rho0 * m.c0 * m.c0, m.s1, m.s2, m.s3, m.gamma0, m.a, mu_cap, ref_cap,
             dref_cap, floor * floor,        false};
  c.linear_us_up = m.s2 == 0.0 && m.s3 == 0.0;
  return c;
}

// Smallest mu > 0 with D(mu) = kDenominatorCap, or +inf if D stays above it up to mu = 10
// (eta = 11, far beyond any state of the paper).
double find_mu_cap(const MgCoeffs& c) {
  const double step = 1.0e-3;
  double lo = 0.0;
  for (double mu = step; mu <= 10.0; mu += step) {
    if (denominator(c, mu) <= kDenominatorCap) {
      double hi = mu;
      for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (denominator(c, mid) <= kDenominatorCap ? hi : lo) = mid;
      }
      return hi;
    }
    lo = mu;
  }
  return std::numeric_limits<double>::infinity();
}

// Isentrope temperature factor T/T_ref = exp[a (1 - 1/eta)] eta^(gamma0 - a): dT/T = -gamma dV/V
// with gamma of eq (24).
double isentrope_theta(const MaterialParams& m, double eta) {
  return std::exp(m.a * (1.0 - 1.0 / eta)) * std::pow(eta, m.gamma0 - m.a);
}

}  // namespace

namespace {
std::atomic<std::size_t> isentrope_tables_count{0};
}  // namespace

std::size_t MieGruneisenEos::isentrope_tables_built() {
  return isentrope_tables_count.load();
}

MieGruneisenEos::MieGruneisenEos(const MaterialParams& m) : m_(m) {
  if (m.eos != EosKind::kMieGruneisen) {
    throw std::invalid_argument("MieGruneisenEos: material '" + m.name +
                                "' is not a Mie-Grueneisen material");
  }
  validate_material(m);
  ++isentrope_tables_count;
  MgCoeffs c = coeffs_of(m_, std::numeric_limits<double>::infinity(), 0, 0);
  mu_cap_ = find_mu_cap(c);
  if (std::isfinite(mu_cap_)) reference_compression(c, mu_cap_, ref_cap_, dref_cap_);
  c = coeffs_of(m_, mu_cap_, ref_cap_, dref_cap_);

  // Principal isentrope through (eta = 1, E = 0), eq (27): dE_s/deta = P(eta, E_s)/eta^2
  // (dE = -P dV per unit initial volume). RK4 on a uniform grid with eta = 1 a node,
  // integrated outwards from it in both directions.
  const int intervals = 2500;
  deta_ = (eta_max_ - eta_min_) / intervals;
  const int i1 = static_cast<int>(std::lround((1.0 - eta_min_) / deta_));
  auto rhs = [&](double eta, double E) {
    double p, dp, g;
    mg_state(c, eta - 1.0, E, p, dp, g);
    return std::max(p, -kTensionCutoffFraction * c.k) / (eta * eta);  // the EOS's own pressure
  };
  isentrope_energy_.assign(intervals + 1, 0.0);
  isentrope_slope_.assign(intervals + 1, 0.0);
  auto sweep = [&](int dir) {
    const double h = dir * deta_;
    double E = 0.0;
    for (int i = i1; i != (dir > 0 ? intervals : 0); i += dir) {
      const double eta = 1.0 + (i - i1) * deta_;
      const double k1 = rhs(eta, E);
      const double k2 = rhs(eta + 0.5 * h, E + 0.5 * h * k1);
      const double k3 = rhs(eta + 0.5 * h, E + 0.5 * h * k2);
      const double k4 = rhs(eta + h, E + h * k3);
      E += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
      isentrope_energy_[i + dir] = E;
    }
  };
  sweep(+1);
  sweep(-1);
  theta_.assign(intervals + 1, 0.0);
  theta_slope_.assign(intervals + 1, 0.0);
  inv_deta_ = 1.0 / deta_;
  inv_cp_volumetric_ = 1.0 / m_.cp_volumetric;
  inv_cbrt_.assign(intervals + 1, 0.0);
  inv_cbrt_slope_.assign(intervals + 1, 0.0);
  for (int i = 0; i <= intervals; ++i) {
    const double eta = 1.0 + (i - i1) * deta_;
    isentrope_slope_[i] = rhs(eta, isentrope_energy_[i]);
    theta_[i] = isentrope_theta(m_, eta);
    // d theta / d eta = theta (a / eta^2 + (gamma0 - a) / eta)
    theta_slope_[i] = theta_[i] * (m_.a / (eta * eta) + (m_.gamma0 - m_.a) / eta);
    inv_cbrt_[i] = 1.0 / std::cbrt(eta);
    inv_cbrt_slope_[i] = -inv_cbrt_[i] / (3.0 * eta);  // d eta^(-1/3) / d eta
  }
}

MieGruneisenEos::IsentropePoint MieGruneisenEos::isentrope_outside(double eta) const {
  // Outside the table the isentrope is continued along its end tangent: such states (eta < 0.5
  // is a failed/void cell, eta > 3 beyond 10 TPa) only feed the temperature estimate.
  const int last = static_cast<int>(isentrope_energy_.size()) - 1;
  if (eta <= eta_min_) {
    return {isentrope_energy_[0] + isentrope_slope_[0] * (eta - eta_min_), isentrope_theta(m_, eta),
            1.0 / std::cbrt(eta)};
  }
  return {isentrope_energy_[last] + isentrope_slope_[last] * (eta - eta_max_),
          isentrope_theta(m_, eta), 1.0 / std::cbrt(eta)};
}

namespace {

// P and c of n states, eq (28) or (29) and the sound speed below.
template <bool kLinear>
__attribute__((always_inline)) inline void mg_pressure_soundspeed(const MgCoeffs& coeffs,
                                                                  std::size_t n, const double* rho,
                                                                  const double* e, double* p,
                                                                  double* cs) {
  // A copy the stores below cannot alias, so that the loop vectorises.
  const MgCoeffs c = coeffs;
  const double inv_rho0 = 1.0 / c.rho0;
  const double cutoff = -kTensionCutoffFraction * c.k;
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    const double mu = rho[i] * inv_rho0 - 1.0;
    const double E = c.rho0 * e[i];
    double pi, dp_dmu, g;
    mg_state_of<kLinear>(c, mu, E, pi, dp_dmu, g);
    p[i] = std::max(pi, cutoff);
    // c^2 = dP/drho|_e + (P / rho^2) dP/de|_rho, with dP/drho|_e = (dP/dmu|_E) / rho0 and
    // dP/de|_rho = rho0 g. Floored at (0.1 C0)^2: strong tension makes it negative.
    const double c2_state = dp_dmu * inv_rho0 + pi * c.rho0 * g / (rho[i] * rho[i]);
    const double c2 = rho[i] > 0.0 ? c2_state : c.c2_floor;
    cs[i] = std::sqrt(std::max(c2, c.c2_floor));
  }
}

// The library's materials (S2 = S3 = 0), compiled for AVX2 as well (hot_loops.hpp): as a
// scalar loop this was 6 % of the paper scene's instructions.
MESOSHOCK_HOT_LOOPS void mg_pressure_soundspeed_linear(const MgCoeffs& c, std::size_t n,
                                                       const double* rho, const double* e,
                                                       double* p, double* cs) {
  mg_pressure_soundspeed<true>(c, n, rho, e, p, cs);
}

}  // namespace

void MieGruneisenEos::pressure_soundspeed(std::size_t n, const double* rho, const double* e,
                                          double* p, double* cs) const {
  const MgCoeffs c = coeffs_of(m_, mu_cap_, ref_cap_, dref_cap_);
  if (c.linear_us_up)
    mg_pressure_soundspeed_linear(c, n, rho, e, p, cs);
  else
    mg_pressure_soundspeed<false>(c, n, rho, e, p, cs);
}

namespace {

// melt_and_temperature_in (E_m of eq 22 with T_m of eq 23, T of eq 25) for the states i < n
// inside the tables, into out; the others get values of no meaning. Returns how many states
// with rho > 0 were outside (void is left: its melt state is not read).
MESOSHOCK_HOT_LOOPS std::size_t mg_melt_states_in_tables(const MieGruneisenEos::IsentropeTables& t,
                                                         std::size_t n, const double* rho,
                                                         const double* e,
                                                         const MeltStateArrays& out) {
  double *melt = out.melt_energy_volumetric, *temperature = out.temperature,
         *inv_cbrt = out.eta_inv_cbrt;
  std::size_t outside = 0;
#pragma omp simd reduction(+ : outside)
  for (std::size_t i = 0; i < n; ++i) {
    const double eta = rho[i] / t.rho0;
    const bool inside = eta > t.eta_min && eta < t.eta_max;  // false for rho <= 0, NaN
    // Outside the tables the look-up reads eta = 1 (any node would do): it is replaced below.
    const MeltState s = MieGruneisenEos::melt_and_temperature_in(t, inside ? rho[i] : t.rho0, e[i]);
    melt[i] = s.melt_energy_volumetric;
    temperature[i] = s.temperature;
    inv_cbrt[i] = s.eta_inv_cbrt;
    outside += inside || !(rho[i] > 0.0) ? 0 : 1;
  }
  return outside;
}

}  // namespace

void MieGruneisenEos::melt_states(std::size_t n, const double* rho, const double* e,
                                  const MeltStateArrays& out) const {
  const IsentropeTables t = isentrope_tables();
  if (mg_melt_states_in_tables(t, n, rho, e, out) == 0) return;
  for (std::size_t i = 0; i < n; ++i) {
    const double eta = rho[i] / t.rho0;
    if ((eta > t.eta_min && eta < t.eta_max) || !(rho[i] > 0.0)) continue;
    const MeltState s = melt_and_temperature(rho[i], e[i]);
    out.melt_energy_volumetric[i] = s.melt_energy_volumetric;
    out.temperature[i] = s.temperature;
    out.eta_inv_cbrt[i] = s.eta_inv_cbrt;
  }
}

double MieGruneisenEos::cold_energy_volumetric(double eta) const {
  const IsentropePoint s = isentrope_at(eta);
  return s.energy - m_.t_ref * m_.cp_volumetric * s.theta;
}

double MieGruneisenEos::temperature(double rho, double e) const {
  // Eq (25), T = (E - E_c)/c_p, written as (E - E_s)/c_p + T_ref theta so that the reference
  // state (rho0, e = 0) gives T_ref exactly. The paper's 300 K is T_ref (300 K by default).
  const double eta = rho / m_.rho0;  // a division: eta = 1 exactly at rho0 (T = T_ref)
  const double E = m_.rho0 * e;
  const IsentropePoint s = isentrope_at(eta);
  return (E - s.energy) * inv_cp_volumetric_ + m_.t_ref * s.theta;
}

double MieGruneisenEos::melt_temperature(double eta) const {
  // Eq (23), Lindemann's law with gamma of eq (24).
  return m_.t_m0 * std::exp(2.0 * m_.a * (1.0 - 1.0 / eta)) *
         std::pow(eta, 2.0 * (m_.gamma0 - m_.a - 1.0 / 3.0));
}

double MieGruneisenEos::melt_energy_volumetric(double eta) const {
  return cold_energy_volumetric(eta) + m_.cp_volumetric * melt_temperature(eta);  // eq (22)
}

std::unique_ptr<Eos> make_eos(const MaterialParams& m) {
  switch (m.eos) {
    case EosKind::kMieGruneisen:
      return std::make_unique<MieGruneisenEos>(m);
    case EosKind::kIdealGas:
      if (!(m.ideal_gamma > 1.0)) {
        throw std::invalid_argument("ideal gas '" + m.name + "': gamma must be > 1");
      }
      validate_material(m);  // the rest, among it no strength (y0_gpa = 0: no melt curve)
      return std::make_unique<IdealGasEos>(m.ideal_gamma);
  }
  throw std::invalid_argument("make_eos: unknown EOS kind for material '" + m.name + "'");
}

}  // namespace mesoshock
