#pragma once
// Fixed Eulerian mesh of nx x ny rectangular cells with two ghost layers, nodes at cell
// corners (a staggered grid: nodal velocities, cell-centred thermodynamic state). Cell (i, j)
// spans [i dx, (i+1) dx] x [j dy, (j+1) dy]; node (i, j) is its bottom-left corner. j runs
// along the shock direction (y, away from the piston).
#include <cstddef>

namespace mesoshock::solver {

struct Grid {
  static constexpr int kGhost = 2;
  int nx = 0, ny = 0;
  double dx = 0, dy = 0;

  int cell_stride() const { return nx + 2 * kGhost; }
  int node_stride() const { return nx + 1 + 2 * kGhost; }
  std::size_t cell_count() const {
    return static_cast<std::size_t>(nx + 2 * kGhost) * (ny + 2 * kGhost);
  }
  std::size_t node_count() const {
    return static_cast<std::size_t>(nx + 1 + 2 * kGhost) * (ny + 1 + 2 * kGhost);
  }
  // i in [-2, nx+1], j in [-2, ny+1] for cells; i in [-2, nx+2] for nodes.
  std::size_t c(int i, int j) const {
    return static_cast<std::size_t>(j + kGhost) * cell_stride() + (i + kGhost);
  }
  std::size_t n(int i, int j) const {
    return static_cast<std::size_t>(j + kGhost) * node_stride() + (i + kGhost);
  }
  double cell_volume() const { return dx * dy; }  // per unit depth, m^2 (= m^3 per m)
  double x_centre(int i) const { return (i + 0.5) * dx; }
  double y_centre(int j) const { return (j + 0.5) * dy; }
};

}  // namespace mesoshock::solver
