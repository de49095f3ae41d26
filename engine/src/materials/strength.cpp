// Steinberg-Guinan shear modulus and yield strength, eqs (19)-(22). The J2 radial return of
// eqs (16)-(18) (Krieg and Key 1976) is inline in the header.
#include "mesoshock/strength.hpp"

#include <algorithm>
#include <cmath>

namespace mesoshock {

namespace {
// The strength model reads temperature and melt energy from a Mie-Grueneisen EOS. A material
// without one (the ideal gas of the verification scenes) has no strength at all; its model
// holds the fluid IN-718 EOS only so that the member is always a valid object, and evaluate()
// returns zeros without touching it.
MaterialParams eos_params_for_strength(const MaterialParams& m) {
  if (m.eos == EosKind::kMieGruneisen) return m;
  return *find_material("ni-alloy-1-fluid");
}
}  // namespace

SteinbergGuinan::SteinbergGuinan(const MaterialParams& m)
    : m_(m), eos_(eos_params_for_strength(m)) {}

StrengthState SteinbergGuinan::evaluate(double rho, double e, double p, double eps_p) const {
  if (!m_.has_strength() || !(rho > 0.0)) return {};  // fluid (Y0 = 0) or void
  const double E = m_.rho0 * e;  // per unit initial volume, as in eqs (19)-(22)
  const MieGruneisenEos::MeltAndTemperature state = eos_.melt_and_temperature(rho, e);
  const double e_melt = state.melt_energy_volumetric;
  if (E >= e_melt) return {};  // molten, eq (22)

  const double t = state.temperature;
  const double eta13 = state.eta_cbrt;
  // Melt softening exp(-f E / (E_m - E)). E is measured from the 300 K reference state, so cold
  // tension gives E < 0 and a factor above 1; it is clamped to 1 (no strengthening from the
  // softening term). The unclamped factor would differ by f |E| / (E_m - E), below 1e-3 for
  // Table 1's f = 0.001 since |E| < E_m in any tension state.
  const double soft = std::exp(-m_.f * std::max(E, 0.0) / (e_melt - E));
  const double thermal = m_.b * (t - m_.t_ref);

  StrengthState s;
  s.shear_modulus = std::max(0.0, m_.g0 * (1.0 + m_.a_g * p / eta13 - thermal) * soft);  // (19)
  // Work hardening, eq (21), capped at Y_max.
  const double hardening =
      std::min(m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + std::max(eps_p, 0.0)), m_.n), m_.y_max);
  s.yield = std::max(0.0, hardening * (1.0 + m_.a_y * p / eta13 - thermal) * soft);  // (20)
  return s;
}

}  // namespace mesoshock
