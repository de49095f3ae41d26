// Material parameters as JSON in user units, and their validation. One table of fields drives
// the writer, the reader and the checks, so every key carries its unit in its name and the
// reader rejects anything it does not know (the model declares its parameters; the loader
// checks them, in the manner of ECOGEN's EOS input).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/material.hpp"
#include "mesoshock/units.hpp"

namespace mesoshock {
namespace {

// One Mie-Grueneisen / Steinberg-Guinan parameter: its JSON key, the SI member and the factor
// from the user unit to SI (si = user * to_si).
// `max` bounds the magnitude in user units: far beyond any metal, it keeps every value and the
// products the EOS forms from it finite (1e300 GPa is a finite double, but not in Pa).
struct Field {
  const char* key;
  double MaterialParams::*member;
  double to_si;
  bool required;
  double max;
};

constexpr double kMJ = 1.0e6;
constexpr double kSmallest = 1.0e-6;
// Longest material name, as long as a label key: names appear in tables, file names and logs.
constexpr std::size_t kMaterialNameMax = 64;

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"rho0_g_cc", &MaterialParams::rho0, units::kKgM3_PerGCc, true, 100},
      {"c0_km_s", &MaterialParams::c0, units::kMPerS_PerKmPerS, true, 100},
      {"s1", &MaterialParams::s1, 1.0, true, 5},
      {"s2", &MaterialParams::s2, 1.0, false, 100},
      {"s3", &MaterialParams::s3, 1.0, false, 100},
      {"gamma0", &MaterialParams::gamma0, 1.0, true, 5},
      {"a", &MaterialParams::a, 1.0, true, 5},
      {"g0_gpa", &MaterialParams::g0, units::kPaPerGPa, true, 1e4},
      {"y0_gpa", &MaterialParams::y0, units::kPaPerGPa, true, 1e3},
      {"y_max_gpa", &MaterialParams::y_max, units::kPaPerGPa, true, 1e3},
      {"beta", &MaterialParams::beta, 1.0, true, 1e6},
      {"n", &MaterialParams::n, 1.0, true, 10},
      {"eps_i", &MaterialParams::eps_i, 1.0, false, 100},
      {"a_g_per_gpa", &MaterialParams::a_g, 1.0 / units::kPaPerGPa, true, 100},
      {"a_y_per_gpa", &MaterialParams::a_y, 1.0 / units::kPaPerGPa, true, 100},
      {"b_per_k", &MaterialParams::b, 1.0, true, 1},
      {"f", &MaterialParams::f, 1.0, true, 1e3},
      {"atomic_mass_g_mol", &MaterialParams::atomic_mass, 1.0, true, 1e3},
      {"t_m0_k", &MaterialParams::t_m0, 1.0, true, 1e5},
      // Heat capacity per unit initial volume, MJ/(m^3 K): Table 1's 0.0000401 Mbar/K = 4.01.
      {"cp_mj_m3_k", &MaterialParams::cp_volumetric, kMJ, true, 1e3},
      {"t_ref_k", &MaterialParams::t_ref, 1.0, false, 1e5},
  };
  return f;
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

[[noreturn]] void fail(const std::string& key, const std::string& what, double got) {
  throw std::invalid_argument("material." + key + " must be " + what + " (got " + fmt(got) + ")");
}

void check_magnitude(const Field& f, double user) {
  if (!(std::abs(user) <= f.max)) fail(f.key, "at most " + fmt(f.max) + " in magnitude", user);
}

double user_value(const MaterialParams& m, const char* key) {
  for (const auto& f : fields()) {
    if (std::string(key) == f.key) return m.*f.member / f.to_si;
  }
  throw std::logic_error(std::string("unknown material field ") + key);
}

std::string allowed_keys(bool ideal) {
  std::string s = ideal ? "name, eos, gamma" : "name, eos";
  if (!ideal) {
    for (const auto& f : fields()) s += std::string(", ") + f.key;
  }
  return s;
}

double read_number(const nlohmann::json& j, const std::string& key) {
  const auto& v = j.at(key);
  if (!v.is_number()) {
    throw std::invalid_argument("material." + key + " must be a number (got " + v.dump() + ")");
  }
  return v.get<double>();
}

// Strength on an EOS without a melt curve (Eos::has_melt): the Steinberg-Guinan model of eqs
// (19)-(20) softens G and Y towards the melt energy of eq (22) and zeroes them above it, which
// an ideal gas does not define.
std::string gas_strength_error(const std::string& name) {
  return "material.y0_gpa must be 0 for eos ideal-gas (material '" + name +
         "'): the Steinberg-Guinan strength model needs the melt energy of eq (22), and the ideal "
         "gas has no melt curve; use eos mie-gruneisen for a material with strength";
}

}  // namespace

