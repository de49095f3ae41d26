// The halo exchange of the solver's fields (halo.hpp). Cell fields mirror about the cell faces
// on the mesh edge (ghost cell -k images interior cell k - 1); node fields about the edge line of
// nodes itself (ghost node -k images node k), which an odd field holds at zero.
#include "solver/halo.hpp"

#include <algorithm>

namespace mesoshock::solver {
namespace {

// The value a ghost takes from its image: the same, or (an odd field across a symmetry plane)
// its negation.
double image(double x, bool flip) {
  return flip ? -x : x;
}

}  // namespace

void Halo::exchange(std::initializer_list<HaloField> fields, HaloRows rows) const {
  for (const HaloField& f : fields) exchange_one(f, rows);
}

void Halo::exchange(const std::vector<HaloField>& fields, HaloRows rows) const {
  for (const HaloField& f : fields) exchange_one(f, rows);
}

void Halo::exchange_one(const HaloField& field, HaloRows rows) const {
  // Sides first: the bottom and top rows then copy the side ghosts of the rows they image.
  if (field.centring == Centring::kCell) {
    fill_cell_sides(*field.values, field.across_x, rows);
    fill_cell_rows(*field.values, field.across_y, rows);
  } else {
    fill_node_sides(*field.values, field.across_x, rows);
    fill_node_rows(*field.values, field.across_y, rows);
  }
}

void Halo::fill_cell_sides(std::vector<double>& f, Parity across_x, HaloRows rows) const {
  const auto& g = grid_;
  const bool ls = left_ == Boundary::kSymmetry, rs = right_ == Boundary::kSymmetry;
  const bool odd = across_x == Parity::kOdd;
  for (int j = 0; j < rows.rows; ++j)
    for (int k = 1; k <= Grid::kGhost; ++k) {
      f[g.c(-k, j)] = image(f[g.c(ls ? k - 1 : 0, j)], ls && odd);
      f[g.c(g.nx - 1 + k, j)] = image(f[g.c(rs ? g.nx - k : g.nx - 1, j)], rs && odd);
    }
}

void Halo::fill_cell_rows(std::vector<double>& f, Parity across_y, HaloRows rows) const {
  const auto& g = grid_;
  const std::size_t n = static_cast<std::size_t>(g.cell_stride());
  // Ghost row dst takes source row src whole, ghost columns included.
  auto copy_row = [&](int dst, int src, bool mirror) {
    double* to = &f[g.c(-Grid::kGhost, dst)];
    const double* from = &f[g.c(-Grid::kGhost, src)];
    if (mirror && across_y == Parity::kOdd) {
      for (std::size_t k = 0; k < n; ++k) to[k] = -from[k];
    } else {
      std::copy(from, from + n, to);
    }
  };
  const bool bs = bottom_ == Boundary::kSymmetry, ts = top_ == Boundary::kSymmetry;
  for (int k = 1; k <= Grid::kGhost; ++k) {
    copy_row(-k, bs ? k - 1 : 0, bs);
    if (rows.top) copy_row(g.ny - 1 + k, ts ? g.ny - k : g.ny - 1, ts);
  }
}

void Halo::fill_node_sides(std::vector<double>& f, Parity across_x, HaloRows rows) const {
  const auto& g = grid_;
  const bool ls = left_ == Boundary::kSymmetry, rs = right_ == Boundary::kSymmetry;
  const bool odd = across_x == Parity::kOdd;
  const int j_last = std::min(rows.rows + Grid::kGhost, g.ny + Grid::kGhost);
  for (int j = -Grid::kGhost; j <= j_last; ++j) {
    // The left side whole, then the right (on a narrow mesh the right reads the left's nodes).
    if (ls && odd) f[g.n(0, j)] = 0;
    for (int k = 1; k <= Grid::kGhost; ++k)
      f[g.n(-k, j)] = ls ? image(f[g.n(k, j)], odd) : f[g.n(0, j)];
    if (rs && odd) f[g.n(g.nx, j)] = 0;
    for (int k = 1; k <= Grid::kGhost; ++k)
      f[g.n(g.nx + k, j)] = rs ? image(f[g.n(g.nx - k, j)], odd) : f[g.n(g.nx, j)];
  }
}

void Halo::fill_node_rows(std::vector<double>& f, Parity across_y, HaloRows rows) const {
  const auto& g = grid_;
  const bool bs = bottom_ == Boundary::kSymmetry, ts = top_ == Boundary::kSymmetry;
  const bool odd = across_y == Parity::kOdd;
  for (int i = -Grid::kGhost; i <= g.nx + Grid::kGhost; ++i) {
    if (bs && odd) f[g.n(i, 0)] = 0;
    for (int k = 1; k <= Grid::kGhost; ++k)
      f[g.n(i, -k)] = bs ? image(f[g.n(i, k)], odd) : f[g.n(i, 0)];
    if (!rows.top) continue;
    if (ts && odd) f[g.n(i, g.ny)] = 0;
    for (int k = 1; k <= Grid::kGhost; ++k)
      f[g.n(i, g.ny + k)] = ts ? image(f[g.n(i, g.ny - k)], odd) : f[g.n(i, g.ny)];
  }
}

void Halo::hold_piston(std::vector<double>& u, std::vector<double>& v,
                       double piston_velocity) const {
  if (bottom_ != Boundary::kPiston) return;
  const auto& g = grid_;
  for (int i = -Grid::kGhost; i <= g.nx + Grid::kGhost; ++i)
    for (int k = 0; k <= Grid::kGhost; ++k) {
      u[g.n(i, -k)] = 0;
      v[g.n(i, -k)] = piston_velocity;
    }
}

}  // namespace mesoshock::solver
