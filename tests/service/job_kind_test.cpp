// The kind of a JobSpec (job_kind.hpp): decided once, from the oneof or from the flat form in
// which every spec was written before the oneof; old specs read as the same jobs, hash as they
// did (so the result cache still answers them), and print as they did.
#include "job_kind.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "proto_json.hpp"
#include "spec.hpp"
#include "store.hpp"
#include "study.hpp"
#include "study_manager.hpp"
#include "temp_dir.hpp"

namespace mesoshock::service {
namespace {

// Specs as the service before the oneof stored them (spec_json of a local database written by
// `mesoshock run` at commit 054d1b7), each with its stored spec_hash and kind column:
//   mesoshock run --slab --material stainless-steel --velocity 1 --cells 200
//   mesoshock run --scene tests/scenes/sod.json
//   mesoshock run --material ni-alloy-1 --fidelity fast --porosity 0.4 --velocity 0.5 --d-min 1
//   mesoshock run --material stainless-steel --porosity 0.3 --d-min 0.8 --d-max 1.2
//     --velocity 0.8 --particles-across 2 --particles-along 1 --cells-per-diameter 4 --seed 7
//     --bed-sides cut --end-time-us 0.001 --frames 3 --label campaign=x
//   mesoshock run --slab --material ni-alloy-1 --velocity 0.1 --cells 300 --transits 2
struct StoredSpec {
  const char* json;
  const char* hash;
  JobKind kind;
};
const StoredSpec kStored[] = {
    {R"({"cells":200,"fresh":true,"material":{"name":"stainless-steel"},"slab":true,"velocity_km_s":1})",
     "a571f3d9b46a9cf4f0665d941704d41b14b4c3e9b462d9db6c20ada0b51870b4", JobKind::kSlab},
    {R"({"fresh":true,"scene":{"background":{"density_g_cc":0.125,"energy_kj_kg":0.2},"bottom":"BOUNDARY_SYMMETRY","cells_x":1,"cells_y":400,"end_time_us":20000,"frames":4,"height_um":1000000,"left":"BOUNDARY_SYMMETRY","materials":[{"params":{"ideal_gamma":1.4,"name":"ideal-gas"}}],"regions":[{"density_g_cc":1,"energy_kj_kg":0.25,"rect":{"x_max_um":2500,"y_max_um":500000}}],"right":"BOUNDARY_SYMMETRY","top":"BOUNDARY_SYMMETRY","width_um":2500}})",
     "759b51216e4b1de12b5aa1467a7cc578f98bc89957bbe62161922d5d338be6e4", JobKind::kScene},
    {R"({"fidelity":"FIDELITY_FAST","fresh":true,"material":{"name":"ni-alloy-1"},"porosity":0.4,"sizes":[{"d_max_um":1,"d_min_um":1}],"velocity_km_s":0.5})",
     "f2aa58094db07a4870fec25e2ed502d18de2239955b72ddfd5dd5384bb02be36", JobKind::kPowder},
    {R"({"bed_sides":"BED_SIDES_CUT","cells_per_diameter":4,"end_time_us":0.001,"frames":3,"fresh":true,"labels":{"campaign":"x"},"material":{"name":"stainless-steel"},"particles_across":2,"particles_along":1,"porosity":0.3,"seed":7,"sizes":[{"d_max_um":1.2,"d_min_um":0.8}],"velocity_km_s":0.8})",
     "566784af7d4597df96ae472a854cc7a0ea68596631be97c5f62fda33c482ce2a", JobKind::kPowder},
    {R"({"cells":300,"fresh":true,"material":{"name":"ni-alloy-1"},"slab":true,"slab_transits":2,"velocity_km_s":0.1})",
     "432ba89cbcc4d5f3cab89a5314d58da7267928f5f0e6468b1b68c225ff818df2", JobKind::kSlab},
};

// A powder bed in the flat form with every powder field set to a value of its own, and the
// job's own fields beside them.
v1::JobSpec old_flat_powder() {
  v1::JobSpec s;
  s.mutable_material()->set_name("ni-alloy-2");
  s.set_porosity(0.35);
  auto* d = s.add_sizes();
  d->set_d_min_um(0.74);
  d->set_d_max_um(0.88);
  d->set_weight(2);
  auto* e = s.add_sizes();
  e->set_d_min_um(1.5);
  e->set_d_max_um(1.5);
  s.set_velocity_km_s(0.62);
  s.set_particles_across(3);
  s.set_particles_along(2);
  s.set_cells_per_diameter(6);
  s.set_fidelity(v1::FIDELITY_FAST);
  s.set_seed(11);
  s.set_end_time_us(0.004);
  s.set_frames(7);
  s.set_bed_sides(v1::BED_SIDES_CUT);
  s.set_snapshots(3);
  (*s.mutable_labels())["campaign"] = "old";
  s.set_priority(4);
  s.set_threads(2);
  s.set_advance_every_cell(true);
  return s;
}

std::string error_of(const v1::JobSpec& s, std::string* field = nullptr) {
  try {
    validate_spec(s);
  } catch (const SpecError& e) {
    if (field) *field = e.field();
    return e.what();
  }
  return "";
}

std::string serialized(const v1::JobSpec& s) {
  std::string out;
  EXPECT_TRUE(s.SerializeToString(&out));
  return out;
}

TEST(JobKind, DecidedByTheOneofOrElseByTheFlatForm) {
  v1::JobSpec s;
  EXPECT_EQ(job_kind(s), JobKind::kPowder);  // an empty spec: a powder bed missing its fields
  s.set_porosity(0.4);
  EXPECT_EQ(job_kind(s), JobKind::kPowder);
  s.set_slab(true);
  EXPECT_EQ(job_kind(s), JobKind::kSlab);  // the flat form's marker
  s.mutable_scene();
  EXPECT_EQ(job_kind(s), JobKind::kScene);  // the oneof decides over the marker
  s.mutable_powder();
  EXPECT_EQ(job_kind(s), JobKind::kPowder);
  s.mutable_solid_slab();
  EXPECT_EQ(job_kind(s), JobKind::kSlab);
  EXPECT_STREQ(job_kind_name(JobKind::kPowder), "powder");  // the store's kind column
  EXPECT_STREQ(job_kind_name(JobKind::kScene), "scene");
  EXPECT_STREQ(job_kind_name(JobKind::kSlab), "slab");
}

TEST(JobKind, AnOldFlatPowderSpecReadsAsThePowderJobWithTheSameValues) {
  const v1::JobSpec old = old_flat_powder();
  const v1::JobSpec up = upgraded_spec(old);
  ASSERT_EQ(up.kind_case(), v1::JobSpec::kPowder);
  const v1::PowderJob& p = up.powder();
  EXPECT_EQ(p.material().name(), "ni-alloy-2");
  EXPECT_EQ(p.porosity(), 0.35);
  ASSERT_EQ(p.sizes_size(), 2);
  EXPECT_EQ(p.sizes(0).d_min_um(), 0.74);
  EXPECT_EQ(p.sizes(0).d_max_um(), 0.88);
  EXPECT_EQ(p.sizes(0).weight(), 2);
  EXPECT_EQ(p.sizes(1).d_min_um(), 1.5);
  EXPECT_EQ(p.velocity_km_s(), 0.62);
  EXPECT_EQ(p.particles_across(), 3);
  EXPECT_EQ(p.particles_along(), 2);
  EXPECT_EQ(p.cells_per_diameter(), 6);
  EXPECT_EQ(p.fidelity(), v1::FIDELITY_FAST);
  EXPECT_EQ(p.seed(), 11u);
  EXPECT_EQ(p.end_time_us(), 0.004);
  EXPECT_EQ(p.frames(), 7);
  EXPECT_EQ(p.bed_sides(), v1::BED_SIDES_CUT);
  EXPECT_EQ(p.snapshots(), 3);
  // The job's own fields stay where they are; no flat field is left behind.
  EXPECT_EQ(up.labels().at("campaign"), "old");
  EXPECT_EQ(up.priority(), 4);
  EXPECT_EQ(up.threads(), 2);
  EXPECT_TRUE(up.advance_every_cell());
  EXPECT_FALSE(up.has_material());
  EXPECT_EQ(up.porosity(), 0);
  EXPECT_EQ(up.sizes_size(), 0);
  EXPECT_EQ(error_of(up), "");
  // Both ways, exactly: the flat form again is the same bytes, and upgrading twice is once.
  EXPECT_EQ(serialized(flat_spec(up)), serialized(old));
  EXPECT_EQ(serialized(upgraded_spec(up)), serialized(up));
  // The engine is handed the same run from either form.
  const EngineJob a = spec_to_engine(old), b = spec_to_engine(up);
  EXPECT_EQ(a.powder.porosity, 0.35);
  EXPECT_EQ(a.powder.seed, b.powder.seed);
  EXPECT_EQ(a.powder.snapshots, 3);
  EXPECT_EQ(a.powder.bed_sides, BedSides::kCut);
  EXPECT_EQ(a.powder.skip_quiet, false);  // advance_every_cell
  EXPECT_EQ(a.estimated_cells, b.estimated_cells);
}

TEST(JobKind, AnOldFlatSlabReadsAsTheSolidSlab) {
  v1::JobSpec old;
  old.mutable_material()->set_name("stainless-steel");
  old.set_slab(true);
  old.set_velocity_km_s(1.5);
  old.set_cells(250);
  old.set_slab_transits(3);
  const v1::JobSpec up = upgraded_spec(old);
  ASSERT_EQ(up.kind_case(), v1::JobSpec::kSolidSlab);
  EXPECT_EQ(up.solid_slab().material().name(), "stainless-steel");
  EXPECT_EQ(up.solid_slab().velocity_km_s(), 1.5);
  EXPECT_EQ(up.solid_slab().cells(), 250);
  EXPECT_EQ(up.solid_slab().slab_transits(), 3);
  EXPECT_FALSE(up.slab());
  EXPECT_EQ(serialized(flat_spec(up)), serialized(old));
  const EngineJob j = spec_to_engine(old);
  ASSERT_EQ(j.kind, EngineJob::Kind::kSlab);
  EXPECT_DOUBLE_EQ(j.slab.velocity, 1500.0);  // km/s -> m/s
  EXPECT_EQ(j.slab.transits, 3);
}

TEST(JobKind, OldSerialisedBytesParseIntoTheNewMessage) {
  // The bytes an older client sends: the flat fields' numbers, which the new JobSpec keeps.
  const std::string bytes = serialized(old_flat_powder());
  v1::JobSpec parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  EXPECT_TRUE(parsed.GetReflection()->GetUnknownFields(parsed).empty());
  EXPECT_EQ(upgraded_spec(parsed).powder().velocity_km_s(), 0.62);
  EXPECT_EQ(spec_hash(parsed), spec_hash(old_flat_powder()));
}

TEST(JobKind, SpecsStoredBeforeTheOneofReadPrintAndHashAsThen) {
  for (const auto& stored : kStored) {
    const v1::JobSpec s = spec_from_json(stored.json);
    EXPECT_EQ(job_kind(s), stored.kind) << stored.json;
    EXPECT_NE(s.kind_case(), v1::JobSpec::KIND_NOT_SET) << stored.json;  // read upgraded
    EXPECT_EQ(error_of(s), "") << stored.json;
    // The cache key is the one stored, so the stored result answers the unchanged job.
    EXPECT_EQ(spec_hash(s), stored.hash) << stored.json;
    // Printed, it is the text stored, byte for byte (the store writes what `-o json` prints).
    EXPECT_EQ(message_to_json(s), stored.json);
  }
}

TEST(JobKind, HashesAreTheSameFromEitherFormAndAsBefore) {
  // Recorded from spec_hash before the oneof (commit 054d1b7) for the flat specs built here.
  v1::JobSpec flat;
  flat.mutable_material()->set_name("ni-alloy-1");
  flat.set_porosity(0.4);
  auto* d = flat.add_sizes();
  d->set_d_min_um(0.74);
  d->set_d_max_um(0.88);
  flat.set_velocity_km_s(0.75);
  const std::string kTable2 = "639df871f8f40a0fc97e9f29963642e9f8cd7fd95f61174f8f2c8e860f536c91";
  EXPECT_EQ(spec_hash(flat), kTable2);
  EXPECT_EQ(spec_hash(upgraded_spec(flat)), kTable2);
  v1::JobSpec nested;  // the same job written in the oneof from the start
  v1::PowderJob& p = *nested.mutable_powder();
  p.mutable_material()->set_name("ni-alloy-1");
  p.set_porosity(0.4);
  auto* e = p.add_sizes();
  e->set_d_min_um(0.74);
  e->set_d_max_um(0.88);
  p.set_velocity_km_s(0.75);
  EXPECT_EQ(spec_hash(nested), kTable2);

  v1::JobSpec all = flat;
  all.set_advance_every_cell(true);
  all.set_snapshots(3);
  all.set_bed_sides(v1::BED_SIDES_CUT);
  all.set_fidelity(v1::FIDELITY_FINE);
  all.set_seed(5);
  all.set_end_time_us(0.2);
  all.set_frames(4);
  all.set_particles_across(3);
  all.set_particles_along(2);
  all.set_cells_per_diameter(6);
  EXPECT_EQ(spec_hash(upgraded_spec(all)),
            "497386c2b44d246e881cf3f2979f7123664124fd4c545349362006a6a71cd430");

  // A study's condition hash (the studies table) is unchanged too.
  v1::StudySpec st;
  st.set_kind(v1::STUDY_KIND_ENSEMBLE);
  *st.mutable_base() = flat;
  st.set_seeds(2);
  st.set_name("x");
  const v1::StudySpec normalised = normalise_study(st);
  EXPECT_EQ(normalised.base().kind_case(), v1::JobSpec::kPowder);
  EXPECT_EQ(study_condition_hash(normalised),
            "3bf887980e2f7df038f189252cfeb4188531d6149cf8b6a8f6131ff8e8bd9526");
}

TEST(JobKind, ASecondKindOrAFieldTheKindHasNotIsNamed) {
  struct Case {
    const char* name;
    v1::JobSpec spec;
    const char* field;
    const char* message;
  };
  v1::JobSpec slab;  // a valid slab in the oneof
  slab.mutable_solid_slab()->mutable_material()->set_name("stainless-steel");
  slab.mutable_solid_slab()->set_velocity_km_s(1);
  slab.mutable_solid_slab()->set_cells(200);
  ASSERT_EQ(error_of(slab), "");
  v1::JobSpec powder = upgraded_spec(old_flat_powder());
  ASSERT_EQ(error_of(powder), "");

  std::vector<Case> cases;
  {
    v1::JobSpec s = slab;
    s.set_porosity(0.4);
    cases.push_back(
        {"porosity on a slab", s, "porosity", "porosity is used only with powder beds (got 0.4)"});
  }
  {
    v1::JobSpec s = slab;
    s.set_fidelity(v1::FIDELITY_FINE);
    cases.push_back({"fidelity on a slab", s, "fidelity",
                     "fidelity is used only with powder beds (got FIDELITY_FINE)"});
  }
  {
    v1::JobSpec s = slab;
    s.set_snapshots(4);
    cases.push_back(
        {"snapshots on a slab", s, "snapshots", "snapshots is used only with powder beds (got 4)"});
  }
  {
    v1::JobSpec s = powder;
    s.set_slab(true);
    cases.push_back(
        {"slab beside powder", s, "slab", "slab and powder are exclusive: set one of them"});
  }
  {
    v1::JobSpec s = powder;
    s.set_cells(100);
    cases.push_back(
        {"cells on a powder bed", s, "cells", "cells is used only with slab: true (got 100)"});
  }
  {
    v1::JobSpec s = powder;
    s.set_porosity(0.3);
    cases.push_back({"porosity given twice", s, "porosity",
                     "porosity is given both flat and in powder: write the spec in one form "
                     "(got 0.3)"});
  }
  {
    v1::JobSpec s;
    *s.mutable_scene() = v1::GeneralScene();
    s.set_velocity_km_s(0.5);
    cases.push_back({"velocity on a scene", s, "velocity_km_s",
                     "velocity_km_s is used only with powder beds and slab: true; a scene has "
                     "scene.piston_velocity_km_s (got 0.5)"});
  }
  {
    // The flat form of a slab with a scene beside it: the second kind is named first.
    v1::JobSpec s;
    s.mutable_material()->set_name("stainless-steel");
    s.set_slab(true);
    s.mutable_scene()->set_cells_x(1);
    cases.push_back(
        {"flat slab and scene", s, "slab", "slab and scene are exclusive: set one of them"});
  }
  for (const auto& c : cases) {
    std::string field;
    EXPECT_EQ(error_of(c.spec, &field), c.message) << c.name;
    EXPECT_EQ(field, c.field) << c.name;
  }
  // slab: true beside solid_slab says the same thing twice: accepted.
  v1::JobSpec twice = slab;
  twice.set_slab(true);
  EXPECT_EQ(error_of(twice), "");
  // Two members of the oneof in JSON are refused by the parser, under the spec's name.
  try {
    spec_from_json(R"({"powder": {"porosity": 0.4}, "scene": {"cells_x": 1}})");
    ADD_FAILURE() << "two kinds in one JSON spec must be refused";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.field(), "spec");
  }
}

TEST(JobKind, JsonIsWrittenFlatAndReadInEitherForm) {
  const v1::JobSpec up = upgraded_spec(old_flat_powder());
  const std::string json = message_to_json(up);
  EXPECT_EQ(json.find("\"powder\""), std::string::npos) << json;  // the keys people know
  EXPECT_NE(json.find("\"porosity\":0.35"), std::string::npos) << json;
  EXPECT_EQ(serialized(spec_from_json(json)), serialized(up));
  // The oneof's own JSON form reads as the same job.
  const v1::JobSpec nested = spec_from_json(
      R"({"solid_slab": {"material": {"name": "stainless-steel"}, "velocity_km_s": 1,
          "cells": 200}})");
  EXPECT_EQ(job_kind(nested), JobKind::kSlab);
  EXPECT_EQ(message_to_json(nested),
            R"({"cells":200,"material":{"name":"stainless-steel"},"slab":true,"velocity_km_s":1})");
  // Inside a Job too (the form of `mesoshock show -o json` and of a reply to an older client).
  v1::Job job;
  *job.mutable_spec() = up;
  flatten_specs_in(&job);
  EXPECT_EQ(job.spec().kind_case(), v1::JobSpec::KIND_NOT_SET);
  EXPECT_EQ(job.spec().porosity(), 0.35);
  upgrade_specs_in(&job);
  EXPECT_EQ(serialized(job.spec()), serialized(up));
}

