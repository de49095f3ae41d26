// Pseudo-gravity packing of section 3.1: the classic sequential deposition algorithm (Visscher and
// Bolsterli 1972 for spheres, in 2D). Each disk falls straight down until it touches the floor or a
// placed disk, then rolls down over its support without friction until it rests on two supports
// that straddle its centre (two disks, or a disk and a side wall), or on the floor. Placed disks
// never move. Packs disks to ~80% area fraction, as the paper says.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "scene/scene_internal.hpp"

namespace mesoshock::scene {

Deposition::Deposition(double width, double max_radius, double length_scale)
    : width_(width),
      // A contact needs |dx| < r_i + r_j <= 2 max_radius: neighbours are in adjacent buckets.
      bucket_width_(2 * max_radius),
      eps_(1e-12 * length_scale),
      buckets_(static_cast<size_t>(width / (2 * max_radius)) + 1) {}

int Deposition::bucket_of(double x) const {
  const int b = static_cast<int>(x / bucket_width_);
  return std::clamp(b, 0, static_cast<int>(buckets_.size()) - 1);
}

void Deposition::candidates(double x, int reach, std::vector<int>& out) const {
  out.clear();
  const int b = bucket_of(x);
  const int b0 = std::max(0, b - reach);
  const int b1 = std::min(static_cast<int>(buckets_.size()) - 1, b + reach);
  for (int q = b0; q <= b1; ++q) out.insert(out.end(), buckets_[q].begin(), buckets_[q].end());
}

// Straight fall of a disk of radius r from height y_from at abscissa x: the first obstacle is the
// one with the highest contact height y_j + sqrt((r + r_j)^2 - dx^2) not above y_from.
Deposition::Landing Deposition::fall(double x, double y_from, double r, int exclude) const {
  Landing best{r, -1};  // the floor: centre at y = r
  candidates(x, 1, scratch_);
  for (int k : scratch_) {
    if (k == exclude) continue;
    const Disk& d = disks_[k];
    const double R = r + d.r, dx = x - d.x;
    if (std::abs(dx) >= R) continue;
    const double yc = d.y + std::sqrt(R * R - dx * dx);
    if (yc <= y_from + eps_ && yc > best.y) best = {yc, k};
  }
  return best;
}

void Deposition::drop(double x, double r) {
  x = std::clamp(x, r, width_ - r);
  Landing land = fall(x, std::numeric_limits<double>::infinity(), r, -1);
  double y = land.y;
  int pivot = land.on;
  int s = 0;  // rolling direction, +1 towards +x
  // Each roll either ends the drop or hands the disk to a lower support, so a few steps suffice;
  // the cap only guards against a numerical cycle (the disk then stays where it is, no overlap).
  for (int step = 0; step < 1000 && pivot >= 0; ++step) {
    const Disk& c = disks_[pivot];
    const double R = r + c.r;
    if (s == 0 || (x - c.x) * s < 0) s = (x >= c.x) ? 1 : -1;
    // Already against the side wall it would roll towards: held by the wall and the pivot.
    if ((s > 0 && x >= width_ - r - eps_) || (s < 0 && x <= r + eps_)) break;
    // Position on the rolling circle: P = C + R (s sin(phi), cos(phi)), phi from the vertical;
    // the disk rolls from phi0 down to the horizontal phi = pi/2.
    const double phi0 = std::atan2(s * (x - c.x), y - c.y);
    double phi_end = std::numbers::pi / 2;
    enum class Event { kFreeFall, kDisk, kFloor, kWall } event = Event::kFreeFall;
    int hit = -1;
    const double phi_eps = 1e-10;
    // Floor: y_c + R cos(phi) = r.
    const double cf = (r - c.y) / R;
    if (cf >= 0 && cf < 1) {
      const double phi = std::acos(cf);
      if (phi > phi0 + phi_eps && phi < phi_end) phi_end = phi, event = Event::kFloor;
    }
    // Side wall on the rolling side: x_c + s R sin(phi) = wall.
    const double wall = (s > 0) ? width_ - r : r;
    const double sw = s * (wall - c.x) / R;
    if (sw >= 0 && sw < 1) {
      const double phi = std::asin(sw);
      if (phi > phi0 + phi_eps && phi < phi_end) phi_end = phi, event = Event::kWall;
    }
    // Other disks: intersections of the rolling circle with the circle of radius r + r_k
    // around each disk k (the path can only reach disks within two buckets of the pivot).
    // A disk already in contact at the start (phi within phi_eps of phi0) stops the roll at once
    // if the roll moves into it, and is ignored if the roll moves away from it (the support it
    // came from). Without the first case a disk that lands on two supports at once, as every
    // disk of an equal-sized (crystal-like) packing does, would roll through the second one and
    // come to rest inside it; which of the two the straight fall reports is round-off.
    candidates(c.x, 2, scratch_);
    for (int k : scratch_) {
      if (k == pivot) continue;
      const Disk& o = disks_[k];
      const double Rk = r + o.r;
      const double dx = o.x - c.x, dy = o.y - c.y, d2 = dx * dx + dy * dy, d = std::sqrt(d2);
      if (d >= R + Rk || d <= std::abs(R - Rk)) continue;
      const double a = (d2 + R * R - Rk * Rk) / (2 * d);  // along the centre line
      const double h = std::sqrt(std::max(0.0, R * R - a * a));
      for (int sign : {-1, 1}) {
        const double px = a * dx / d + sign * h * (-dy) / d;
        const double py = a * dy / d + sign * h * dx / d;
        const double phi = std::atan2(s * px, py);
        if (!(phi > phi0 - phi_eps && phi < phi_end)) continue;
        // Direction of motion along the rolling circle at phi: d/dphi of (s sin, cos).
        const double tx = s * std::cos(phi), ty = -std::sin(phi);
        const bool approaching = (px - dx) * tx + (py - dy) * ty < 0;
        if (phi <= phi0 + phi_eps && !approaching) continue;
        phi_end = std::max(phi, phi0), event = Event::kDisk, hit = k;
      }
    }
    x = c.x + s * R * std::sin(phi_end);
    y = c.y + R * std::cos(phi_end);
    if (event == Event::kFloor || event == Event::kWall) break;  // stable on floor or wall + disk
    if (event == Event::kDisk) {
      const Disk& o = disks_[hit];
      // Supports on both sides of the centre: at rest. (When the new contact is slightly above
      // the centre the disk is wedged sideways; with a near-horizontal pair of contacts it could
      // in principle slip down between them, which we neglect: it stays, without overlap.)
      if ((x - c.x) * (x - o.x) <= 0) break;
      // Both on one side: the new contact is then below the centre, and rolling on over it moves
      // away from the old one (the approach that made the contact is the same condition).
      pivot = hit;
      continue;
    }
    // Rolled off the side of the pivot: fall again from there.
    x = std::clamp(x, r, width_ - r);
    const Landing next = fall(x, y, r, pivot);
    y = next.y;
    pivot = next.on;
  }
  disks_.push_back({x, y, r, 0});
  buckets_[bucket_of(x)].push_back(static_cast<int>(disks_.size()) - 1);
}

double Deposition::complete_height(double column) const {
  const int nc = std::max(1, static_cast<int>(std::lround(width_ / column)));
  const double cw = width_ / nc;
  std::vector<double> top(nc, 0.0);
  for (const Disk& d : disks_) {
    const int c = std::clamp(static_cast<int>(d.x / cw), 0, nc - 1);
    top[c] = std::max(top[c], d.y);
  }
  return *std::min_element(top.begin(), top.end());
}

}  // namespace mesoshock::scene
