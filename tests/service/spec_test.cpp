// JobSpec validation and conversion (user units -> SI), the canonical hash, the JSON form and
// the conversion of engine results and frames back to user units. No server.
#include "spec.hpp"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "sha256.hpp"
#include "temp_dir.hpp"

namespace mesoshock::service {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Table 2 of the seed: Ni-alloy 1, porosity 0.4, d = 0.74-0.88 um, piston 0.75 km/s.
v1::JobSpec table2_spec() {
  v1::JobSpec s;
  v1::PowderJob& p = *s.mutable_powder();
  p.mutable_material()->set_name("ni-alloy-1");
  p.set_porosity(0.4);
  auto* d = p.add_sizes();
  d->set_d_min_um(0.74);
  d->set_d_max_um(0.88);
  p.set_velocity_km_s(0.75);
  return s;
}

// The message of the SpecError a spec raises, or "" when it is accepted.
std::string error_of(const v1::JobSpec& s, SpecError::Kind* kind = nullptr,
                     std::string* field = nullptr, const SpecLimits& limits = {}) {
  try {
    validate_spec(s, limits);
  } catch (const SpecError& e) {
    if (kind) *kind = e.kind();
    if (field) *field = e.field();
    return e.what();
  }
  return "";
}

TEST(SpecTest, PowderSpecConvertsToSi) {
  auto s = table2_spec();
  s.mutable_powder()->set_end_time_us(0.5);
  s.mutable_powder()->set_frames(20);
  s.mutable_powder()->set_cells_per_diameter(16);
  const EngineJob j = spec_to_engine(s);
  ASSERT_EQ(j.kind, EngineJob::Kind::kPowder);
  const PowderRunConfig& c = j.powder;
  EXPECT_DOUBLE_EQ(c.piston_velocity, 750.0);  // 0.75 km/s
  ASSERT_EQ(c.sizes.size(), 1u);
  EXPECT_DOUBLE_EQ(c.sizes[0].d_min, 0.74e-6);  // um -> m
  EXPECT_DOUBLE_EQ(c.sizes[0].d_max, 0.88e-6);
  EXPECT_DOUBLE_EQ(c.sizes[0].weight, 1.0);  // weight 0 reads as 1
  EXPECT_DOUBLE_EQ(c.end_time, 0.5e-6);      // us -> s
  EXPECT_EQ(c.frames, 20);
  EXPECT_DOUBLE_EQ(c.cells_per_diameter, 16);
  // The proto's documented defaults for fields left at 0.
  EXPECT_EQ(c.particles_across, 10);
  EXPECT_EQ(c.particles_along, 5);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.threads, 1);
  EXPECT_EQ(c.fidelity, Fidelity::kStandard);
  // Table 1: rho0 = 8.26 g/cm^3 for Ni-based alloy 1.
  EXPECT_DOUBLE_EQ(c.material.rho0, 8260.0);
  EXPECT_DOUBLE_EQ(j.rho_solid, 8260.0);
  // (10 * 16) * (5 * 16 * 1.5) cells.
  EXPECT_DOUBLE_EQ(j.estimated_cells, 160.0 * 120.0);
}

TEST(SpecTest, FidelityPresetsMapToTheEngineEnum) {
  auto s = table2_spec();
  s.mutable_powder()->set_fidelity(v1::FIDELITY_FAST);
  EXPECT_EQ(spec_to_engine(s).powder.fidelity, Fidelity::kFast);
  s.mutable_powder()->set_fidelity(v1::FIDELITY_FINE);
  EXPECT_EQ(spec_to_engine(s).powder.fidelity, Fidelity::kFine);
  s.mutable_powder()->set_fidelity(v1::FIDELITY_STANDARD);
  EXPECT_EQ(spec_to_engine(s).powder.fidelity, Fidelity::kStandard);
  EXPECT_DOUBLE_EQ(spec_to_engine(s).powder.cells_per_diameter, 0);  // the engine applies it
}

