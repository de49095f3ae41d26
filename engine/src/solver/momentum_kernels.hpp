#pragma once
// The kernels of one momentum remap sweep (remap_momentum.cpp calls them in this order, row by
// row, from its parallel loops): nodal momentum moves on the dual mesh, whose cells are
// centred on the nodes, with the mass fluxes of the material sweep.
//   momentum_flux.cpp    each node's dual mass, the dual mass fluxes between neighbouring
//                        nodes, and the limited face velocities they carry;
//   momentum_update.cpp  each node's new velocity and the kinetic energy the update loses.
#include <cstddef>

#include "mesoshock/boundary.hpp"
#include "solver/grid.hpp"

namespace mesoshock::solver {

// kAlongX: the sweep's direction, fixed at compile time so that the index arithmetic folds.
//
// One momentum sweep's arrays, as plain pointers to the start of the mesh arrays: the node
// arrays (index Grid::n) and the cell arrays of the material sweep (index Grid::c).
struct MomentumArrays {
  Grid grid;
  std::ptrdiff_t off;       // index offset of the next node along the sweep: 1, or the row stride
  const double* mflux;      // mass through each cell's low face along the sweep (mfx or mfy)
  const double* mass_post;  // cell masses after the material sweep
  const double *u, *v;      // the velocity before the sweep
  double* mass4;            // four times each node's dual mass after the sweep
  double* dual_flux;        // dual-mesh mass flux from each node to the next along the sweep
  double *face_u, *face_v;  // the limited face values of u and v that the dual fluxes carry
  double *u_new, *v_new;    // the velocity after the sweep
  double* ke_loss;          // the kinetic energy lost per unit of the four cells' mass (J/kg)
};

// The mesh edges as the dual fluxes see them (edge_face_flux).
struct MomentumEdges {
  Boundary left, right, bottom, top;
  int j_end;  // rows [0, j_end) were advanced; the top is reached when j_end == ny
};

// mass4 of the nodes [i_lo, i_hi) of node row j.
void node_mass4_row(const MomentumArrays& ma, int j, int i_lo, int i_hi);

// The dual fluxes of the nodes [i_lo, i_hi) of node row j. direct: the interior nodes read
// their four faces directly (a fast path; off, every node takes the edge rules' general form).
template <bool kAlongX>
void dual_flux_row(const MomentumArrays& ma, const MomentumEdges& edges, int j, int i_lo, int i_hi,
                   bool direct);

// face_u, face_v of the nodes [i_lo, i_hi) of node row j: van Leer's monotone face values.
template <bool kAlongX>
void face_velocity_row(const MomentumArrays& ma, int j, int i_lo, int i_hi);

// What holds a node's velocity: below m_floor of dual mass (times four) it carries none;
// below m_light its velocity stays within its neighbours' range.
struct NodeMassLimits {
  double m_floor, m_light;
};

// The new velocity and kinetic-energy loss of the nodes i in [0, nx] of node row j. A
// symmetry plane holds v on the whole row (v_held) and u at an end node (u_held_lo, u_held_hi).
template <bool kAlongX>
void update_node_row(const MomentumArrays& ma, int j, NodeMassLimits limits, bool v_held,
                     bool u_held_lo, bool u_held_hi);

}  // namespace mesoshock::solver
