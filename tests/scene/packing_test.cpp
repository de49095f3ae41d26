// Scene generation of section 3.1: validation, porosity by the 1/S rescaling, the pseudo-gravity
// packing's own density, colouring, reproducibility and speed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "mesoshock/scene.hpp"

namespace {

using mesoshock::Disk;
using mesoshock::Packing;
using mesoshock::PackingRequest;

// The paper's small Ni particles: uniform on 0.74-0.88 um.
PackingRequest paper_request(double porosity, int across = 10, int along = 5,
                             std::uint64_t seed = 1,
                             mesoshock::BedSides sides = mesoshock::BedSides::kWalls) {
  PackingRequest r;
  r.sides = sides;
  r.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  r.porosity = porosity;
  r.particles_across = across;
  r.particles_along = along;
  r.seed = seed;
  return r;
}

std::string message_of(const PackingRequest& r) {
  try {
    mesoshock::generate_packing(r);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Packing, RejectsOutOfRangeFieldsByName) {
  PackingRequest r = paper_request(0.4);
  r.particles_across = 1;
  EXPECT_EQ(message_of(r), "particles_across must be in [2, 100] (got 1)");
  r = paper_request(0.4);
  r.particles_along = 101;
  EXPECT_EQ(message_of(r), "particles_along must be in [1, 100] (got 101)");
  r = paper_request(0.75);
  EXPECT_EQ(message_of(r), "porosity must be in [0, 0.7] (got 0.75)");
  r = paper_request(0.4);
  r.sizes[0].d_min = 0;
  EXPECT_NE(message_of(r).find("sizes[0].d_min must be > 0"), std::string::npos);
  r = paper_request(0.4);
  r.sizes[0].d_max = 0.5e-6;
  EXPECT_NE(message_of(r).find("sizes[0].d_max must be >= d_min"), std::string::npos);
  r = paper_request(0.4);
  r.sizes.push_back({1e-6, 2e-6, 0});
  EXPECT_NE(message_of(r).find("sizes[1].weight must be > 0"), std::string::npos);
  r = paper_request(0.4);
  r.sizes.clear();
  EXPECT_NE(message_of(r).find("sizes"), std::string::npos);
  // A disk wider than the bed cannot be deposited between the walls.
  r = paper_request(0.4, 2);
  r.sizes = {{0.1e-6, 0.2e-6, 100}, {5e-6, 5e-6, 1}};
  EXPECT_NE(message_of(r).find("particles_across must be at least"), std::string::npos);
}

// Exact porosity of a packing, recomputed independently of generate_packing's bookkeeping.
double recomputed_porosity(const Packing& p) {
  return 1 - mesoshock::disk_union_area(p.disks, p.width, p.height) / (p.width * p.height);
}

class PorosityTarget : public ::testing::TestWithParam<double> {};

TEST_P(PorosityTarget, AchievedWithinHalfAPercent) {
  const double phi = GetParam();
  const Packing p = mesoshock::generate_packing(paper_request(phi));
  // The spec's tolerance is 0.005; bisection on an exact area gets far closer.
  EXPECT_NEAR(p.achieved_porosity, phi, 0.005);
  EXPECT_NEAR(p.achieved_porosity, phi, 1e-6);
  // The reported value is the exact porosity of the returned disks (union area, 1e-9: rounding).
  EXPECT_NEAR(recomputed_porosity(p), p.achieved_porosity, 1e-9);
  EXPECT_FALSE(p.solid_bed);
}

INSTANTIATE_TEST_SUITE_P(PaperAndRange, PorosityTarget,
                         ::testing::Values(0.02, 0.1, 0.18, 0.19, 0.4, 0.6, 0.7));

TEST(Packing, PseudoGravityPacksToAboutEightyPercent) {
  // Section 3.1: "typically packs the particles to a density of approximately 80%". Averaged over
  // a wide bed and a few seeds, the sequential deposition of near-equal disks gives 0.78-0.84
  // (the floor layer, the side walls and the clipped top lower it slightly); 0.04 around 0.8
  // checks the algorithm, with either kind of sides.
  for (mesoshock::BedSides sides : {mesoshock::BedSides::kWalls, mesoshock::BedSides::kCut}) {
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed)
      sum += mesoshock::generate_packing(paper_request(0.4, 20, 10, seed, sides)).packing_porosity;
    EXPECT_NEAR(1 - sum / 4, 0.80, 0.04);
  }
}

// The checks every bed passes, walls or cut: drawn diameters, mean, S, size, count, no overlap
// at S > 1, nothing above the top.
void expect_bed_geometry(const Packing& p) {
  // Final diameters are the drawn ones (the paper keeps the original size distribution).
  for (const Disk& d : p.disks) {
    EXPECT_GE(2 * d.r, 0.74e-6);
    EXPECT_LE(2 * d.r, 0.88e-6);
  }
  // Mean of ~50 draws from U[0.74, 0.88]: sd of the mean 0.04/sqrt(50) = 0.006 um; 0.02 = 3 sd.
  EXPECT_NEAR(p.mean_diameter, 0.81e-6, 0.02e-6);
  // Porosity 0.4 from a ~0.2 packing: S^2 ~ (1 - 0.2) / (1 - 0.4), the area scaling of shrunk
  // disks; clipping at the edges makes it inexact, 3% covers that.
  const double s_expected = std::sqrt((1 - p.packing_porosity) / (1 - p.achieved_porosity));
  EXPECT_GT(p.scale_factor, 1.0);
  EXPECT_NEAR(p.scale_factor, s_expected, 0.03 * s_expected);
  // Bed = S times (across x along) expected mean diameters, exactly by construction.
  EXPECT_NEAR(p.width, p.scale_factor * 10 * 0.81e-6, 1e-18);
  EXPECT_NEAR(p.height, p.scale_factor * 5 * 0.81e-6, 1e-18);
  // About across * along particles: 80% area fraction of the unscaled bed holds 1.0 times that
  // many disks, plus the clipped top row and, cut, the disks clipped by the two sides (about
  // along each); 0.8-1.6 allows for the random edges.
  const double n = static_cast<double>(p.disks.size());
  EXPECT_GT(n, 0.8 * 50);
  EXPECT_LT(n, 1.6 * 50);
  // With S > 1 the disks are disjoint (1e-9 d: rounding of the contact positions); every disk
  // reaches into the bed and none lies entirely above it.
  for (size_t a = 0; a < p.disks.size(); ++a) {
    const Disk& da = p.disks[a];
    EXPECT_GT(da.x + da.r, 0.0);
    EXPECT_LT(da.x - da.r, p.width);
    EXPECT_GE(da.y - da.r, -1e-15);
    EXPECT_LT(da.y - da.r, p.height);
    for (size_t b = a + 1; b < p.disks.size(); ++b) {
      const Disk& db = p.disks[b];
      EXPECT_GE(std::hypot(da.x - db.x, da.y - db.y), da.r + db.r - 1e-9 * p.mean_diameter);
    }
  }
}

TEST(Packing, GeometryOfTheBedBetweenWalls) {
  const Packing p = mesoshock::generate_packing(paper_request(0.4));
  expect_bed_geometry(p);
  for (const Disk& d : p.disks) {  // inside the side walls
    EXPECT_GE(d.x - d.r, -1e-15);
    EXPECT_LE(d.x + d.r, p.width + 1e-15);
  }
}

TEST(Packing, GeometryOfTheBedCutFromAWiderDeposition) {
  const Packing p =
      mesoshock::generate_packing(paper_request(0.4, 10, 5, 1, mesoshock::BedSides::kCut));
  expect_bed_geometry(p);
  int crossing_left = 0, crossing_right = 0;
  for (const Disk& d : p.disks) {
    crossing_left += d.x - d.r < 0;
    crossing_right += d.x + d.r > p.width;
  }
  // Cut from the bulk, disks cross both sides (about one per diameter of height: 5 each).
  EXPECT_GT(crossing_left, 1);
  EXPECT_GT(crossing_right, 1);
}

// Porosity of the band x in [x0, x1] of the bed, from volume fractions on a grid of d/16 cells
// with 8 x 8 samples per cell (sampling error well below 0.001 of the band's area).
double band_porosity(const Packing& p, double x0, double x1) {
  const double h = p.mean_diameter / 16;
  const int nx = static_cast<int>(std::lround((x1 - x0) / h));
  const int ny = static_cast<int>(std::lround(p.height / h));
  const double dx = (x1 - x0) / nx, dy = p.height / ny;
  const mesoshock::SlotFractions f = mesoshock::rasterise(p, nx, ny, x0, 0.0, dx, dy, 8);
  double solid = 0;
  for (float v : f.vf) solid += v;
  return 1.0 - solid / (static_cast<double>(nx) * ny);
}

// Mean over seeds 1-4 and both sides of (porosity of the outermost diameter-wide band - bed's).
double side_band_excess(mesoshock::BedSides sides) {
  double excess = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Packing p = mesoshock::generate_packing(paper_request(0.19, 10, 5, seed, sides));
    const double d = p.mean_diameter;
    excess +=
        band_porosity(p, 0, d) + band_porosity(p, p.width - d, p.width) - 2 * p.achieved_porosity;
  }
  return excess / 8;
}