TEST(SpecTest, BedSidesMapToTheEngineEnumAndWallsHashAsUnset) {
  auto s = table2_spec();
  EXPECT_EQ(spec_to_engine(s).powder.bed_sides, BedSides::kWalls);  // unset: walls
  const std::string unset = spec_hash(s);
  s.mutable_powder()->set_bed_sides(v1::BED_SIDES_WALLS);
  EXPECT_EQ(spec_to_engine(s).powder.bed_sides, BedSides::kWalls);
  // Explicit walls is the same run as the unset field, and hashes as the specs stored before
  // the field existed.
  EXPECT_EQ(spec_hash(s), unset);
  s.mutable_powder()->set_bed_sides(v1::BED_SIDES_CUT);
  EXPECT_EQ(spec_to_engine(s).powder.bed_sides, BedSides::kCut);
  EXPECT_NE(spec_hash(s), unset);  // another bed
}

struct BadCase {
  const char* name;
  void (*mutate)(v1::JobSpec&);
  const char* field;
  const char* message;  // the whole message, so the wording stays what users are promised
};

TEST(SpecTest, EveryBadFieldIsNamedWithItsRange) {
  const std::vector<BadCase> cases = {
      {"porosity high", [](v1::JobSpec& s) { s.mutable_powder()->set_porosity(0.9); }, "porosity",
       "porosity must be in [0, 0.7] (got 0.9)"},
      {"porosity negative", [](v1::JobSpec& s) { s.mutable_powder()->set_porosity(-0.1); },
       "porosity", "porosity must be in [0, 0.7] (got -0.1)"},
      {"porosity nan", [](v1::JobSpec& s) { s.mutable_powder()->set_porosity(kNaN); }, "porosity",
       "porosity must be a finite number in [0, 0.7] (got nan)"},
      {"velocity low", [](v1::JobSpec& s) { s.mutable_powder()->set_velocity_km_s(0.01); },
       "velocity_km_s", "velocity_km_s must be in [0.02, 5] (got 0.01)"},
      {"velocity missing", [](v1::JobSpec& s) { s.mutable_powder()->clear_velocity_km_s(); },
       "velocity_km_s", "velocity_km_s must be in [0.02, 5] (got 0)"},
      {"velocity inf", [](v1::JobSpec& s) { s.mutable_powder()->set_velocity_km_s(kInf); },
       "velocity_km_s", "velocity_km_s must be a finite number in [0.02, 5] (got inf)"},
      {"d_min small",
       [](v1::JobSpec& s) { s.mutable_powder()->mutable_sizes(0)->set_d_min_um(0.05); },
       "sizes[0].d_min_um", "sizes[0].d_min_um must be in [0.1, 1000] (got 0.05)"},
      {"d_max below d_min",
       [](v1::JobSpec& s) { s.mutable_powder()->mutable_sizes(0)->set_d_max_um(0.5); },
       "sizes[0].d_max_um", "sizes[0].d_max_um must be in [d_min_um = 0.74, 1000] (got 0.5)"},
      {"d_max nan",
       [](v1::JobSpec& s) { s.mutable_powder()->mutable_sizes(0)->set_d_max_um(kNaN); },
       "sizes[0].d_max_um", "sizes[0].d_max_um must be in [d_min_um = 0.74, 1000] (got nan)"},
      {"weight negative",
       [](v1::JobSpec& s) { s.mutable_powder()->mutable_sizes(0)->set_weight(-1); },
       "sizes[0].weight", "sizes[0].weight must be 0 (default 1) or in [1e-06, 1000000] (got -1)"},
      {"no sizes", [](v1::JobSpec& s) { s.mutable_powder()->clear_sizes(); }, "sizes",
       "sizes must hold at least one interval {d_min_um, d_max_um} with 0.1 <= d_min_um <= "
       "d_max_um <= 1000"},
      {"across 1", [](v1::JobSpec& s) { s.mutable_powder()->set_particles_across(1); },
       "particles_across", "particles_across must be 0 (default 10) or in [2, 100] (got 1)"},
      {"across 101", [](v1::JobSpec& s) { s.mutable_powder()->set_particles_across(101); },
       "particles_across", "particles_across must be 0 (default 10) or in [2, 100] (got 101)"},
      {"along negative", [](v1::JobSpec& s) { s.mutable_powder()->set_particles_along(-3); },
       "particles_along", "particles_along must be 0 (default 5) or in [1, 100] (got -3)"},
      {"cpd 2", [](v1::JobSpec& s) { s.mutable_powder()->set_cells_per_diameter(2); },
       "cells_per_diameter",
       "cells_per_diameter must be 0 (from the fidelity preset) or in [4, 64] (got 2)"},
      {"cpd nan", [](v1::JobSpec& s) { s.mutable_powder()->set_cells_per_diameter(kNaN); },
       "cells_per_diameter",
       "cells_per_diameter must be 0 (from the fidelity preset) or in [4, 64] (got nan)"},
      {"frames", [](v1::JobSpec& s) { s.mutable_powder()->set_frames(1001); }, "frames",
       "frames must be in [0, 1000] (got 1001)"},
      {"end time negative", [](v1::JobSpec& s) { s.mutable_powder()->set_end_time_us(-1); },
       "end_time_us", "end_time_us must be in [0, 1000000] (got -1)"},
      {"threads", [](v1::JobSpec& s) { s.set_threads(65); }, "threads",
       "threads must be in [0, 64] (got 65)"},
      {"priority", [](v1::JobSpec& s) { s.set_priority(5000); }, "priority",
       "priority must be in [-1000, 1000] (got 5000)"},
      {"fidelity",
       [](v1::JobSpec& s) { s.mutable_powder()->set_fidelity(static_cast<v1::Fidelity>(7)); },
       "fidelity",
       "fidelity must be one of FIDELITY_FAST, FIDELITY_STANDARD, FIDELITY_FINE (got 7)"},
      {"bed sides",
       [](v1::JobSpec& s) { s.mutable_powder()->set_bed_sides(static_cast<v1::BedSides>(3)); },
       "bed_sides", "bed_sides must be one of BED_SIDES_WALLS, BED_SIDES_CUT (got 3)"},
      {"label key", [](v1::JobSpec& s) { (*s.mutable_labels())["bad key"] = "v"; }, "labels",
       "labels keys may use letters, digits and _ - . / only (got 'bad key')"},
      {"cells without slab", [](v1::JobSpec& s) { s.set_cells(100); }, "cells",
       "cells is used only with slab: true (got 100)"},
      {"transits without slab", [](v1::JobSpec& s) { s.set_slab_transits(5); }, "slab_transits",
       "slab_transits is used only with slab: true (got 5)"},
  };
  for (const auto& c : cases) {
    auto s = table2_spec();
    c.mutate(s);
    SpecError::Kind kind{};
    std::string field;
    EXPECT_EQ(error_of(s, &kind, &field), c.message) << c.name;
    EXPECT_EQ(field, c.field) << c.name;
    EXPECT_EQ(kind, SpecError::Kind::kInvalid) << c.name;
  }
}

