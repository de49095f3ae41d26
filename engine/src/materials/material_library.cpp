// The built-in material library: Table 1 of the seed paper (Benson, Nesterenko et al. 1997)
// and the artificial variants of its section 3.2, converted once to SI.
#include <optional>
#include <string>
#include <vector>

#include "mesoshock/material.hpp"
#include "mesoshock/units.hpp"

namespace mesoshock {
namespace {

using units::cm_us_to_m_s;
using units::g_cc_to_kg_m3;
using units::mbar_per_k_to_pa_per_k;
using units::mbar_to_pa;
using units::per_mbar_to_per_pa;

// Ni-based alloy 1 (IN718 strength and density on Steinberg's Ni data), Table 1.
// Table 1's "q" row (1 for both materials) has no role in eqs (19)-(30) and is not stored.
MaterialParams ni_alloy_1() {
  MaterialParams m;
  m.name = "ni-alloy-1";
  m.eos = EosKind::kMieGruneisen;
  m.rho0 = g_cc_to_kg_m3(8.26);
  m.c0 = cm_us_to_m_s(0.465);
  m.s1 = 1.445;
  m.s2 = 0;  // unstated in Table 1
  m.s3 = 0;
  m.gamma0 = 1.93;
  m.a = 1.4;
  m.g0 = mbar_to_pa(0.85);
  m.y0 = mbar_to_pa(0.007136);
  m.y_max = mbar_to_pa(0.012);
  m.beta = 2.75;
  m.n = 0.475;
  m.eps_i = 0;  // unstated in Table 1
  m.a_g = per_mbar_to_per_pa(1.63);
  m.a_y = per_mbar_to_per_pa(1.0);
  m.b = 0.000326;
  m.f = 0.001;
  m.atomic_mass = 58.7;
  m.t_m0 = 2330;
  // Table 1 prints c_p = 0.0000401 "Mbar cm^3/g K"; it is the per-initial-volume heat
  // capacity of eq (26) in Mbar/K (4.01 MJ/(m^3 K)).
  m.cp_volumetric = mbar_per_k_to_pa_per_k(0.0000401);
  m.t_ref = 300.0;
  return m;
}

// Stainless steel (SS304 data of Steinberg with Y0, Y_max from EP-450 microhardness), Table 1.
MaterialParams stainless_steel() {
  MaterialParams m;
  m.name = "stainless-steel";
  m.eos = EosKind::kMieGruneisen;
  m.rho0 = g_cc_to_kg_m3(7.77);
  m.c0 = cm_us_to_m_s(0.457);
  m.s1 = 1.49;
  m.s2 = 0;
  m.s3 = 0;
  m.gamma0 = 1.93;
  m.a = 1.4;
  m.g0 = mbar_to_pa(0.77);
  m.y0 = mbar_to_pa(0.0205);
  m.y_max = mbar_to_pa(0.024);
  m.beta = 43;
  m.n = 0.35;
  m.eps_i = 0;
  m.a_g = per_mbar_to_per_pa(2.6);
  m.a_y = per_mbar_to_per_pa(2.6);
  m.b = 0.00045;
  m.f = 0.001;
  m.atomic_mass = 55.35;
  m.t_m0 = 2380;
  m.cp_volumetric = mbar_per_k_to_pa_per_k(0.0000423);
  m.t_ref = 300.0;
  return m;
}

std::vector<MaterialParams> build_library() {
  std::vector<MaterialParams> lib;
  lib.push_back(ni_alloy_1());
  lib.push_back(stainless_steel());

  // Section 3.2, variant 1: Y0 lowered by an order of magnitude, 0.0205 -> 0.00205 Mbar.
  MaterialParams weak = stainless_steel();
  weak.name = "stainless-steel-weak";
  weak.y0 = mbar_to_pa(0.00205);
  lib.push_back(weak);

  // Variant 2: the fluid model, Y0 = 0 with the other IN-718 parameters; no strength update.
  MaterialParams fluid = ni_alloy_1();
  fluid.name = "ni-alloy-1-fluid";
  fluid.y0 = 0;
  lib.push_back(fluid);

  // Variant 3: Ni-based alloy 2, density 8.9 g/cm^3, the rest of Ni-based alloy 1. The
  // volumetric c_p is kept as printed in Table 1 (the paper changes only the density).
  MaterialParams ni2 = ni_alloy_1();
  ni2.name = "ni-alloy-2";
  ni2.rho0 = g_cc_to_kg_m3(8.9);
  lib.push_back(ni2);

  // Variant 4: heavy particles, density 19.35 g/cm^3, the rest of Ni-based alloy 1 (c_p kept).
  MaterialParams heavy = ni_alloy_1();
  heavy.name = "ni-alloy-1-heavy";
  heavy.rho0 = g_cc_to_kg_m3(19.35);
  lib.push_back(heavy);
  return lib;
}

}  // namespace

const std::vector<MaterialParams>& material_library() {
  static const std::vector<MaterialParams> lib = build_library();
  return lib;
}

std::optional<MaterialParams> find_material(const std::string& name) {
  for (const auto& m : material_library()) {
    if (m.name == name) return m;
  }
  return std::nullopt;
}

std::vector<std::string> material_names() {
  std::vector<std::string> names;
  for (const auto& m : material_library()) names.push_back(m.name);
  return names;
}

MaterialParams ideal_gas(double gamma, const std::string& name) {
  MaterialParams m;
  m.name = name;
  m.eos = EosKind::kIdealGas;
  m.ideal_gamma = gamma;
  // rho0 only scales the (unused) volumetric heat capacity; 1 keeps cp_specific() finite.
  m.rho0 = 1.0;
  return m;
}

}  // namespace mesoshock
