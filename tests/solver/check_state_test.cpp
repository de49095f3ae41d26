// The state check the run loop makes after every step: it must name the first bad value (what,
// where, which step) and pass a sound state. It reads a row at a time without branches and
// looks for the culprit only in a row that failed, so both halves are exercised here.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/general_scene.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {

constexpr int kNx = 6, kNy = 5;

// A uniform ideal gas at rest on a closed 6 x 5 mesh, with one cell's density and energy set.
Solver gas_with_cell(int i, int j, float density, float energy) {
  Grid g;
  g.nx = kNx;
  g.ny = kNy;
  g.dx = g.dy = 0.01;
  Solver::SlotInit gas;
  gas.params = ideal_gas(1.4);
  gas.vf.assign(kNx * kNy, 1.0f);
  gas.density.assign(kNx * kNy, 1.0f);
  gas.energy.assign(kNx * kNy, 2.5f);
  gas.density[j * kNx + i] = density;
  gas.energy[j * kNx + i] = energy;
  const std::vector<float> rest(kNx * kNy, 0.0f);
  return Solver(g, {gas}, rest, rest, Boundary::kSymmetry, Boundary::kSymmetry, Boundary::kSymmetry,
                Boundary::kSymmetry, 0.0, 0.0, TimestepControl::summed(0.5));
}

std::string failure_of(const Solver& s) {
  try {
    s.check_state();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(CheckState, PassesASoundState) {
  const Solver s = gas_with_cell(2, 3, 1.0f, 2.5f);
  EXPECT_EQ(failure_of(s), "");
}

TEST(CheckState, NamesANonFiniteEnergyAndItsCell) {
  const Solver s = gas_with_cell(4, 3, 1.0f, std::numeric_limits<float>::quiet_NaN());
  const std::string msg = failure_of(s);
  EXPECT_NE(msg.find("energy"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at cell (4, 3)"), std::string::npos) << msg;
}

// (A density <= 0 in SlotInit means the reference density, so a bad density is set as +inf.)
TEST(CheckState, NamesAnInfiniteEnergyInTheFirstCell) {
  const Solver s = gas_with_cell(0, 0, 1.0f, -std::numeric_limits<float>::infinity());
  const std::string msg = failure_of(s);
  EXPECT_NE(msg.find("energy -inf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at cell (0, 0)"), std::string::npos) << msg;
}

TEST(CheckState, NamesAnInfiniteDensityInTheLastCell) {
  const Solver s = gas_with_cell(kNx - 1, kNy - 1, std::numeric_limits<float>::infinity(), 2.5f);
  const std::string msg = failure_of(s);
  EXPECT_NE(msg.find("density"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at cell (5, 4)"), std::string::npos) << msg;
}

}  // namespace
}  // namespace mesoshock::solver
