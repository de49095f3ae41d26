// Volume fractions of the material slots on the Eulerian mesh. Only the cells under each disk's
// bounding box are visited: a per-cell list of the disks reaching into it is built first (CSR),
// then each cell is either exactly full (inside one disk and the bed) or point-sampled. Material
// exists only inside the bed rectangle [0, width] x [0, height], the same clipping the porosity
// of generate_packing() uses. Where disks overlap (S < 1) a sample point belongs to the disk of
// largest power r^2 - |p - c|^2, which splits a sintered neck along the radical line through the
// two intersection points, so fractions never sum above 1.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mesoshock/scene.hpp"

namespace mesoshock {
namespace {

int cell_floor(double v, int n) {
  return std::clamp(static_cast<int>(std::floor(v)), 0, n - 1);
}

}  // namespace

SlotFractions rasterise(const Packing& p, int nx, int ny, double x0, double y0, double dx,
                        double dy, int subsamples) {
  if (nx <= 0 || ny <= 0)
    throw std::invalid_argument("rasterise: nx and ny must be > 0 (got " + std::to_string(nx) +
                                ", " + std::to_string(ny) + ")");
  if (!(dx > 0) || !(dy > 0)) throw std::invalid_argument("rasterise: dx and dy must be > 0");
  if (subsamples < 1)
    throw std::invalid_argument("rasterise: subsamples must be >= 1 (got " +
                                std::to_string(subsamples) + ")");

  SlotFractions out;
  out.nx = nx;
  out.ny = ny;
  out.n_slots = p.solid_bed ? 1 : p.n_slots;
  const size_t ncell = static_cast<size_t>(nx) * ny;
  out.vf.assign(static_cast<size_t>(out.n_slots) * ncell, 0.0f);
  const double W = p.width, H = p.height;

  if (p.solid_bed) {
    // Exact overlap of each cell with the solid block.
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double cx0 = x0 + i * dx, cy0 = y0 + j * dy;
        const double ox = std::max(0.0, std::min(cx0 + dx, W) - std::max(cx0, 0.0));
        const double oy = std::max(0.0, std::min(cy0 + dy, H) - std::max(cy0, 0.0));
        out.vf[static_cast<size_t>(j) * nx + i] = static_cast<float>(ox * oy / (dx * dy));
      }
    return out;
  }

  // Cell range covered by a disk's bounding box clipped to the bed.
  struct Range {
    int i0, i1, j0, j1;
  };
  auto range_of = [&](const Disk& d, Range& r) {
    const double bx0 = std::max(d.x - d.r, 0.0), bx1 = std::min(d.x + d.r, W);
    const double by0 = std::max(d.y - d.r, 0.0), by1 = std::min(d.y + d.r, H);
    if (bx1 <= bx0 || by1 <= by0) return false;
    if (bx1 <= x0 || by1 <= y0 || bx0 >= x0 + nx * dx || by0 >= y0 + ny * dy) return false;
    r = {cell_floor((bx0 - x0) / dx, nx), cell_floor((bx1 - x0) / dx, nx),
         cell_floor((by0 - y0) / dy, ny), cell_floor((by1 - y0) / dy, ny)};
    return true;
  };
  // The disk reaches into the cell if the cell's nearest point to its centre is inside it.
  auto touches = [&](const Disk& d, int i, int j) {
    const double cx0 = x0 + i * dx, cy0 = y0 + j * dy;
    const double qx = std::clamp(d.x, cx0, cx0 + dx) - d.x;
    const double qy = std::clamp(d.y, cy0, cy0 + dy) - d.y;
    return qx * qx + qy * qy < d.r * d.r;
  };

  // CSR lists of disks per cell: count, prefix sum, fill.
  std::vector<int> start(ncell + 1, 0);
  Range r{};
  for (const Disk& d : p.disks) {
    if (!range_of(d, r)) continue;
    for (int j = r.j0; j <= r.j1; ++j)
      for (int i = r.i0; i <= r.i1; ++i)
        if (touches(d, i, j)) ++start[static_cast<size_t>(j) * nx + i + 1];
  }
  for (size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  std::vector<int> items(static_cast<size_t>(start[ncell]));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < p.disks.size(); ++k) {
      const Disk& d = p.disks[k];
      if (!range_of(d, r)) continue;
      for (int j = r.j0; j <= r.j1; ++j)
        for (int i = r.i0; i <= r.i1; ++i)
          if (touches(d, i, j))
            items[fill[static_cast<size_t>(j) * nx + i]++] = static_cast<int>(k);
    }
  }

  const int n = subsamples;
  const float n2 = static_cast<float>(n * n);  // count / n2 is exactly 1 for a full cell
  std::vector<int> count(static_cast<size_t>(out.n_slots), 0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t c = static_cast<size_t>(j) * nx + i;
      const int b = start[c], e = start[c + 1];
      if (b == e) continue;
      const double cx0 = x0 + i * dx, cy0 = y0 + j * dy;
      const bool in_bed = cx0 >= 0 && cx0 + dx <= W && cy0 >= 0 && cy0 + dy <= H;
      if (e - b == 1 && in_bed) {
        // Entirely inside the disk iff its farthest corner is.
        const Disk& d = p.disks[items[b]];
        const double fx = std::max(std::abs(cx0 - d.x), std::abs(cx0 + dx - d.x));
        const double fy = std::max(std::abs(cy0 - d.y), std::abs(cy0 + dy - d.y));
        if (fx * fx + fy * fy <= d.r * d.r) {
          out.vf[static_cast<size_t>(d.slot) * ncell + c] = 1.0f;
          continue;
        }
      }
      for (int q = b; q < e; ++q) count[p.disks[items[q]].slot] = 0;
      for (int sb = 0; sb < n; ++sb) {
        const double py = cy0 + (sb + 0.5) * dy / n;
        if (py < 0 || py > H) continue;
        for (int sa = 0; sa < n; ++sa) {
          const double px = cx0 + (sa + 0.5) * dx / n;
          if (px < 0 || px > W) continue;
          int owner = -1;
          double best = 0;
          for (int q = b; q < e; ++q) {
            const Disk& d = p.disks[items[q]];
            const double power = d.r * d.r - ((px - d.x) * (px - d.x) + (py - d.y) * (py - d.y));
            if (power > best) best = power, owner = d.slot;
          }
          if (owner >= 0) ++count[owner];
        }
      }
      for (int q = b; q < e; ++q) {
        const int s = p.disks[items[q]].slot;
        out.vf[static_cast<size_t>(s) * ncell + c] = static_cast<float>(count[s]) / n2;
      }
    }
  return out;
}

}  // namespace mesoshock
