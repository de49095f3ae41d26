#pragma once
// Internal pieces of scene generation, split by stage: deposition (pseudo-gravity packing),
// colouring (material slots). generate_packing() in packing.cpp strings them together.
#include <algorithm>
#include <vector>

#include "mesoshock/scene.hpp"
#include "scene/rng.hpp"

namespace mesoshock::scene {

// The growing packing: drops one disk at a time and finds where it comes to rest.
class Deposition {
 public:
  Deposition(double width, double max_radius, double length_scale);
  // Drops a disk of radius r at abscissa x (clamped to [r, width - r]) and places it.
  void drop(double x, double r);
  const std::vector<Disk>& disks() const { return disks_; }
  // Lowest, over columns of the given width, of the highest disk centre in the column
  // (0 while some column is empty): below it the packing cannot change any more.
  double complete_height(double column) const;

 private:
  struct Landing {
    double y;
    int on;  // disk index, -1 for the floor
  };
  Landing fall(double x, double y_from, double r, int exclude) const;
  void candidates(double x, int reach, std::vector<int>& out) const;
  int bucket_of(double x) const;

  double width_, bucket_width_, eps_;
  std::vector<Disk> disks_;
  std::vector<std::vector<int>> buckets_;  // disks by x column, for local contact queries
  mutable std::vector<int> scratch_;
};

// Sequential pseudo-gravity deposition of disks into the box 0 <= x <= width, y >= 0 (the floor
// is the piston face, the side walls are the symmetry planes). `draw_radius()` gives the next
// radius, dropped at a uniform random abscissa; dropping stops once the packing is complete up to
// `complete_height` (see Deposition::complete_height) or after `max_disks`.
template <class DrawRadius>
std::vector<Disk> deposit_disks(double width, double complete_height, double column, int max_disks,
                                double max_radius, double length_scale, Rng& rng,
                                DrawRadius&& draw_radius) {
  Deposition dep(width, max_radius, length_scale);
  const int per_check = std::max(1, static_cast<int>(width / column));
  for (int n = 0; n < max_disks; ++n) {
    const double r = draw_radius();
    dep.drop(rng.uniform(r, width - r), r);
    if ((n + 1) % per_check == 0 && dep.complete_height(column) >= complete_height) break;
  }
  return dep.disks();
}

// DSatur greedy colouring of the contact graph. Disks are neighbours when their surfaces are
// closer than `gap` in the final bed or in the deposited packing: the 1/S rescale opens every
// contact of the packing by (S - 1)(r_i + r_j), more than the default 5% gap already at porosity
// 0.3, yet those are the particles that collide first when the shock closes the pores. In the
// final frame the deposited centres are the final ones divided by S, radii unchanged.
// Writes Disk::slot and returns the number of slots used.
int colour_disks(std::vector<Disk>& disks, double gap, double scale_factor);

}  // namespace mesoshock::scene
