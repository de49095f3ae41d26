#pragma once
// The Lagrange step's arithmetic for one cell and material, written once: the predictor and
// the corrector call it from their general loops (any slot count, mixed cells, void) and from
// their row loops (one material filling a row), which differ only in the shape of the loop.
// Inline and branch-free (selects), so that the row loops vectorise.
#include <algorithm>
#include <cstddef>

namespace mesoshock::solver {

// The volume change of a cell from the volumes its four faces swept (vfx, vfy: the cell's left
// and bottom faces; the right one is vfx[1], the top one vfy[up], up the cell row stride).
inline double cell_volume_change(const double* vfx, const double* vfy, std::ptrdiff_t up) {
  return vfx[1] - vfx[0] + vfy[up] - vfy[0];
}

// The work -(p + q) dV of the nodal forces on a cell whose volume changes by dv.
inline double cell_pdv_work(double p_force, double q, double dv) {
  return -(p_force + q) * dv;
}

// The predictor's half-step state of a material of density rho, volume vol, energy e and
// pressure p whose volume changes by d (its share of the cell's): its mass over the new
// volume (never below a thousandth of the old), its energy less the work (p + q) d.
struct HalfStepState {
  double rho, e;
};
inline HalfStepState half_step_state(double rho, double vol, double e, double p, double q,
                                     double d) {
  const double mass = rho * vol;
  const double vol_half = std::max(vol + d, 1e-3 * vol);
  return {mass / vol_half, e - (p + q) * d / std::max(mass, 1e-300)};
}

// The corrector's update of a material of volume vol, density rho and energy e: its share of
// the volume change d (the material keeps a thousandth of its volume at least) and the work w
// done on it.
struct CorrectedState {
  double vol, rho, e;
};
inline CorrectedState corrected_state(double vol, double rho, double e, double d, double w) {
  const double dv = std::max(d, -0.999 * vol);
  const double mass = rho * vol;
  const double vol_new = vol + dv;
  return {vol_new, mass / vol_new, e + w / mass};
}

}  // namespace mesoshock::solver
