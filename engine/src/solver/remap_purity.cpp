// The sweep's first kernel: for every cell a face stencil can reach, the slot that fills it
// (to within kPureFraction) and whether it is alone there (no other material, no void). The
// faces then read a byte where they would divide volumes, up to four times per face.
#include "hot_loops.hpp"
#include "solver/remap_cell.hpp"
#include "solver/remap_kernels.hpp"

namespace mesoshock::solver {

template <std::size_t kSlots>
MESOSHOCK_HOT_LOOPS void mark_pure_cells(const SweepArrays& sw, int j, int i_lo, int i_hi) {
  constexpr signed char kAlone = CellFields::kAloneFlag;
  const std::size_t nslot = kSlots > 0 ? kSlots : sw.nslot;
  if constexpr (kSlots == 1) {
    // One slot: the loop below, its branches as selects, so that it vectorises (the cell is
    // full if its one slot fills it, and then alone unless it holds void).
    const std::size_t c0 = sw.grid.c(0, j);
    const double* __restrict vol = sw.slots[0].vol + c0;
    const double* __restrict vol_lag = sw.vol_lag + c0;
    const double* __restrict void_vol = sw.void_vol + c0;
    signed char* __restrict pure = sw.pure_slot + c0;
#pragma omp simd
    for (int i = i_lo; i < i_hi; ++i) {
      const bool full = vol[i] > 0 && volume_fraction(vol[i], vol_lag[i]) >= kPureFraction;
      const signed char alone = void_vol[i] == 0 ? kAlone : 0;
      pure[i] = full ? alone : static_cast<signed char>(-1);
    }
    return;
  }
  for (int i = i_lo; i < i_hi; ++i) {
    const std::size_t c = sw.grid.c(i, j);
    signed char full = -1;
    std::size_t present = 0;
    for (std::size_t m = 0; m < nslot; ++m) {
      const double vol = sw.slots[m].vol[c];
      if (!(vol > 0)) continue;
      ++present;
      if (full < 0 && volume_fraction(vol, sw.vol_lag[c]) >= kPureFraction)
        full = static_cast<signed char>(m);
    }
    if (full >= 0 && present == 1 && sw.void_vol[c] == 0) full |= kAlone;
    sw.pure_slot[c] = full;
  }
}

template void mark_pure_cells<0>(const SweepArrays&, int, int, int);
template void mark_pure_cells<1>(const SweepArrays&, int, int, int);

}  // namespace mesoshock::solver
