// Steinberg-Guinan model set-up: the saturation strain and the work-hardening table of eq (21).
// The model itself, eqs (19)-(22), and the J2 radial return of eqs (16)-(18) (Krieg and Key
// 1976) are inline in the header.
#include "mesoshock/strength.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <typeinfo>

#include "hot_loops.hpp"

namespace mesoshock {

SteinbergGuinan::SteinbergGuinan(const MaterialParams& m, const Eos& eos) : m_(m), eos_(&eos) {
  validate_material(m_);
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
// How close the work-hardening table's interpolant must come to eq (21) at every interval's
// midpoint (where a cubic Hermite errs most) for the table to be used: the error bound is
// h^4/384 max|Y''''|, 4e-14 of Y0 for Table 1's IN-718 (beta 2.75, n 0.475, saturating at 72%
// strain) and below 1e-15 for its steel (beta 43, 1.3%).
constexpr double kHardeningTableTolerance = 1e-13;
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
    if (!(std::abs(HermiteWeights(0.5, h)(f, df, k) - want) <= kHardeningTableTolerance * want))
      return;
  }
  hardening_value_ = std::move(f);
  hardening_slope_ = std::move(df);
  hardening_step_ = h;
  inv_hardening_step_ = 1.0 / h;
}

MESOSHOCK_HOT_LOOPS void SteinbergGuinan::evaluate_range(std::size_t lo, std::size_t hi,
                                                         const std::uint8_t* wanted,
                                                         const double* rho, const double* e,
                                                         const double* p, const double* eps_p,
                                                         double* shear, double* yield,
                                                         const MeltStateArrays& melt) const {
  const Eos& eos = *eos_;
  if (!m_.has_strength() || hardening_value_.empty()) {
    for (std::size_t i = lo; i < hi; ++i) {
      if (wanted[i] == 0) continue;
      const StrengthState st = evaluate(rho[i], e[i], p[i], eps_p[i]);
      shear[i] = st.shear_modulus;
      yield[i] = st.yield;
    }
    return;
  }
  if (lo >= hi) return;
  // Values and pointers in locals, which the stores below cannot alias.
  const double rho0 = m_.rho0, f = m_.f, b = m_.b, t_ref = m_.t_ref, g0 = m_.g0, a_g = m_.a_g,
               a_y = m_.a_y, y_max = m_.y_max, unstrained = hardening_unstrained_,
               saturated = eps_saturated_, step = hardening_step_, inv_step = inv_hardening_step_;
  const double *h_value = hardening_value_.data(), *h_slope = hardening_slope_.data();
  std::size_t scalar = 0;  // states the loop could not take, wanted or not
  // Cell i's shear modulus and yield from its melt state (E_m of eq 22, T of eq 25, eta^(-1/3) of
  // eqs 19-20), evaluate()'s arithmetic; false, with the shear modulus marked -1 for the pass
  // below, where evaluate() must take the state: not valid (the caller's test), molten (zero G
  // and Y), the softening's exp near the melt, or a NaN strain. Every such state is marked,
  // wanted or not: the byte mask read here would keep the loops from vectorising with AVX2
  // (GCC 12), and the pass below skips the unwanted ones. Captured by value: locals that the
  // stores cannot alias; always inlined: not inlined, the paper scene's steps took 6% longer.
  const auto from_melt_state = [=](std::size_t i, bool valid, double e_melt, double temperature,
                                   double eta_inv_cbrt) __attribute__((always_inline)) {
    const double eps = eps_p[i];
    const double E = rho0 * e[i];
    // Melt softening exponent of eqs (19)-(20), E clamped at 0 as in evaluate().
    const double x = -f * std::max(E, 0.0) / (e_melt - E);
    const double soft = detail::exp_softening_polynomial(x);
    // hardening(), eq (21): unstrained, capped, or the table (read at strain 0 where not used).
    const bool tabulated = eps > 0.0 && eps < saturated;
    const double from_table =
        hardening_from_table(h_value, h_slope, step, inv_step, y_max, tabulated ? eps : 0.0);
    const double hard = eps <= 0.0 ? unstrained : (eps >= saturated ? y_max : from_table);
    const double p_scaled = p[i] * eta_inv_cbrt;       // P / eta^(1/3) of eqs (19)-(20)
    const double thermal = b * (temperature - t_ref);  // T of eq (25)
    const StrengthState st = moduli(g0, a_g, a_y, hard, p_scaled, thermal, soft);
    const bool simple = valid && E < e_melt && std::abs(x) < detail::kExpPolynomialReach &&
                        (eps <= 0.0 || eps >= saturated || tabulated);
    shear[i] = simple ? st.shear_modulus : -1.0;
    yield[i] = st.yield;
    return simple;
  };
  // The two loops below differ only in where the melt state comes from: the library's EOS is
  // read inside the loop (its tables' look-up fused with the model, 1 % of the paper scene's
  // instructions fewer than its melt_states and a loop over the arrays), any other EOS through
  // one melt_states call. Their arithmetic is evaluate()'s, tested bit for bit for both.
  if (typeid(eos) == typeid(MieGruneisenEos)) {
    const MieGruneisenEos::IsentropeTables tables =
        static_cast<const MieGruneisenEos&>(eos).isentrope_tables();
#pragma omp simd reduction(+ : scalar)
    for (std::size_t i = lo; i < hi; ++i) {
      const double r = rho[i];
      const double eta = r / rho0;
      const bool inside = eta > tables.eta_min && eta < tables.eta_max;  // false for r <= 0, NaN
      // Outside the tables the look-up reads eta = 1 (any node would do): it is not used.
      const MeltState state =
          MieGruneisenEos::melt_and_temperature_in(tables, inside ? r : rho0, e[i]);
      // Void (r <= 0) and out-of-table states are left to evaluate().
      scalar += from_melt_state(i, inside, state.melt_energy_volumetric, state.temperature,
                                state.eta_inv_cbrt)
                    ? 0
                    : 1;
    }
  } else {
    // E_m of eq (22), T of eq (25) and eta^(-1/3) of the range's states, from the material's
    // EOS in one call: the same values as its melt_state, which evaluate() reads.
    eos.melt_states(hi - lo, rho + lo, e + lo, melt.from(lo));
    const double *melt_energy = melt.melt_energy_volumetric, *temperature = melt.temperature,
                 *inv_cbrt = melt.eta_inv_cbrt;
#pragma omp simd reduction(+ : scalar)
    for (std::size_t i = lo; i < hi; ++i) {
      // Void (rho <= 0 or NaN) is left to evaluate().
      scalar +=
          from_melt_state(i, rho[i] > 0.0, melt_energy[i], temperature[i], inv_cbrt[i]) ? 0 : 1;
    }
  }
  if (scalar == 0) return;
  for (std::size_t i = lo; i < hi; ++i) {
    if (shear[i] != -1.0 || wanted[i] == 0) continue;
    const StrengthState st = evaluate(rho[i], e[i], p[i], eps_p[i]);
    shear[i] = st.shear_modulus;
    yield[i] = st.yield;
  }
}

}  // namespace mesoshock