TEST(SpecTest, MaterialMustBeKnownOrValid) {
  auto s = table2_spec();
  s.mutable_powder()->mutable_material()->set_name("unobtainium");
  std::string field;
  const std::string msg = error_of(s, nullptr, &field);
  EXPECT_EQ(field, "material.name");
  // The message lists the library so the user can pick one.
  EXPECT_NE(msg.find("'unobtainium' is not a library material"), std::string::npos) << msg;
  for (const auto& n : material_names()) EXPECT_NE(msg.find(n), std::string::npos) << n;

  s.mutable_powder()->clear_material();
  EXPECT_EQ(error_of(s, nullptr, &field).rfind("material must be set", 0), 0u);
  EXPECT_EQ(field, "material");
}

TEST(SpecTest, MaterialParamsGoThroughTheEngineLoader) {
  // The library material written out in full reads back as the same parameters.
  const MaterialParams ni = *find_material("ni-alloy-1");
  auto s = table2_spec();
  *s.mutable_powder()->mutable_material()->mutable_params() = material_to_proto(ni);
  EXPECT_DOUBLE_EQ(s.powder().material().params().rho0_g_cc(), 8.26);  // Table 1
  const PowderRunConfig c = spec_to_engine(s).powder;
  EXPECT_DOUBLE_EQ(c.material.rho0, ni.rho0);
  EXPECT_DOUBLE_EQ(c.material.y0, ni.y0);
  EXPECT_DOUBLE_EQ(c.material.cp_volumetric, ni.cp_volumetric);
  EXPECT_DOUBLE_EQ(c.material.a_g, ni.a_g);

  // A NaN never reaches the loader; the field is named.
  s.mutable_powder()->mutable_material()->mutable_params()->set_y0_gpa(kNaN);
  std::string field;
  EXPECT_EQ(error_of(s, nullptr, &field),
            "material.params.y0_gpa must be a finite number (got nan)");
  // A non-physical value is refused by the engine's own checks, under the params' name.
  *s.mutable_powder()->mutable_material()->mutable_params() = material_to_proto(ni);
  s.mutable_powder()->mutable_material()->mutable_params()->set_rho0_g_cc(-1);
  const std::string msg = error_of(s, nullptr, &field);
  EXPECT_EQ(field, "material.params");
  EXPECT_NE(msg.find("rho0_g_cc"), std::string::npos) << msg;
}

