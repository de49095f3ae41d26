// Input at the edges of what the spec, the JSON reader and the request checks accept: each
// case is refused with the field named and the allowed range (or, where the input is fine,
// read as meant), and no message echoes an unbounded input. No server.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "config.hpp"
#include "mesoshock/material.hpp"
#include "request_status.hpp"
#include "service.hpp"
#include "spec.hpp"
#include "test_specs.hpp"

namespace mesoshock::service {
namespace {

std::string error_of(const v1::JobSpec& s) {
  try {
    validate_spec(s);
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

std::string json_error_of(const std::string& text) {
  try {
    spec_from_json(text);
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

// A one-column shock tube of ideal gas, 10 x 1000 um: the gas fills the domain.
v1::JobSpec gas_scene() {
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
  sc->set_end_time_us(200);
  return s;
}

v1::SceneRegion* add_rect(v1::JobSpec& s, double x0, double y0, double x1, double y1, int mat) {
  auto* r = s.mutable_scene()->add_regions();
  r->mutable_rect()->set_x_min_um(x0);
  r->mutable_rect()->set_y_min_um(y0);
  r->mutable_rect()->set_x_max_um(x1);
  r->mutable_rect()->set_y_max_um(y1);
  r->set_material(mat);
  if (mat >= 0) r->set_density_g_cc(0.001);
  return r;
}

TEST(HostileInput, ASizeWeightTooSmallToNormaliseIsRefused) {
  auto s = test::tiny_powder();
  s.mutable_sizes(0)->set_weight(4.9e-324);  // the smallest denormal
  EXPECT_EQ(error_of(s),
            "sizes[0].weight must be 0 (default 1) or in [1e-06, 1000000] (got 4.940656458e-324)");
  s.mutable_sizes(0)->set_weight(1e-6);  // the bound itself is accepted
  EXPECT_EQ(error_of(s), "");
}

TEST(HostileInput, MaterialParamsOutOfScaleNameTheFieldWithTheGivenValue) {
  auto s = test::tiny_powder();
  *s.mutable_material()->mutable_params() = material_to_proto(*find_material("stainless-steel"));
  s.mutable_material()->mutable_params()->set_y0_gpa(1e300);  // finite in GPa, not in Pa
  EXPECT_EQ(error_of(s),
            "material.params: material.y0_gpa must be at most 1000 in magnitude (got 1e+300)");
  s.mutable_material()->mutable_params()->set_y0_gpa(2.05);
  s.mutable_material()->mutable_params()->set_rho0_g_cc(1e300);
  EXPECT_EQ(error_of(s),
            "material.params: material.rho0_g_cc must be at most 100 in magnitude (got 1e+300)");
  // The engine's own loader, without the spec around it, says the same.
  nlohmann::json j = material_to_json(*find_material("ni-alloy-1"));
  j["y0_gpa"] = 1e300;
  try {
    material_from_json(j);
    FAIL() << "y0_gpa 1e300 must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "material.y0_gpa must be at most 1000 in magnitude (got 1e+300)");
  }
}

TEST(HostileInput, ANegativeIdealGammaIsBlamedOnIdealGamma) {
  auto s = gas_scene();
  s.mutable_scene()->mutable_materials(0)->mutable_params()->set_ideal_gamma(-1.4);
  EXPECT_EQ(error_of(s),
            "scene.materials[0].params: ideal_gamma must be > 1 for an ideal gas, or 0 (unset) "
            "for Mie-Grueneisen parameters (got -1.4)");
}

TEST(HostileInput, MaterialNamesAreBoundedAndNotEchoedWhole) {
  auto s = test::tiny_powder();
  *s.mutable_material()->mutable_params() = material_to_proto(*find_material("ni-alloy-1"));
  s.mutable_material()->mutable_params()->set_name(std::string(65, 'n'));  // 64 is the cap
  EXPECT_EQ(error_of(s), "material.params: material.name must be at most 64 characters (got 65)");
  s.mutable_material()->mutable_params()->set_name(std::string(64, 'n'));
  EXPECT_EQ(error_of(s), "");
  // A 1 MB library name comes back as its first 64 characters and its length.
  s.mutable_material()->set_name(std::string(1 << 20, 'm'));
  const std::string e = error_of(s);
  EXPECT_EQ(e.rfind("material.name '" + std::string(64, 'm') +
                        "...' (1048576 bytes) is not a "
                        "library material (known: ni-alloy-1,",
                    0),
            0u)
      << e.substr(0, 200);
  EXPECT_LT(e.size(), 400u);
}

TEST(HostileInput, LabelKeysAreNotEchoedWhole) {
  auto s = test::tiny_powder();
  (*s.mutable_labels())[std::string(9000, 'k')] = "v";
  EXPECT_EQ(error_of(s), "labels keys must be 1 to 64 characters (got '" + std::string(64, 'k') +
                             "...' (9000 bytes))");
}

TEST(HostileInput, QuotedInputIsCutAtACharacterBoundary) {
  EXPECT_EQ(quote_input("short"), "'short'");
  // 63 ASCII characters then a 2-byte character straddling the 64-byte cut: kept out whole.
  const std::string s = std::string(63, 'a') + "\xc3\xa9" + "tail";
  EXPECT_EQ(quote_input(s), "'" + std::string(63, 'a') + "...' (69 bytes)");
}

TEST(HostileInput, SceneRegionsWhollyOutsideTheDomainAreRefused) {
  auto s = gas_scene();
  add_rect(s, 20, 0, 30, 500, 0);  // x from 20 um in a 10 um wide domain
  EXPECT_EQ(error_of(s),
            "scene.regions[0].rect lies wholly outside the domain [0, 10] x [0, 1000] um "
            "(scene.width_um x scene.height_um)");
  s = gas_scene();
  add_rect(s, -5, 0, 0, 500, 0);  // touching the left edge covers no cell
  EXPECT_NE(error_of(s).find("scene.regions[0].rect lies wholly outside"), std::string::npos);
  s = gas_scene();
  add_rect(s, -5, 0, 0.5, 500, 0);  // overlapping half a cell: accepted
  EXPECT_EQ(error_of(s), "");
  // A disk whose bounding box overlaps the corner but whose circle does not: centre
  // (-3, -3) um, radius 4 um, 4.24 um from the corner (0, 0).
  s = gas_scene();
  auto* d = s.mutable_scene()->add_regions();
  d->mutable_disk()->set_x_um(-3);
  d->mutable_disk()->set_y_um(-3);
  d->mutable_disk()->set_radius_um(4);
  d->set_material(0);
  d->set_density_g_cc(0.001);
  EXPECT_NE(error_of(s).find("scene.regions[0].disk lies wholly outside the domain"),
            std::string::npos);
  d->mutable_disk()->set_radius_um(4.5);  // now it reaches in
  EXPECT_EQ(error_of(s), "");
}

TEST(HostileInput, AnAllVoidSceneIsRefused) {
  auto s = gas_scene();
  s.mutable_scene()->mutable_background()->set_material(-1);
  s.mutable_scene()->mutable_background()->set_density_g_cc(0);
  s.mutable_scene()->mutable_background()->set_energy_kj_kg(0);
  EXPECT_EQ(error_of(s),
            "scene.regions must place some material: the background is void (material -1) and "
            "there are no regions");
  add_rect(s, 0, 0, 10, 500, -1)->set_density_g_cc(0);
  EXPECT_EQ(error_of(s),
            "scene.regions must place some material: the background is void (material -1) and "
            "so is every region");
  add_rect(s, 0, 500, 10, 1000, 0);  // gas in the upper half
  EXPECT_EQ(error_of(s), "");
}

TEST(HostileInput, TheJsonReaderIsStrict) {
  const std::string good =
      R"({"material": {"name": "ni-alloy-1"}, "porosity": 0.4, "sizes": [{"d_min_um": 0.74,
          "d_max_um": 0.88}], "velocity_km_s": 0.75, "particles_across": 2, "seed": "42"})";
  ASSERT_EQ(json_error_of(good), "");
  EXPECT_EQ(spec_from_json(good).powder().seed(),
            42u);  // 64-bit integers may come quoted, as printed
  EXPECT_NE(json_error_of(R"({'porosity': 0.4})").find("spec is not valid JSON: "),
            std::string::npos);
  EXPECT_EQ(json_error_of(R"({"particles_across": "0x10"})"),
            "spec.particles_across must be an integer JSON number (got the string '0x10')");
  EXPECT_EQ(json_error_of(R"({"particles_across": "16"})"),
            "spec.particles_across must be an integer JSON number (got the string '16')");
  EXPECT_EQ(json_error_of(R"({"particles_across": 2.5})"),
            "spec.particles_across must be an integer (got a number 2.5)");
  EXPECT_EQ(json_error_of(R"({"seed": "0x10"})"),
            "spec.seed must be an integer JSON number or a quoted decimal integer (got the "
            "string '0x10')");
  EXPECT_EQ(json_error_of(R"({"sizes": {"d_min_um": 1, "d_max_um": 2}})"),
            "spec.sizes must be an array (got an object)");
  EXPECT_EQ(json_error_of(R"({"particlesAcross": 2})"),
            "spec.particlesAcross is not a key: use the snake_case name 'particles_across'");
  EXPECT_EQ(json_error_of(R"({"porosity": "0.4"})"),
            "spec.porosity must be a JSON number (got the string '0.4')");
  EXPECT_EQ(json_error_of(R"({"slab": 1})"), "spec.slab must be true or false (got a number 1)");
  EXPECT_EQ(json_error_of(R"({"scene": {"regions": [{"rect": []}]}})"),
            "spec.scene.regions[0].rect must be an object (Rect) (got an array)");
  EXPECT_EQ(json_error_of(R"({"labels": {"k": 5}})"),
            "spec.labels['k'] must be a string (got a number 5)");
  const std::string unknown = json_error_of(R"({"porosty": 0.4})");
  EXPECT_EQ(unknown.rfind("spec has no field 'porosty' (JobSpec has: material, porosity,", 0), 0u)
      << unknown;
}

TEST(HostileInput, StringsThatAreNotUtf8AreNamed) {
  EXPECT_TRUE(is_valid_utf8("plain, \xc3\xa9t\xc3\xa9, \xe2\x82\xac, \xf0\x9f\x98\x80"));
  EXPECT_FALSE(is_valid_utf8("\xff"));
  EXPECT_FALSE(is_valid_utf8("\xc0\xaf"));          // an overlong '/'
  EXPECT_FALSE(is_valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(is_valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(is_valid_utf8("\xe2\x82"));          // cut short
  auto s = test::tiny_powder();
  (*s.mutable_labels())["run"] = "a\xff";
  try {
    check_utf8_strings(s, "spec");
    FAIL() << "an invalid label value must be named";
  } catch (const SpecError& e) {
    EXPECT_STREQ(e.what(), "spec.labels['run'].value must be valid UTF-8 text");
  }
}

TEST(HostileInput, AnUnparsedRequestIsExplainedAndOtherStatusesPass) {
  const grpc::Status st = explain_unparsed_request(grpc::Status(grpc::StatusCode::INTERNAL, ""),
                                                   "/mesoshock.v1.Mesoshock/SubmitJob");
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(st.error_message(),
            "/mesoshock.v1.Mesoshock/SubmitJob: the request could not be parsed as its protobuf "
            "message; every string field (ids, labels, names) must be valid UTF-8");
  const grpc::Status worded(grpc::StatusCode::INTERNAL, "GetJob: internal error: x");
  EXPECT_EQ(explain_unparsed_request(worded, "m").error_message(), "GetJob: internal error: x");
}

TEST(HostileInput, BearerSchemeIsCaseInsensitive) {
  // RFC 7235 section 2.1: auth-scheme is case-insensitive; one or more spaces follow it.
  EXPECT_EQ(bearer_credentials("Bearer abc"), "abc");
  EXPECT_EQ(bearer_credentials("bearer abc"), "abc");
  EXPECT_EQ(bearer_credentials("BEARER  abc"), "abc");
  EXPECT_EQ(bearer_credentials("Bearerabc"), "");
  EXPECT_EQ(bearer_credentials("Basic abc"), "");
  EXPECT_EQ(bearer_credentials("Bearer"), "");
}

TEST(HostileInput, ListenAddressesAreJudgedByWhatTheyResolveTo) {
  // A name that only looks like 127/8 does not resolve (.invalid is reserved, RFC 2606).
  const ListenAddressCheck fake = check_listen_address("127.example.invalid:50641");
  EXPECT_FALSE(fake.loopback);
  EXPECT_NE(fake.detail.find("the host 127.example.invalid does not resolve"), std::string::npos)
      << fake.detail;
  EXPECT_TRUE(check_listen_address("127.0.0.2:1").loopback);
  EXPECT_TRUE(check_listen_address("[::ffff:127.0.0.1]:1").loopback);  // v4-mapped loopback
  const ListenAddressCheck any = check_listen_address("0.0.0.0:1");
  EXPECT_FALSE(any.loopback);
  EXPECT_EQ(any.detail, "the host 0.0.0.0 resolves to 0.0.0.0, not only loopback addresses");
  EXPECT_FALSE(check_listen_address(":50051").loopback);  // every interface
}

TEST(HostileInput, ListPagesLeaveRoomUnderTheMessageLimit) {
  EXPECT_EQ(list_page_budget(4 * 1024 * 1024), 4u * 1024 * 1024 - 4096);
  EXPECT_EQ(list_page_budget(1024), 1u);  // the smallest max-message-bytes: one job a page
}

}  // namespace
}  // namespace mesoshock::service
