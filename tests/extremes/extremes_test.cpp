// Numerical stability at the edges of the supported envelope (ctest label `extremes`): each
// case either finishes with finite fields, no negative density or volume fraction and
// conservation within the solver's bounds, or is refused before it starts with a message that
// names the parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mesoshock/run.hpp"

namespace mesoshock {
namespace {

struct Case {
  std::string name;
  std::string material = "ni-alloy-1";
  double porosity = 0.4;
  double d_um = 0.81;
  double u_km_s = 0.75;
  double cells_per_diameter = 6;
  int across = 4, along = 3;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

class Extremes : public ::testing::TestWithParam<Case> {};

TEST_P(Extremes, FinishesFiniteAndConservative) {
  const Case& k = GetParam();
  PowderRunConfig c;
  c.material = *find_material(k.material);
  c.porosity = k.porosity;
  c.sizes = {{0.9 * k.d_um * 1e-6, 1.1 * k.d_um * 1e-6, 1.0}};
  c.piston_velocity = k.u_km_s * 1e3;
  c.cells_per_diameter = k.cells_per_diameter;
  c.particles_across = k.across;
  c.particles_along = k.along;
  const PowderRunResult r = run_powder(c, nullptr, nullptr);
  const auto& f = r.final_fields;
  for (std::size_t q = 0; q < f.names.size(); ++q)
    for (float v : f.values[q]) ASSERT_TRUE(std::isfinite(v)) << f.names[q];
  for (float rho : f.values[0]) ASSERT_GE(rho, 0.f);
  for (std::size_t q = 0; q < f.names.size(); ++q) {
    if (f.names[q].rfind("volume_fraction_", 0) != 0) continue;
    for (float v : f.values[q]) {
      ASSERT_TRUE(v >= 0.f && v <= 1.f + 1e-6f) << f.names[q];
    }
  }
  // The solver issue's bounds: mass to 1e-10, energy to 1e-3 of the work done.
  EXPECT_LT(r.stats.mass_error, 1e-10);
  EXPECT_LT(r.stats.energy_error, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(
    Envelope, Extremes,
    ::testing::Values(Case{"slowest_piston", "ni-alloy-1", 0.4, 0.81, 0.02},
                      Case{"fastest_piston", "ni-alloy-1", 0.4, 0.81, 5.0},  // melts
                      Case{"solid_bed", "ni-alloy-1", 0.0, 0.81, 1.0},
                      Case{"most_porous", "ni-alloy-1", 0.7, 0.81, 1.0},
                      Case{"fluid", "ni-alloy-1-fluid", 0.4, 0.81, 0.75},
                      Case{"heavy", "ni-alloy-1-heavy", 0.4, 0.81, 0.49},
                      Case{"smallest_particles", "ni-alloy-1", 0.4, 0.112, 0.75},  // d_min 0.1 um
                      Case{"largest_particles", "ni-alloy-1", 0.4, 900.0, 0.75},
                      Case{"coarsest_mesh", "ni-alloy-1", 0.4, 0.81, 0.75, 4},
                      Case{"finest_mesh", "ni-alloy-1", 0.4, 0.81, 0.75, 64, 2, 1}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

TEST(ExtremesRefused, OutsideTheEnvelopeNamesTheParameter) {
  PowderRunConfig c;
  c.material = *find_material("ni-alloy-1");
  c.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  c.piston_velocity = 6000;  // above 5 km/s
  try {
    validate_powder_config(c);
    FAIL() << "6 km/s was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_km_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0.02, 5]"), std::string::npos) << e.what();
  }
  c.piston_velocity = 750;
  c.porosity = 0.8;
  EXPECT_THROW(validate_powder_config(c), std::invalid_argument);
  c.porosity = 0.4;
  c.cells_per_diameter = 100;
  EXPECT_THROW(validate_powder_config(c), std::invalid_argument);
}

}  // namespace
}  // namespace mesoshock
