// `mesoshock run` end to end through the binary: scene files (the protobuf JSON mapping of a
// JobSpec), the slab shortcut and a small powder bed, with their JSON output parsed back.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/client_run.hpp"
#include "mesoshock/results_revision.hpp"

namespace {

using mesoshock::test::Output;
using mesoshock::test::run;

nlohmann::json last_json_line(const std::string& s) {
  const auto end = s.find_last_not_of('\n');
  const auto start = s.rfind('\n', end);
  return nlohmann::json::parse(s.substr(start == std::string::npos ? 0 : start + 1));
}

std::string scene(const char* name) {
  return std::string(MESOSHOCK_SOURCE_DIR) + "/tests/scenes/" + name;
}

TEST(RunCli, SodSceneFileConservesMassAndEnergy) {
  const Output o = run("run --scene " + scene("sod.json") + " --output json --no-record");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto j = last_json_line(o.out);
  const auto& fs = j.at("field_summary");
  for (const char* k : {"volume", "mass", "density", "pressure", "internal_energy",
                        "kinetic_energy", "total_energy"})
    EXPECT_TRUE(fs.contains(k)) << k;
  // Mass per unit depth: (1000 + 125)/2 kg/m^3 over 2.5 mm x 1 m; exact to round-off since
  // the tube is closed.
  EXPECT_NEAR(fs.at("mass").get<double>(), 562.5 * 2.5e-3, 1e-12);
  // Initial energy: rho e = p / (gamma - 1): (1e5 + 1e4)/0.4/2 J/m^3 over the same area;
  // the closed tube keeps it to round-off (the remap returns lost kinetic energy as heat).
  EXPECT_NEAR(fs.at("total_energy").get<double>(), 137500.0 * 2.5e-3, 1e-9 * 343.75);
  EXPECT_LT(j.at("stats").at("mass_error").get<double>(), 1e-10);
}

TEST(RunCli, NoSkipQuietAdvancesEveryCellWithTheSameResult) {
  const std::string cmd = "run --scene " + scene("sod.json") + " --output json --no-record";
  const Output skip = run(cmd);
  const Output every = run(cmd + " --no-skip-quiet");
  ASSERT_EQ(skip.status, 0) << skip.out;
  ASSERT_EQ(every.status, 0) << every.out;
  const auto a = last_json_line(skip.out), b = last_json_line(every.out);
  // Skipping rows no wave has reached changes no result: the field summary is the same to the
  // last digit JSON prints (17 significant), and so is the step count.
  EXPECT_EQ(a.at("field_summary"), b.at("field_summary"));
  EXPECT_EQ(a.at("stats").at("steps"), b.at("stats").at("steps"));
  // ...but the work: every cell every step with the flag, fewer without (the tube's upper half
  // is quiet until the waves from its middle reach it).
  EXPECT_EQ(b.at("stats").at("cells_advanced_fraction").get<double>(), 1.0);
  EXPECT_LT(a.at("stats").at("cells_advanced_fraction").get<double>(), 1.0);
}

TEST(RunCli, SlabReportsHugoniotPressureAndShockSpeed) {
  const Output o = run(
      "run --slab --material ni-alloy-1-fluid --velocity 2 --cells 400 --output json --no-record");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto j = last_json_line(o.out);
  // Us = 4.65 + 1.445 * 2 km/s, P = rho0 Us up = 8.26 * 7.54 * 2 GPa; 2% as the solver issue.
  EXPECT_NEAR(j.at("us_km_s").get<double>(), 7.54, 0.02 * 7.54);
  EXPECT_NEAR(j.at("p_cal_gpa").get<double>(), 124.56, 0.02 * 124.56);
  for (const char* k : {"wall_s", "steps", "cells", "cell_updates", "cell_updates_per_s",
                        "mass_error", "energy_error"})
    EXPECT_TRUE(j.at("stats").contains(k)) << k;
}

TEST(RunCli, StrengthSlabReportsTheTwoWavesApart) {
  const Output o =
      run("run --slab --material ni-alloy-1 --velocity 0.1 --cells 400 --output json --no-record");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto j = last_json_line(o.out);
  // The precursor near the longitudinal sound speed sqrt((K + 4G/3) / rho0) = 5.94 km/s (2%:
  // pressure hardening and the Hugoniot's curvature raise it by 0.8%), the plastic wave behind
  // it (4.85 km/s, tests/extremes/strength_extremes_test.cpp holds it to 1% of its reference)
  // and us_km_s the plastic one.
  EXPECT_NEAR(j.at("us_elastic_km_s").get<double>(), 5.94, 0.02 * 5.94);
  EXPECT_NEAR(j.at("us_plastic_km_s").get<double>(), 4.85, 0.02 * 4.85);
  EXPECT_EQ(j.at("us_km_s").get<double>(), j.at("us_plastic_km_s").get<double>());
  EXPECT_NEAR(j.at("hel_gpa").get<double>(), 1.239, 0.02 * 1.239);
  EXPECT_LT(j.at("plateau_noise").get<double>(), 0.01);
}

TEST(RunCli, SlabTransitsOutsideTheRangeNamesIt) {
  const Output o =
      run("run --slab --material ni-alloy-1 --velocity 0.1 --cells 400 --transits 50 --no-record",
          "&1");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("slab_transits must be in [0.1, 20] (got 50)"), std::string::npos) << o.out;
}