TEST(Packing, CutSidesHaveNoWallLayer) {
  // Disks deposited against a flat side wall stack into an ordered layer with large pores, which
  // the side symmetry planes mirror into channels. A cut bed's outermost diameter-wide bands
  // must be as porous as the bed: one band holds ~6 particles and its porosity scatters with
  // sd ~0.035 from seed to seed, so the mean of 8 bands has sd ~0.012; 0.04 is about 3 sd
  // (measured -0.006). Between walls the same bands are 0.136 more porous (single bands
  // 0.24-0.40 against the bed's 0.19): more than 0.08 says the option changes what it claims to.
  EXPECT_NEAR(side_band_excess(mesoshock::BedSides::kCut), 0.0, 0.04);
  EXPECT_GT(side_band_excess(mesoshock::BedSides::kWalls), 0.08);
}

TEST(Packing, NoSliversAtTheClippedEdges) {
  // A disk clipped to a sliver thinner than a cell is a speck whose fate in the solver turns on
  // round-off (one broke the 100x scale invariance of a quasistatic cut-bed run by 2-5%). Every
  // disk must reach a quarter of its radius into the bed; the packing ensures it at the final S,
  // so only rounding (1e-9 r) is allowed. Seeds 1-40: with slivers chosen once, at the first S,
  // seeds 7 and 10 between walls and 16, 26 and 34 cut kept disks 4e-5 to 1e-3 r deep that had
  // come in when S was found again.
  for (mesoshock::BedSides sides : {mesoshock::BedSides::kWalls, mesoshock::BedSides::kCut})
    for (double phi : {0.05, 0.19, 0.25, 0.4, 0.7})
      for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        const Packing p = mesoshock::generate_packing(paper_request(phi, 10, 5, seed, sides));
        for (const Disk& d : p.disks) {
          const double depth = std::min({d.x + d.r, p.width - (d.x - d.r), p.height - (d.y - d.r)});
          ASSERT_GE(depth, (0.25 - 1e-9) * d.r) << "phi " << phi << " seed " << seed;
        }
      }
}

