// Exact areas of disks clipped to a rectangle: the porosity of section 3.1 is computed from these,
// never from a pixel count, so the bisection on S converges to the requested value.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "mesoshock/scene.hpp"

namespace mesoshock {
namespace {

// Primitive of sqrt(r^2 - u^2) on [-r, r].
double half_chord_primitive(double u, double r) {
  const double s = std::sqrt(std::max(0.0, r * r - u * u));
  return 0.5 * (u * s + r * r * std::asin(std::clamp(u / r, -1.0, 1.0)));
}

}  // namespace

// Integrates the vertical chord length of the disk, clipped to [y0, y1], over x in [x0, x1].
// Between the abscissae where the disk's upper or lower boundary crosses y0 or y1 the clipped chord
// is one of (y1 - y0), (y1 + h), (h - y0), 2h with h = sqrt(r^2 - u^2), all with closed primitives.
double disk_rectangle_area(double cx, double cy, double r, double x0, double y0, double x1,
                           double y1) {
  if (!(r > 0) || x1 <= x0 || y1 <= y0) return 0.0;
  // Work relative to the centre.
  const double a0 = std::max(x0 - cx, -r), a1 = std::min(x1 - cx, r);
  const double b0 = y0 - cy, b1 = y1 - cy;
  if (a1 <= a0 || b1 <= -r || b0 >= r) return 0.0;

  std::array<double, 8> br{};
  int nb = 0;
  br[nb++] = a0;
  br[nb++] = a1;
  for (double b : {b0, b1}) {
    if (std::abs(b) < r) {
      const double u = std::sqrt(r * r - b * b);
      for (double v : {-u, u})
        if (v > a0 && v < a1) br[nb++] = v;
    }
  }
  for (int k = 1; k < nb; ++k)  // insertion sort of at most 6 values
    for (int m = k; m > 0 && br[m - 1] > br[m]; --m) std::swap(br[m - 1], br[m]);

  double area = 0;
  for (int k = 0; k + 1 < nb; ++k) {
    const double u0 = br[k], u1 = br[k + 1];
    if (u1 <= u0) continue;
    const double um = 0.5 * (u0 + u1);
    const double hm = std::sqrt(std::max(0.0, r * r - um * um));
    const bool top_is_line = b1 < hm;      // chord top is y1, else the circle
    const bool bottom_is_line = b0 > -hm;  // chord bottom is y0, else the circle
    const double top = top_is_line ? b1 : hm, bottom = bottom_is_line ? b0 : -hm;
    if (top <= bottom) continue;  // the chord misses the band on this sub-interval
    const double h_int = half_chord_primitive(u1, r) - half_chord_primitive(u0, r);
    const double w = u1 - u0;
    area += (top_is_line ? b1 * w : h_int) - (bottom_is_line ? b0 * w : -h_int);
  }
  return area;
}

// Area of (union of disks) ∩ [0,W]x[0,H] by Green's theorem, A = ∮ x dy along the boundary,
// counter-clockwise. The boundary is made of circle arcs not inside any other disk and inside the
// rectangle, plus pieces of the rectangle's edges inside the union; of the edges only x = W
// contributes (x = 0 gives zero, horizontal edges have dy = 0). Exact up to rounding.
double disk_union_area(const std::vector<Disk>& disks, double width, double height) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const size_t n = disks.size();
  if (n == 0 || !(width > 0) || !(height > 0)) return 0.0;

