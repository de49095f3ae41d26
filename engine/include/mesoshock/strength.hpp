#pragma once
// Steinberg-Guinan shear modulus and yield, eqs (19)-(22), and J2 radial return, eqs (16)-(18).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mesoshock/eos.hpp"
#include "mesoshock/hermite.hpp"
#include "mesoshock/material.hpp"

namespace mesoshock {

// Plane-strain deviatoric stress (xx, yy, xy, zz), Pa. The deviator is traceless:
// sxx + syy + szz = 0 is kept by the update.
struct Deviator {
  double xx = 0, yy = 0, xy = 0, zz = 0;
  double j2() const { return 0.5 * (xx * xx + yy * yy + zz * zz) + xy * xy; }
  // von Mises equivalent stress, eq (18): sqrt(3/2 s:s) = sqrt(3 J2).
  double von_mises() const { return std::sqrt(3.0 * j2()); }
};

struct StrengthState {
  double shear_modulus = 0;  // Pa
  double yield = 0;          // Pa
};

// The model reads the melt energy and temperature of eqs (22) and (25) from the material's own
// EOS, given at construction and held by address, neither owned nor copied: a slot with
// strength integrates its isentrope once (its EOS's), and any EOS with a melt curve
// (Eos::has_melt) can carry strength. The EOS must outlive the model; a temporary is refused.
class SteinbergGuinan {
 public:
  // Validates m (validate_material): strength (y0 > 0) only on an EOS with a melt curve.
  SteinbergGuinan(const MaterialParams& m, const Eos& eos);
  SteinbergGuinan(const MaterialParams& m, const Eos&& eos) = delete;
  // G and Y at density rho, specific energy e (J/kg), pressure p and equivalent plastic strain
  // eps_p, with the melt state of the model's EOS; both zero at or above the melt energy
  // (eq 22). Work hardening capped at Y_max (21).
  StrengthState evaluate(double rho, double e, double p, double eps_p) const;
  // evaluate() for the cells i in [lo, hi) of row arrays with wanted[i] != 0, into shear[i]
  // and yield[i], to the bit; the other cells get values of no meaning. A loop that vectorises
  // takes the states below the melt energy with the softening's polynomial and a tabulated or
  // capped hardening; evaluate() takes the rest (void, molten, near the melt). It reads the
  // melt states of a Mie-Grueneisen EOS from its tables, in the loop; those of any other EOS
  // from one Eos::melt_states call into melt (row buffers of at least hi cells, not used for
  // Mie-Grueneisen). Absent cells may hold any values.
  void evaluate_range(std::size_t lo, std::size_t hi, const std::uint8_t* wanted, const double* rho,
                      const double* e, const double* p, const double* eps_p, double* shear,
                      double* yield, const MeltStateArrays& melt) const;
  const MaterialParams& params() const { return m_; }
  const Eos& eos() const { return *eos_; }

 private:
  // Work hardening of eq (21), y0 (1 + beta (eps_i + eps_p))^n capped at y_max.
  double hardening(double eps_p) const;
  // Eq (21) read from its table at 0 < eps_p < eps_saturated_ (the table is not empty).
  static double hardening_from_table(const double* value, const double* slope, double step,
                                     double inv_step, double y_max, double eps_p);
  // G and Y of eqs (19)-(20) from the hardening, P / eta^(1/3), the thermal term B (T - T_ref)
  // and the melt softening: the last step of evaluate and of evaluate_range.
  static StrengthState moduli(double g0, double a_g, double a_y, double hardening, double p_scaled,
                              double thermal, double soft);
  void build_hardening_table();

  MaterialParams m_;
  const Eos* eos_;  // the material's own, not owned
  // eq (21) at eps_p = 0 (material that has not yielded yet), computed once by the same
  // expression, so the shortcut gives the same bits.
  double hardening_unstrained_ = 0;
  // A plastic strain at or above which eq (21) is at its cap y_max (see hardening()).
  double eps_saturated_ = 0;
  static constexpr int kHardeningIntervals = 1024;
  // Eq (21) and its slope on a uniform grid over (0, eps_saturated_), read by cubic Hermite
  // interpolation in place of a pow per cell and material; empty when the strain has no cap or
  // the interpolation misses the formula by more than kHardeningTableTolerance.
  std::vector<double> hardening_value_, hardening_slope_;
  double hardening_step_ = 0, inv_hardening_step_ = 0;
};

// Inline: evaluate_range calls evaluate for the states its loop does not take, and the
// polynomial below from that loop; calls across files cost more than the arithmetic between them.
namespace detail {
// exp(x) for the melt-softening exponent x = -f E / (E_m - E) of eqs (19)-(20). With Table 1's
// f = 0.001 it stays within 2^-7 of zero until E is within 11% of the melt energy, where a
// degree-7 Taylor polynomial is exact to round-off (remainder |x|^8/8! < 1e-21); this is a
// fifth of a libm exp, called per cell and material. Larger |x| takes std::exp.
constexpr double kExpPolynomialReach = 0.0078125;  // 2^-7
__attribute__((always_inline)) inline double exp_softening_polynomial(double x) {
  double p = 1.0 / 5040;  // Horner, from x^7/7! down
  for (const double c : {1.0 / 720, 1.0 / 120, 1.0 / 24, 1.0 / 6, 1.0 / 2, 1.0, 1.0}) p = c + x * p;
  return p;
}
inline double exp_softening(double x) {
  if (!(std::abs(x) < kExpPolynomialReach)) return std::exp(x);
  return exp_softening_polynomial(x);
}

}  // namespace detail

inline double SteinbergGuinan::hardening(double eps_p) const {
  // No pow per call: material not yet yielded (most cells ahead of and at the front) takes the
  // value at zero strain, material past saturation the cap (Table 1's steel saturates at 1.3%
  // plastic strain), and strains between read the table. A NaN strain takes the formula.
  if (eps_p <= 0.0) return hardening_unstrained_;
  if (eps_p >= eps_saturated_) return m_.y_max;
  if (!hardening_value_.empty() && eps_p > 0.0)
    return hardening_from_table(hardening_value_.data(), hardening_slope_.data(), hardening_step_,
                                inv_hardening_step_, m_.y_max, eps_p);
  return std::min(m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + eps_p), m_.n), m_.y_max);
}

