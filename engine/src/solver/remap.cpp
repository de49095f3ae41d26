// The remap back to the fixed mesh, dimensionally split with alternating sweep order. Each
// sweep moves, through every face, the volume the face swept in the Lagrange step: the share
// of each material comes from Youngs' PLIC reconstruction in the donor cell, and the density,
// energy, stress and plastic strain it carries from van Leer's (1977) monotonic MUSCL
// reconstruction. Nodal momentum is remapped after each material sweep (remap_momentum.cpp).
#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/remap_kernels.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {

MESOSHOCK_HOT_LOOPS void Solver::remap(bool x_first) {
  const auto& g = grid_;
  const double vcell = g.cell_volume();
  // Ghost cells keep the Eulerian volume; interior cells start from their Lagrangian volume.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, -Grid::kGhost, g.ny + Grid::kGhost);
    for (int j = share.begin; j < share.end; ++j)
      for (int i = -Grid::kGhost; i < g.nx + Grid::kGhost; ++i) {
        const bool interior = i >= 0 && j >= 0 && i < g.nx && j < std::min(g.ny, active_rows_);
        if (!interior) cells_.vol_lag[g.c(i, j)] = vcell;
      }
  }
  sweep(x_first);
  remap_momentum(x_first);
  sweep(!x_first);
  remap_momentum(!x_first);
  // The two sweeps return every cell to the mesh volume; remove the round-off. A cell left
  // short by more than round-off lost volume to a clip (it gave the same material through both
  // faces of a sweep, each flux capped at what it held, not the two together): the shortfall
  // is a gap, and update_eos makes it void. Stretching the solids to fill it instead blew a
  // 1e-6 sliver up to the whole cell at 1e-6 of its density, where 4G/3rho ran the time step
  // down to 1e-17 s (1.1 km/s at 24 cells per diameter).
  constexpr double kRoundOff = 1e-9;
  const int j_end = std::min(g.ny, active_rows_);
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.c(i, j);
        double total = cells_.void_vol[c];
        for (const auto& s : slots_) total += s.vol[c];
        cells_.vol_lag[c] = vcell;
        if (total < (1 - kRoundOff) * vcell) continue;  // also an empty cell (total 0)
        const double scale = vcell / total;
        for (auto& s : slots_) {
          if (s.vol[c] <= 0) continue;
          const double m = s.rho[c] * s.vol[c];
          s.vol[c] *= scale;
          s.rho[c] = m / s.vol[c];
        }
        cells_.void_vol[c] *= scale;
      }
  }
}

void Solver::sweep(bool along_x) {
  // A single-material scene (the gas problems) takes a body compiled for one slot; each is
  // compiled per direction, so the index arithmetic of the direction folds away.
  // (The one-slot body is a fast path: see set_fast_paths.)
  const bool one = slots_.size() == 1 && fast_paths_;
  if (along_x)
    one ? sweep_slots<1, true>() : sweep_slots<0, true>();
  else
    one ? sweep_slots<1, false>() : sweep_slots<0, false>();
}

// The sweep's kernels in order (remap_kernels.hpp), each over the rows of its parallel loop.
template <std::size_t kSlots, bool kAlongX>
void Solver::sweep_slots() {
  const auto& g = grid_;
  const int j_end = std::min(g.ny, active_rows_);
  const std::size_t nslot = kSlots > 0 ? kSlots : slots_.size();
  std::vector<SlotArrays> slots;
  for (auto& s : slots_) slots.push_back(slot_arrays(s));
  const SweepArrays sw = sweep_arrays(kAlongX, slots.data());

  // 1. Which material fills each cell, for every cell a face stencil can reach (two ghost
  //    layers along the sweep).
  const int pj_lo = kAlongX ? 0 : -Grid::kGhost;
  const int pj_hi = kAlongX ? j_end : std::min(j_end + Grid::kGhost, g.ny + Grid::kGhost);
  const int pi_lo = kAlongX ? -Grid::kGhost : 0, pi_hi = kAlongX ? g.nx + Grid::kGhost : g.nx;
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, pj_lo, pj_hi);
    for (int j = share.begin; j < share.end; ++j) mark_pure_cells<kSlots>(sw, j, pi_lo, pi_hi);
  }

  // 2. The fluxes through every face: x faces i in [0, nx] of rows [0, j_end); y faces j in
  //    [0, j_end] of columns [0, nx). Runs of pure faces need every slot to have a bit in
  //    flux_slots, and are a fast path (set_fast_paths).
  const int fi_end = kAlongX ? g.nx + 1 : g.nx;
  const int fj_end = kAlongX ? j_end : j_end + 1;
  const bool runs = nslot <= CellFields::kMaskedSlots && fast_paths_;
