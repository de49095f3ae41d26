// Steinberg-Guinan shear modulus and yield strength, eqs (19)-(22). The J2 radial return of
// eqs (16)-(18) (Krieg and Key 1976) is inline in the header.
#include "mesoshock/strength.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

// exp(x) for the melt-softening exponent x = -f E / (E_m - E) of eqs (19)-(20). With Table 1's
// f = 0.001 it stays within 2^-7 of zero until E is within 11% of the melt energy, where a
// degree-7 Taylor polynomial is exact to round-off (remainder |x|^8/8! < 1e-21); this is a
// fifth of a libm exp, called per cell and material. Larger |x| takes std::exp.
inline double exp_softening(double x) {
  if (!(std::abs(x) < 0.0078125)) return std::exp(x);
  double p = 1.0 / 5040;  // Horner, from x^7/7! down
  for (const double c : {1.0 / 720, 1.0 / 120, 1.0 / 24, 1.0 / 6, 1.0 / 2, 1.0, 1.0}) p = c + x * p;
  return p;
}
}  // namespace

SteinbergGuinan::SteinbergGuinan(const MaterialParams& m)
    : m_(m), eos_(eos_params_for_strength(m)) {
  if (!m_.has_strength()) return;
  hardening_unstrained_ =
      std::min(m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + 0.0), m_.n), m_.y_max);
  // The strain where y0 (1 + beta (eps_i + eps))^n reaches y_max, moved up until eq (21)
  // evaluated there is at the cap. Every step of the expression (sum, product by beta > 0,
  // pow with n > 0, product by y0 > 0) is monotone under rounding, so any larger strain is at
  // the cap too and the shortcut returns exactly what the formula would. Without a cap
  // (y_max <= y0 or no hardening) the shortcut is off.
  eps_saturated_ = std::numeric_limits<double>::infinity();
  if (m_.beta > 0 && m_.n > 0 && m_.y0 > 0 && m_.y_max > m_.y0) {
    double eps = (std::pow(m_.y_max / m_.y0, 1.0 / m_.n) - 1.0) / m_.beta - m_.eps_i;
    eps = std::max(eps, 0.0) * (1.0 + 1e-12);
    for (int k = 0; k < 64 && m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + eps), m_.n) < m_.y_max;
         ++k)
      eps = eps * (1.0 + 1e-9) + 1e-15;
    if (m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + eps), m_.n) >= m_.y_max) eps_saturated_ = eps;
  }
  build_hardening_table();
}

namespace {
// Nodes of the work-hardening table, and how close its interpolant must come to eq (21) at
// every interval's midpoint (where a cubic Hermite errs most) for the table to be used: the
// error bound is h^4/384 max|Y''''|, 4e-14 of Y0 for Table 1's IN-718 (beta 2.75, n 0.475,
// saturating at 72% strain) and below 1e-15 for its steel (beta 43, 1.3%).
constexpr int kHardeningIntervals = 1024;
constexpr double kHardeningTableTolerance = 1e-13;

double hermite(const std::vector<double>& f, const std::vector<double>& df, double h, int i,
               double t) {
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * f[i] + (t3 - 2 * t2 + t) * h * df[i] +
         (-2 * t3 + 3 * t2) * f[i + 1] + (t3 - t2) * h * df[i + 1];
}
}  // namespace

void SteinbergGuinan::build_hardening_table() {
  hardening_value_.clear();
  hardening_slope_.clear();
  if (!std::isfinite(eps_saturated_) || !(eps_saturated_ > 0)) return;
  const double h = eps_saturated_ / kHardeningIntervals;
  auto formula = [&](double eps) {
    return m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + eps), m_.n);
  };
  std::vector<double> f(kHardeningIntervals + 1), df(kHardeningIntervals + 1);
  for (int k = 0; k <= kHardeningIntervals; ++k) {
    const double x = 1.0 + m_.beta * (m_.eps_i + k * h);
    f[k] = m_.y0 * std::pow(x, m_.n);
    df[k] = m_.y0 * m_.n * m_.beta * std::pow(x, m_.n - 1.0);  // dY/d eps_p
  }
  for (int k = 0; k < kHardeningIntervals; ++k) {
    const double want = formula((k + 0.5) * h);
    if (!(std::abs(hermite(f, df, h, k, 0.5) - want) <= kHardeningTableTolerance * want)) return;
  }
  hardening_value_ = std::move(f);
  hardening_slope_ = std::move(df);
  hardening_step_ = h;
  inv_hardening_step_ = 1.0 / h;
}

double SteinbergGuinan::hardening(double eps_p) const {
  // No pow per call: material not yet yielded (most cells ahead of and at the front) takes the
  // value at zero strain, material past saturation the cap (Table 1's steel saturates at 1.3%
  // plastic strain), and strains between read the table. A NaN strain takes the formula.
  if (eps_p <= 0.0) return hardening_unstrained_;
  if (eps_p >= eps_saturated_) return m_.y_max;
  if (!hardening_value_.empty() && eps_p > 0.0) {
    const double x = eps_p * inv_hardening_step_;
    const int i = std::min(static_cast<int>(x), kHardeningIntervals - 1);
    return std::min(hermite(hardening_value_, hardening_slope_, hardening_step_, i, x - i),
                    m_.y_max);
  }
  return std::min(m_.y0 * std::pow(1.0 + m_.beta * (m_.eps_i + eps_p), m_.n), m_.y_max);
}

StrengthState SteinbergGuinan::evaluate(double rho, double e, double p, double eps_p) const {
  if (!m_.has_strength() || !(rho > 0.0)) return {};  // fluid (Y0 = 0) or void
  const double E = m_.rho0 * e;  // per unit initial volume, as in eqs (19)-(22)
  const MieGruneisenEos::MeltAndTemperature state = eos_.melt_and_temperature(rho, e);
  const double e_melt = state.melt_energy_volumetric;
  if (E >= e_melt) return {};  // molten, eq (22)

  const double t = state.temperature;
  const double p_scaled = p * state.eta_inv_cbrt;  // P / eta^(1/3) of eqs (19)-(20)
  // Melt softening exp(-f E / (E_m - E)). E is measured from the 300 K reference state, so cold
  // tension gives E < 0 and a factor above 1; it is clamped to 1 (no strengthening from the
  // softening term). The unclamped factor would differ by f |E| / (E_m - E), below 1e-3 for
  // Table 1's f = 0.001 since |E| < E_m in any tension state.
  const double soft = exp_softening(-m_.f * std::max(E, 0.0) / (e_melt - E));
  const double thermal = m_.b * (t - m_.t_ref);

  StrengthState s;
  s.shear_modulus = std::max(0.0, m_.g0 * (1.0 + m_.a_g * p_scaled - thermal) * soft);  // (19)
  // Work hardening, eq (21), capped at Y_max.
  s.yield = std::max(0.0, hardening(eps_p) * (1.0 + m_.a_y * p_scaled - thermal) * soft);  // (20)
  return s;
}

}  // namespace mesoshock
