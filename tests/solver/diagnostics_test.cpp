// The row profiles of section 3.3 on a state whose averages are known by hand: half of each
// row is gas moving along the shock direction, half is void at rest. Eq (36) takes the plain
// mean of u_y across the row (void counted at its velocity, zero), so the microkinetic energy
// is not the mass-weighted velocity variance; the mean particle velocity is the material's.
#include "solver/diagnostics.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "mesoshock/general_scene.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {

constexpr int kNx = 4, kNy = 5;
constexpr double kV = 2.0;  // m/s, shock direction
constexpr double kRho = 1.0;

// Columns 0 and 1 gas (rho = 1 kg/m^3) moving at v = kV; columns 2 and 3 void at rest, or,
// with `excluded_layer`, a second gas at rest that the diagnostics leave out (as the piston's
// dense layer is).
Solver half_void_rows(bool excluded_layer = false) {
  Grid g;
  g.nx = kNx;
  g.ny = kNy;
  g.dx = g.dy = 0.01;
  Solver::SlotInit gas;
  gas.params = ideal_gas(1.4);
  gas.vf.assign(kNx * kNy, 0.0f);
  gas.density.assign(kNx * kNy, static_cast<float>(kRho));
  gas.energy.assign(kNx * kNy, 2.5f);
  std::vector<float> vy(kNx * kNy, 0.0f);
  for (int j = 0; j < kNy; ++j)
    for (int i = 0; i < 2; ++i) {
      gas.vf[j * kNx + i] = 1.0f;
      vy[j * kNx + i] = static_cast<float>(kV);
    }
  std::vector<Solver::SlotInit> slots = {gas};
  if (excluded_layer) {
    Solver::SlotInit layer = gas;
    for (float& vf : layer.vf) vf = 1.0f - vf;
    layer.diagnostic = false;
    slots.push_back(layer);
  }
  const std::vector<float> vx(kNx * kNy, 0.0f);
  return Solver(g, slots, vx, vy, Boundary::kSymmetry, Boundary::kSymmetry, Boundary::kSymmetry,
                Boundary::kSymmetry, 0.0, 0.0, TimestepControl::summed(0.5));
}

TEST(Profiles, MacrokineticEnergyUsesThePlainMeanAcrossTheRow) {
  const Solver s = half_void_rows();
  const ProfileFrame f = compute_profiles(s);
  // Row 2: its nodes are interior (the bottom and top symmetry planes hold v = 0 only on the
  // end rows of nodes). A node takes the mean of its cells' velocities: kV inside the gas,
  // kV/2 on the gas-void column, 0 in the void. The cell velocities (the mean of four nodes)
  // are then kV, 0.75 kV, 0.25 kV and 0 across the row.
  const std::size_t row = 2;
  const double e_tkin = 0.5 * kRho * (1.0 + 0.75 * 0.75) * kV * kV / kNx;  // eq (32), J/m^3
  const double rho_row = 0.5 * kRho;                                       // eq (34)
  const double u_plain = (1.0 + 0.75 + 0.25 + 0.0) * kV / kNx;             // eq (36): 0.5 kV
  const double e_macro = 0.5 * rho_row * u_plain * u_plain;
  // Tolerance: the state is set from floats of exact binary values (1, 2, 2.5), so only the
  // summation order separates the code's sums from these; 1e-12 relative is round-off.
  EXPECT_NEAR(f.e_tkin[row], e_tkin, 1e-12 * e_tkin);
  EXPECT_NEAR(f.density_kg_m3[row], rho_row, 1e-12);
  EXPECT_NEAR(f.e_macro[row], e_macro, 1e-12 * e_macro);
  // 0.1328125 rho kV^2; the mass-weighted mean (0.875 kV) would give 0.0039 rho kV^2.
  EXPECT_NEAR(f.e_mkin[row], e_tkin - e_macro, 1e-12 * e_tkin);
  EXPECT_NEAR(f.e_mkin[row], 0.1328125 * kRho * kV * kV, 1e-12);
  // The mean particle velocity is the gas's momentum over its mass: (1 + 0.75) kV / 2.
  EXPECT_NEAR(f.velocity_m_s[row], 0.875 * kV, 1e-12);
  EXPECT_NEAR(f.porosity[row], 0.5, 1e-12);
}

// Material the diagnostics leave out (the piston's dense layer) is not part of the row's
// powder: neither its mass nor its area counts, so the row's means are those of the gas's two
// cells alone: density kRho (not 0.5 kRho over the whole row), energies per the gas's area,
// and the plain mean of eq (36) over the gas's cells, (1 + 0.75) kV / 2.
TEST(Profiles, ExcludedMaterialIsOutsideTheRowMean) {
  const Solver s = half_void_rows(/*excluded_layer=*/true);
  const ProfileFrame f = compute_profiles(s);
  const std::size_t row = 2;
  // The gas's two cells are half the row: every mean is over kNx / 2 cells.
  const double e_tkin = 0.5 * kRho * (1.0 + 0.75 * 0.75) * kV * kV / (kNx / 2);
  const double u_plain = 0.875 * kV;
  const double e_macro = 0.5 * kRho * u_plain * u_plain;
  // Tolerance as above: round-off of sums of exact binary values.
  EXPECT_NEAR(f.density_kg_m3[row], kRho, 1e-12);
  EXPECT_NEAR(f.e_tkin[row], e_tkin, 1e-12 * e_tkin);
  EXPECT_NEAR(f.e_macro[row], e_macro, 1e-12 * e_macro);
  // 0.0078125 rho kV^2; counting the layer's cells (at 0.25 kV and 0) would give 0.1328125.
  EXPECT_NEAR(f.e_mkin[row], 0.0078125 * kRho * kV * kV, 1e-12);
  EXPECT_NEAR(f.porosity[row], 0.0, 1e-12);
}

}  // namespace
}  // namespace mesoshock::solver
