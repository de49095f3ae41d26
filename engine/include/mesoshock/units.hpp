#pragma once
// Internal unit system of the engine: SI throughout (m, s, kg, Pa, J/kg, K).
// Users speak km/s, um, GPa, g/cm^3, K and kJ/kg; the paper's Table 1 speaks Mbar, cm/us and
// Mbar/K. Every conversion happens at an edge of the engine through these functions, so the
// solver never sees a non-SI number.
namespace mesoshock::units {

inline constexpr double kPaPerGPa = 1.0e9;
inline constexpr double kPaPerMbar = 1.0e11;
inline constexpr double kMPerUm = 1.0e-6;
inline constexpr double kMPerS_PerKmPerS = 1.0e3;
inline constexpr double kMPerS_PerCmPerUs = 1.0e4;  // 1 cm/us = 1e-2 m / 1e-6 s
inline constexpr double kKgM3_PerGCc = 1.0e3;
inline constexpr double kJkgPerKJkg = 1.0e3;
inline constexpr double kGasConstant = 8.314462618;  // J/(mol K)

constexpr double gpa_to_pa(double gpa) {
  return gpa * kPaPerGPa;
}
constexpr double pa_to_gpa(double pa) {
  return pa / kPaPerGPa;
}
constexpr double mbar_to_pa(double mbar) {
  return mbar * kPaPerMbar;
}
constexpr double pa_to_mbar(double pa) {
  return pa / kPaPerMbar;
}
constexpr double per_mbar_to_per_pa(double per_mbar) {
  return per_mbar / kPaPerMbar;
}
constexpr double per_pa_to_per_mbar(double per_pa) {
  return per_pa * kPaPerMbar;
}
constexpr double um_to_m(double um) {
  return um * kMPerUm;
}
constexpr double m_to_um(double m) {
  return m / kMPerUm;
}
constexpr double km_s_to_m_s(double km_s) {
  return km_s * kMPerS_PerKmPerS;
}
constexpr double m_s_to_km_s(double m_s) {
  return m_s / kMPerS_PerKmPerS;
}
constexpr double cm_us_to_m_s(double cm_us) {
  return cm_us * kMPerS_PerCmPerUs;
}
constexpr double m_s_to_cm_us(double m_s) {
  return m_s / kMPerS_PerCmPerUs;
}
constexpr double g_cc_to_kg_m3(double g_cc) {
  return g_cc * kKgM3_PerGCc;
}
constexpr double kg_m3_to_g_cc(double kg_m3) {
  return kg_m3 / kKgM3_PerGCc;
}
constexpr double kj_kg_to_j_kg(double kj_kg) {
  return kj_kg * kJkgPerKJkg;
}
constexpr double j_kg_to_kj_kg(double j_kg) {
  return j_kg / kJkgPerKJkg;
}
// Table 1 gives c_p per unit initial volume in Mbar/K (energy per cm^3 per K; the printed
// "Mbar cm^3/g K" is the per-volume quantity of eq (26), c_p = 3 R rho0 / M).
constexpr double mbar_per_k_to_pa_per_k(double v) {
  return v * kPaPerMbar;
}
constexpr double pa_per_k_to_mbar_per_k(double v) {
  return v / kPaPerMbar;
}

}  // namespace mesoshock::units