TEST(SpecTest, OversizedJobsAreResourceExhausted) {
  auto s = table2_spec();
  s.mutable_powder()->set_particles_across(100);
  s.mutable_powder()->set_particles_along(100);
  s.mutable_powder()->set_cells_per_diameter(64);
  SpecError::Kind kind{};
  // (100 * 64) * (100 * 64 * 1.5) = 61.44 million cells, over the 4 million default.
  const std::string msg = error_of(s, &kind);
  EXPECT_EQ(kind, SpecError::Kind::kTooLarge);
  EXPECT_NE(msg.find("61440000 cells exceeds the limit of 4000000"), std::string::npos) << msg;
  // The limit is configurable: 10 x 5 particles at 16 cells per diameter are 19200 cells.
  s.mutable_powder()->set_particles_across(10);
  s.mutable_powder()->set_particles_along(5);
  s.mutable_powder()->set_cells_per_diameter(16);
  EXPECT_EQ(error_of(s), "");
  SpecLimits small;
  small.max_cells = 19199;
  EXPECT_NE(error_of(s, &kind, nullptr, small), "");
  EXPECT_EQ(kind, SpecError::Kind::kTooLarge);
}

TEST(SpecTest, SlabSpecs) {
  v1::JobSpec s;
  s.mutable_material()->set_name("stainless-steel");
  s.set_slab(true);
  s.set_cells(200);
  s.set_velocity_km_s(1.0);
  const EngineJob j = spec_to_engine(s);
  ASSERT_EQ(j.kind, EngineJob::Kind::kSlab);
  EXPECT_DOUBLE_EQ(j.slab.velocity, 1000.0);
  EXPECT_EQ(j.slab.cells, 200);
  EXPECT_DOUBLE_EQ(j.rho_solid, 7770.0);  // Table 1: stainless steel 7.77 g/cm^3
  s.set_cells(5);
  EXPECT_EQ(error_of(s), "cells must be in [20, 100000] (got 5)");  // run_slab needs >= 20
  s.set_cells(200);
  // The run's length: 0 is the default 0.8 transits; a longer run lengthens the mesh, and the
  // size estimate with it.
  EXPECT_DOUBLE_EQ(spec_to_engine(s).slab.transits, 0.8);
  s.set_slab_transits(4);
  EXPECT_DOUBLE_EQ(spec_to_engine(s).slab.transits, 4.0);
  EXPECT_DOUBLE_EQ(spec_to_engine(s).estimated_cells, 1000.0);
  s.set_slab_transits(25);
  EXPECT_EQ(error_of(s), "slab_transits must be in [0.1, 20] (got 25)");
  s.clear_slab_transits();
  s.mutable_scene()->set_cells_x(1);
  EXPECT_EQ(error_of(s), "slab and scene are exclusive: set one of them");
}

v1::JobSpec sod_scene() {
  v1::JobSpec s;
  auto* sc = s.mutable_scene();
  sc->set_width_um(10);
  sc->set_height_um(1000);
  sc->set_cells_x(1);
  sc->set_cells_y(100);
  auto* gas = sc->add_materials()->mutable_params();
  gas->set_name("gas");
  gas->set_ideal_gamma(1.4);
  sc->mutable_background()->set_material(0);
  sc->mutable_background()->set_density_g_cc(0.000125);
  sc->mutable_background()->set_energy_kj_kg(200);
  auto* left = sc->add_regions();
  left->mutable_rect()->set_x_max_um(10);
  left->mutable_rect()->set_y_max_um(500);
  left->set_density_g_cc(0.001);
  left->set_energy_kj_kg(250);
  sc->set_bottom(v1::BOUNDARY_SYMMETRY);
  sc->set_top(v1::BOUNDARY_SYMMETRY);
  sc->set_end_time_us(200);
  return s;
}

