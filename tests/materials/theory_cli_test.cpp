// The theory commands of the mesoshock CLI, run as a user would: the binary with popen, its
// JSON output parsed and checked, and its exit code for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace {

struct Result {
  int exit_code = -1;
  std::string out, err;
};

Result run(const std::string& args) {
  const std::string bin = std::string(MESOSHOCK_BINARY_DIR) + "/client/mesoshock";
  const auto err_path = std::filesystem::temp_directory_path() /
                        ("mesoshock_cli_test_" + std::to_string(::getpid()) + ".err");
  const std::string cmd = bin + " " + args + " 2>" + err_path.string();
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  std::filesystem::remove(err_path);
  return r;
}

nlohmann::json run_json(const std::string& args) {
  const auto r = run(args);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  return nlohmann::json::parse(r.out);
}

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (const auto& it : j.items()) k.insert(it.key());
  return k;
}

}  // namespace

TEST(TheoryCli, PredictIn718) {
  const auto j = run_json("predict --material ni-alloy-1 --porosity 0.4 --output json");
  EXPECT_EQ(keys(j), (std::set<std::string>{"porous_model", "e_ds_kj_kg", "e_dc_kj_kg", "p_c1_gpa",
                                            "p_c2_gpa"}));
  EXPECT_EQ(j["porous_model"], "consistent");
  // The paper's 3.2 GPa (Carroll-Holt, K = 0.5, eq 13 on the snowplow Hugoniot); 0.05 GPa is half
  // its last printed digit, and the consistent Hugoniot is 1% below the snowplow at 0.51 km/s.
  EXPECT_NEAR(j["p_c1_gpa"].get<double>(), 3.20, 0.05);
  // Closed form E_ds = 64.6033 kJ/kg (see theory_test); JSON doubles round-trip exactly.
  EXPECT_NEAR(j["e_ds_kj_kg"].get<double>(), 64.60332601261843, 1e-9);
  EXPECT_NEAR(j["e_dc_kj_kg"].get<double>() / j["e_ds_kj_kg"].get<double>(), std::sqrt(3.0) / 2.0,
              1e-12);
}

TEST(TheoryCli, PredictWithVelocity) {
  const auto j =
      run_json("predict --material ni-alloy-1 --porosity 0.4 --velocity 0.22 --output json");
  EXPECT_EQ(keys(j), (std::set<std::string>{"porous_model", "e_ds_kj_kg", "e_dc_kj_kg", "p_c1_gpa",
                                            "p_c2_gpa", "p_st_gpa", "rho_st_g_cc", "e_int_kj_kg",
                                            "regime"}));
  // Table 10 row 1: P_st = 0.6 GPa (printed to one decimal: 0.05 GPa), E = u^2/2 = 24.2 kJ/kg.
  EXPECT_NEAR(j["p_st_gpa"].get<double>(), 0.6, 0.05);
  EXPECT_NEAR(j["e_int_kj_kg"].get<double>(), 24.2, 1e-12);
  EXPECT_EQ(j["regime"], "quasistatic");
  const auto d =
      run_json("predict --material ni-alloy-1 --porosity 0.4 --velocity 1.1 --output json");
  EXPECT_EQ(d["regime"], "dynamic");
}

TEST(TheoryCli, HugoniotSolidAndPorous) {
  const auto s = run_json("hugoniot --material ni-alloy-1 --velocity 1 --output json");
  EXPECT_EQ(keys(s), (std::set<std::string>{"porous_model", "us_km_s", "p_gpa", "rho_g_cc",
                                            "e_kj_kg", "t_k"}));
  EXPECT_EQ(s["porous_model"], "solid");
  // Us = 4.65 + 1.445 * 1 km/s; P = 8.26 g/cc * 6.095 km/s * 1 km/s = 50.3447 GPa. Closed form,
  // through unit conversions only: 1e-9.
  EXPECT_NEAR(s["us_km_s"].get<double>(), 6.095, 1e-9);
  EXPECT_NEAR(s["p_gpa"].get<double>(), 8.26 * 6.095, 1e-9);
  EXPECT_NEAR(s["rho_g_cc"].get<double>(), 8.26 * 6.095 / 5.095, 1e-9);
  EXPECT_NEAR(s["e_kj_kg"].get<double>(), 500.0, 1e-9);
  EXPECT_GT(s["t_k"].get<double>(), 300.0);
  const auto p = run_json(
      "hugoniot --material ni-alloy-1 --velocity 1 --porosity 0.4 --porous-model snowplow "
      "--output json");
  EXPECT_EQ(p["porous_model"], "snowplow");
  // Us = up / phi = 2.5 km/s, P = 0.6 * 8.26 * 2.5 * 1 = 12.39 GPa, rho = rho_s.
  EXPECT_NEAR(p["us_km_s"].get<double>(), 2.5, 1e-9);
  EXPECT_NEAR(p["p_gpa"].get<double>(), 12.39, 1e-9);
  EXPECT_NEAR(p["rho_g_cc"].get<double>(), 8.26, 1e-12);
  // All of E = 500 kJ/kg is thermal at rho_s: T = 300 + 500e3 * 8260 / 4.01e6 K.
  EXPECT_NEAR(p["t_k"].get<double>(), 300.0 + 5e5 * 8260 / 4.01e6, 1e-6);
}