TEST(Packing, EveryDiskRestsOnSupportsBeforeRescaling) {
  // Undo the magnification by S to get the deposited packing. Between walls, a deposited disk
  // is at rest on the floor, or on two supports (earlier disks or a side wall) within rounding
  // of contact distance; the supports can be above its centre when it is wedged sideways.
  const Packing p = mesoshock::generate_packing(paper_request(0.4));
  const double s = p.scale_factor, w0 = p.width / s, tol = 1e-9 * p.mean_diameter;
  for (size_t a = 0; a < p.disks.size(); ++a) {
    const Disk& d = p.disks[a];
    const double x = d.x / s, y = d.y / s;
    if (std::abs(y - d.r) < tol) continue;  // on the floor
    int supports = (std::abs(x - d.r) < tol) + (std::abs(x - (w0 - d.r)) < tol);
    for (size_t b = 0; b < p.disks.size(); ++b) {
      const Disk& o = p.disks[b];
      if (b < a && std::abs(std::hypot(x - o.x / s, y - o.y / s) - d.r - o.r) < tol) ++supports;
    }
    EXPECT_GE(supports, 2) << "disk " << a;
  }
  // Asking for the packing's own porosity leaves the packing nearly as deposited: S = 1 to
  // within what the slivers dropped at the clipped top change. Each is under 7.2% of a disk
  // (a quarter radius deep), about 0.1% of this bed's area, and moves S by about half that;
  // 0.005 allows four of them.
  const Packing q = mesoshock::generate_packing(paper_request(p.packing_porosity));
  EXPECT_NEAR(q.scale_factor, 1.0, 0.005);
}

