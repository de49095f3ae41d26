#pragma once
// What the remap's kernels see of the solver: plain pointers to the start of the mesh arrays
// they read and write (index Grid::c), gathered once per sweep. A kernel takes these views and
// a row (or a run of faces in it); it knows nothing of the solver's containers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/fields.hpp"
#include "solver/grid.hpp"

namespace mesoshock::solver {

// A cell a material fills to within this fraction counts as full of it: its face fluxes need no
// interface reconstruction, and a slope through it is a slope within the material.
inline constexpr double kPureFraction = 1.0 - 1e-9;

// One material slot: its state and its fluxes through the low face of each cell along the
// sweep. The strength fields are null for a slot without strength.
struct SlotArrays {
  double *vol, *rho, *e;
  double *sxx, *syy, *sxy, *szz, *eps;
  double *f_vol, *f_mass, *f_energy;
  double *f_sxx, *f_syy, *f_sxy, *f_szz, *f_eps;
  double rho0;  // reference density, kg/m^3
  bool strength;

  // The same arrays from cell `offset` on (a row's first cell), for the row loops' index i.
  SlotArrays from(std::size_t offset) const {
    auto at = [&](double* p) { return p ? p + offset : nullptr; };
    return {at(vol),   at(rho),   at(e),     at(sxx),    at(syy),      at(sxy),
            at(szz),   at(eps),   at(f_vol), at(f_mass), at(f_energy), at(f_sxx),
            at(f_syy), at(f_sxy), at(f_szz), at(f_eps),  rho0,         strength};
  }
};

inline SlotArrays slot_arrays(MaterialSlot& s) {
  auto p = [](std::vector<double>& v) { return v.empty() ? nullptr : v.data(); };
  return {p(s.vol),   p(s.rho),   p(s.e),     p(s.sxx),    p(s.syy),      p(s.sxy),
          p(s.szz),   p(s.eps),   p(s.f_vol), p(s.f_mass), p(s.f_energy), p(s.f_sxx),
          p(s.f_syy), p(s.f_sxy), p(s.f_szz), p(s.f_eps),  s.params.rho0, s.has_strength()};
}

// One sweep along x or y: the mesh, the slots, and the cell arrays of the sweep. The face
// arrays (vf, mflux, f_void, flux_slots and the slots' fluxes) hold at cell c the face on c's
// low side along the sweep.
struct SweepArrays {
  Grid grid;
  std::ptrdiff_t step;  // index offset of the next cell along the sweep: 1, or the row stride
  std::size_t nslot;
  const SlotArrays* slots;  // nslot of them
  const double* vf;         // volume the face swept in the Lagrange step (vfx or vfy)
  double* mflux;            // mass through the face (mfx or mfy)
  double* vol_lag;          // cell volume after the Lagrange step, then after each sweep
  double* void_vol;
  double* f_void;     // void volume through the face
  double* mass_post;  // cell mass after the sweep
  // Per cell, the slot that fills it (-1: none), plus kAloneFlag when nothing else shares it.
  signed char* pure_slot;
  // Per face, bit m set when slot m crosses it (CellFields::flux_slots).
  std::uint16_t* flux_slots;
};

// Whether slot m's flux arrays hold a flux at face k this sweep: slots from
// CellFields::kMaskedSlots on have no bit and always do.
inline bool slot_crosses(const std::uint16_t* flux_slots, std::size_t m, std::size_t k) {
  return m >= CellFields::kMaskedSlots || ((flux_slots[k] >> m) & 1u) != 0;
}

}  // namespace mesoshock::solver
