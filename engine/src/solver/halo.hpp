#pragma once
// The halo: every ghost layer of the mesh (Grid::kGhost cells or nodes beyond each side) is
// filled here, for any list of cell and node fields, from the four sides' boundary conditions:
// a mirror image at a symmetry plane (eq 15), a zero-gradient copy at a transmitting side and at
// a driven (piston) side. The piston's prescription of the nodes it drives is a separate piece
// (hold_piston).
//
// The kernels see only filled ghost layers, never the boundary conditions that filled them: a
// mesh split among processes would replace this file's exchange by one that receives the ghost
// layers facing another process and fills the physical sides as here, the kernels untouched.
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "mesoshock/boundary.hpp"
#include "solver/grid.hpp"

namespace mesoshock::solver {

// Where a field lives: at cell centres (Grid::c) or at the nodes (Grid::n).
enum class Centring : std::uint8_t { kCell, kNode };

// How a field transforms under the mirror image at a symmetry plane: kEven keeps its sign (a
// density, the velocity component along the plane), kOdd flips it (the velocity component
// normal to the plane, a shear stress). An odd node field is zero on the plane itself.
enum class Parity : std::uint8_t { kEven, kOdd };

struct HaloField {
  std::vector<double>* values;
  Centring centring;
  Parity across_x = Parity::kEven;  // at the planes x = const (left and right sides)
  Parity across_y = Parity::kEven;  // at the planes y = const (bottom and top sides)
};

// The rows whose ghost layers an exchange fills. The solver advances only the rows a wave has
// reached (Solver::active_rows), so the side layers are filled for the interior rows
// [0, rows) (node fields: the node rows [-kGhost, rows + kGhost]), the bottom layers always,
// and the top ones only when `top` says the top side is reached.
struct HaloRows {
  int rows;
  bool top;
};

class Halo {
 public:
  Halo(const Grid& grid, Boundary left, Boundary right, Boundary bottom, Boundary top)
      : grid_(grid), left_(left), right_(right), bottom_(bottom), top_(top) {}

  // Fills the ghost layers of every field: first the side columns of the rows, then the bottom
  // and top rows whole (ghost columns included), so that the corners take the side values of
  // the rows they copy.
  void exchange(std::initializer_list<HaloField> fields, HaloRows rows) const;
  void exchange(const std::vector<HaloField>& fields, HaloRows rows) const;

  // A piston at the bottom (Boundary::kPiston) drives its nodes: node row 0 and the ghost rows
  // below it move with the piston, u = 0 and v = piston_velocity, whatever the exchange put
  // there. Nothing on any other bottom. Call after the exchange of u and v.
  void hold_piston(std::vector<double>& u, std::vector<double>& v, double piston_velocity) const;

 private:
  void exchange_one(const HaloField& field, HaloRows rows) const;
  void fill_cell_sides(std::vector<double>& f, Parity across_x, HaloRows rows) const;
  void fill_cell_rows(std::vector<double>& f, Parity across_y, HaloRows rows) const;
  void fill_node_sides(std::vector<double>& f, Parity across_x, HaloRows rows) const;
  void fill_node_rows(std::vector<double>& f, Parity across_y, HaloRows rows) const;

  Grid grid_;
  Boundary left_, right_, bottom_, top_;
};

}  // namespace mesoshock::solver
