// The halo exchange (engine/src/solver/halo.cpp) on a small mesh: each boundary condition
// fills the ghost layers with the images the kernels expect, and the piston holds its nodes.
// The halo only copies and negates values, so every expectation is exact (no tolerance): a
// ghost equals its image bit for bit.
#include "solver/halo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mesoshock::solver {
namespace {

constexpr double kUnset = -12345.0;  // what a ghost the exchange must not touch keeps

Grid small_grid() {
  Grid g;
  g.nx = 4;
  g.ny = 3;
  g.dx = g.dy = 1.0;
  return g;
}

// A cell field with distinct interior values (1 + 10 i + j) and kUnset in every ghost.
std::vector<double> cell_field(const Grid& g) {
  std::vector<double> f(g.cell_count(), kUnset);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) f[g.c(i, j)] = 1 + 10 * i + j;
  return f;
}

// A node field likewise (2 + 10 i + j on the nodes (0..nx, 0..ny)).
std::vector<double> node_field(const Grid& g) {
  std::vector<double> f(g.node_count(), kUnset);
  for (int j = 0; j <= g.ny; ++j)
    for (int i = 0; i <= g.nx; ++i) f[g.n(i, j)] = 2 + 10 * i + j;
  return f;
}

TEST(Halo, SymmetryMirrorsCellFieldsAboutTheEdgeFaces) {
  const Grid g = small_grid();
  const Halo halo(g, Boundary::kSymmetry, Boundary::kSymmetry, Boundary::kSymmetry,
                  Boundary::kSymmetry);
  std::vector<double> even = cell_field(g), odd = cell_field(g);
  halo.exchange({{&even, Centring::kCell}, {&odd, Centring::kCell, Parity::kOdd, Parity::kOdd}},
                {g.ny, true});
  const std::vector<double> ref = cell_field(g);
  for (int j = 0; j < g.ny; ++j) {
    // Ghost cell -k images cell k - 1; nx - 1 + k images nx - k.
    EXPECT_EQ(even[g.c(-1, j)], ref[g.c(0, j)]);
    EXPECT_EQ(even[g.c(-2, j)], ref[g.c(1, j)]);
    EXPECT_EQ(even[g.c(g.nx, j)], ref[g.c(g.nx - 1, j)]);
    EXPECT_EQ(even[g.c(g.nx + 1, j)], ref[g.c(g.nx - 2, j)]);
    EXPECT_EQ(odd[g.c(-2, j)], -ref[g.c(1, j)]);
    EXPECT_EQ(odd[g.c(g.nx + 1, j)], -ref[g.c(g.nx - 2, j)]);
  }
  for (int i = 0; i < g.nx; ++i) {
    EXPECT_EQ(even[g.c(i, -2)], ref[g.c(i, 1)]);
    EXPECT_EQ(even[g.c(i, g.ny)], ref[g.c(i, g.ny - 1)]);
    EXPECT_EQ(odd[g.c(i, -1)], -ref[g.c(i, 0)]);
    EXPECT_EQ(odd[g.c(i, g.ny + 1)], -ref[g.c(i, g.ny - 2)]);
  }
  // A corner images the diagonal cell: an odd field flips twice.
  EXPECT_EQ(even[g.c(-1, -1)], ref[g.c(0, 0)]);
  EXPECT_EQ(odd[g.c(-1, -1)], ref[g.c(0, 0)]);
  EXPECT_EQ(odd[g.c(g.nx + 1, g.ny)], ref[g.c(g.nx - 2, g.ny - 1)]);
}

TEST(Halo, OpenSidesCopyTheEdgeCellsOnTheRowsAdvancedOnly) {
  const Grid g = small_grid();
  const Halo halo(g, Boundary::kTransmitting, Boundary::kTransmitting, Boundary::kPiston,
                  Boundary::kTransmitting);
  std::vector<double> odd = cell_field(g);
  // Two rows advanced, the top not reached: the sides of row 2 and the top layers stay.
  halo.exchange({{&odd, Centring::kCell, Parity::kOdd, Parity::kOdd}}, {2, false});
  const std::vector<double> ref = cell_field(g);
  for (int j = 0; j < 2; ++j)
    for (int k = 1; k <= Grid::kGhost; ++k) {
      // Zero-gradient copies: parity plays no part away from a symmetry plane.
      EXPECT_EQ(odd[g.c(-k, j)], ref[g.c(0, j)]);
      EXPECT_EQ(odd[g.c(g.nx - 1 + k, j)], ref[g.c(g.nx - 1, j)]);
    }
  EXPECT_EQ(odd[g.c(-1, 2)], kUnset);
  EXPECT_EQ(odd[g.c(g.nx, 2)], kUnset);
  for (int i = -Grid::kGhost; i < g.nx + Grid::kGhost; ++i) {
    // A piston's ghost cells copy the bottom row, its ghost columns included.
    EXPECT_EQ(odd[g.c(i, -2)], odd[g.c(i, 0)]);
    EXPECT_EQ(odd[g.c(i, g.ny)], kUnset);
  }
  EXPECT_EQ(odd[g.c(-2, -2)], ref[g.c(0, 0)]);
}

