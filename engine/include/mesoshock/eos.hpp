#pragma once
// Equation of state contract (after the small-contract style of simple hydro EOS modules):
// pressure and sound speed from density and specific internal energy, evaluated over arrays
// so that a material's cells are dispatched once per step.
//
// Energy convention: the solver carries specific internal energy e (J/kg) with e = 0 at
// T = 300 K and rho = rho0. Eqs (19)-(29) of the seed paper use E, energy per unit initial
// volume: E = rho0 * e. Conversions live inside the EOS.
#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

#include "mesoshock/hermite.hpp"
#include "mesoshock/material.hpp"

namespace mesoshock {

// What the Steinberg-Guinan strength model (eqs 19-22) reads of a material's thermal state at
// (rho, e): the melt energy E_m of eq (22) per unit initial volume (Pa), the temperature of eq
// (25) (K), and eta^(-1/3) with eta = rho / rho0, the compression factor of eqs (19)-(20), which
// an EOS that tabulates its isentrope in eta reads from the same table.
struct MeltState {
  double melt_energy_volumetric = 0, temperature = 0, eta_inv_cbrt = 1;
};
// The same for n states, one array per quantity (the batch form, as pressure_soundspeed).
struct MeltStateArrays {
  double *melt_energy_volumetric, *temperature, *eta_inv_cbrt;
  MeltStateArrays from(std::size_t i) const {
    return {melt_energy_volumetric + i, temperature + i, eta_inv_cbrt + i};
  }
};

// The contract a material's EOS fulfils. Every EOS gives pressure, sound speed and
// temperature. An EOS that can carry strength also has a melt curve: has_melt() is true and
// melt_state / melt_states give the MeltState above. A new EOS either implements all three
// (and may then be combined with strength) or leaves the defaults, which say it has no melt
// curve and throw if asked for one (validate_material rejects a strength model on such a
// material, naming y0_gpa, before any EOS is built).
class Eos {
 public:
  virtual ~Eos() = default;
  // p[i], cs[i] (sound speed, m/s) for rho[i] (kg/m^3), e[i] (J/kg), i < n.
  virtual void pressure_soundspeed(std::size_t n, const double* rho, const double* e, double* p,
                                   double* cs) const = 0;
  double pressure(double rho, double e) const;
  double sound_speed(double rho, double e) const;
  // Temperature (K) from eq (25) for Mie-Grueneisen; ideal gas returns e / cv with cv = 1.
  virtual double temperature(double rho, double e) const = 0;
  // Whether melt_state and melt_states are defined (the EOS has a melt curve, eq 22).
  virtual bool has_melt() const { return false; }
  // The melt state at (rho, e); the default throws std::logic_error (no melt curve).
  virtual MeltState melt_state(double rho, double e) const;
  // melt_state for rho[i], e[i], i < n, into out's arrays, to the bit, where rho[i] > 0; void
  // (rho <= 0 or NaN, which has no melt state the strength model reads) may get any values.
  // The default calls melt_state per state (so it throws without a melt curve). The strength
  // model calls it once per row of cells, so an EOS overrides it with a loop that vectorises.
  virtual void melt_states(std::size_t n, const double* rho, const double* e,
                           const MeltStateArrays& out) const;
};

// Mie-Grueneisen of eqs (27)-(29): compression uses eq (28) with the squared denominator of
// the Us-up-referenced form (the square is lost in the printed equation), tension eq (29).
class MieGruneisenEos final : public Eos {
 public:
  explicit MieGruneisenEos(const MaterialParams& m);
  void pressure_soundspeed(std::size_t n, const double* rho, const double* e, double* p,
                           double* cs) const override;
  double temperature(double rho, double e) const override;
  // Cold energy E_c(eta) of eq (27) per unit initial volume (Pa = J/m^3); E_c(1) = -300 c_p.
  double cold_energy_volumetric(double eta) const;
  // Lindemann melt temperature of eq (23), K.
  double melt_temperature(double eta) const;
  // Melt energy E_m = E_c + c_p T_m of eq (22), per unit initial volume (Pa).
  double melt_energy_volumetric(double eta) const;
  // The melt energy of eq (22) (per unit initial volume, Pa) and the temperature of eq (25), K,
  // of one state at once: both read the isentrope at the same compression, which is evaluated
  // once, and the melt temperature of eq (23) is formed from the isentrope's temperature
  // factor (T_m / T_m0 = theta^2 / eta^(2/3), the same function). The values equal those of
  // melt_energy_volumetric(rho / rho0) and temperature(rho, e) to 1e-12 (the tabulated
  // theta). eta^(-1/3), which the strength model's eqs (19)-(20) need too, is returned with
  // them (tabulated like theta, within 2e-13 of 1/cbrt(eta)).
  MeltState melt_and_temperature(double rho, double e) const;
  // The Eos contract's melt state: melt_and_temperature, and its batch form over arrays (a loop
  // that vectorises over the states inside the tables, melt_and_temperature for the others).
  bool has_melt() const override { return true; }
  MeltState melt_state(double rho, double e) const override { return melt_and_temperature(rho, e); }
  void melt_states(std::size_t n, const double* rho, const double* e,
                   const MeltStateArrays& out) const override;
  // How many times this process has built isentrope tables (once per construction from
  // parameters, 6 x 2501 doubles = 120 kB): lets a test check that a material slot with
  // strength builds one set, its EOS's, which the strength model reads.
  static std::size_t isentrope_tables_built();
  // The isentrope tables as values and pointers, for loops that vectorise: a copy that no
  // store of the loop can alias.
  struct IsentropeTables {
    double eta_min, eta_max, deta, inv_deta, rho0, t_ref, cp_volumetric, inv_cp_volumetric, t_m0;
    int last;  // the last node
    const double *energy, *energy_slope, *theta, *theta_slope, *inv_cbrt, *inv_cbrt_slope;
  };
  IsentropeTables isentrope_tables() const;
  // melt_and_temperature of a state whose eta = rho / rho0 lies inside the tables
  // (eta_min < eta < eta_max), with the same arithmetic.
  static MeltState melt_and_temperature_in(const IsentropeTables& t, double rho, double e);
  // The isentrope's temperature factor theta = T_s / T_ref = exp(a(1-1/eta)) eta^(gamma0-a)
  // as the EOS evaluates it (tabulated within [0.5, 3], the formula outside).
  double isentrope_temperature_factor(double eta) const { return isentrope_at(eta).theta; }
  const MaterialParams& params() const { return m_; }