TEST(RunCli, PowderBedReportsEveryResultKey) {
  const Output o =
      run("run --material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 --velocity 1.1 "
          "--particles-across 4 --particles-along 3 --fidelity fast --output json --no-record");
  ASSERT_EQ(o.status, 0) << o.out;
  const auto j = last_json_line(o.out);
  for (const char* k :
       {"regime", "rho_final_g_cc", "p_st_gpa", "p_cal_gpa", "e_int_kj_kg", "e_int_per_mass_kj_kg",
        "e_mkin_kj_kg", "e_d_kj_kg", "shock_width_over_d", "achieved_porosity", "stats"})
    EXPECT_TRUE(j.contains(k)) << k;
  // Which engine results revision computed it, so results of different engines are told apart.
  EXPECT_EQ(j.at("results_revision").get<int>(), mesoshock::kResultsRevision);
  // The packing meets the requested porosity to 0.005 (the scenes issue).
  EXPECT_NEAR(j.at("achieved_porosity").get<double>(), 0.4, 0.005);
  // At 1.1 km/s (P_st about 13.5 GPa, far above P_c2) the label is dynamic in the paper and
  // for any resolution.
  EXPECT_EQ(j.at("regime").get<std::string>(), "dynamic");
}

TEST(RunCli, BedSidesFlagReachesThePacking) {
  const std::string scene =
      "run --material ni-alloy-1 --porosity 0.4 --d-min 0.74 --d-max 0.88 --velocity 1.1 "
      "--particles-across 4 --particles-along 3 --fidelity fast --output json --no-record";
  const Output walls = run(scene + " --bed-sides walls");
  const Output cut = run(scene + " --bed-sides cut");
  ASSERT_EQ(walls.status, 0) << walls.out;
  ASSERT_EQ(cut.status, 0) << cut.out;
  const auto jw = last_json_line(walls.out), jc = last_json_line(cut.out);
  // Same porosity (to 0.005), another bed: the same seed packs other disks when the bed is cut
  // from a wider deposition, so the run differs (E_mkin of a dynamic run, far above round-off).
  EXPECT_NEAR(jc.at("achieved_porosity").get<double>(), 0.4, 0.005);
  const double ew = jw.at("e_mkin_kj_kg").get<double>(), ec = jc.at("e_mkin_kj_kg").get<double>();
  EXPECT_GT(std::abs(ew - ec), 1e-6 * ew);
  // Walls are the default: the same run as without the flag.
  const Output dflt = run(scene);
  ASSERT_EQ(dflt.status, 0) << dflt.out;
  EXPECT_EQ(last_json_line(dflt.out).at("e_mkin_kj_kg").get<double>(), ew);
  EXPECT_EQ(run(scene + " --bed-sides sides").status, 2);
}