TEST(Halo, SymmetryHoldsTheNormalVelocityAtZeroOnThePlane) {
  const Grid g = small_grid();
  const Halo halo(g, Boundary::kSymmetry, Boundary::kTransmitting, Boundary::kSymmetry,
                  Boundary::kSymmetry);
  std::vector<double> u = node_field(g), v = node_field(g);
  halo.exchange({{&u, Centring::kNode, Parity::kOdd, Parity::kEven},
                 {&v, Centring::kNode, Parity::kEven, Parity::kOdd}},
                {g.ny, true});
  const std::vector<double> ref = node_field(g);
  for (int j = 1; j < g.ny; ++j) {
    // Left plane: u zero on it, ghost node -k the negated image of node k; v even.
    EXPECT_EQ(u[g.n(0, j)], 0.0);
    EXPECT_EQ(u[g.n(-2, j)], -ref[g.n(2, j)]);
    EXPECT_EQ(v[g.n(0, j)], ref[g.n(0, j)]);
    EXPECT_EQ(v[g.n(-1, j)], ref[g.n(1, j)]);
    // Right side open: the edge node is copied, itself left as it was.
    EXPECT_EQ(u[g.n(g.nx, j)], ref[g.n(g.nx, j)]);
    EXPECT_EQ(u[g.n(g.nx + 2, j)], ref[g.n(g.nx, j)]);
  }
  for (int i = 1; i < g.nx; ++i) {
    EXPECT_EQ(v[g.n(i, 0)], 0.0);
    EXPECT_EQ(v[g.n(i, g.ny)], 0.0);
    EXPECT_EQ(v[g.n(i, -1)], -ref[g.n(i, 1)]);
    EXPECT_EQ(v[g.n(i, g.ny + 2)], -ref[g.n(i, g.ny - 2)]);
    EXPECT_EQ(u[g.n(i, -2)], ref[g.n(i, 2)]);
  }
}

TEST(Halo, PistonHoldsItsNodeRowAndTheGhostRowsBelow) {
  const Grid g = small_grid();
  const Halo piston(g, Boundary::kSymmetry, Boundary::kSymmetry, Boundary::kPiston,
                    Boundary::kTransmitting);
  std::vector<double> u = node_field(g), v = node_field(g);
  const double vp = 750.0;
  piston.exchange({{&u, Centring::kNode, Parity::kOdd, Parity::kEven},
                   {&v, Centring::kNode, Parity::kEven, Parity::kOdd}},
                  {g.ny, true});
  piston.hold_piston(u, v, vp);
  for (int i = -Grid::kGhost; i <= g.nx + Grid::kGhost; ++i) {
    for (int k = 0; k <= Grid::kGhost; ++k) {
      EXPECT_EQ(u[g.n(i, -k)], 0.0);
      EXPECT_EQ(v[g.n(i, -k)], vp);
    }
    // Node row 1 moves with the material: not the piston's.
    if (i > 0 && i < g.nx) {
      EXPECT_EQ(v[g.n(i, 1)], node_field(g)[g.n(i, 1)]);
    }
  }
  // On any other bottom hold_piston leaves the nodes alone.
  const Halo wall(g, Boundary::kSymmetry, Boundary::kSymmetry, Boundary::kSymmetry,
                  Boundary::kTransmitting);
  std::vector<double> u2 = node_field(g), v2 = node_field(g);
  wall.hold_piston(u2, v2, vp);
  EXPECT_EQ(v2, node_field(g));
  EXPECT_EQ(u2, node_field(g));
}

}  // namespace
}  // namespace mesoshock::solver
