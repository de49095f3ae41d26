#pragma once
// Material parameters of the Mie-Grueneisen EOS (eqs 27-29) and Steinberg-Guinan strength
// (eqs 19-23), in SI. The built-in library holds Table 1 of the seed paper and its variants.
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

namespace mesoshock {

enum class EosKind { kMieGruneisen, kIdealGas };

struct MaterialParams {
  std::string name;
  EosKind eos = EosKind::kMieGruneisen;
  // Mie-Grueneisen, eqs (28)-(30).
  double rho0 = 0;  // reference (solid) density, kg/m^3
  double c0 = 0;    // bulk sound speed, m/s
  double s1 = 0;    // Us-up slope
  double s2 = 0;    // Table 1 leaves S2, S3 unstated: zero, as usual
  double s3 = 0;
  double gamma0 = 0;  // Grueneisen parameter
  double a = 0;       // first-order volume correction of gamma, eq (24)
  // Steinberg-Guinan, eqs (19)-(21).
  double g0 = 0;             // shear modulus, Pa
  double y0 = 0;             // yield strength, Pa (0 = fluid: no strength update at all)
  double y_max = 0;          // work-hardening cap, Pa
  double beta = 0;           // hardening coefficient
  double n = 0;              // hardening exponent
  double eps_i = 0;          // initial plastic strain (Table 1 leaves it unstated: zero)
  double a_g = 0;            // A, pressure coefficient of G, 1/Pa
  double a_y = 0;            // A', pressure coefficient of Y, 1/Pa
  double b = 0;              // B, temperature coefficient, 1/K
  double f = 0;              // melt-softening exponent f of eqs (19)-(20)
  double atomic_mass = 0;    // M, g/mol
  double t_m0 = 0;           // melt temperature at ambient pressure, K
  double cp_volumetric = 0;  // c_p per unit initial volume, Pa/K (J/(m^3 K)), eq (26)
  double t_ref = 300.0;      // reference (initial) temperature, K
  // Ideal gas (verification only).
  double ideal_gamma = 0;

  bool has_strength() const { return eos == EosKind::kMieGruneisen && y0 > 0; }
  double cp_specific() const { return cp_volumetric / rho0; }  // J/(kg K)
};

// Built-in library: ni-alloy-1, stainless-steel (Table 1), stainless-steel-weak,
// ni-alloy-1-fluid, ni-alloy-2, ni-alloy-1-heavy (section 3.2 variants).
const std::vector<MaterialParams>& material_library();
// Returns the named library material or nullopt.
std::optional<MaterialParams> find_material(const std::string& name);
// Names of the library materials, in library order (for error messages).
std::vector<std::string> material_names();

// A material given in full by a user, as JSON in user units (see material_to_json); throws
// std::invalid_argument naming the missing or non-physical field and its allowed range.
MaterialParams material_from_json(const nlohmann::json& j);
// Every parameter with its user unit in the key name (rho0_g_cc, c0_km_s, g0_gpa, ...).
nlohmann::json material_to_json(const MaterialParams& m);
// Checks every parameter; throws std::invalid_argument naming the field and allowed range.
void validate_material(const MaterialParams& m);

// An ideal gas used by the verification scenes (Sod); gamma > 1.
MaterialParams ideal_gas(double gamma, const std::string& name = "ideal-gas");

}  // namespace mesoshock