void validate_material(const MaterialParams& m) {
  if (m.name.empty()) throw std::invalid_argument("material.name must be a non-empty string");
  if (m.name.size() > kMaterialNameMax) {
    throw std::invalid_argument("material.name must be at most " +
                                std::to_string(kMaterialNameMax) + " characters (got " +
                                std::to_string(m.name.size()) + ")");
  }
  if (m.eos == EosKind::kIdealGas) {
    if (!std::isfinite(m.ideal_gamma) || !(m.ideal_gamma > 1.0)) {
      fail("gamma", "> 1", m.ideal_gamma);
    }
    if (m.ideal_gamma > 100.0) fail("gamma", "at most 100", m.ideal_gamma);
    if (m.y0 != 0) throw std::invalid_argument(gas_strength_error(m.name));
    return;
  }
  for (const auto& f : fields()) {
    const double v = m.*f.member / f.to_si;
    if (!std::isfinite(v)) fail(f.key, "a finite number", v);
    check_magnitude(f, v);
  }
  auto v = [&](const char* key) { return user_value(m, key); };
  // Positive means at least kSmallest in the field's unit: a denormal density or sound speed is
  // > 0 yet overflows the first quotient formed from it.
  auto positive = [&](const char* key) {
    if (!(v(key) > 0)) fail(key, "> 0", v(key));
    if (v(key) < kSmallest) fail(key, "at least " + fmt(kSmallest), v(key));
  };
  auto non_negative = [&](const char* key) {
    if (!(v(key) >= 0)) fail(key, ">= 0", v(key));
  };
  positive("rho0_g_cc");
  positive("c0_km_s");
  // S1 < 1 would make Us fall below C0 + up; S1 >= 5 is far outside any metal (Table 1: 1.4-1.5).
  if (!(v("s1") >= 1.0 && v("s1") < 5.0)) fail("s1", "in [1, 5)", v("s1"));
  if (!(v("gamma0") > 0.0 && v("gamma0") < 5.0)) fail("gamma0", "in (0, 5)", v("gamma0"));
  if (!(v("a") >= 0.0 && v("a") < 5.0)) fail("a", "in [0, 5)", v("a"));
  non_negative("y0_gpa");
  if (!(v("y_max_gpa") >= v("y0_gpa"))) {
    fail("y_max_gpa", ">= y0_gpa = " + fmt(v("y0_gpa")), v("y_max_gpa"));
  }
  if (v("y0_gpa") > 0) {
    if (!(v("g0_gpa") > 0)) fail("g0_gpa", "> 0 when y0_gpa > 0", v("g0_gpa"));
  } else {
    non_negative("g0_gpa");
  }
  non_negative("beta");
  non_negative("n");
  non_negative("eps_i");
  non_negative("a_g_per_gpa");
  non_negative("a_y_per_gpa");
  non_negative("b_per_k");
  non_negative("f");
  positive("atomic_mass_g_mol");
  positive("t_ref_k");
  if (!(v("t_m0_k") > v("t_ref_k"))) {
    fail("t_m0_k", "> t_ref_k = " + fmt(v("t_ref_k")), v("t_m0_k"));
  }
  positive("cp_mj_m3_k");
}

nlohmann::json material_to_json(const MaterialParams& m) {
  nlohmann::json j;
  j["name"] = m.name;
  if (m.eos == EosKind::kIdealGas) {
    j["eos"] = "ideal-gas";
    j["gamma"] = m.ideal_gamma;
    return j;
  }
  for (const auto& f : fields()) j[f.key] = m.*f.member / f.to_si;
  return j;
}

MaterialParams material_from_json(const nlohmann::json& j) {
  if (!j.is_object()) {
    throw std::invalid_argument("material must be a JSON object (got " +
                                std::string(j.type_name()) + ")");
  }
  MaterialParams m;
  bool ideal = false;
  if (j.contains("eos")) {
    const auto& e = j.at("eos");
    if (e.is_string() && e.get<std::string>() == "ideal-gas") {
      ideal = true;
    } else if (!(e.is_string() && e.get<std::string>() == "mie-gruneisen")) {
      throw std::invalid_argument("material.eos must be one of: mie-gruneisen, ideal-gas (got " +
                                  e.dump() + ")");
    }
  }
  std::set<std::string> allowed = {"name", "eos"};
  if (ideal) {
    allowed.insert("gamma");
  } else {
    for (const auto& f : fields()) allowed.insert(f.key);
  }
  for (const auto& item : j.items()) {
    // Strength asked of a gas gets the reason, not just "unknown key".
    if (ideal && item.key() == "y0_gpa" && !(item.value().is_number() && item.value() == 0)) {
      const auto name = j.find("name");
      throw std::invalid_argument(gas_strength_error(
          name != j.end() && name->is_string() ? name->get<std::string>() : std::string()));
    }
    if (!allowed.count(item.key())) {
      throw std::invalid_argument("material: unknown key '" + item.key() +
                                  "' (allowed: " + allowed_keys(ideal) + ")");
    }
  }
  if (!j.contains("name")) throw std::invalid_argument("material.name is required");
  if (!j.at("name").is_string()) {
    throw std::invalid_argument("material.name must be a string (got " + j.at("name").dump() + ")");
  }
  m.name = j.at("name").get<std::string>();
  if (ideal) {
    if (!j.contains("gamma")) throw std::invalid_argument("material.gamma is required (> 1)");
    m = ideal_gas(read_number(j, "gamma"), m.name);
    validate_material(m);
    return m;
  }
  m.eos = EosKind::kMieGruneisen;
  for (const auto& f : fields()) {
    if (j.contains(f.key)) {
      const double user = read_number(j, f.key);
      check_magnitude(f, user);  // before the unit conversion, which could overflow
      m.*f.member = user * f.to_si;
    } else if (f.required) {
      throw std::invalid_argument(std::string("material.") + f.key + " is required");
    }
  }
  validate_material(m);
  return m;
}

}  // namespace mesoshock
