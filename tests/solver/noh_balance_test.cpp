// The cylindrical Noh problem on a quarter plane: cold gas flowing radially inwards at 1 m/s
// onto the axis, symmetry planes on the left and bottom, transmitting sides on the right and
// top through which the gas keeps flowing in at the mesh's corner and edges. The mass and
// energy balance must see what crosses every side (inflow along both axes at once, in
// through the corner), so both errors are round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mesoshock/general_scene.hpp"
#include "solver/diagnostics.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {

TEST(NohBalance, CylindricalInflowThroughTwoOpenSidesBalancesToRoundOff) {
  constexpr int kN = 40;
  Grid g;
  g.nx = g.ny = kN;
  g.dx = g.dy = 1.0 / kN;  // m
  Solver::SlotInit gas;
  gas.params = ideal_gas(5.0 / 3.0);
  gas.vf.assign(kN * kN, 1.0f);
  gas.density.assign(kN * kN, 1.0f);  // kg/m^3
  gas.energy.assign(kN * kN, 1e-6f);  // J/kg: cold
  std::vector<float> vx(kN * kN), vy(kN * kN);
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const double x = (i + 0.5) * g.dx, y = (j + 0.5) * g.dy, r = std::hypot(x, y);
      vx[j * kN + i] = static_cast<float>(-x / r);  // m/s
      vy[j * kN + i] = static_cast<float>(-y / r);
    }
  Solver s(g, {gas}, vx, vy, Boundary::kSymmetry, Boundary::kTransmitting, Boundary::kSymmetry,
           Boundary::kTransmitting, 0.0, 0.0, TimestepControl::summed(0.5));
  while (s.time() < 0.6) s.step(0.6 - s.time());  // the shock reaches r = 0.2 m
  double mass_error = 0, energy_error = 0;
  balance_errors(s, mass_error, energy_error);
  // The gas that came in carries far more energy than the cold start (its kinetic energy), so
  // the scale is what crossed the sides. Exact in exact arithmetic; 1e-11 is a factor of 100
  // over the round-off of these sums; a side left out shows as an error of order 1 (the
  // kinetic energy that came in through it).
  EXPECT_GT(s.balance().mass_in, 0.1 * s.initial_balance().mass);
  EXPECT_LT(mass_error, 1e-11);
  EXPECT_LT(energy_error, 1e-11);
}

}  // namespace
}  // namespace mesoshock::solver
