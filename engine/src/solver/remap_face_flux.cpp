// The face-flux kernel of a sweep: through every face, the volume the face swept in the
// Lagrange step leaves its donor cell. The share of each material (void included) is the
// fraction of the swept strip that Youngs' PLIC interface in the donor gives it; the density,
// energy, stress and plastic strain it carries are van Leer's (1977) monotonic MUSCL values
// where the stencil lies inside the material, the donor's own values across an interface.
// Runs of faces inside one material go to the fast path (remap_face_runs.cpp).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "hot_loops.hpp"
#include "solver/plic.hpp"
#include "solver/remap_cell.hpp"
#include "solver/remap_kernels.hpp"

namespace mesoshock::solver {
namespace {

constexpr signed char kAlone = CellFields::kAloneFlag;
constexpr std::size_t kMasked = CellFields::kMaskedSlots;
// Runs shorter than this go to the general loop (the vector loop's set-up would not pay).
constexpr int kMinRun = 8;

// The slot filling cell c, or -1.
int full_slot(const SweepArrays& sw, std::size_t c) {
  const signed char f = sw.pure_slot[c];
  return f < 0 ? -1 : (f & (kAlone - 1));
}

// The slot whose material alone fills the stencil of face (fi, fj), or -1.
inline int stencil_slot(const SweepArrays& sw, int fi, int fj) {
  const std::ptrdiff_t step = sw.step;
  const signed char* ps = &sw.pure_slot[sw.grid.c(fi, fj)];
  const signed char f = ps[-2 * step];
  const bool same = (f >= kAlone) & (ps[-step] == f) & (ps[0] == f) & (ps[step] == f);
  return same ? f - kAlone : -1;
}

void zero_fluxes(const SlotArrays& s, std::size_t k) {
  s.f_vol[k] = s.f_mass[k] = s.f_energy[k] = 0;
  if (s.strength) s.f_sxx[k] = s.f_syy[k] = s.f_sxy[k] = s.f_szz[k] = s.f_eps[k] = 0;
}

// The fraction of the strip a face sweeping the fraction w of donor (di, dj) takes that is the
// material of volume fractions vf_at(cell): Youngs' normal from the 3x3 stencil around the
// donor, then the strip of the PLIC interface.
template <bool kAlongX, class VfAt>
double strip_fraction(const Grid& g, int di, int dj, double w, bool positive, VfAt&& vf_at) {
  const double f = vf_at(g.c(di, dj));
  if (f <= 0) return 0.0;
  if (f >= kPureFraction) return 1.0;
  // The eight neighbours, each read once (a read is a division; the corners enter both
  // components).
  const double f_ne = vf_at(g.c(di + 1, dj + 1)), f_e = vf_at(g.c(di + 1, dj)),
               f_se = vf_at(g.c(di + 1, dj - 1)), f_nw = vf_at(g.c(di - 1, dj + 1)),
               f_w = vf_at(g.c(di - 1, dj)), f_sw = vf_at(g.c(di - 1, dj - 1)),
               f_n = vf_at(g.c(di, dj + 1)), f_s = vf_at(g.c(di, dj - 1));
  const double gx = (f_ne + 2 * f_e + f_se - f_nw - 2 * f_w - f_sw) / (8 * g.dx);
  const double gy = (f_ne + 2 * f_n + f_nw - f_se - 2 * f_s - f_sw) / (8 * g.dy);
  // Outward normal (towards less material) in unit-cell coordinates.
  const double nx = -gx * g.dx, ny = -gy * g.dy;
  return kAlongX ? plic_strip_fraction(f, nx, ny, w, positive)
                 : plic_strip_fraction(f, ny, nx, w, positive);
}

// The volumes fvol[m] (fvol[nslot]: the void) that leave mixed donor d (cell (di, dj)) through
// a face sweeping aflux, the fraction w of it; out_share: the part of what the donor holds that
// may leave through this face (donor_out_share).
template <std::size_t kSlots, bool kAlongX>
void share_swept_volume(const SweepArrays& sw, std::size_t d, int di, int dj, double aflux,
                        double out_share, double w, bool positive, double* frac, double* fvol) {
  const std::size_t nslot = kSlots > 0 ? kSlots : sw.nslot;
  const double* vol_lag = sw.vol_lag;
  const double* void_vol = sw.void_vol;
  double total = 0;
  for (std::size_t m = 0; m < nslot; ++m) {
    const double* vol = sw.slots[m].vol;
    auto vf_at = [&](std::size_t c) { return volume_fraction(vol[c], vol_lag[c]); };
    frac[m] = vol[d] > 0 ? strip_fraction<kAlongX>(sw.grid, di, dj, w, positive, vf_at) : 0.0;
    total += frac[m];
  }
  auto void_at = [&](std::size_t c) { return volume_fraction(void_vol[c], vol_lag[c]); };
  frac[nslot] =
      void_vol[d] > 0 ? strip_fraction<kAlongX>(sw.grid, di, dj, w, positive, void_at) : 0.0;
  total += frac[nslot];
  if (total <= 0) {
    // Degenerate donor: share by volume fractions.
    total = 0;
    for (std::size_t m = 0; m < nslot; ++m)
      total += (frac[m] = volume_fraction(sw.slots[m].vol[d], vol_lag[d]));
    total += (frac[nslot] = volume_fraction(void_vol[d], vol_lag[d]));
    if (total <= 0) {
      // A donor with no volume left to share: what the face swept is void.
      std::fill(frac, frac + nslot + 1, 0.0);
      frac[nslot] = total = 1.0;
    }
  }
  for (std::size_t m = 0; m <= nslot; ++m) frac[m] /= total;
  // Volumes leaving the donor: the PLIC share of each material (void included), never more
  // than the donor holds; what the caps cut off goes to the materials that have room, in
  // proportion to that room. The shares then add up to the swept volume exactly, so no cell
  // is over- or under-filled.
  auto have = [&](std::size_t m) {
    return out_share * (m < nslot ? sw.slots[m].vol[d] : void_vol[d]);
  };
  double taken = 0, room = 0;
  for (std::size_t m = 0; m <= nslot; ++m) {
    fvol[m] = std::min(aflux * frac[m], have(m));
    taken += fvol[m];
    room += have(m) - fvol[m];
  }
  // (A donor sharing its content between two outgoing faces may have less room than the
  // deficit: then each material gives its whole share, and the face sweeps less; the
  // acceptor's shortfall becomes void, as Solver::remap says.)
  const double deficit = std::min(aflux - taken, room);
  if (deficit > 0 && room > 0) {
    for (std::size_t m = 0; m <= nslot; ++m) fvol[m] += deficit * (have(m) - fvol[m]) / room;
  }
}

// The fluxes through face (fi, fj), the low face of cell (fi, fj) along the sweep.
template <std::size_t kSlots, bool kAlongX>
void face_fluxes(const SweepArrays& sw, int fi, int fj, double* frac, double* fvol) {
  const Grid& g = sw.grid;
  const std::size_t nslot = kSlots > 0 ? kSlots : sw.nslot;
  const std::size_t cface = g.c(fi, fj);
  const double flux = sw.vf[cface];
  if (flux == 0) {
    sw.flux_slots[cface] = 0;
    for (std::size_t m = kMasked; m < nslot; ++m) zero_fluxes(sw.slots[m], cface);
    sw.f_void[cface] = 0;
    sw.mflux[cface] = 0;
    return;
  }
  // Neighbours along the sweep: offset k cells from the face's high-side cell.
  auto cell_at = [&](int k) { return kAlongX ? g.c(fi + k, fj) : g.c(fi, fj + k); };
  const bool positive = flux > 0;
  const int kd = positive ? -1 : 0, ka = positive ? 0 : -1, ku = positive ? -2 : 1;
  // The donor's share of what it holds that may leave through this face: all of it, or, when
  // its other face along the sweep takes volume out too, the part in proportion to the
  // volumes the two faces sweep. Each face capped alone at all the donor holds let the two
  // together take more than that, and the remainder went negative (mass was created when it
  // was cleared).
  const double* vf_row = &sw.vf[cface];
  const double other_out =
      positive ? std::max(0.0, -vf_row[-sw.step]) : std::max(0.0, vf_row[sw.step]);
  const double out_share = donor_out_share(std::abs(flux), other_out);
  const std::size_t d = cell_at(kd), a = cell_at(ka), up = cell_at(ku);
  const double w = swept_fraction(std::abs(flux), sw.vol_lag[d]);
  const double aflux = std::abs(flux), sgn = positive ? 1.0 : -1.0;
  // A pure donor (one material full to within kPureFraction, no other material, no void)
  // gives that material alone, at most what it holds: the sharing reduces to exactly this (a
  // strip fraction of 1, nothing to renormalise or redistribute), and most faces of a scene
  // have a pure donor, so they skip its divisions.
  if (sw.pure_slot[d] >= kAlone) {
    const std::size_t only = static_cast<std::size_t>(sw.pure_slot[d] - kAlone);
    std::fill(fvol, fvol + nslot + 1, 0.0);
    fvol[only] = std::min(aflux, out_share * sw.slots[only].vol[d]);
  } else {
    const int di = kAlongX ? fi + kd : fi, dj = kAlongX ? fj : fj + kd;
    share_swept_volume<kSlots, kAlongX>(sw, d, di, dj, aflux, out_share, w, positive, frac, fvol);
  }
  double mass_flux = 0;
  std::uint16_t crossing = 0;
  for (std::size_t m = 0; m < nslot; ++m) {
    const SlotArrays& s = sw.slots[m];
    const double fv = fvol[m];
    if (fv <= 0) {
      if (m >= kMasked) zero_fluxes(s, cface);
      continue;
    }
    if (m < kMasked) crossing |= static_cast<std::uint16_t>(1u << m);
    // MUSCL face values where the three-cell stencil is pure in this material; the donor
    // value in mixed regions (a slope across an interface would mix unrelated states).
    const int mi = static_cast<int>(m);
    const bool smooth = full_slot(sw, up) == mi && full_slot(sw, d) == mi && full_slot(sw, a) == mi;
    auto face = [&](const double* q) {
      if (!smooth) return q[d];
      return positive ? muscl_face_value(q[up], q[d], q[a], w)
                      : muscl_face_value(q[a], q[d], q[up], w);
    };
    const std::ptrdiff_t k = static_cast<std::ptrdiff_t>(cface);
    mass_flux += s.strength ? store_face_fluxes<true>(s, k, sgn, fv, face)
                            : store_face_fluxes<false>(s, k, sgn, fv, face);
  }
  sw.flux_slots[cface] = crossing;
  sw.f_void[cface] = sgn * fvol[nslot];
  sw.mflux[cface] = mass_flux;
}

}  // namespace

template <std::size_t kSlots, bool kAlongX>
MESOSHOCK_HOT_LOOPS void face_fluxes_row(const SweepArrays& sw, int fj, int fi_end, bool runs,
                                         FaceRowScratch& scratch) {
  auto& run_bounds = scratch.run_bounds;
  run_bounds.clear();
  if (runs) {
    int fi = 0;
    while (fi < fi_end) {
      const int m = stencil_slot(sw, fi, fj);
      int end = fi + 1;
      if (m >= 0)
        while (end < fi_end && stencil_slot(sw, end, fj) == m) ++end;
      if (m >= 0 && end - fi >= kMinRun) {
        const std::size_t slot = static_cast<std::size_t>(m);
        if (sw.slots[slot].strength)
          pure_run_fluxes<true, kAlongX>(sw, fj, slot, fi, end);
        else
          pure_run_fluxes<false, kAlongX>(sw, fj, slot, fi, end);
        run_bounds.push_back(fi);
        run_bounds.push_back(end);
      }
      fi = end;
    }
  }
  run_bounds.push_back(fi_end);  // sentinel: no run starts at a real face after the last
  std::size_t next_run = 0;
  for (int fi = 0; fi < fi_end; ++fi) {
    if (fi == run_bounds[next_run]) {
      fi = run_bounds[next_run + 1] - 1;
      next_run += 2;
      continue;
    }
    face_fluxes<kSlots, kAlongX>(sw, fi, fj, scratch.frac.data(), scratch.fvol.data());
  }
}

template void face_fluxes_row<0, false>(const SweepArrays&, int, int, bool, FaceRowScratch&);
template void face_fluxes_row<0, true>(const SweepArrays&, int, int, bool, FaceRowScratch&);
template void face_fluxes_row<1, false>(const SweepArrays&, int, int, bool, FaceRowScratch&);
template void face_fluxes_row<1, true>(const SweepArrays&, int, int, bool, FaceRowScratch&);

}  // namespace mesoshock::solver