 private:
  MaterialParams m_;
  // Principal 300 K isentrope energy E_s(eta), tabulated on a uniform eta grid at construction
  // (eq 27's integral); E_c = E_s - 300 c_p theta(eta), theta = exp(a(1-1/eta)) eta^(gamma0-a)
  // the isentrope's temperature factor, tabulated on the same grid: the strength model reads
  // both per cell, and one Hermite interpolation replaces an exp and a pow (theta is smooth:
  // the cubic is within 1e-12 of the formula on this grid, tested).
  double eta_min_ = 0.5, eta_max_ = 3.0, deta_ = 0, inv_deta_ = 0;
  // 1 / c_p, so that the per-cell calls multiply instead of divide.
  double inv_cp_volumetric_ = 0;
  std::vector<double> isentrope_energy_;
  std::vector<double> isentrope_slope_;  // dE_s/deta = P(eta, E_s)/eta^2 at the nodes
  std::vector<double> theta_, theta_slope_;
  // eta^(-1/3) and its slope at the nodes: the strength model's cube root (eqs 19, 20, 23),
  // interpolated like theta instead of a libm cbrt and a division per cell and material.
  std::vector<double> inv_cbrt_, inv_cbrt_slope_;
  struct IsentropePoint {
    double energy, theta, inv_cbrt;
  };
  // E_s and theta at eta: cubic Hermite in the table, outside it (isentrope_outside) E_s on
  // its end tangent and theta from its formula.
  IsentropePoint isentrope_at(double eta) const;
  IsentropePoint isentrope_outside(double eta) const;
  // The interpolation of isentrope_at inside the tables, and the melt energy and temperature
  // of a state from its isentrope point: the pieces melt_and_temperature and
  // melt_and_temperature_in share.
  static IsentropePoint isentrope_in(const IsentropeTables& t, double eta);
  static MeltState melt_and_temperature_of(const IsentropeTables& t, const IsentropePoint& s,
                                           double E);
  // Beyond mu_cap_ (where the eq-28 denominator has fallen to 1/4) the reference curve is
  // continued linearly from its value and slope there, so P stays finite near mu = 1/(S1-1).
  double mu_cap_ = 0, ref_cap_ = 0, dref_cap_ = 0;
};

// Inline, with isentrope_at: the strength model calls them per cell and material, and a call
// across files per look-up cost more than the look-up.
inline MieGruneisenEos::IsentropeTables MieGruneisenEos::isentrope_tables() const {
  return {eta_min_,
          eta_max_,
          deta_,
          inv_deta_,
          m_.rho0,
          m_.t_ref,
          m_.cp_volumetric,
          inv_cp_volumetric_,
          m_.t_m0,
          static_cast<int>(isentrope_energy_.size()) - 1,
          isentrope_energy_.data(),
          isentrope_slope_.data(),
          theta_.data(),
          theta_slope_.data(),
          inv_cbrt_.data(),
          inv_cbrt_slope_.data()};
}

__attribute__((always_inline)) inline MieGruneisenEos::IsentropePoint MieGruneisenEos::isentrope_in(
    const IsentropeTables& t, double eta) {
  const double x = (eta - t.eta_min) * t.inv_deta;
  const int i = std::min(static_cast<int>(x), t.last - 1);
  // Cubic Hermite with the exact slopes at both nodes: O(deta^4) like the RK4 table itself.
  // For eta^(-1/3) the error bound is deta^4/384 max|d4/deta4 eta^(-1/3)| = 9e-15 at eta = 1
  // (deta = 1e-3), 1.8e-13 at eta = 0.5: round-off for a strength model, and a tenth of the
  // cost of a cbrt and a division.
  const HermiteWeights w(x - i, t.deta);
  return {w(t.energy, t.energy_slope, i), w(t.theta, t.theta_slope, i),
          w(t.inv_cbrt, t.inv_cbrt_slope, i)};
}

inline MieGruneisenEos::IsentropePoint MieGruneisenEos::isentrope_at(double eta) const {
  if (!(eta > eta_min_ && eta < eta_max_)) return isentrope_outside(eta);
  return isentrope_in(isentrope_tables(), eta);
}

// The expressions of cold_energy_volumetric, melt_energy_volumetric and temperature, with the
// isentrope energy and temperature factor shared.
__attribute__((always_inline)) inline MeltState MieGruneisenEos::melt_and_temperature_of(
    const IsentropeTables& t, const IsentropePoint& s, double E) {
  const double es = s.energy, theta = s.theta;
  const double cold = es - t.t_ref * t.cp_volumetric * theta;
  // Eq (23): T_m0 exp[2a(1 - 1/eta)] eta^(2(gamma0 - a - 1/3)) = T_m0 theta^2 / eta^(2/3), which
  // saves an exp and a pow per call (the strength model calls it per cell and material).
  const double r = s.inv_cbrt;  // eta^(-1/3)
  const double t_melt = t.t_m0 * (theta * theta) * (r * r);
  return {cold + t.cp_volumetric * t_melt, (E - es) * t.inv_cp_volumetric + t.t_ref * theta, r};
}

__attribute__((always_inline)) inline MeltState MieGruneisenEos::melt_and_temperature_in(
    const IsentropeTables& t, double rho, double e) {
  const double eta = rho / t.rho0;  // a division: eta = 1 exactly at rho0 (T = T_ref)
  return melt_and_temperature_of(t, isentrope_in(t, eta), t.rho0 * e);
}

inline MeltState MieGruneisenEos::melt_and_temperature(double rho, double e) const {
  const double eta = rho / m_.rho0;  // a division: eta = 1 exactly at rho0 (T = T_ref)
  return melt_and_temperature_of(isentrope_tables(), isentrope_at(eta), m_.rho0 * e);
}

// The ideal gas has no melt curve (has_melt() is false): it cannot carry strength, and
// validate_material rejects y0_gpa > 0 on it.
class IdealGasEos final : public Eos {
 public:
  explicit IdealGasEos(double gamma) : gamma_(gamma) {}
  void pressure_soundspeed(std::size_t n, const double* rho, const double* e, double* p,
                           double* cs) const override;
  double temperature(double, double e) const override { return e; }
  double gamma() const { return gamma_; }

 private:
  double gamma_;
};

std::unique_ptr<Eos> make_eos(const MaterialParams& m);

}  // namespace mesoshock
