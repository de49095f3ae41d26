// Exact disk-rectangle and disk-union areas against closed forms and brute-force quadrature.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "mesoshock/scene.hpp"

namespace {

using mesoshock::Disk;
using mesoshock::disk_rectangle_area;
using mesoshock::disk_union_area;
constexpr double kPi = std::numbers::pi;

// Reference by the midpoint rule on the vertical chord length: the integrand is continuous with
// sqrt end singularities, so n = 200000 strips are accurate to ~1e-8 r^2.
double chord_quadrature(double cx, double cy, double r, double x0, double y0, double x1,
                        double y1) {
  const int n = 200000;
  const double a = std::max(x0, cx - r), b = std::min(x1, cx + r);
  if (b <= a) return 0;
  const double h = (b - a) / n;
  double s = 0;
  for (int k = 0; k < n; ++k) {
    const double x = a + (k + 0.5) * h, u = x - cx;
    const double c = std::sqrt(std::max(0.0, r * r - u * u));
    s += std::max(0.0, std::min(y1, cy + c) - std::max(y0, cy - c));
  }
  return s * h;
}

TEST(DiskRectangleArea, ClosedForms) {
  const double r = 0.7;
  // Whole disk, half, quarter: exact to rounding (1e-14 relative).
  EXPECT_NEAR(disk_rectangle_area(1, 2, r, -5, -5, 5, 5), kPi * r * r, 1e-14);
  EXPECT_NEAR(disk_rectangle_area(1, 2, r, 1, -5, 5, 5), 0.5 * kPi * r * r, 1e-14);
  EXPECT_NEAR(disk_rectangle_area(1, 2, r, 1, 2, 9, 9), 0.25 * kPi * r * r, 1e-14);
  // Circular segment above y = cy + h: r^2 acos(h/r) - h sqrt(r^2 - h^2).
  const double h = 0.3;
  const double seg = r * r * std::acos(h / r) - h * std::sqrt(r * r - h * h);
  EXPECT_NEAR(disk_rectangle_area(1, 2, r, -5, 2 + h, 5, 5), seg, 1e-14);
  // Disjoint and degenerate rectangles give 0.
  EXPECT_EQ(disk_rectangle_area(1, 2, r, 3, 3, 4, 4), 0.0);
  EXPECT_EQ(disk_rectangle_area(1, 2, r, 1, 2, 1, 3), 0.0);
  // A rectangle inside the disk is its own area.
  EXPECT_NEAR(disk_rectangle_area(0, 0, 1, -0.3, -0.2, 0.4, 0.5), 0.7 * 0.7, 1e-15);
}

TEST(DiskRectangleArea, MatchesQuadratureForRandomRectangles) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int t = 0; t < 200; ++t) {
    double x0 = u(g), x1 = u(g), y0 = u(g), y1 = u(g);
    if (x1 < x0) std::swap(x0, x1);
    if (y1 < y0) std::swap(y0, y1);
    const double exact = disk_rectangle_area(0.1, -0.2, 1.0, x0, y0, x1, y1);
    // Quadrature error ~1e-8 (see above); 1e-7 leaves margin.
    EXPECT_NEAR(exact, chord_quadrature(0.1, -0.2, 1.0, x0, y0, x1, y1), 1e-7)
        << x0 << " " << y0 << " " << x1 << " " << y1;
  }
}

TEST(DiskUnionArea, TwoOverlappingDisksIsTwoDisksMinusLens) {
  const double r = 1, d = 1.2;
  // Lens of two equal circles at distance d: 2 r^2 acos(d / 2r) - (d / 2) sqrt(4 r^2 - d^2).
  const double lens = 2 * r * r * std::acos(d / (2 * r)) - 0.5 * d * std::sqrt(4 * r * r - d * d);
  const std::vector<Disk> disks = {{5, 5, r, 0}, {5 + d, 5, r, 1}};
  EXPECT_NEAR(disk_union_area(disks, 20, 20), 2 * kPi * r * r - lens, 1e-12);
}

TEST(DiskUnionArea, NestedAndDuplicateDisksCountOnce) {
  // A disk inside another adds nothing; an identical copy adds nothing (1e-12: rounding).
  EXPECT_NEAR(disk_union_area({{5, 5, 2, 0}, {5.5, 5, 1, 1}}, 20, 20), kPi * 4, 1e-12);
  EXPECT_NEAR(disk_union_area({{5, 5, 2, 0}, {5, 5, 2, 1}}, 20, 20), kPi * 4, 1e-12);
}

TEST(DiskUnionArea, DisjointDisksEqualSumOfClippedAreas) {
  // Non-overlapping disks on a jittered lattice, several cut by the rectangle's edges.
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1), rad(0.2, 0.45);
  std::vector<Disk> disks;
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < 6; ++i) disks.push_back({i + jitter(g), j + jitter(g), rad(g), 0});
  const double w = 4.7, h = 4.3;
  double sum = 0;
  for (const Disk& d : disks) sum += disk_rectangle_area(d.x, d.y, d.r, 0, 0, w, h);
  EXPECT_NEAR(disk_union_area(disks, w, h), sum, 1e-12 * w * h);  // both exact
}

TEST(DiskUnionArea, OverlappingClippedDisksMatchPixelCount) {
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> pos(-0.5, 5.5), rad(0.3, 0.9);
  std::vector<Disk> disks;
  for (int k = 0; k < 40; ++k) disks.push_back({pos(g), pos(g), rad(g), 0});
  const double w = 5, h = 5;
  const int n = 2000;  // midpoint pixel count: error ~ perimeter * pixel / n, ~1e-4 of the area
  long inside = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = (i + 0.5) * w / n, y = (j + 0.5) * h / n;
      for (const Disk& d : disks)
        if ((x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) < d.r * d.r) {
          ++inside;
          break;
        }
    }
  const double pixels = static_cast<double>(inside) / (static_cast<double>(n) * n) * w * h;
  EXPECT_NEAR(disk_union_area(disks, w, h), pixels, 1e-3 * w * h);
}

}  // namespace
