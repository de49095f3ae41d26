// A map study's spec: where its transitions come from (the finder unless asked otherwise), the
// finder's defaults at each porosity, and the bad inputs refused with the field named. No runs.
#include <gtest/gtest.h>

#include <string>

#include "spec.hpp"
#include "study.hpp"

namespace mesoshock {
namespace {

namespace v1 = mesoshock::v1;
using service::normalise_study;
using service::SpecError;

v1::StudySpec map_of(const std::string& material) {
  v1::StudySpec s;
  s.set_kind(v1::STUDY_KIND_MAP);
  v1::PowderJob& p = *s.mutable_base()->mutable_powder();
  p.mutable_material()->set_name(material);
  auto* d = p.add_sizes();
  d->set_d_min_um(0.74);
  d->set_d_max_um(0.88);
  p.set_particles_across(4);
  p.set_particles_along(3);
  p.set_fidelity(v1::FIDELITY_FAST);
  s.set_seeds(2);
  for (double phi : {0.4, 0.3}) s.add_porosities(phi);
  for (double u : {0.75, 0.3, 0.5}) s.add_velocities_km_s(u);
  return s;
}

// The message of the SpecError normalise_study throws ("" if none).
std::string error_of(const v1::StudySpec& s) {
  try {
    normalise_study(s);
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

TEST(MapSpec, TheFinderIsTheDefaultWithTheTransitionStudysStoppingRule) {
  const v1::StudySpec n = normalise_study(map_of("ni-alloy-1"));
  EXPECT_EQ(n.map_transitions(), v1::STUDY_MAP_TRANSITIONS_FINDER);
  // A transition study's defaults (docs/studies.md): 5% and 48 runs, here per porosity.
  EXPECT_EQ(n.rel_width(), 0.05);
  EXPECT_EQ(n.max_runs(), 48);
  // The grid sorted, as the map's cells are laid out.
  EXPECT_EQ(n.porosities(0), 0.3);
  EXPECT_EQ(n.velocities_km_s(0), 0.3);
  EXPECT_TRUE(service::finder_transitions(n));
}

TEST(MapSpec, AGridMapHasNoFinderSettingsSoItsConditionIgnoresThem) {
  v1::StudySpec s = map_of("ni-alloy-1");
  s.set_map_transitions(v1::STUDY_MAP_TRANSITIONS_GRID);
  s.set_rel_width(0.2);
  s.set_max_runs(30);
  const v1::StudySpec n = normalise_study(s);
  EXPECT_EQ(n.rel_width(), 0);
  EXPECT_EQ(n.max_runs(), 0);
  EXPECT_FALSE(service::finder_transitions(n));
  // A material without strength has no boundary to find, but its grid can be mapped.
  v1::StudySpec fluid = map_of("ni-alloy-1-fluid");
  fluid.set_map_transitions(v1::STUDY_MAP_TRANSITIONS_GRID);
  EXPECT_EQ(error_of(fluid), "");
}

TEST(MapSpec, BadInputIsRefusedNamingTheField) {
  // Without strength every run is dynamic: the finder is refused, the way out named.
  const std::string fluid = error_of(map_of("ni-alloy-1-fluid"));
  EXPECT_EQ(fluid.rfind("material must have strength", 0), 0u) << fluid;
  EXPECT_NE(fluid.find("--transitions grid"), std::string::npos) << fluid;

  v1::StudySpec budget = map_of("ni-alloy-1");
  budget.set_max_runs(5);  // under 3 x seeds = 6: not one bracket's velocities
  EXPECT_EQ(error_of(budget), "max_runs must be in [3 x seeds = 6, 2000] (got 5)");

  v1::StudySpec twice = map_of("ni-alloy-1");
  twice.add_velocities_km_s(0.50004);  // 0.5 km/s to 0.1 m/s
  EXPECT_EQ(error_of(twice),
            "velocities_km_s must not repeat a velocity to 0.1 m/s (0.50004 km/s is listed twice)");
  v1::StudySpec phi_twice = map_of("ni-alloy-1");
  phi_twice.add_porosities(0.4);
  EXPECT_EQ(error_of(phi_twice), "porosities must not repeat a porosity (0.4 is listed twice)");

  v1::StudySpec unknown = map_of("ni-alloy-1");
  unknown.set_map_transitions(static_cast<v1::StudyMapTransitions>(7));
  EXPECT_EQ(error_of(unknown),
            "map_transitions must be STUDY_MAP_TRANSITIONS_FINDER or STUDY_MAP_TRANSITIONS_GRID");
}

}  // namespace
}  // namespace mesoshock
