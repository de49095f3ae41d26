// The material library (Table 1 and the section 3.2 variants), its JSON form and validation.
// Library values are exact decimal conversions of Table 1, so they are compared to 1e-14
// relative (a couple of roundings of the unit factor).
#include "mesoshock/material.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/units.hpp"

using mesoshock::EosKind;
using mesoshock::find_material;
using mesoshock::material_from_json;
using mesoshock::material_to_json;
using mesoshock::MaterialParams;

namespace {
constexpr double kRel = 1e-14;
void expect_rel(double got, double want) {
  EXPECT_NEAR(got, want, kRel * std::abs(want));
}

MaterialParams get(const std::string& name) {
  auto m = find_material(name);
  EXPECT_TRUE(m.has_value()) << name;
  return *m;
}

// Expects material_from_json(j) to throw and its message to contain `what`.
void expect_rejects(const nlohmann::json& j, const std::string& what) {
  try {
    material_from_json(j);
    ADD_FAILURE() << "accepted: " << j.dump();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << what;
  }
}
}  // namespace

TEST(MaterialLibrary, NamesInOrder) {
  const std::vector<std::string> want = {"ni-alloy-1",           "stainless-steel",
                                         "stainless-steel-weak", "ni-alloy-1-fluid",
                                         "ni-alloy-2",           "ni-alloy-1-heavy"};
  EXPECT_EQ(mesoshock::material_names(), want);
  EXPECT_FALSE(find_material("copper").has_value());
}

TEST(MaterialLibrary, NiAlloy1IsTable1InSI) {
  const auto m = get("ni-alloy-1");
  EXPECT_EQ(m.eos, EosKind::kMieGruneisen);
  expect_rel(m.g0, 85e9);      // 0.85 Mbar
  expect_rel(m.y0, 0.7136e9);  // 0.007136 Mbar
  expect_rel(m.beta, 2.75);
  expect_rel(m.n, 0.475);
  expect_rel(m.y_max, 1.2e9);   // 0.012 Mbar
  expect_rel(m.a_g, 1.63e-11);  // 1.63 / Mbar
  expect_rel(m.a_y, 1.0e-11);   // A' = 1 / Mbar
  expect_rel(m.b, 0.000326);
  expect_rel(m.f, 0.001);
  expect_rel(m.atomic_mass, 58.7);
  expect_rel(m.t_m0, 2330);
  expect_rel(m.gamma0, 1.93);
  expect_rel(m.a, 1.4);
  expect_rel(m.rho0, 8260);
  expect_rel(m.c0, 4650);               // 0.465 cm/us
  expect_rel(m.cp_volumetric, 4.01e6);  // 0.0000401 Mbar/K
  expect_rel(m.s1, 1.445);
  EXPECT_EQ(m.s2, 0.0);
  EXPECT_EQ(m.s3, 0.0);
  EXPECT_EQ(m.eps_i, 0.0);
  EXPECT_EQ(m.t_ref, 300.0);
  EXPECT_TRUE(m.has_strength());
  expect_rel(m.cp_specific(), 4.01e6 / 8260);
}

TEST(MaterialLibrary, StainlessSteelIsTable1InSI) {
  const auto m = get("stainless-steel");
  expect_rel(m.g0, 77e9);
  expect_rel(m.y0, 2.05e9);
  expect_rel(m.beta, 43);
  expect_rel(m.n, 0.35);
  expect_rel(m.y_max, 2.4e9);
  expect_rel(m.a_g, 2.6e-11);
  expect_rel(m.a_y, 2.6e-11);
  expect_rel(m.b, 0.00045);
  expect_rel(m.f, 0.001);
  expect_rel(m.atomic_mass, 55.35);
  expect_rel(m.t_m0, 2380);
  expect_rel(m.gamma0, 1.93);
  expect_rel(m.a, 1.4);
  expect_rel(m.rho0, 7770);
  expect_rel(m.c0, 4570);
  expect_rel(m.cp_volumetric, 4.23e6);
  expect_rel(m.s1, 1.49);
}

TEST(MaterialLibrary, VariantsChangeOneParameterEach) {
  const auto ni = get("ni-alloy-1");
  const auto ss = get("stainless-steel");
  auto same_except = [](MaterialParams a, const MaterialParams& b, auto patch) {
    patch(a);
    a.name = b.name;
    EXPECT_EQ(material_to_json(a), material_to_json(b)) << b.name;
  };
  same_except(ss, get("stainless-steel-weak"),
              [](MaterialParams& m) { m.y0 = mesoshock::units::mbar_to_pa(0.00205); });
  same_except(ni, get("ni-alloy-1-fluid"), [](MaterialParams& m) { m.y0 = 0; });
  same_except(ni, get("ni-alloy-2"), [](MaterialParams& m) { m.rho0 = 8900; });
  same_except(ni, get("ni-alloy-1-heavy"), [](MaterialParams& m) { m.rho0 = 19350; });
  EXPECT_FALSE(get("ni-alloy-1-fluid").has_strength());
}

TEST(MaterialLibrary, EveryMaterialValidates) {
  for (const auto& m : mesoshock::material_library()) {
    EXPECT_NO_THROW(mesoshock::validate_material(m)) << m.name;
  }
}