  // Uniform bucket grid for neighbour queries: cell size = largest diameter.
  double rmax = 0;
  for (const Disk& d : disks) rmax = std::max(rmax, d.r);
  if (!(rmax > 0)) return 0.0;
  double xmin = disks[0].x, ymin = disks[0].y, xmax = xmin, ymax = ymin;
  for (const Disk& d : disks) {
    xmin = std::min(xmin, d.x), xmax = std::max(xmax, d.x);
    ymin = std::min(ymin, d.y), ymax = std::max(ymax, d.y);
  }
  const double cell = 2 * rmax;
  const int gx = static_cast<int>((xmax - xmin) / cell) + 1;
  const int gy = static_cast<int>((ymax - ymin) / cell) + 1;
  std::vector<int> start(static_cast<size_t>(gx) * gy + 1, 0), items(n);
  auto bucket = [&](const Disk& d) {
    const int i = std::min(gx - 1, static_cast<int>((d.x - xmin) / cell));
    const int j = std::min(gy - 1, static_cast<int>((d.y - ymin) / cell));
    return static_cast<size_t>(j) * gx + i;
  };
  for (const Disk& d : disks) ++start[bucket(d) + 1];
  for (size_t b = 0; b + 1 < start.size(); ++b) start[b + 1] += start[b];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < n; ++k) items[fill[bucket(disks[k])]++] = static_cast<int>(k);
  }
  auto neighbours = [&](size_t k, std::vector<int>& out) {
    out.clear();
    const Disk& d = disks[k];
    const int i0 = static_cast<int>((d.x - xmin) / cell),
              j0 = static_cast<int>((d.y - ymin) / cell);
    for (int j = std::max(0, j0 - 1); j <= std::min(gy - 1, j0 + 1); ++j)
      for (int i = std::max(0, i0 - 1); i <= std::min(gx - 1, i0 + 1); ++i) {
        const size_t b = static_cast<size_t>(j) * gx + i;
        for (int q = start[b]; q < start[b + 1]; ++q)
          if (static_cast<size_t>(items[q]) != k) out.push_back(items[q]);
      }
  };
  // Identical disks would each count the other's boundary as uncovered; keep the first only.
  auto duplicate_of_earlier = [&](size_t k, const std::vector<int>& nb) {
    for (int q : nb) {
      const Disk &a = disks[k], &b = disks[q];
      if (static_cast<size_t>(q) < k && a.x == b.x && a.y == b.y && a.r == b.r) return true;
    }
    return false;
  };
  // Strictly inside: a point on a coincident circle is not covered, hence the duplicate rule.
  auto inside_other = [&](double px, double py, const std::vector<int>& nb) {
    for (int q : nb) {
      const Disk& b = disks[q];
      const double dx = px - b.x, dy = py - b.y;
      if (dx * dx + dy * dy < b.r * b.r) return true;
    }
    return false;
  };

  double area = 0;
  std::vector<int> nb;
  std::vector<double> angles;
  for (size_t k = 0; k < n; ++k) {
    const Disk& c = disks[k];
    if (!(c.r > 0)) continue;
    // Skip disks that do not reach into the rectangle.
    const double qx = std::clamp(c.x, 0.0, width) - c.x, qy = std::clamp(c.y, 0.0, height) - c.y;
    if (qx * qx + qy * qy >= c.r * c.r) continue;
    neighbours(k, nb);
    if (duplicate_of_earlier(k, nb)) continue;
    angles.assign({0.0, two_pi});
    auto add = [&](double t) {
      t = std::fmod(t, two_pi);
      if (t < 0) t += two_pi;
      angles.push_back(t);
    };
    for (int q : nb) {
      const Disk& o = disks[q];
      const double dx = o.x - c.x, dy = o.y - c.y, d = std::hypot(dx, dy);
      if (d >= c.r + o.r || d <= std::abs(c.r - o.r)) continue;  // disjoint or nested
      const double base = std::atan2(dy, dx);
      const double half =
          std::acos(std::clamp((d * d + c.r * c.r - o.r * o.r) / (2 * d * c.r), -1.0, 1.0));
      add(base - half), add(base + half);
    }
    for (double X : {0.0, width})
      if (std::abs(X - c.x) < c.r) {
        const double t = std::acos((X - c.x) / c.r);
        add(t), add(-t);
      }
    for (double Y : {0.0, height})
      if (std::abs(Y - c.y) < c.r) {
        const double t = std::asin((Y - c.y) / c.r);
        add(t), add(std::numbers::pi - t);
      }
    std::sort(angles.begin(), angles.end());
    for (size_t a = 0; a + 1 < angles.size(); ++a) {
      const double t0 = angles[a], t1 = angles[a + 1];
      if (t1 <= t0) continue;
      const double tm = 0.5 * (t0 + t1);
      const double px = c.x + c.r * std::cos(tm), py = c.y + c.r * std::sin(tm);
      if (px <= 0 || px >= width || py <= 0 || py >= height) continue;
      if (inside_other(px, py, nb)) continue;
      // ∫ x dy with x = cx + r cos t, dy = r cos t dt.
      area += c.x * c.r * (std::sin(t1) - std::sin(t0)) +
              c.r * c.r * (0.5 * (t1 - t0) + 0.25 * (std::sin(2 * t1) - std::sin(2 * t0)));
    }
  }

  // Right edge x = W, traversed upwards: W times the length of {y : (W, y) in the union}.
  std::vector<double> ys = {0.0, height};
  std::vector<int> edge;
  for (size_t k = 0; k < n; ++k) {
    const Disk& c = disks[k];
    const double u = width - c.x;
    if (std::abs(u) < c.r) {
      edge.push_back(static_cast<int>(k));
      const double h = std::sqrt(c.r * c.r - u * u);
      for (double y : {c.y - h, c.y + h})
        if (y > 0 && y < height) ys.push_back(y);
    }
  }
  std::sort(ys.begin(), ys.end());
  double covered = 0;
  for (size_t a = 0; a + 1 < ys.size(); ++a) {
    const double ym = 0.5 * (ys[a] + ys[a + 1]);
    for (int q : edge) {
      const Disk& c = disks[q];
      const double dx = width - c.x, dy = ym - c.y;
      if (dx * dx + dy * dy < c.r * c.r) {
        covered += ys[a + 1] - ys[a];
        break;
      }
    }
  }
  return area + width * covered;
}

}  // namespace mesoshock