TEST(SpecTest, SceneSpecs) {
  const EngineJob j = spec_to_engine(sod_scene());
  ASSERT_EQ(j.kind, EngineJob::Kind::kScene);
  const GeneralSceneConfig& c = j.scene;
  EXPECT_DOUBLE_EQ(c.height, 1e-3);
  EXPECT_EQ(c.ny, 100);
  ASSERT_EQ(c.materials.size(), 1u);
  EXPECT_EQ(c.materials[0].eos, EosKind::kIdealGas);
  EXPECT_DOUBLE_EQ(c.materials[0].ideal_gamma, 1.4);
  EXPECT_DOUBLE_EQ(c.background.density, 0.125);  // g/cm^3 -> kg/m^3
  EXPECT_DOUBLE_EQ(c.background.energy, 2.0e5);   // kJ/kg -> J/kg
  ASSERT_EQ(c.shapes.size(), 1u);
  EXPECT_DOUBLE_EQ(c.shapes[0].y1, 500e-6);
  EXPECT_EQ(c.bottom, Boundary::kSymmetry);
  EXPECT_EQ(c.left, Boundary::kSymmetry);  // unspecified sides are symmetry planes
  EXPECT_DOUBLE_EQ(c.end_time, 200e-6);

  auto bad = sod_scene();
  bad.mutable_scene()->mutable_regions(0)->set_material(3);
  EXPECT_EQ(error_of(bad),
            "scene.regions[0].material must be -1 (void) or an index in [0, 0] into "
            "scene.materials (got 3)");
  bad = sod_scene();
  bad.mutable_scene()->set_cells_x(0);
  EXPECT_EQ(error_of(bad), "scene.cells_x must be in [1, 100000] (got 0)");
  bad = sod_scene();
  bad.mutable_scene()->set_cells_x(10000);
  bad.mutable_scene()->set_cells_y(10000);
  SpecError::Kind kind{};
  error_of(bad, &kind);
  EXPECT_EQ(kind, SpecError::Kind::kTooLarge);  // 1e8 cells
  bad = sod_scene();
  bad.mutable_scene()->clear_end_time_us();
  EXPECT_EQ(error_of(bad), "scene.end_time_us must be in (0, 1000000] (got 0)");
}

TEST(SpecTest, Sha256KnownAnswers) {
  // FIPS 180-4 examples.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(SpecTest, HashIgnoresLabelsPriorityFreshAndThreadsOnly) {
  const auto base = table2_spec();
  const std::string h = spec_hash(base);
  EXPECT_EQ(h.size(), 64u);
  auto same = base;
  (*same.mutable_labels())["campaign"] = "x";
  same.set_priority(9);
  same.set_fresh(true);
  same.set_threads(4);
  EXPECT_EQ(spec_hash(same), h);
  auto seed1 = base;
  seed1.mutable_powder()->set_seed(1);  // 0 means 1: the same run
  EXPECT_EQ(spec_hash(seed1), h);
  auto seed2 = base;
  seed2.mutable_powder()->set_seed(2);
  EXPECT_NE(spec_hash(seed2), h);  // another packing
  auto faster = base;
  faster.mutable_powder()->set_velocity_km_s(0.76);
  EXPECT_NE(spec_hash(faster), h);
  auto neg_zero = base;
  neg_zero.mutable_powder()->set_end_time_us(-0.0);
  EXPECT_EQ(spec_hash(neg_zero), h);  // -0 and 0 are the same end time
}

TEST(SpecTest, JsonRoundTripAndStrictKeys) {
  auto s = table2_spec();
  (*s.mutable_labels())["campaign"] = "t2";
  const std::string json = spec_to_json(s);
  EXPECT_NE(json.find("\"velocity_km_s\": 0.75"), std::string::npos) << json;  // snake_case
  const v1::JobSpec back = spec_from_json(json);
  EXPECT_EQ(back.SerializeAsString(), s.SerializeAsString());
  try {
    spec_from_json(R"({"velocity": 0.75})");
    FAIL() << "an unknown key must be refused";
  } catch (const SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
  }
  // NaN is accepted by the JSON mapping, then refused by validation.
  const auto nan_spec = spec_from_json(
      R"({"material":{"name":"ni-alloy-1"},"porosity":"NaN","sizes":[{"d_min_um":1,"d_max_um":2}],"velocity_km_s":1})");
  EXPECT_EQ(error_of(nan_spec), "porosity must be a finite number in [0, 0.7] (got nan)");

  test::TempDir dir;
  std::ofstream(dir.file("spec.json")) << json;
  EXPECT_EQ(spec_from_json_file(dir.file("spec.json")).powder().velocity_km_s(), 0.75);
  EXPECT_THROW(spec_from_json_file(dir.file("missing.json")), SpecError);
}

