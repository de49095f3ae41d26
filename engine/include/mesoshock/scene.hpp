#pragma once
// Powder scene generation, section 3.1 of the seed paper: Monte Carlo diameters, pseudo-gravity
// packing of disks, rescaling of diameters by 1/S to the requested porosity, colouring of
// touching particles into as few material slots as needed, rasterisation to volume fractions.
// All lengths in metres.
#include <cstdint>
#include <vector>

namespace mesoshock {

// Diameters uniform on [d_min, d_max]; a mixture is several intervals chosen with weights.
struct SizeInterval {
  double d_min = 0, d_max = 0;  // m
  double weight = 1.0;
};

// How the bed's sides are made (both are symmetry planes in the solver).
// kWalls: the bed is the deposition box; disks fall between two flat side walls, as in a
//   pseudo-gravity box, and the ones against a wall stack into an ordered layer with larger
//   pores (at porosity 0.19 its diameter-wide bands are 0.136 more porous than the bed).
// kCut: the bed is cut from the middle of a deposition two largest diameters wider on each
//   side, so its sides are bulk packing and disks crossing them are clipped.
enum class BedSides { kWalls, kCut };

struct PackingRequest {
  std::vector<SizeInterval> sizes;
  double porosity = 0.4;      // requested 2D porosity of the bed, 0 <= phi <= 0.7
  int particles_across = 10;  // across the shock direction (x)
  int particles_along = 5;    // along the shock direction (y): "short" 5, "long" 11
  std::uint64_t seed = 1;
  // Contact tolerance for colouring: disks closer than this gap (m) get different slots.
  // 0 means: 5% of the mean diameter. The gap is taken as the smaller of the final one and the
  // one in the deposited packing before the 1/S rescale, so disks that touched when deposited
  // (and collide first under compaction) never share a slot even where the rescale opened them.
  double contact_gap = 0;
  BedSides sides = BedSides::kWalls;
};

struct Disk {
  double x = 0, y = 0;  // centre, m (y along the shock direction, bed starts at y = 0)
  double r = 0;         // radius after the 1/S rescaling, m
  int slot = 0;         // colour: touching disks never share a slot
};

struct Packing {
  double width = 0;   // bed width in x, m (side boundaries are symmetry planes)
  double height = 0;  // bed height in y, m; disks are clipped to [0,width] x [0,height]
  std::vector<Disk> disks;
  double mean_diameter = 0;      // mean of the drawn (rescaled) diameters, m
  double scale_factor = 1;       // S of section 3.1 (packing diameters / final diameters)
  double achieved_porosity = 0;  // exact, from disk-rectangle intersection areas
  int n_slots = 0;               // colours used
  // Porosity 0 exactly: a fully dense block [0,width] x [0,height] with no disks (a finite set
  // of disks cannot tile a rectangle). rasterise() fills it with slot 0; n_slots is 1.
  bool solid_bed = false;
  double packing_porosity = 0;  // of the deposited packing (S = 1) in the bed, all disks
};

// Throws std::invalid_argument naming the field for an impossible request.
// Same request and seed give the same packing bit for bit.
// Choices (details in src/scene/packing.cpp):
// - Bed W0 = particles_across * E[d] by H0 = particles_along * E[d], E[d] the expected
//   diameter of the distribution: the deposition box itself (BedSides::kWalls), or a window cut
//   from the middle of a box two largest diameters wider on each side (BedSides::kCut). Disks
//   are deposited until every column of width E[d] has a disk centre above H0 + E[d], so the
//   packing below H0 is complete; disks wholly outside the bed are dropped, disks crossing its
//   top (or, cut, its sides) are clipped by it, and disks that would reach less than a quarter
//   radius into it are dropped. The floor (the piston face) is a wall.
// - The final disks have exactly the drawn diameters; the bed is the packing magnified by S
//   (width S W0, height S H0), the same geometry as packing S d and shrinking by 1/S.
// - Porosity above the packing's own (~0.2): S > 1, disjoint disks, exact clipped areas.
//   Below it (the paper's 0.18 and 0.19 are there): S < 1, disks overlap like sintered necks and
//   the porosity is the exact union area. Porosity 0 exactly: solid_bed, no disks.
Packing generate_packing(const PackingRequest& req);

// Volume fractions of each slot on a uniform grid: cell (i, j) spans
// [x0 + i dx, x0 + (i+1) dx] x [y0 + j dy, y0 + (j+1) dy]. Each cell is sampled with
// subsamples x subsamples points (exact area would be the limit); values in [0, 1] and the sum
// over slots <= 1 (the rest is void). Material exists only inside the bed [0,width] x [0,height]
// (as the porosity counts it); where disks overlap (S < 1) a point belongs to the disk of largest
// power r^2 - |p - c|^2. Cells wholly inside one disk and the bed are exactly 1.
struct SlotFractions {
  int nx = 0, ny = 0, n_slots = 0;
  std::vector<float> vf;  // index (slot * ny + j) * nx + i
  float at(int slot, int i, int j) const {
    return vf[(static_cast<size_t>(slot) * ny + j) * nx + i];
  }
};
SlotFractions rasterise(const Packing& p, int nx, int ny, double x0, double y0, double dx,
                        double dy, int subsamples = 8);

// Exact area of the disk (cx, cy, r) inside the rectangle [x0, x1] x [y0, y1].
double disk_rectangle_area(double cx, double cy, double r, double x0, double y0, double x1,
                           double y1);
// Exact area of the union of the disks inside [0, width] x [0, height] (Green's theorem over the
// boundary arcs; overlapping disks are counted once).
double disk_union_area(const std::vector<Disk>& disks, double width, double height);

}  // namespace mesoshock