TEST(Packing, ColouringSeparatesNeighboursWithFewSlots) {
  for (double phi : {0.19, 0.4, 0.6}) {
    const Packing p = mesoshock::generate_packing(paper_request(phi));
    const double gap = 0.05 * p.mean_diameter;  // the default contact_gap
    const double s = p.scale_factor;
    // Neighbours: closer than the gap in the final bed or in the deposited packing (centres / S).
    auto gap_between = [&](const Disk& a, const Disk& b) {
      const double dist = std::hypot(a.x - b.x, a.y - b.y);
      return std::min(dist, dist / s) - a.r - b.r;
    };
    for (size_t a = 0; a < p.disks.size(); ++a) {
      const Disk& da = p.disks[a];
      EXPECT_GE(da.slot, 0);
      EXPECT_LT(da.slot, p.n_slots);
      for (size_t b = a + 1; b < p.disks.size(); ++b) {
        const Disk& db = p.disks[b];
        if (gap_between(da, db) < gap) {
          EXPECT_NE(da.slot, db.slot) << a << " " << b << " phi " << phi;
        }
      }
    }
    // Contact graphs of disks are (nearly) planar: 4 colours exist, DSatur finds 4-5; 6 = spec.
    EXPECT_LE(p.n_slots, 6) << "phi " << phi;
    EXPECT_GE(p.n_slots, 3) << "phi " << phi;  // a packed bed has touching triples
  }
}

TEST(Packing, SameSeedSameBitsOtherSeedOtherPacking) {
  const Packing a = mesoshock::generate_packing(paper_request(0.4, 10, 5, 42));
  const Packing b = mesoshock::generate_packing(paper_request(0.4, 10, 5, 42));
  const Packing c = mesoshock::generate_packing(paper_request(0.4, 10, 5, 43));
  ASSERT_EQ(a.disks.size(), b.disks.size());
  for (size_t k = 0; k < a.disks.size(); ++k) {
    EXPECT_EQ(std::memcmp(&a.disks[k].x, &b.disks[k].x, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.disks[k].y, &b.disks[k].y, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.disks[k].r, &b.disks[k].r, sizeof(double)), 0);
    EXPECT_EQ(a.disks[k].slot, b.disks[k].slot);
  }
  EXPECT_EQ(std::memcmp(&a.scale_factor, &b.scale_factor, sizeof(double)), 0);
  bool differs = a.disks.size() != c.disks.size();
  for (size_t k = 0; !differs && k < a.disks.size(); ++k) differs = a.disks[k].x != c.disks[k].x;
  EXPECT_TRUE(differs);
}

TEST(Packing, MixtureDrawsIntervalsByWeight) {
  PackingRequest r = paper_request(0.4, 30, 20);
  r.sizes = {{0.5e-6, 0.6e-6, 3.0}, {0.9e-6, 1.0e-6, 1.0}};
  const Packing p = mesoshock::generate_packing(r);
  int small = 0;
  for (const Disk& d : p.disks) {
    const double dd = 2 * d.r;
    const bool in_small = dd >= 0.5e-6 && dd <= 0.6e-6, in_large = dd >= 0.9e-6 && dd <= 1.0e-6;
    EXPECT_TRUE(in_small || in_large) << dd;
    small += in_small;
  }
  // Weight 3:1 gives 75% small disks by count; with ~900 disks the binomial sd is 1.4%, and
  // trimming the top row changes little: 5% band.
  EXPECT_NEAR(static_cast<double>(small) / p.disks.size(), 0.75, 0.05);
  EXPECT_NEAR(p.achieved_porosity, 0.4, 1e-6);
}

TEST(Packing, SolidBedForZeroPorosity) {
  const Packing p = mesoshock::generate_packing(paper_request(0.0));
  EXPECT_TRUE(p.solid_bed);
  EXPECT_TRUE(p.disks.empty());
  EXPECT_EQ(p.n_slots, 1);
  EXPECT_EQ(p.achieved_porosity, 0.0);
  EXPECT_NEAR(p.width, 10 * 0.81e-6, 1e-18);  // across x expected mean diameter, S = 1
  EXPECT_NEAR(p.height, 5 * 0.81e-6, 1e-18);
}

TEST(Packing, ThousandParticlesWellUnderASecond) {
  const auto t0 = std::chrono::steady_clock::now();
  const Packing p = mesoshock::generate_packing(paper_request(0.4, 40, 25));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(p.disks.size(), 800u);  // ~1000 particles requested
  EXPECT_LT(s, 1.0);                // spec: N ~ 1000 well under a second
}

}  // namespace