// A slab stored with a powder field beside it (the service before the oneof accepted and
// ignored it): it reads back without the field, hashes as stored and runs.
TEST(JobKind, AStoredSlabWithAPowderFieldBesideItStillReadsAndRuns) {
  test::TempDir dir;
  const std::string db = dir.file("jobs.db");
  const char* old_json =
      R"({"cells":200,"fidelity":"FIDELITY_FAST","material":{"name":"stainless-steel"},"slab":true,"velocity_km_s":1})";
  {
    Store store(db);
    store.insert_job("j-1", spec_from_json(kStored[0].json), kStored[0].hash,
                     "2026-01-01T00:00:00.000Z");
  }
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    const std::string sql =
        std::string("UPDATE jobs SET spec_json = '") + old_json + "' WHERE id = 'j-1'";
    EXPECT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(raw);
  }
  Store store(db);
  const auto r = store.get("j-1");
  ASSERT_TRUE(r);
  EXPECT_EQ(job_kind(r->spec), JobKind::kSlab);
  EXPECT_EQ(r->spec.fidelity(), v1::FIDELITY_UNSPECIFIED);
  EXPECT_EQ(error_of(r->spec), "");
  EXPECT_EQ(spec_hash(r->spec), kStored[0].hash);
  // Submitted anew, the same spec is refused with the field named.
  std::string field;
  EXPECT_EQ(error_of(spec_from_json(old_json), &field),
            "fidelity is used only with powder beds (got FIDELITY_FAST)");
  EXPECT_EQ(field, "fidelity");
}

}  // namespace
}  // namespace mesoshock::service
