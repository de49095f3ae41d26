// Sod's shock tube against the exact Riemann solution: L1 density error at two resolutions
// and its rate of convergence.
#include <gtest/gtest.h>

#include <cmath>

#include "exact_riemann.hpp"
#include "mesoshock/general_scene.hpp"

namespace mesoshock {
namespace {

constexpr double kGamma = 1.4;

GeneralSceneConfig sod_scene(int cells, bool along_y) {
  GeneralSceneConfig c;
  c.materials = {ideal_gas(kGamma)};
  c.width = along_y ? 1.0 / cells : 1.0;
  c.height = along_y ? 1.0 : 1.0 / cells;
  c.nx = along_y ? 1 : cells;
  c.ny = along_y ? cells : 1;
  // Right state everywhere, left state painted over the low half; e = p / ((gamma-1) rho).
  c.background = {0, 0.125, 0.1 / (0.4 * 0.125), 0, 0};
  SceneShape left;
  left.kind = SceneShape::Kind::kRect;
  left.x0 = 0;
  left.y0 = 0;
  left.x1 = along_y ? c.width : 0.5;
  left.y1 = along_y ? 0.5 : c.height;
  left.state = {0, 1.0, 1.0 / (0.4 * 1.0), 0, 0};
  c.shapes = {left};
  c.left = c.right = c.bottom = c.top = Boundary::kSymmetry;
  c.end_time = 0.2;
  c.subsamples = 1;
  return c;
}

double l1_density_error(int cells, bool along_y, double* mass_error, double* energy_error) {
  const SceneRunResult r = run_scene(sod_scene(cells, along_y), nullptr, nullptr);
  testing::ExactRiemann exact({1.0, 0, 1.0}, {0.125, 0, 0.1}, kGamma);
  const auto& f = r.final_fields;
  double err = 0;
  for (int k = 0; k < cells; ++k) {
    const double x = (k + 0.5) / cells;
    const double rho = f.values[0][static_cast<std::size_t>(k)];
    err += std::abs(rho - exact.sample((x - 0.5) / r.time).rho) / cells;
  }
  if (mass_error) *mass_error = r.stats.mass_error;
  if (energy_error) *energy_error = r.stats.energy_error;
  return err;
}

TEST(Sod, DensityErrorFallsWithResolution) {
  double me = 0, ee = 0;
  const double e100 = l1_density_error(100, true, nullptr, nullptr);
  const double e400 = l1_density_error(400, true, &me, &ee);
  const double rate = std::log(e100 / e400) / std::log(4.0);
  std::printf("Sod L1(rho): 100 cells %.4e, 400 cells %.4e, rate %.3f\n", e100, e400, rate);
  // With discontinuities a second-order scheme converges in L1 at order 1 at the shock and
  // m/(m+1) = 2/3 at the contact (smeared by the linear wave); the expected overall rate is
  // between 2/3 and 1 (0.71 measured). Below 0.6 the scheme has lost its second order.
  EXPECT_GT(rate, 0.6);
  // Typical L1 density errors of MUSCL-type schemes on Sod at 100 cells are ~5e-3 to 1e-2.
  EXPECT_LT(e100, 0.02);
  // Closed tube: mass is conserved to round-off and energy to the remap's kinetic-energy loss.
  EXPECT_LT(me, 1e-12);
  EXPECT_LT(ee, 1e-3);
}

TEST(Sod, SameAnswerAlongEitherAxis) {
  // The split remap treats x and y alike: a tube along x gives the same profile as along y.
  const double ey = l1_density_error(100, true, nullptr, nullptr);
  const double ex = l1_density_error(100, false, nullptr, nullptr);
  EXPECT_NEAR(ex, ey, 1e-3 * ey);
}

}  // namespace
}  // namespace mesoshock