TEST(RunCli, BadInputExitsTwoAndNamesTheField) {
  const Output o =
      run("run --material ni-alloy-1 --porosity 0.9 --d-min 1 --velocity 1 --no-record");
  EXPECT_EQ(o.status, 2);
  const std::string cmd = std::string(MESOSHOCK_BINARY_DIR) +
                          "/client/mesoshock run --material ni-alloy-1 --porosity 0.9 --d-min 1 "
                          "--velocity 1 --no-record 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string err;
  std::array<char, 1024> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) err.append(buf.data(), n);
  pclose(p);
  EXPECT_NE(err.find("porosity"), std::string::npos) << err;
  EXPECT_NE(err.find("0.7"), std::string::npos) << err;
}

// A scene file goes through the same strict reader and scene checks as a submitted spec: each
// lenient or absurd form exits 2 with the key or region named.
TEST(RunCli, SceneFilesAreReadStrictlyAndAbsurdScenesRefused) {
  const std::string dir = std::string(MESOSHOCK_BINARY_DIR) + "/tests/cli";
  const std::string err = dir + "/strict_scene.err";
  auto refused = [&](const std::string& name, const std::string& text) {
    const std::string file = dir + "/" + name + ".json";
    FILE* f = std::fopen(file.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    const Output o = run("run --scene " + file + " --no-record", err);
    EXPECT_EQ(o.status, 2) << name;
    FILE* e = std::fopen(err.c_str(), "r");
    std::string msg;
    std::array<char, 1024> buf{};
    size_t n;
    while (e && (n = std::fread(buf.data(), 1, buf.size(), e)) > 0) msg.append(buf.data(), n);
    if (e) std::fclose(e);
    return msg;
  };
  // The Sod tube of tests/scenes/sod.json, in one line, with one thing changed each time.
  const std::string head =
      R"({"scene": {"width_um": 2500, "height_um": 1000000, "cells_x": 1, "cells_y": 400,
      "materials": [{"params": {"name": "ideal-gas", "ideal_gamma": 1.4}}],
      "background": {"material": 0, "density_g_cc": 0.125, "energy_kj_kg": 0.2},)";
  const std::string tail = R"(, "end_time_us": 20000, "frames": 4}})";
  const std::string region =
      R"("regions": [{"rect": {"x_min_um": 0, "y_min_um": 0, "x_max_um": 2500,
      "y_max_um": 500000}, "material": 0, "density_g_cc": 1.0, "energy_kj_kg": 0.25}])";
  EXPECT_NE(refused("single_quotes", "{'scene': {}}").find("is not valid JSON"), std::string::npos);
  EXPECT_NE(refused("camel", head + region + R"(, "endTimeUs": 20000, "frames": 4}})")
                .find("spec.scene.endTimeUs is not a key: use the snake_case name 'end_time_us'"),
            std::string::npos);
  EXPECT_NE(refused("hex", head + region + R"(, "end_time_us": 20000, "frames": "0x10"}})")
                .find("spec.scene.frames must be an integer JSON number (got the string '0x10')"),
            std::string::npos);
  EXPECT_NE(refused("object_for_array", head + R"("regions": {"material": 0})" + tail)
                .find("spec.scene.regions must be an array (got an object)"),
            std::string::npos);
  const std::string outside =
      R"("regions": [{"rect": {"x_min_um": 3000, "y_min_um": 0, "x_max_um": 4000,
      "y_max_um": 500000}, "material": 0, "density_g_cc": 1.0, "energy_kj_kg": 0.25}])";
  EXPECT_NE(refused("outside", head + outside + tail)
                .find("scene.regions[0].rect lies wholly outside the domain [0, 2500] x [0, "
                      "1000000] um"),
            std::string::npos);
}

}  // namespace
