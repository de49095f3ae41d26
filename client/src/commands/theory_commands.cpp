// Theory commands, in-process: the material library, Nesterenko's criterion and the Hugoniots.
//   mesoshock materials [--output json]
//   mesoshock predict  --material NAME --porosity PHI [--velocity KM_S] [--output json]
//   mesoshock hugoniot --material NAME --velocity KM_S [--porosity PHI] [--output json]
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "commands/material_arg.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/theory.hpp"
#include "mesoshock/units.hpp"
#include "output_flag.hpp"

namespace mesoshock::cli {
namespace {

namespace u = mesoshock::units;

constexpr double kMaxPorosity = kPredictPorosityMax;
constexpr double kMaxVelocityKmS = 20.0;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Porosity in [0, 0.95); predict needs pores (> 0): a dense solid has no pore to collapse and
// eq (13) has alpha0 - 1 = 0 in its denominator.
void check_porosity(double phi, bool allow_zero) {
  const bool ok = (allow_zero ? phi >= 0.0 : phi > 0.0) && phi < kMaxPorosity;
  if (!ok) {
    throw std::invalid_argument(
        std::string("--porosity must be in ") + (allow_zero ? "[0, " : "(0, ") + num(kMaxPorosity) +
        ")" + (allow_zero ? " (0 = solid)" : " for predict") + " (got " + num(phi) + ")");
  }
}

void check_velocity(double v_km_s) {
  if (!(v_km_s > 0.0 && v_km_s <= kMaxVelocityKmS)) {
    throw std::invalid_argument("--velocity must be in (0, " + num(kMaxVelocityKmS) +
                                "] km/s (got " + num(v_km_s) + ")");
  }
}

void add_output_option(CLI::App* sub, std::string& output) {
  add_output_flag(sub, output);
}

// One aligned row: label, value, unit.
void row(const std::string& label, const std::string& value, const std::string& unit = "") {
  std::printf("%-24s %14s %s\n", label.c_str(), value.c_str(), unit.c_str());
}
void row(const std::string& label, double value, const std::string& unit = "") {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", value);
  row(label, std::string(buf), unit);
}

void print_json(const nlohmann::json& j) {
  std::cout << j.dump(2) << "\n";
}

// ---------------------------------------------------------------------------------------------
void add_materials(CLI::App& app, CliContext& ctx) {
  auto output = std::make_shared<std::string>("table");
  auto* sub = app.add_subcommand("materials", "List the built-in material library (Table 1)");
  add_output_option(sub, *output);
  sub->callback([output, &ctx] {
    if (*output == "json") {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& m : material_library()) list.push_back(material_to_json(m));
      print_json({{"materials", list}});
    } else {
      std::printf("%-22s %9s %8s %6s %7s %7s %7s %8s %7s %10s\n", "name", "rho0", "C0", "S1",
                  "gamma0", "G0", "Y0", "Y_max", "T_m0", "c_p");
      std::printf("%-22s %9s %8s %6s %7s %7s %7s %8s %7s %10s\n", "", "g/cm3", "km/s", "", "",
                  "GPa", "GPa", "GPa", "K", "MJ/m3/K");
      for (const auto& m : material_library()) {
        std::printf("%-22s %9.3f %8.3f %6.3f %7.3f %7.2f %7.4f %8.3f %7.0f %10.3f\n",
                    m.name.c_str(), u::kg_m3_to_g_cc(m.rho0), u::m_s_to_km_s(m.c0), m.s1, m.gamma0,
                    u::pa_to_gpa(m.g0), u::pa_to_gpa(m.y0), u::pa_to_gpa(m.y_max), m.t_m0,
                    m.cp_volumetric / 1e6);
      }
    }
    ctx.exit_code = 0;
  });
}

// ---------------------------------------------------------------------------------------------
struct PredictArgs {
  std::string material;
  double porosity = 0;
  double velocity_km_s = std::numeric_limits<double>::quiet_NaN();
  std::string porous_model = "consistent";
  std::string output = "table";
};

// --porous-model: which porous Hugoniot gives the pressures (theory.hpp, PorousModel).
void add_porous_model_option(CLI::App* sub, std::string& into) {
  sub->add_option("--porous-model", into,
                  "Porous Hugoniot: consistent (the solid's Mie-Grueneisen EOS with the heat of "
                  "compaction, default) or snowplow (full densification to the solid density)");
}

void add_predict(CLI::App& app, CliContext& ctx) {
  auto a = std::make_shared<PredictArgs>();
  auto* sub = app.add_subcommand(
      "predict", "Nesterenko's criterion: E_ds, E_dc, P_c1, P_c2 and, with --velocity, the regime");
  sub->add_option("--material", a->material, "Library name or JSON file of a material")->required();
  sub->add_option("--porosity", a->porosity, "Initial porosity, in (0, 0.95)")->required();
  auto* vel = sub->add_option("--velocity", a->velocity_km_s,
                              "Particle (piston) velocity, km/s, in (0, 20]");
  add_porous_model_option(sub, a->porous_model);
  add_output_option(sub, a->output);
  sub->callback([a, vel, &ctx] {
    const PorousModel model = parse_porous_model(a->porous_model, "--porous-model");
    const MaterialParams m = resolve_material(a->material);
    check_porosity(a->porosity, false);
    const bool has_v = vel->count() > 0;
    if (has_v) check_velocity(a->velocity_km_s);
    const double v =
        has_v ? u::km_s_to_m_s(a->velocity_km_s) : std::numeric_limits<double>::quiet_NaN();
    const Prediction p = predict(m, a->porosity, v, model);
    if (a->output == "json") {
      nlohmann::json j = {{"porous_model", porous_model_name(p.porous_model)},
                          {"e_ds_kj_kg", u::j_kg_to_kj_kg(p.e_ds)},
                          {"e_dc_kj_kg", u::j_kg_to_kj_kg(p.e_dc)},
                          {"p_c1_gpa", u::pa_to_gpa(p.p_c1)},
                          {"p_c2_gpa", u::pa_to_gpa(p.p_c2)}};
      if (p.has_velocity) {
        j["p_st_gpa"] = u::pa_to_gpa(p.p_st);
        j["rho_st_g_cc"] = u::kg_m3_to_g_cc(p.rho_st);
        j["e_int_kj_kg"] = u::j_kg_to_kj_kg(p.e_int);
        j["regime"] = regime_name(p.regime);
      }
      print_json(j);
    } else {
      row("material", m.name);
      row("porosity", a->porosity);
      row("Y0", u::pa_to_gpa(m.y0), "GPa");
      row("porous Hugoniot", porous_model_name(p.porous_model));
      row("E_ds (Carroll-Holt)", u::j_kg_to_kj_kg(p.e_ds), "kJ/kg");
      row("E_dc (cylinder)", u::j_kg_to_kj_kg(p.e_dc), "kJ/kg");
      row("P_c1 (K = 0.5)", u::pa_to_gpa(p.p_c1), "GPa");
      row("P_c2 (K = 0.25)", u::pa_to_gpa(p.p_c2), "GPa");
      if (p.has_velocity) {
        row("velocity", a->velocity_km_s, "km/s");
        row("P_st", u::pa_to_gpa(p.p_st), "GPa");
        row("rho behind the shock", u::kg_m3_to_g_cc(p.rho_st), "g/cm3");
        row("E = u^2/2", u::j_kg_to_kj_kg(p.e_int), "kJ/kg");
        row("E_ds/E", p.e_ds / p.e_int);
        row("regime", regime_name(p.regime));
      }
    }
    ctx.exit_code = 0;
  });
}

// ---------------------------------------------------------------------------------------------
struct HugoniotArgs {
  std::string material;
  double porosity = 0;
  double velocity_km_s = 0;
  std::string porous_model = "consistent";
  std::string output = "table";
};

void add_hugoniot(CLI::App& app, CliContext& ctx) {
  auto a = std::make_shared<HugoniotArgs>();
  auto* sub = app.add_subcommand("hugoniot",
                                 "Shock state at a particle velocity: solid, or porous "
                                 "(Mie-Grueneisen-consistent or snowplow)");
  sub->add_option("--material", a->material, "Library name or JSON file of a material")->required();
  sub->add_option("--velocity", a->velocity_km_s, "Particle velocity, km/s, in (0, 20]")
      ->required();
  sub->add_option("--porosity", a->porosity, "Initial porosity, in [0, 0.95); 0 = solid");
  add_porous_model_option(sub, a->porous_model);
  add_output_option(sub, a->output);
  sub->callback([a, &ctx] {
    const PorousModel model = parse_porous_model(a->porous_model, "--porous-model");
    const MaterialParams m = resolve_material(a->material);
    if (m.eos != EosKind::kMieGruneisen) {
      throw std::invalid_argument("--material " + a->material +
                                  ": the Hugoniot needs a Mie-Grueneisen material");
    }
    check_porosity(a->porosity, true);
    check_velocity(a->velocity_km_s);
    const double up = u::km_s_to_m_s(a->velocity_km_s);
    const HugoniotState h =
        a->porosity > 0 ? porous_hugoniot(m, a->porosity, up, model) : solid_hugoniot(m, up);
    const std::string hugoniot = a->porosity > 0 ? porous_model_name(model) : "solid";
    if (a->output == "json") {
      print_json({{"porous_model", hugoniot},
                  {"us_km_s", u::m_s_to_km_s(h.us)},
                  {"p_gpa", u::pa_to_gpa(h.p)},
                  {"rho_g_cc", u::kg_m3_to_g_cc(h.rho)},
                  {"e_kj_kg", u::j_kg_to_kj_kg(h.e)},
                  {"t_k", h.t}});
    } else {
      row("material", m.name);
      row("porosity", a->porosity);
      row("Hugoniot", hugoniot);
      row("particle velocity", a->velocity_km_s, "km/s");
      row("shock velocity", u::m_s_to_km_s(h.us), "km/s");
      row("pressure", u::pa_to_gpa(h.p), "GPa");
      row("density", u::kg_m3_to_g_cc(h.rho), "g/cm3");
      row("internal energy", u::j_kg_to_kj_kg(h.e), "kJ/kg");
      row("temperature (eq 25)", h.t, "K");
    }
    ctx.exit_code = 0;
  });
}

}  // namespace

void add_theory_commands(CLI::App& app, CliContext& ctx) {
  add_materials(app, ctx);
  add_predict(app, ctx);
  add_hugoniot(app, ctx);
}

}  // namespace mesoshock::cli
