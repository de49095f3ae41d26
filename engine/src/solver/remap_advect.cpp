// The advection kernel of a sweep: each cell's materials take the fluxes in through its low
// face and out through its high one (volume, mass, energy, stress, plastic strain), the void
// and the cell's volume likewise; a material left a sliver is removed. Its fast path takes a
// row of one fluid as vector loops (advect_single_fluid_row); the arithmetic per cell is the
// general loop's, to the bit (remap_cell.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "hot_loops.hpp"
#include "solver/remap_cell.hpp"
#include "solver/remap_kernels.hpp"

namespace mesoshock::solver {
namespace {

// A material is removed from a cell when its volume fraction falls below kSliver, or when the
// remap has left it at less than kMinDensityRatio of its reference density (a sliver whose
// mass was carried off without its volume: no solid expands that far without spalling, and its
// specific energies would diverge). Its mass and energy are counted as removed (RunStats).
constexpr double kSliver = 1e-9;
constexpr double kMinDensityRatio = 0.05;

// Whether a material of volume vol and mass m (after the sweep) in a cell of volume vcell is
// a sliver to remove.
inline bool is_sliver(double vol, double m, double rho0, double vcell) {
  return vol <= kSliver * vcell || m <= kMinDensityRatio * rho0 * vol;
}

}  // namespace

template <bool kAlongX>
MESOSHOCK_HOT_LOOPS bool advect_single_fluid_row(const SweepArrays& sw, int j, double* vol_new,
                                                 double* m_new, double* e_new) {
  const auto& g = sw.grid;
  const std::ptrdiff_t step = kAlongX ? 1 : sw.step;
  const std::size_t row = g.c(0, j);
  const SlotArrays s = sw.slots[0].from(row);
  if (s.strength) return false;
  const std::uint16_t* bits = sw.flux_slots + row;
  const double* f_void = sw.f_void + row;
  const double* vf = sw.vf + row;
  double* void_vol = sw.void_vol + row;
  double* vol_lag = sw.vol_lag + row;
  double* mass_post = sw.mass_post + row;
  const double sliver = kSliver * g.cell_volume(), density_floor = kMinDensityRatio * s.rho0;
  // A slot flux through a face, zero where the slot's bit is clear (its value is stale).
  auto through = [&](const double* f, std::ptrdiff_t k) __attribute__((always_inline)) {
    return (bits[k] & 1u) != 0 ? f[k] : 0.0;
  };
  // First pass: the new state into the row buffers, and whether every cell qualifies.
  int general = 0;
#pragma omp simd reduction(+ : general)
  for (int i = 0; i < g.nx; ++i) {
    const AdvectedState a = advected_state(s.vol[i], s.rho[i] * s.vol[i], s.e[i],
                                           through(s.f_vol, i), through(s.f_vol, i + step),
                                           through(s.f_mass, i), through(s.f_mass, i + step),
                                           through(s.f_energy, i), through(s.f_energy, i + step));
    vol_new[i] = a.vol;
    m_new[i] = a.mass;
    e_new[i] = a.e;
    const bool removed = (vol_new[i] <= sliver) | (m_new[i] <= density_floor * vol_new[i]);
    general += ((s.vol[i] > 0) & !removed) ? 0 : 1;
  }
  if (general > 0) return false;
#pragma omp simd
  for (int i = 0; i < g.nx; ++i) {
    s.vol[i] = vol_new[i];
    s.rho[i] = m_new[i] / vol_new[i];
    s.e[i] = e_new[i];
    void_vol[i] = advected_void(void_vol[i], f_void[i], f_void[i + step]);
    vol_lag[i] += vf[i] - vf[i + step];
    mass_post[i] = 0.0 + m_new[i];
  }
  return true;
}

template <std::size_t kSlots, bool kAlongX>
MESOSHOCK_HOT_LOOPS void advect_cells_row(const SweepArrays& sw, int j, const double* u,
                                          const double* v, double& removed_mass,
                                          double& removed_energy) {
  const auto& g = sw.grid;
  const std::size_t nslot = kSlots > 0 ? kSlots : sw.nslot;
  const double vcell = g.cell_volume();
  for (int i = 0; i < g.nx; ++i) {
    const std::size_t c = g.c(i, j);
    const std::size_t hi = kAlongX ? g.c(i + 1, j) : g.c(i, j + 1);
    double mass_post = 0;
    for (std::size_t m = 0; m < nslot; ++m) {
      const SlotArrays& s = sw.slots[m];
      const bool in_lo = slot_crosses(sw.flux_slots, m, c);
      const bool in_hi = slot_crosses(sw.flux_slots, m, hi);
      if (!in_lo && !in_hi && !(s.vol[c] > 0)) continue;  // absent, and nothing comes in
      // A flux array's value through the low face (in) and the high face (out), zero where
      // the slot does not cross; the sums below keep the order of a plain flux update.
      auto in = [&](const double* f) { return in_lo ? f[c] : 0.0; };
      auto out = [&](const double* f) { return in_hi ? f[hi] : 0.0; };
      const double dvol = in(s.f_vol) - out(s.f_vol);
      if (s.vol[c] <= 0 && dvol <= 0) continue;
      // A material entering a cell it was absent from brings its whole state with it: the
      // stale values kept for an empty slot must not leak in (0 * inf is NaN).
      const bool had = s.vol[c] > 0;
      if (!had) {
        s.vol[c] = 0;
        s.e[c] = 0;
        if (s.strength) s.sxx[c] = s.syy[c] = s.sxy[c] = s.szz[c] = s.eps[c] = 0;
      }
      const double m_old = had ? s.rho[c] * s.vol[c] : 0.0;
      const AdvectedState next =
          advected_state(s.vol[c], m_old, s.e[c], in(s.f_vol), out(s.f_vol), in(s.f_mass),
                         out(s.f_mass), in(s.f_energy), out(s.f_energy));
      const double vol_new = next.vol, m_new = next.mass;
      if (is_sliver(vol_new, m_new, s.rho0, vcell)) {
        const double e_gone = std::max(m_new, 0.0) * (m_new > 0 ? next.e : 0.0);
        removed_mass += std::max(m_new, 0.0);
        // Its kinetic energy goes with it: the cell gave each of its four nodes a quarter of
        // its mass, at the nodes' velocities before this sweep's momentum remap (which no
        // longer sees the mass).
        double u2 = 0;
        for (const std::size_t n : {g.n(i, j), g.n(i + 1, j), g.n(i, j + 1), g.n(i + 1, j + 1)})
          u2 += u[n] * u[n] + v[n] * v[n];
        removed_energy += e_gone + std::max(m_new, 0.0) * 0.125 * u2;
        s.vol[c] = 0;
        continue;
      }
      if (s.strength) {
        const double v_old = s.vol[c];
        s.sxx[c] = (s.sxx[c] * v_old + in(s.f_sxx) - out(s.f_sxx)) / vol_new;
        s.syy[c] = (s.syy[c] * v_old + in(s.f_syy) - out(s.f_syy)) / vol_new;
        s.sxy[c] = (s.sxy[c] * v_old + in(s.f_sxy) - out(s.f_sxy)) / vol_new;
        s.szz[c] = (s.szz[c] * v_old + in(s.f_szz) - out(s.f_szz)) / vol_new;
        s.eps[c] = (s.eps[c] * m_old + in(s.f_eps) - out(s.f_eps)) / m_new;
      }
      s.vol[c] = vol_new;
      s.rho[c] = m_new / vol_new;
      s.e[c] = next.e;
      mass_post += m_new;
    }
    sw.void_vol[c] = advected_void(sw.void_vol[c], sw.f_void[c], sw.f_void[hi]);
    sw.vol_lag[c] += sw.vf[c] - sw.vf[hi];
    sw.mass_post[c] = mass_post;
  }
}

template bool advect_single_fluid_row<false>(const SweepArrays&, int, double*, double*, double*);
template bool advect_single_fluid_row<true>(const SweepArrays&, int, double*, double*, double*);
template void advect_cells_row<0, false>(const SweepArrays&, int, const double*, const double*,
                                         double&, double&);
template void advect_cells_row<0, true>(const SweepArrays&, int, const double*, const double*,
                                        double&, double&);
template void advect_cells_row<1, false>(const SweepArrays&, int, const double*, const double*,
                                         double&, double&);
template void advect_cells_row<1, true>(const SweepArrays&, int, const double*, const double*,
                                        double&, double&);

}  // namespace mesoshock::solver
