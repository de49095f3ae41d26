#pragma once
// Steinberg-Guinan shear modulus and yield, eqs (19)-(22), and J2 radial return, eqs (16)-(18).
#include <algorithm>
#include <cmath>
#include <vector>

#include "mesoshock/eos.hpp"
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

class SteinbergGuinan {
 public:
  explicit SteinbergGuinan(const MaterialParams& m);
  // G and Y at density rho, specific energy e (J/kg), pressure p and equivalent plastic strain
  // eps_p; both zero at or above the melt energy (eq 22). Work hardening capped at Y_max (21).
  StrengthState evaluate(double rho, double e, double p, double eps_p) const;
  const MaterialParams& params() const { return m_; }

 private:
  // Work hardening of eq (21), y0 (1 + beta (eps_i + eps_p))^n capped at y_max.
  double hardening(double eps_p) const;
  void build_hardening_table();

  MaterialParams m_;
  MieGruneisenEos eos_;
  // eq (21) at eps_p = 0 (material that has not yielded yet), computed once by the same
  // expression, so the shortcut gives the same bits.
  double hardening_unstrained_ = 0;
  // A plastic strain at or above which eq (21) is at its cap y_max (see hardening()).
  double eps_saturated_ = 0;
  // Eq (21) and its slope on a uniform grid over (0, eps_saturated_), read by cubic Hermite
  // interpolation in place of a pow per cell and material; empty when the strain has no cap or
  // the interpolation misses the formula by more than kHardeningTableTolerance.
  std::vector<double> hardening_value_, hardening_slope_;
  double hardening_step_ = 0, inv_hardening_step_ = 0;
};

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
