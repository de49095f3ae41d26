#pragma once
// Bit-for-bit comparison of two solvers' state: the checks that an optimisation changes no bit
// (threads 1 against 2 in bench/, fast paths against their general loops in
// tests/solver/fast_path_test.cpp) compare every array a step reads or leaves behind.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "solver/solver.hpp"

namespace mesoshock::solver {

// Every double array of slot `sl`, named with prefix p: its state, then its remap fluxes.
template <class F>
void for_each_slot_array(const MaterialSlot& sl, const std::string& p, F&& f) {
  f(p + "vol", sl.vol);
  f(p + "rho", sl.rho);
  f(p + "e", sl.e);
  f(p + "p", sl.p);
  f(p + "sxx", sl.sxx);
  f(p + "syy", sl.syy);
  f(p + "sxy", sl.sxy);
  f(p + "szz", sl.szz);
  f(p + "eps", sl.eps);
  f(p + "f_vol", sl.f_vol);
  f(p + "f_mass", sl.f_mass);
  f(p + "f_energy", sl.f_energy);
  f(p + "f_sxx", sl.f_sxx);
  f(p + "f_syy", sl.f_syy);
  f(p + "f_sxy", sl.f_sxy);
  f(p + "f_szz", sl.f_szz);
  f(p + "f_eps", sl.f_eps);
}

// Every double array of the cell and node fields, named (the node fields with the scratch the
// momentum remap leaves in them).
template <class F>
void for_each_mesh_array(const Solver& s, F&& f) {
  const auto& c = s.cells();
  f("cell.mass", c.mass);
  f("cell.pressure", c.pressure);
  f("cell.p_force", c.p_force);
  f("cell.q", c.q);
  f("cell.cs", c.cs);
  f("cell.sxx", c.sxx);
  f("cell.syy", c.syy);
  f("cell.sxy", c.sxy);
  f("cell.shear_speed2", c.shear_speed2);
  f("cell.vol_lag", c.vol_lag);
  f("cell.vfx", c.vfx);
  f("cell.vfy", c.vfy);
  f("cell.mfx", c.mfx);
  f("cell.mfy", c.mfy);
  f("cell.void_vol", c.void_vol);
  f("cell.f_void", c.f_void);
  f("cell.mass_post", c.mass_post);
  const auto& n = s.nodes();
  f("node.u", n.u);
  f("node.v", n.v);
  // After a step the shared node arrays hold the momentum remap's scratch (NodeFields): summed
  // masses, dual mass fluxes and face velocities.
  const auto remap = n.momentum_remap();
  f("node.mass4", remap.mass4);
  f("node.dual_flux", remap.dual_flux);
  f("node.face_u", remap.face_u);
  f("node.face_v", remap.face_v);
  f("node.ke_loss_specific", n.ke_loss_specific);
  f("node.u_new", n.u_new);
  f("node.v_new", n.v_new);
}

// Every double array of the solver: each slot's, then the mesh's.
template <class F>
void for_each_array(const Solver& s, F&& f) {
  for (std::size_t m = 0; m < s.slots().size(); ++m)
    for_each_slot_array(s.slots()[m], "slot" + std::to_string(m) + ".", f);
  for_each_mesh_array(s, f);
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Values of a and b that differ bit for bit (arrays of different sizes: the larger size).
template <class T>
std::int64_t count_diff(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return static_cast<std::int64_t>(std::max(a.size(), b.size()));
  std::int64_t d = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::memcmp(&a[k], &b[k], sizeof(T)) != 0) ++d;
  return d;
}

// Which entries of a slot's remap fluxes (f_vol ... f_eps) are compared. A slot's flux at a
// face is defined only where the last sweep's crossing mask (CellFields::flux_slots) has its
// bit (slots from kMaskedSlots on: everywhere); elsewhere it is stale. Two runs of the same
// code leave the same stale values (kEvery holds them to that too); two paths that compute
// the same fluxes but leave different stale values are compared where the fluxes are defined.
enum class FluxEntries { kEvery, kDefined };

// Number of values that differ bit for bit between the complete states of a and b: every
// array of for_each_array, the per-cell flags (open, pure_slot, flux_slots), time, step count
// and the balance. `first` (if given) names the first differing array.
std::int64_t compare_state(const Solver& a, const Solver& b, std::string* first,
                           FluxEntries fluxes = FluxEntries::kEvery);

}  // namespace mesoshock::solver