// The default porous Hugoniot is the Mie-Grueneisen-consistent one: ni-alloy-1 at porosity 0.4 and
// 1 km/s gives 12.00 GPa at 8.44 g/cc (tests/materials/porous_hugoniot_test.cpp computes it
// independently); the table names it.
TEST(TheoryCli, HugoniotPorousIsConsistentByDefault) {
  const auto p =
      run_json("hugoniot --material ni-alloy-1 --velocity 1 --porosity 0.4 --output json");
  EXPECT_EQ(p["porous_model"], "consistent");
  // 12.0046 GPa, 8.44065 g/cc from the independent solution; 1e-4 relative covers its bisection
  // and the printed digits used here.
  EXPECT_NEAR(p["p_gpa"].get<double>(), 12.0046, 1e-4 * 12.0);
  EXPECT_NEAR(p["rho_g_cc"].get<double>(), 8.44065, 1e-4 * 8.44);
  EXPECT_NEAR(p["e_kj_kg"].get<double>(), 500.0, 1e-9);  // u^2/2, the energy equation from rest
  const auto t = run("hugoniot --material ni-alloy-1 --velocity 1 --porosity 0.4");
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("consistent"), std::string::npos) << t.out;
}

TEST(TheoryCli, MaterialsJsonListsTheLibrary) {
  const auto j = run_json("materials --output json");
  ASSERT_TRUE(j.contains("materials"));
  ASSERT_EQ(j["materials"].size(), 6u);
  EXPECT_EQ(j["materials"][0]["name"], "ni-alloy-1");
  EXPECT_NEAR(j["materials"][0]["y0_gpa"].get<double>(), 0.7136, 1e-12);
  EXPECT_EQ(j["materials"][5]["name"], "ni-alloy-1-heavy");
  EXPECT_NEAR(j["materials"][5]["rho0_g_cc"].get<double>(), 19.35, 1e-12);
}

TEST(TheoryCli, TableOutputHasUnits) {
  const auto r = run("predict --material stainless-steel --porosity 0.4 --velocity 0.7");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("GPa"), std::string::npos);
  EXPECT_NE(r.out.find("kJ/kg"), std::string::npos);
  // The regime row spelt as everywhere else (the label, not the protobuf enum name).
  EXPECT_NE(r.out.find("regime"), std::string::npos);
  EXPECT_EQ(r.out.find("REGIME_"), std::string::npos);
  const auto m = run("materials");
  EXPECT_EQ(m.exit_code, 0);
  EXPECT_NE(m.out.find("stainless-steel-weak"), std::string::npos);
}

TEST(TheoryCli, MaterialFromJsonFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("mesoshock_cli_mat_" + std::to_string(::getpid()) + ".json");
  auto mat = run_json("materials --output json")["materials"][0];
  mat["name"] = "my-alloy";
  mat["y0_gpa"] = 1.4272;  // twice IN718's Y0: E_ds and P_c double
  mat["y_max_gpa"] = 2.0;  // must stay >= y0
  std::ofstream(path) << mat.dump();
  // Eq (13) on the snowplow Hugoniot is linear in E_ds, so in Y0.
  const auto j = run_json("predict --material " + path.string() +
                          " --porosity 0.4 --porous-model snowplow --output json");
  EXPECT_NEAR(j["p_c1_gpa"].get<double>(), 2.0 * 3.201740837185369, 1e-9);
  mat["rho0_g_cc"] = -1;
  std::ofstream(path) << mat.dump();
  const auto bad = run("predict --material " + path.string() + " --porosity 0.4");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("material.rho0_g_cc must be > 0 (got -1)"), std::string::npos) << bad.err;
  std::filesystem::remove(path);
}

TEST(TheoryCli, BadInputExitsWith2AndSaysWhy) {
  const auto name = run("predict --material unobtainium --porosity 0.4 --output json");
  EXPECT_EQ(name.exit_code, 2);
  EXPECT_NE(name.err.find("unobtainium"), std::string::npos) << name.err;
  EXPECT_NE(name.err.find("ni-alloy-1, stainless-steel"), std::string::npos) << name.err;
  EXPECT_TRUE(name.out.empty());

  const auto phi = run("predict --material ni-alloy-1 --porosity 1.2");
  EXPECT_EQ(phi.exit_code, 2);
  EXPECT_NE(phi.err.find("--porosity must be in"), std::string::npos) << phi.err;

  const auto phi_h = run("hugoniot --material ni-alloy-1 --velocity 1 --porosity 0.95");
  EXPECT_EQ(phi_h.exit_code, 2);
  EXPECT_NE(phi_h.err.find("--porosity must be in [0, 0.95)"), std::string::npos) << phi_h.err;

  const auto v = run("hugoniot --material ni-alloy-1 --velocity 25");
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("--velocity must be in (0, 20] km/s (got 25)"), std::string::npos) << v.err;

  const auto v0 = run("predict --material ni-alloy-1 --porosity 0.4 --velocity 0");
  EXPECT_EQ(v0.exit_code, 2);

  const auto model =
      run("hugoniot --material ni-alloy-1 --velocity 1 --porosity 0.4 "
          "--porous-model fluffy");
  EXPECT_EQ(model.exit_code, 2);
  EXPECT_NE(model.err.find("--porous-model must be consistent or snowplow (got 'fluffy')"),
            std::string::npos)
      << model.err;

  const auto fmt = run("materials --output xml");
  EXPECT_EQ(fmt.exit_code, 2);
}