__attribute__((always_inline)) inline double SteinbergGuinan::hardening_from_table(
    const double* value, const double* slope, double step, double inv_step, double y_max,
    double eps_p) {
  const double x = eps_p * inv_step;
  const int i = std::min(static_cast<int>(x), kHardeningIntervals - 1);
  return std::min(HermiteWeights(x - i, step)(value, slope, i), y_max);
}

__attribute__((always_inline)) inline StrengthState SteinbergGuinan::moduli(
    double g0, double a_g, double a_y, double hardening, double p_scaled, double thermal,
    double soft) {
  StrengthState s;
  s.shear_modulus = std::max(0.0, g0 * (1.0 + a_g * p_scaled - thermal) * soft);  // (19)
  // Work hardening, eq (21), capped at Y_max.
  s.yield = std::max(0.0, hardening * (1.0 + a_y * p_scaled - thermal) * soft);  // (20)
  return s;
}

inline StrengthState SteinbergGuinan::evaluate(double rho, double e, double p, double eps_p) const {
  if (!m_.has_strength() || !(rho > 0.0)) return {};  // fluid (Y0 = 0) or void
  const double E = m_.rho0 * e;                      // per unit initial volume, as in eqs (19)-(22)
  const MeltState state = eos_->melt_state(rho, e);  // E_m of eq (22), T of eq (25)
  const double e_melt = state.melt_energy_volumetric;
  if (E >= e_melt) return {};  // molten, eq (22)

  const double t = state.temperature;
  const double p_scaled = p * state.eta_inv_cbrt;  // P / eta^(1/3) of eqs (19)-(20)
  // Melt softening exp(-f E / (E_m - E)). E is measured from the 300 K reference state, so cold
  // tension gives E < 0 and a factor above 1; it is clamped to 1 (no strengthening from the
  // softening term). The unclamped factor would differ by f |E| / (E_m - E), below 1e-3 for
  // Table 1's f = 0.001 since |E| < E_m in any tension state.
  const double soft = detail::exp_softening(-m_.f * std::max(E, 0.0) / (e_melt - E));
  const double thermal = m_.b * (t - m_.t_ref);

  return moduli(m_.g0, m_.a_g, m_.a_y, hardening(eps_p), p_scaled, thermal, soft);
}

struct ReturnResult {
  Deviator s;          // returned deviator
  double d_eps_p = 0;  // equivalent plastic strain increment
  bool plastic = false;
};

// Radial return (Krieg and Key): if sqrt(3 J2(trial)) > yield, scale the deviator back onto
// the yield surface; the equivalent plastic strain increment is (sigma_vm - Y)/(3 G).
// Pure function. With yield <= 0 the deviator returns to zero (fluid / melted). Inline: the
// strength update calls it per cell and material.
inline ReturnResult radial_return(const Deviator& trial, double yield, double shear_modulus) {
  ReturnResult r;
  const double vm = trial.von_mises();
  const double y = std::max(yield, 0.0);
  // A relative slack of 1e-12 makes the return idempotent: a deviator already returned onto
  // the surface (von Mises = Y up to rounding) is left alone.
  if (vm <= y * (1.0 + 1e-12)) {
    r.s = trial;
    return r;
  }
  // Eq (16) integrated with the elastic predictor: the plastic corrector is radial in deviator
  // space, s = s_trial Y / sigma_vm, and the plastic strain increment of eq (17) is
  // (sigma_vm - Y) / (3 G). Scaling keeps the trace (zero) of the deviator.
  const double scale = y / vm;
  r.s = {trial.xx * scale, trial.yy * scale, trial.xy * scale, trial.zz * scale};
  r.d_eps_p = shear_modulus > 0.0 ? (vm - y) / (3.0 * shear_modulus) : 0.0;
  r.plastic = true;
  return r;
}

}  // namespace mesoshock
