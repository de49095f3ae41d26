// Volume fractions from rasterise(): exact full cells, bounds, agreement with the exact porosity,
// convergence with subsampling, the solid bed, speed.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "mesoshock/scene.hpp"

namespace {

using mesoshock::Disk;
using mesoshock::Packing;
using mesoshock::SlotFractions;

Packing paper_packing(double porosity, int across = 10, int along = 5) {
  mesoshock::PackingRequest r;
  r.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  r.porosity = porosity;
  r.particles_across = across;
  r.particles_along = along;
  return mesoshock::generate_packing(r);
}

// Mesh exactly covering the bed with ~cpd cells per mean diameter.
struct BedMesh {
  int nx, ny;
  double dx, dy;
};
BedMesh bed_mesh(const Packing& p, double cpd) {
  const int nx = static_cast<int>(std::lround(p.width / p.mean_diameter * cpd));
  const int ny = static_cast<int>(std::lround(p.height / p.mean_diameter * cpd));
  return {nx, ny, p.width / nx, p.height / ny};
}

double solid_fraction(const SlotFractions& f) {
  double s = 0;
  for (float v : f.vf) s += v;
  return s / (static_cast<double>(f.nx) * f.ny);
}

TEST(Rasterise, CellInsideADiskIsExactlyFull) {
  Packing p;
  p.width = p.height = 10;
  p.disks = {{5, 5, 2, 1}};
  p.n_slots = 2;
  // Unit cells: (5, 5) spans [5, 6] x [5, 6], all corners within r = 2 of the centre.
  const SlotFractions f = mesoshock::rasterise(p, 10, 10, 0, 0, 1, 1, 8);
  EXPECT_EQ(f.at(1, 5, 5), 1.0f);  // exact, not sampled
  EXPECT_EQ(f.at(0, 5, 5), 0.0f);
  EXPECT_EQ(f.at(1, 0, 0), 0.0f);  // far outside
  // Cell [6, 7] x [6, 7] is cut by the circle: exact area of the piece via the closed form;
  // 8x8 samples of a nearly straight chord are good to ~1/8 of a cell row, 0.1 is generous.
  const double exact = mesoshock::disk_rectangle_area(5, 5, 2, 6, 6, 7, 7);
  EXPECT_NEAR(f.at(1, 6, 6), exact, 0.1);
  EXPECT_GT(f.at(1, 6, 6), 0.0f);
  EXPECT_LT(f.at(1, 6, 6), 1.0f);
}

TEST(Rasterise, MaterialOnlyInsideTheBed) {
  // A disk crossing the top of the bed contributes only below it, as the porosity counts it.
  Packing p;
  p.width = 4;
  p.height = 2;
  p.disks = {{2, 2, 1, 0}};
  p.n_slots = 1;
  const SlotFractions f = mesoshock::rasterise(p, 4, 4, 0, 0, 1, 1, 8);
  EXPECT_EQ(f.at(0, 1, 2), 0.0f);  // cell [1,2] x [2,3] is inside the disk but above the bed
  // Cell [1,2] x [1,2] is the disk's lower-left quarter square: pi/4 inside; 8x8 samples of the
  // arc are good to a few hundredths.
  EXPECT_NEAR(f.at(0, 1, 1), std::numbers::pi / 4, 0.03);
}

TEST(Rasterise, TotalSolidMatchesExactPorosity) {
  for (double phi : {0.19, 0.4, 0.6}) {
    const Packing p = paper_packing(phi);
    const BedMesh m = bed_mesh(p, 20);
    const SlotFractions f = mesoshock::rasterise(p, m.nx, m.ny, 0, 0, m.dx, m.dy, 8);
    // Spec tolerance: 0.01 at 8x8 subsamples and 20 cells per diameter.
    EXPECT_NEAR(solid_fraction(f), 1 - p.achieved_porosity, 0.01) << "phi " << phi;
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i) {
        double sum = 0;
        for (int s = 0; s < f.n_slots; ++s) {
          EXPECT_GE(f.at(s, i, j), 0.0f);
          sum += f.at(s, i, j);
        }
        EXPECT_LE(sum, 1 + 1e-6);  // void fills the rest
      }
  }
}