TEST(SpecTest, FramesConvertToUserUnits) {
  ProfileFrame f;
  f.time_s = 2e-7;
  f.y_m = {1e-6};
  f.e_tkin = {8.26e6};  // J/m^3; / 8260 kg/m^3 = 1000 J/kg = 1 kJ/kg of dense material
  f.e_int = {16.52e6};
  f.e_mkin = {4.13e6};
  f.e_macro = {0};
  f.pressure_pa = {6.9e9};
  f.density_kg_m3 = {8260};
  f.spin_1_s = {3e6};
  f.porosity = {0.25};
  f.velocity_m_s = {750};
  const v1::ProfileFrame p = frame_to_proto(f, 8260);
  EXPECT_DOUBLE_EQ(p.time_us(), 0.2);
  EXPECT_DOUBLE_EQ(p.y_um(0), 1.0);
  EXPECT_DOUBLE_EQ(p.e_tkin_kj_kg(0), 1.0);
  EXPECT_DOUBLE_EQ(p.e_int_kj_kg(0), 2.0);
  EXPECT_DOUBLE_EQ(p.e_mkin_kj_kg(0), 0.5);
  EXPECT_DOUBLE_EQ(p.pressure_gpa(0), 6.9);
  EXPECT_DOUBLE_EQ(p.density_g_cc(0), 8.26);
  EXPECT_DOUBLE_EQ(p.spin_1_us(0), 3.0);
  EXPECT_DOUBLE_EQ(p.porosity(0), 0.25);
  EXPECT_DOUBLE_EQ(p.velocity_km_s(0), 0.75);
}

TEST(SpecTest, PowderResultConvertsToUserUnits) {
  PowderRunResult r;
  r.regime = Regime::kDynamic;
  r.rho_final = 8260;
  r.p_st = 6.9e9;
  r.p_cal = 7.1e9;
  r.e_int = 2.8e5;  // J/kg
  r.e_int_per_mass = 2.6e5;
  r.e_mkin = 1.25e4;
  r.e_d = 3.0e4;
  r.us = 1500;
  r.achieved_porosity = 0.401;
  r.stats.steps = 42;
  const v1::JobResult p = result_to_proto(r);
  EXPECT_EQ(p.regime(), v1::REGIME_DYNAMIC);
  EXPECT_DOUBLE_EQ(p.rho_final_g_cc(), 8.26);
  EXPECT_DOUBLE_EQ(p.p_st_gpa(), 6.9);
  EXPECT_DOUBLE_EQ(p.p_cal_gpa(), 7.1);
  EXPECT_DOUBLE_EQ(p.e_int_kj_kg(), 280);
  EXPECT_DOUBLE_EQ(p.e_int_per_mass_kj_kg(), 260);
  EXPECT_DOUBLE_EQ(p.e_mkin_kj_kg(), 12.5);
  EXPECT_DOUBLE_EQ(p.e_d_kj_kg(), 30);
  EXPECT_DOUBLE_EQ(p.us_km_s(), 1.5);
  EXPECT_DOUBLE_EQ(p.achieved_porosity(), 0.401);
  EXPECT_EQ(p.stats().steps(), 42);

  // The engine's own JSON of the result (used by the local run) says the same in the same keys.
  // The regime is the label both print ("dynamic"), which the plain protobuf parser does not
  // know: compared as text, the other keys parsed.
  nlohmann::json engine_json = result_to_json(r);
  EXPECT_EQ(engine_json.at("regime"), regime_label(p.regime()));
  EXPECT_EQ(engine_json.at("regime"), "dynamic");
  engine_json.erase("regime");
  v1::JobResult from_engine;
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = true;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(engine_json.dump(), &from_engine, opts).ok());
  EXPECT_DOUBLE_EQ(from_engine.rho_final_g_cc(), p.rho_final_g_cc());
  EXPECT_DOUBLE_EQ(from_engine.p_st_gpa(), p.p_st_gpa());
  EXPECT_DOUBLE_EQ(from_engine.e_mkin_kj_kg(), p.e_mkin_kj_kg());
  EXPECT_DOUBLE_EQ(from_engine.us_km_s(), p.us_km_s());
}

}  // namespace
}  // namespace mesoshock::service
