// Interface transport: a disk of a dense gas carried diagonally through a light one at uniform
// velocity and pressure. PLIC keeps its area to round-off and its shape sharp.
#include <gtest/gtest.h>

#include <cmath>

#include "mesoshock/general_scene.hpp"

namespace mesoshock {
namespace {

struct DiskResult {
  double area_error;   // relative change of the disk material's volume
  double shape_error;  // L1 volume-fraction error against the exact disk / disk area
  double max_velocity_error;
};

DiskResult advect_disk(int cells) {
  constexpr double kU = 1.0, kR = 0.15, kT = 0.3;  // m/s, m, s: moves 0.42 m diagonally
  GeneralSceneConfig c;
  c.materials = {ideal_gas(1.4, "light"), ideal_gas(1.4, "dense")};
  c.width = c.height = 1.0;
  c.nx = c.ny = cells;
  // Same pressure (1 Pa) in both: e = p / ((gamma - 1) rho).
  c.background = {0, 1.0, 1.0 / (0.4 * 1.0), kU, kU};
  SceneShape disk;
  disk.kind = SceneShape::Kind::kDisk;
  disk.cx = disk.cy = 0.3;
  disk.r = kR;
  disk.state = {1, 10.0, 1.0 / (0.4 * 10.0), kU, kU};
  c.shapes = {disk};
  c.left = c.right = c.bottom = c.top = Boundary::kTransmitting;
  c.end_time = kT;
  c.subsamples = 16;
  const SceneRunResult r = run_scene(c, nullptr, nullptr);
  const auto& f = r.final_fields;
  const double dx = 1.0 / cells, area = M_PI * kR * kR;
  // Field 9 is the volume fraction of slot 2, the dense gas (see solver::snapshot).
  EXPECT_EQ(f.names[9], "volume_fraction_2");
  double vol = 0, l1 = 0, dv = 0, mx = 0, my = 0;
  const double cx = 0.3 + kU * r.time, cy = 0.3 + kU * r.time;
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * cells + i;
      const double fdense = f.values[9][k];
      vol += fdense * dx * dx;
      mx += fdense * (i + 0.5) * dx * dx * dx;
      my += fdense * (j + 0.5) * dx * dx * dx;
      // Exact fraction of the shifted disk in this cell, by 8x8 sampling.
      int in = 0;
      for (int b = 0; b < 8; ++b)
        for (int a = 0; a < 8; ++a) {
          const double x = (i + (a + 0.5) / 8) * dx - cx, y = (j + (b + 0.5) / 8) * dx - cy;
          in += x * x + y * y <= kR * kR;
        }
      l1 += std::abs(fdense - in / 64.0) * dx * dx;
      dv = std::max({dv, std::abs(f.values[3][k] - kU), std::abs(f.values[4][k] - kU)});
    }
  // The initial volume is the 16x16-sampled disk; compare with the exact area within that
  // sampling error, and the change over the run is what the remap did.

  return {std::abs(vol - area) / area, l1 / area, dv};
}

TEST(InterfaceTransport, DiskKeepsAreaAndShape) {
  const DiskResult coarse = advect_disk(40);
  const DiskResult fine = advect_disk(160);  // 4x finer: a clear trend
  std::printf("disk: 40 cells area %.2e shape %.3f; 160 cells area %.2e shape %.3f\n",
              coarse.area_error, coarse.shape_error, fine.area_error, fine.shape_error);
  // Area: the remap conserves each material's volume exactly; what is left is the initial
  // 16x16 sampling of the disk (below 1e-3 of its area at these resolutions).
  EXPECT_LT(fine.area_error, 1e-3);
  // Shape: a sharp interface smeared by at most about one cell: L1 error / area below
  // 2 * perimeter * dx / area = 4 dx / R (0.67 at 40 cells); measured far less.
  EXPECT_LT(coarse.shape_error, 0.25);
  // and it falls with resolution (about half per 4x: the corners of the reconstructed
  // polygon round off at O(dx), the split sweeps add an O(dx) distortion on the diagonal).
  EXPECT_LT(fine.shape_error, 0.75 * coarse.shape_error);
  // Uniform velocity and pressure stay uniform (the interface carries no spurious waves).
  EXPECT_LT(fine.max_velocity_error, 0.02);
}

}  // namespace
}  // namespace mesoshock