#pragma omp parallel num_threads(threads_)
  {
    FaceRowScratch scratch(nslot);
    const RowBalance::Share share(row_balance_, 0, fj_end);
    for (int fj = share.begin; fj < share.end; ++fj)
      face_fluxes_row<kSlots, kAlongX>(sw, fj, fi_end, runs, scratch);
  }
  count_edge_fluxes(sw, kAlongX);

  // 3. The fluxes applied to the interior cells. Removed slivers are summed per row and then in
  //    row order, so the balance is the same whatever the thread count. One fluid (kSlots ==
  //    1) takes a row whose cells all qualify as vector loops through row buffers (they stay in
  //    cache: the state arrays are read once and written once).
  std::vector<double> row_removed_mass(static_cast<std::size_t>(std::max(j_end, 1)), 0.0);
  std::vector<double> row_removed_energy(row_removed_mass.size(), 0.0);
  const double* u = nodes_.u.data();
  const double* v = nodes_.v.data();
#pragma omp parallel num_threads(threads_)
  {
    std::vector<double> vol_row(kSlots == 1 ? g.nx : 0), m_row(vol_row.size()),
        e_row(vol_row.size());
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      if constexpr (kSlots == 1) {
        if (advect_single_fluid_row<kAlongX>(sw, j, vol_row.data(), m_row.data(), e_row.data()))
          continue;
      }
      advect_cells_row<kSlots, kAlongX>(sw, j, u, v, row_removed_mass[j], row_removed_energy[j]);
    }
  }
  for (std::size_t j = 0; j < row_removed_mass.size(); ++j) {
    mass_in_ -= row_removed_mass[j];
    energy_in_ -= row_removed_energy[j];
    energy_exchanged_ += std::abs(row_removed_energy[j]);
    removed_mass_ += row_removed_mass[j];
  }
}

SweepArrays Solver::sweep_arrays(bool along_x, const SlotArrays* slots) {
  auto& cf = cells_;
  return {grid_,
          along_x ? 1 : grid_.cell_stride(),
          slots_.size(),
          slots,
          (along_x ? cf.vfx : cf.vfy).data(),
          (along_x ? cf.mfx : cf.mfy).data(),
          cf.vol_lag.data(),
          cf.void_vol.data(),
          cf.f_void.data(),
          cf.mass_post.data(),
          cf.pure_slot.data(),
          cf.flux_slots.data()};
}

// Boundary bookkeeping: mass and internal energy carried in through the mesh edges (the
// kinetic energy that crosses them is counted by remap_momentum, from the dual fluxes).
void Solver::count_edge_fluxes(const SweepArrays& sw, bool along_x) {
  const auto& g = grid_;
  const int j_end = std::min(g.ny, active_rows_);
  // A slot's flux through face k, zero where the slot does not cross.
  auto flux_at = [&](const double* f, std::size_t m, std::size_t k) {
    return slot_crosses(sw.flux_slots, m, k) ? f[k] : 0.0;
  };
  double m_in = 0, e_in = 0;
  if (along_x) {
    for (int j = 0; j < j_end; ++j) {
      const std::size_t lo = g.c(0, j), hi = g.c(g.nx, j);
      for (std::size_t m = 0; m < sw.nslot; ++m) {
        const SlotArrays& s = sw.slots[m];
        m_in += flux_at(s.f_mass, m, lo) - flux_at(s.f_mass, m, hi);
        e_in += flux_at(s.f_energy, m, lo) - flux_at(s.f_energy, m, hi);
      }
    }
  } else {
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t lo = g.c(i, 0), hi = g.c(i, g.ny);
      for (std::size_t m = 0; m < sw.nslot; ++m) {
        const SlotArrays& s = sw.slots[m];
        m_in += flux_at(s.f_mass, m, lo);
        e_in += flux_at(s.f_energy, m, lo);
        if (j_end == g.ny) {
          m_in -= flux_at(s.f_mass, m, hi);
          e_in -= flux_at(s.f_energy, m, hi);
        }
      }
    }
  }
  mass_in_ += m_in;
  energy_in_ += e_in;
  energy_exchanged_ += std::abs(e_in);
}

}  // namespace mesoshock::solver