TEST(MaterialJson, KeysCarryUnits) {
  const auto j = material_to_json(get("ni-alloy-1"));
  // Exactly the documented key set.
  std::set<std::string> keys;
  for (const auto& it : j.items()) keys.insert(it.key());
  const std::set<std::string> want = {"name",
                                      "rho0_g_cc",
                                      "c0_km_s",
                                      "s1",
                                      "s2",
                                      "s3",
                                      "gamma0",
                                      "a",
                                      "g0_gpa",
                                      "y0_gpa",
                                      "y_max_gpa",
                                      "beta",
                                      "n",
                                      "eps_i",
                                      "a_g_per_gpa",
                                      "a_y_per_gpa",
                                      "b_per_k",
                                      "f",
                                      "atomic_mass_g_mol",
                                      "t_m0_k",
                                      "cp_mj_m3_k",
                                      "t_ref_k"};
  EXPECT_EQ(keys, want);
  expect_rel(j["rho0_g_cc"].get<double>(), 8.26);
  expect_rel(j["c0_km_s"].get<double>(), 4.65);
  expect_rel(j["y0_gpa"].get<double>(), 0.7136);
  expect_rel(j["g0_gpa"].get<double>(), 85.0);
  expect_rel(j["a_g_per_gpa"].get<double>(), 0.0163);  // 1.63 / Mbar = 0.0163 / GPa
  expect_rel(j["cp_mj_m3_k"].get<double>(), 4.01);
  EXPECT_EQ(j["name"], "ni-alloy-1");
}

TEST(MaterialJson, RoundTripOfEveryLibraryMaterial) {
  for (const auto& m : mesoshock::material_library()) {
    const auto back = material_from_json(material_to_json(m));
    EXPECT_EQ(back.name, m.name);
    // One multiplication and one division by the unit factor: within 2 ulps.
    expect_rel(back.rho0, m.rho0);
    expect_rel(back.c0, m.c0);
    expect_rel(back.y0, m.y0);
    expect_rel(back.g0, m.g0);
    expect_rel(back.y_max, m.y_max);
    expect_rel(back.a_g, m.a_g);
    expect_rel(back.a_y, m.a_y);
    expect_rel(back.cp_volumetric, m.cp_volumetric);
    expect_rel(back.t_m0, m.t_m0);
    expect_rel(back.s1, m.s1);
    EXPECT_EQ(back.eos, EosKind::kMieGruneisen);
  }
}

TEST(MaterialJson, OptionalKeysDefault) {
  auto j = material_to_json(get("ni-alloy-1"));
  for (const char* k : {"s2", "s3", "eps_i", "t_ref_k"}) j.erase(k);
  const auto m = material_from_json(j);
  EXPECT_EQ(m.s2, 0.0);
  EXPECT_EQ(m.s3, 0.0);
  EXPECT_EQ(m.eps_i, 0.0);
  EXPECT_EQ(m.t_ref, 300.0);
}

TEST(MaterialJson, RejectsUnknownMissingAndBadValues) {
  const auto good = material_to_json(get("ni-alloy-1"));
  auto with = [&](const std::string& k, const nlohmann::json& v) {
    auto j = good;
    j[k] = v;
    return j;
  };
  auto without = [&](const std::string& k) {
    auto j = good;
    j.erase(k);
    return j;
  };
  expect_rejects(with("density", 8.0), "unknown key 'density'");
  expect_rejects(without("rho0_g_cc"), "material.rho0_g_cc is required");
  expect_rejects(without("name"), "material.name is required");
  expect_rejects(with("rho0_g_cc", -1), "material.rho0_g_cc must be > 0 (got -1)");
  expect_rejects(with("rho0_g_cc", "8.26"), "material.rho0_g_cc must be a number");
  expect_rejects(with("c0_km_s", 0), "material.c0_km_s must be > 0 (got 0)");
  expect_rejects(with("s1", 0.9), "material.s1 must be in [1, 5) (got 0.9)");
  expect_rejects(with("gamma0", 5), "material.gamma0 must be in (0, 5) (got 5)");
  expect_rejects(with("y0_gpa", -0.1), "material.y0_gpa must be >= 0");
  expect_rejects(with("y_max_gpa", 0.5), "material.y_max_gpa must be >= y0_gpa");
  expect_rejects(with("g0_gpa", 0), "material.g0_gpa must be > 0 when y0_gpa > 0");
  expect_rejects(with("t_m0_k", 250), "material.t_m0_k must be > t_ref_k");
  expect_rejects(with("cp_mj_m3_k", 0), "material.cp_mj_m3_k must be > 0");
  expect_rejects(with("n", -1), "material.n must be >= 0");
  expect_rejects(with("beta", -1), "material.beta must be >= 0");
  expect_rejects(with("f", -0.1), "material.f must be >= 0");
  expect_rejects(with("eos", "tillotson"), "material.eos must be one of");
  expect_rejects(nlohmann::json::array(), "material must be a JSON object");
  // A fluid may have no shear modulus.
  auto fluid = with("y0_gpa", 0.0);
  fluid["g0_gpa"] = 0.0;
  EXPECT_NO_THROW(material_from_json(fluid));
}

TEST(MaterialJson, IdealGas) {
  const auto g = mesoshock::ideal_gas(1.4, "air");
  EXPECT_EQ(g.eos, EosKind::kIdealGas);
  EXPECT_FALSE(g.has_strength());
  const auto j = material_to_json(g);
  EXPECT_EQ(j, (nlohmann::json{{"name", "air"}, {"eos", "ideal-gas"}, {"gamma", 1.4}}));
  const auto back = material_from_json(j);
  EXPECT_EQ(back.eos, EosKind::kIdealGas);
  EXPECT_EQ(back.ideal_gamma, 1.4);
  expect_rejects({{"name", "x"}, {"eos", "ideal-gas"}, {"gamma", 1.0}},
                 "material.gamma must be > 1 (got 1)");
  expect_rejects({{"name", "x"}, {"eos", "ideal-gas"}, {"gamma", 1.4}, {"s1", 1}},
                 "unknown key 's1'");
}
