#pragma once
// Structure-of-arrays storage of the solver state. Cell arrays include the ghost layers
// (Grid::c), node arrays likewise (Grid::n). Each material slot keeps its own volume, density,
// specific internal energy and, only if it has strength, deviatoric stress and equivalent
// plastic strain. Void is the material with no mass: its volume is what the solid slots leave.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "mesoshock/eos.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/strength.hpp"
#include "solver/grid.hpp"

namespace mesoshock::solver {

// Mixed cells with void. A cell holding more void than this fraction of its volume has open
// pore space: it takes every volume change on its void (the solids in it are neither
// compressed nor expanded, void closes before solids compress) and, consistently, exerts no
// stress on its nodes and does no work: it is a free surface at cell resolution. Once its void
// falls below the fraction the cell is solid: volume changes are shared by the solids in
// proportion to their volumes and it carries their volume-weighted stress (eq 34). Forces and
// work always match, so total energy is conserved.
//
// A cell whose void the coming step's compression would use up is closing and counts as solid
// at once (CellFields::open): otherwise its solids would be compressed within the step while
// the cell pushes back with nothing, and a cell on a pore's edge, whose void the remap refills
// every step, would stay stress-free while its solid was crushed without bound. The work its
// nodes do on the vanishing void becomes heat in its solids (pore-collapse heating).
inline constexpr double kOpenPoreFraction = 1e-3;

struct MaterialSlot {
  MaterialParams params;
  std::unique_ptr<Eos> eos;
  // Absent for fluids: no strength update at all. It reads *eos (held by address): eos is set
  // once, before it, and never replaced.
  std::optional<SteinbergGuinan> strength;
  bool diagnostic = true;  // counted in powder diagnostics (false for the piston slot)

  // Per cell (with ghosts). vol is the material's volume in the cell (m^2 per unit depth). The
  // material's sound speed is not kept: update_eos folds it into CellFields::cs row by row.
  // p is the material's pressure from update_eos, except within a step: from the Lagrange
  // predictor to the end of the step it holds the half-step pressure that the corrector's work
  // and the strength model read (the start-of-step pressure has then been used up). update_eos
  // rewrites every row the predictor wrote (the active rows plus one; it covers the active rows
  // plus two, and the active region never shrinks), so between steps p is the EOS pressure.
  std::vector<double> vol, rho, e, p;
  // Deviatoric stress and equivalent plastic strain: allocated only for slots with strength.
  std::vector<double> sxx, syy, sxy, szz, eps;
  // Scratch of one remap sweep: fluxes through the low face of each cell (volume, mass,
  // internal energy, stress x volume, plastic strain x mass).
  std::vector<double> f_vol, f_mass, f_energy, f_sxx, f_syy, f_sxy, f_szz, f_eps;

  bool has_strength() const { return strength.has_value(); }
};

struct CellFields {
  // Mixture state per cell, recomputed from the slots each step.
  std::vector<double> mass;           // kg per unit depth
  std::vector<double> pressure;       // Pa, volume-fraction weighted (eq 34)
  std::vector<double> p_force;        // Pa, pressure used by the nodal forces this step
  std::vector<double> q;              // artificial viscosity, Pa
  std::vector<double> cs;             // max sound speed of the materials present, m/s
  std::vector<double> sxx, syy, sxy;  // volume-fraction weighted deviator (eq 34 style)
  std::vector<double> shear_speed2;   // 4G/(3 rho) of the stiffest material present, m^2/s^2
  std::vector<double> vol_lag;        // cell volume after the Lagrange step / during the remap
  std::vector<double> vfx, vfy;       // volume fluxes through the left / bottom face of each cell
  std::vector<double> mfx, mfy;       // mass fluxes through the same faces
  std::vector<double> void_vol;       // void volume per cell
  std::vector<unsigned char> open;    // 1: open pore space, stress-free this step (see above)
  std::vector<double> f_void;         // void volume flux of the current sweep
  std::vector<double> mass_post;      // cell mass after the current sweep
  // Remap scratch, per sweep: the slot that fills the cell to within the remap's purity
  // tolerance (-1: none), plus kAloneFlag when no other material and no void share the cell.
  std::vector<signed char> pure_slot;
  static constexpr signed char kAloneFlag = 64;  // so at most 64 slots (the constructor checks)
  // Remap scratch, per face of the current sweep: bit m set when slot m crosses the face. The
  // flux arrays of a slot are written and read only where its bit is set (most faces carry one
  // material of several), so they hold stale values elsewhere. Slots from kMaskedSlots on have
  // no bit and are always written and read.
  std::vector<std::uint16_t> flux_slots;
  static constexpr std::size_t kMaskedSlots = 16;
};

// The node arrays of the Lagrange step, by name (NodeFields::lagrange).
template <class Array>
struct LagrangeNodeArrays {
  Array& u0;  // velocity at the start of the step, m/s
  Array& v0;
  Array& uc;  // time-centred velocity of the step, (u0 + u) / 2
  Array& vc;
};

// The node arrays of a momentum remap sweep, by name (NodeFields::momentum_remap).
template <class Array>
struct MomentumRemapNodeArrays {
  Array& mass4;      // the summed post-sweep mass of each node's four cells (four dual masses)
  Array& dual_flux;  // dual-mesh mass flux from each node to the next along the sweep
  Array& face_u;     // the limited face values of u and v that the dual fluxes carry
  Array& face_v;
};

struct NodeFields {
  std::vector<double> u, v;  // velocity at the end of the step, m/s
  // Four node arrays that two phases of the step share, each phase naming them for what they
  // hold while it runs: from the start of the Lagrange step to the strength update the
  // start-of-step and time-centred velocities (lagrange()), then the momentum remap's summed
  // masses, dual fluxes and face velocities (momentum_remap()). Between steps they hold the
  // momentum remap's values, no velocities: a diagnostic must not read them.
  std::vector<double> shared[4];
  LagrangeNodeArrays<std::vector<double>> lagrange() {
    return {shared[0], shared[1], shared[2], shared[3]};
  }
  LagrangeNodeArrays<const std::vector<double>> lagrange() const {
    return {shared[0], shared[1], shared[2], shared[3]};
  }
  MomentumRemapNodeArrays<std::vector<double>> momentum_remap() {
    return {shared[0], shared[1], shared[2], shared[3]};
  }
  MomentumRemapNodeArrays<const std::vector<double>> momentum_remap() const {
    return {shared[0], shared[1], shared[2], shared[3]};
  }
  // Kinetic energy the momentum remap lost at each node, per unit of the summed mass of its
  // four cells (J/kg): the specific heating it gives each of them.
  std::vector<double> ke_loss_specific;
  std::vector<double> u_new, v_new;  // scratch: remapped velocity components
};

}  // namespace mesoshock::solver