TEST(Rasterise, OverlappingDisksNeverExceedOne) {
  // Porosity 0.05 needs S < 1: disks overlap, yet a point belongs to one slot only.
  const Packing p = paper_packing(0.05);
  ASSERT_LT(p.scale_factor, 1.0);
  const BedMesh m = bed_mesh(p, 20);
  const SlotFractions f = mesoshock::rasterise(p, m.nx, m.ny, 0, 0, m.dx, m.dy, 8);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      double sum = 0;
      for (int s = 0; s < f.n_slots; ++s) sum += f.at(s, i, j);
      EXPECT_LE(sum, 1 + 1e-6);
    }
  EXPECT_NEAR(solid_fraction(f), 1 - p.achieved_porosity, 0.01);  // as above
}

TEST(Rasterise, ErrorFallsWithSubsampling) {
  const Packing p = paper_packing(0.4);
  const BedMesh m = bed_mesh(p, 10);  // coarse, so the sampling error dominates
  auto error = [&](int n) {
    const SlotFractions f = mesoshock::rasterise(p, m.nx, m.ny, 0, 0, m.dx, m.dy, n);
    return std::abs(solid_fraction(f) - (1 - p.achieved_porosity));
  };
  const double e1 = error(1), e4 = error(4), e16 = error(16);
  // Point sampling errors at the ~1000 boundary cells partly cancel; with n^2 samples per cell the
  // error of each falls ~1/n. Require a clear fall from 1 to 16 samples across.
  EXPECT_LT(e16, e1);
  EXPECT_LT(e16, e4 + 1e-4);
  EXPECT_LT(e16, 2e-3);
}

TEST(Rasterise, PerSlotAreasMatchExactAreas) {
  const Packing p = paper_packing(0.4);
  const BedMesh m = bed_mesh(p, 20);
  const SlotFractions f = mesoshock::rasterise(p, m.nx, m.ny, 0, 0, m.dx, m.dy, 8);
  for (int s = 0; s < p.n_slots; ++s) {
    double exact = 0, sampled = 0;
    for (const Disk& d : p.disks)
      if (d.slot == s)
        exact += mesoshock::disk_rectangle_area(d.x, d.y, d.r, 0, 0, p.width, p.height);
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i) sampled += f.at(s, i, j) * m.dx * m.dy;
    // Same 1% of the bed as the total, applied per slot.
    EXPECT_NEAR(sampled, exact, 0.01 * p.width * p.height) << "slot " << s;
  }
}

TEST(Rasterise, SolidBedIsExactOverlapWithTheBlock) {
  const Packing p = paper_packing(0.0);
  ASSERT_TRUE(p.solid_bed);
  // Rows of 0.3 of the bed height: the fourth, [0.9, 1.2] H, is one third inside. The first
  // column lies left of the bed (x0 = -dx).
  const double dy = 0.3 * p.height, dx = p.width / 3;
  const SlotFractions f = mesoshock::rasterise(p, 4, 4, -dx, 0, dx, dy, 8);
  ASSERT_EQ(f.n_slots, 1);
  EXPECT_FLOAT_EQ(f.at(0, 1, 0), 1.0f);
  EXPECT_FLOAT_EQ(f.at(0, 0, 1), 0.0f);
  EXPECT_NEAR(f.at(0, 2, 3), 0.1 / 0.3, 1e-6);  // exact overlap, rounded to float
}

TEST(Rasterise, ThousandParticlesFast) {
  const Packing p = paper_packing(0.4, 40, 25);
  const BedMesh m = bed_mesh(p, 20);  // ~800 x 500 cells
  const auto t0 = std::chrono::steady_clock::now();
  const SlotFractions f = mesoshock::rasterise(p, m.nx, m.ny, 0, 0, m.dx, m.dy, 8);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NEAR(solid_fraction(f), 0.6, 0.01);  // as in TotalSolidMatchesExactPorosity
  EXPECT_LT(s, 1.0);  // only boundary cells are sampled; ~0.1 s expected in Release
}

}  // namespace
