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

struct PackingRequest {
  std::vector<SizeInterval> sizes;
  double porosity = 0.4;     // requested 2D porosity of the bed, 0 <= phi <= 0.7
  int particles_across = 10; // across the shock direction (x)
  int particles_along = 5;   // along the shock direction (y): "short" 5, "long" 11
  std::uint64_t seed = 1;
  // Contact tolerance for colouring: disks closer than this gap (m) get different slots.
  // 0 means: 5% of the mean diameter.
  double contact_gap = 0;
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
};

// Throws std::invalid_argument naming the field for an impossible request.
// Same request and seed give the same packing bit for bit.
Packing generate_packing(const PackingRequest& req);

// Volume fractions of each slot on a uniform grid: cell (i, j) spans
// [x0 + i dx, x0 + (i+1) dx] x [y0 + j dy, y0 + (j+1) dy]. Each cell is sampled with
// subsamples x subsamples points (exact area would be the limit); values in [0, 1] and the sum
// over slots <= 1 (the rest is void).
struct SlotFractions {
  int nx = 0, ny = 0, n_slots = 0;
  std::vector<float> vf;  // index (slot * ny + j) * nx + i
  float at(int slot, int i, int j) const { return vf[(static_cast<size_t>(slot) * ny + j) * nx + i]; }
};
SlotFractions rasterise(const Packing& p, int nx, int ny, double x0, double y0, double dx,
                        double dy, int subsamples = 8);

}  // namespace mesoshock
