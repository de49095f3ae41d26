// The spec's one table of limits and defaults (spec_limits.hpp): the engine's checks refuse a
// value outside it with a message naming the field and the table's range, and the engine's
// defaults are the table's.
#include "mesoshock/spec_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "mesoshock/general_scene.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/run.hpp"

namespace {

namespace l = mesoshock::limits;

std::string message_of(const mesoshock::PowderRunConfig& c) {
  try {
    mesoshock::validate_powder_config(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

mesoshock::PowderRunConfig valid() {
  mesoshock::PowderRunConfig c;
  c.material = *mesoshock::find_material("ni-alloy-1");
  c.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  c.piston_velocity = 750;
  return c;
}

TEST(SpecLimits, TextsCarryTheRangeTheUnitAndTheDefault) {
  EXPECT_EQ(l::range_text(l::kPorosity), "[0, 0.7]");
  EXPECT_EQ(l::range_text(l::kVelocity), "[0.02, 5] km/s");
  EXPECT_EQ(l::help_text(l::kParticlesAlong),
            "particles along the shock direction, [1, 100] (default 5)");
  // Without a default (the velocity must be given) none is quoted.
  EXPECT_EQ(l::help_text(l::kVelocity).find("default"), std::string::npos);
  EXPECT_EQ(l::int_default(l::kParticlesAcross, 0), 10);
  EXPECT_EQ(l::int_default(l::kParticlesAcross, 7), 7);
}

TEST(SpecLimits, TheEnginesDefaultsAreTheTables) {
  const mesoshock::PowderRunConfig c;
  EXPECT_DOUBLE_EQ(c.porosity, l::kPorosity.default_value);
  EXPECT_EQ(c.particles_across, 10);
  EXPECT_EQ(c.particles_along, 5);
  EXPECT_EQ(c.threads, 1);
  EXPECT_DOUBLE_EQ(mesoshock::SlabRunOptions{}.transits, 0.8);
  EXPECT_TRUE(message_of(valid()).empty()) << message_of(valid());
}

TEST(SpecLimits, BadInputNamesTheFieldAndTheTablesRange) {
  auto c = valid();
  c.piston_velocity = 6000;  // 6 km/s, above the table's 5
  EXPECT_EQ(message_of(c), "velocity_km_s must be in [0.02, 5] km/s (got 6)");
  c = valid();
  c.porosity = 0.75;
  EXPECT_EQ(message_of(c), "porosity must be in [0, 0.7] (got 0.75)");
  c = valid();
  c.sizes = {{0.05e-6, 0.88e-6, 1.0}};
  EXPECT_EQ(message_of(c), "sizes[0].d_min_um must be in [0.1, 1000] µm (got 0.05)");
  c = valid();
  c.particles_along = 0;
  EXPECT_EQ(message_of(c), "particles_along must be in [1, 100] (got 0)");
  c = valid();
  c.snapshots = 101;
  EXPECT_EQ(message_of(c), "snapshots must be in [0, 100] (got 101)");
  // NaN is outside every range, and said so.
  c = valid();
  c.porosity = std::nan("");
  EXPECT_EQ(message_of(c), "porosity must be in [0, 0.7] (got nan)");
}

}  // namespace
