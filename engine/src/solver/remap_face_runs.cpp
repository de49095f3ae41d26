// The face-flux kernel's fast path: a run of faces whose four-cell stencils hold one material
// alone takes the general loop's pure-donor, smooth-stencil branch at every face (a strip
// fraction of 1, MUSCL values through the donor's neighbours). Written as a loop on plain
// pointers over the run, with the donor and its neighbours loaded on both sides and selected
// by the flux's sign, it vectorises; the arithmetic per face is the general loop's, to the bit
// (remap_cell.hpp). In a gas scene a run is a whole row (less the edge faces along x, whose
// stencils reach the ghost cells); in a powder bed it is a stretch across a particle.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "hot_loops.hpp"
#include "solver/remap_cell.hpp"
#include "solver/remap_kernels.hpp"

namespace mesoshock::solver {

template <bool kStrength, bool kAlongX>
MESOSHOCK_HOT_LOOPS void pure_run_fluxes(const SweepArrays& sw, int fj, std::size_t m, int f_lo,
                                         int f_hi) {
  const std::ptrdiff_t step = kAlongX ? 1 : sw.step;
  const std::size_t row = sw.grid.c(0, fj);
  const SlotArrays s = sw.slots[m].from(row);
  const double* vf = sw.vf + row;
  const double* vol_lag = sw.vol_lag + row;
  double* f_void = sw.f_void + row;
  double* m_flux = sw.mflux + row;
  std::uint16_t* crossing = sw.flux_slots + row;
  const std::uint16_t bit = static_cast<std::uint16_t>(1u << m);
#pragma omp simd
  for (int fi = f_lo; fi < f_hi; ++fi) {
    const double flux = vf[fi];
    const bool positive = flux > 0;
    // Donor d, acceptor a, upwind up: cells -1, 0, -2 for a positive flux, 0, -1, +1 else.
    const double vl_m1 = vol_lag[fi - step], vl_0 = vol_lag[fi];
    const double v_m1 = s.vol[fi - step], v_0 = s.vol[fi];
    const double vd = positive ? vl_m1 : vl_0;
    const double aflux = std::abs(flux), sgn = positive ? 1.0 : -1.0;
    const double w = swept_fraction(aflux, vd);
    const double other_out =
        positive ? std::max(0.0, -vf[fi - step]) : std::max(0.0, vf[fi + step]);
    const double share = donor_out_share(aflux, other_out);
    const double fv = std::min(aflux, share * (positive ? v_m1 : v_0));
    // MUSCL face value: van Leer's slope through (up, d, a) for a positive flux, (a, d, up)
    // otherwise; the four cells are read whatever the sign.
    auto face = [&](const double* q) __attribute__((always_inline)) {
      const double q_m2 = q[fi - 2 * step], q_m1 = q[fi - step], q_0 = q[fi], q_p1 = q[fi + step];
      const double q_d = positive ? q_m1 : q_0;
      const double first = positive ? q_m2 : q_m1;
      const double last = positive ? q_0 : q_p1;
      return muscl_face_value(first, q_d, last, w);
    };
    const double fm_signed = store_face_fluxes<kStrength>(s, fi, sgn, fv, face);
    // A face with no flux carries nothing: no bit, no void, no mass (the general loop's first
    // branch); its slot fluxes above are never read.
    const bool moving = flux != 0;
    crossing[fi] = moving ? bit : std::uint16_t{0};
    f_void[fi] = moving ? sgn * 0.0 : 0.0;
    m_flux[fi] = moving ? 0.0 + fm_signed : 0.0;
  }
}

template void pure_run_fluxes<false, false>(const SweepArrays&, int, std::size_t, int, int);
template void pure_run_fluxes<false, true>(const SweepArrays&, int, std::size_t, int, int);
template void pure_run_fluxes<true, false>(const SweepArrays&, int, std::size_t, int, int);
template void pure_run_fluxes<true, true>(const SweepArrays&, int, std::size_t, int, int);

}  // namespace mesoshock::solver
