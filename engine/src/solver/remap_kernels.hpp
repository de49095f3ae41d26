#pragma once
// The kernels of one remap sweep (remap.cpp calls them in this order, row by row, from its
// parallel loops), one per file:
//   remap_purity.cpp     which material fills each cell the sweep's stencils reach;
//   remap_face_flux.cpp  the volume, mass, energy, stress and plastic-strain fluxes through
//                        every face: Youngs' PLIC shares of the donor, van Leer's MUSCL values;
//   remap_face_runs.cpp  its fast path: runs of faces inside one material, as a vector loop;
//   remap_advect.cpp     the cells' new state from the fluxes, slivers removed, and its fast
//                        path for a row of one fluid.
// A kernel's arithmetic per face or cell is written once, in remap_cell.hpp; a fast path
// differs from the general loop only in the shape of its loop (Solver::set_fast_paths).
#include <cstddef>
#include <vector>

#include "solver/remap_arrays.hpp"

namespace mesoshock::solver {

// The pure_slot of the cells [i_lo, i_hi) of row j. kSlots: the slot count when fixed (the
// slot loops unroll), 0 for any.
template <std::size_t kSlots>
void mark_pure_cells(const SweepArrays& sw, int j, int i_lo, int i_hi);

// Per-thread scratch of face_fluxes_row.
struct FaceRowScratch {
  explicit FaceRowScratch(std::size_t nslot) : frac(nslot + 1), fvol(nslot + 1) {}
  std::vector<int> run_bounds;     // the row's runs of pure faces, as [start, end) pairs
  std::vector<double> frac, fvol;  // one face's PLIC shares and volumes, per slot and void
};

// The fluxes through the faces fi in [0, fi_end) of face row fj (the faces along x of cell row
// fj, or along y below cell row fj). runs: whether runs of pure faces take pure_run_fluxes.
template <std::size_t kSlots, bool kAlongX>
void face_fluxes_row(const SweepArrays& sw, int fj, int fi_end, bool runs, FaceRowScratch& scratch);

// The fluxes of slot m through the faces [f_lo, f_hi) of face row fj, whose four-cell stencils
// (donor, acceptor and upwind cell, for either sign of the flux) hold the slot alone: the
// general loop's pure-donor, smooth-stencil branch at every face, as a vector loop.
template <bool kStrength, bool kAlongX>
void pure_run_fluxes(const SweepArrays& sw, int fj, std::size_t m, int f_lo, int f_hi);

// The new state of the cells of row j from the sweep's fluxes; slivers removed, their mass and
// energy (kinetic energy at the node velocities u, v) added to removed_mass, removed_energy.
template <std::size_t kSlots, bool kAlongX>
void advect_cells_row(const SweepArrays& sw, int j, const double* u, const double* v,
                      double& removed_mass, double& removed_energy);

// advect_cells_row for a row of one fluid (slot 0, no strength) that fills every cell before
// and after the sweep with no sliver to remove, as vector loops through the row buffers
// vol_new, m_new, e_new (nx each). Returns false, having changed nothing, for a row that
// does not qualify.
template <bool kAlongX>
bool advect_single_fluid_row(const SweepArrays& sw, int j, double* vol_new, double* m_new,
                             double* e_new);

}  // namespace mesoshock::solver
