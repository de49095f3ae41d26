// The remap back to the fixed mesh, dimensionally split with alternating sweep order. Each
// sweep moves, through every face, the volume the face swept in the Lagrange step: the share
// of each material comes from Youngs' PLIC reconstruction in the donor cell, and the density,
// energy, stress and plastic strain it carries from van Leer's (1977) monotonic MUSCL
// reconstruction. Nodal momentum is remapped conservatively on the dual mesh.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include "solver/plic.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {

constexpr double kPure = 1.0 - 1e-9;
// A material is removed from a cell when its volume fraction falls below kSliver, or when the
// remap has left it at less than kMinDensityRatio of its reference density (a sliver whose
// mass was carried off without its volume: no solid expands that far without spalling, and its
// specific energies would diverge). Its mass and energy are counted as removed (RunStats).
constexpr double kSliver = 1e-9;
constexpr double kMinDensityRatio = 0.05;

// van Leer's harmonic slope, zero at extrema: the monotonic limiter of MUSCL.
inline double van_leer_slope(double up, double mid, double down) {
  const double a = mid - up, b = down - mid;
  if (a * b <= 0) return 0;
  return 2 * a * b / (a + b);
}
// The same slope with the extremum test as a select, for loops that vectorise: the quotient is
// formed either way (a + b may then be zero) and dropped at an extremum.
inline double van_leer_slope_select(double up, double mid, double down) {
  const double a = mid - up, b = down - mid;
  const double slope = 2 * a * b / (a + b);
  return a * b <= 0 ? 0.0 : slope;
}

}  // namespace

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
  const bool one = slots_.size() == 1;
  if (along_x)
    one ? sweep_slots<1, true>() : sweep_slots<0, true>();
  else
    one ? sweep_slots<1, false>() : sweep_slots<0, false>();
}

template <std::size_t kSlots, bool kAlongX>
void Solver::sweep_slots() {
  constexpr bool along_x = kAlongX;
  const auto& g = grid_;
  auto& cf = cells_;
  const int j_end = std::min(g.ny, active_rows_);
  const std::size_t nslot = kSlots > 0 ? kSlots : slots_.size();
  // Face index ranges: x faces i in [0, nx] of rows [0, j_end); y faces j in [0, j_end] of
  // columns [0, nx).
  const int fi_end = along_x ? g.nx + 1 : g.nx;
  const int fj_end = along_x ? j_end : j_end + 1;

  auto vf_of = [&](const MaterialSlot& s, std::size_t c) {
    const double v = cf.vol_lag[c];
    return v > 0 ? s.vol[c] / v : 0.0;
  };
  auto void_vf = [&](std::size_t c) {
    const double v = cf.vol_lag[c];
    return v > 0 ? cf.void_vol[c] / v : 0.0;
  };

  // Once per sweep, for every cell a face stencil can reach (two ghost layers along the
  // sweep): the slot that fills the cell and whether it is alone there. The faces then read a
  // byte where they divided volumes, up to four times per face.
  auto& pure_slot = cf.pure_slot;
  constexpr signed char kAlone = CellFields::kAloneFlag;
  const int pj_lo = along_x ? 0 : -Grid::kGhost;
  const int pj_hi = along_x ? j_end : std::min(j_end + Grid::kGhost, g.ny + Grid::kGhost);
  const int pi_lo = along_x ? -Grid::kGhost : 0, pi_hi = along_x ? g.nx + Grid::kGhost : g.nx;
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, pj_lo, pj_hi);
    for (int j = share.begin; j < share.end; ++j)
      for (int i = pi_lo; i < pi_hi; ++i) {
        const std::size_t c = g.c(i, j);
        signed char full = -1;
        std::size_t present = 0;
        for (std::size_t m = 0; m < nslot; ++m) {
          if (!(slots_[m].vol[c] > 0)) continue;
          ++present;
          if (full < 0 && vf_of(slots_[m], c) >= kPure) full = static_cast<signed char>(m);
        }
        if (full >= 0 && present == 1 && cf.void_vol[c] == 0) full |= kAlone;
        pure_slot[c] = full;
      }
  }
  // The slot filling cell c, or -1.
  auto full_slot = [&](std::size_t c) -> int {
    const signed char f = pure_slot[c];
    return f < 0 ? -1 : (f & (kAlone - 1));
  };
  // Whether slot m's flux arrays hold a flux at face k this sweep (CellFields::flux_slots), and
  // the flux itself (zero where the slot does not cross).
  auto& flux_slots = cf.flux_slots;
  constexpr std::size_t kMasked = CellFields::kMaskedSlots;
  auto crosses = [&](std::size_t m, std::size_t k) {
    return m >= kMasked || ((flux_slots[k] >> m) & 1u) != 0;
  };
  auto flux_at = [&](const std::vector<double>& f, std::size_t m, std::size_t k) {
    return crosses(m, k) ? f[k] : 0.0;
  };
  auto zero_fluxes = [](MaterialSlot& s, std::size_t k) {
    s.f_vol[k] = s.f_mass[k] = s.f_energy[k] = 0;
    if (s.has_strength()) s.f_sxx[k] = s.f_syy[k] = s.f_sxy[k] = s.f_szz[k] = s.f_eps[k] = 0;
  };

  // Runs of faces whose four-cell stencil (the donor, the acceptor and the upwind cell, for
  // either sign of the flux) holds one material alone (pure_slot == kAlone | m) take the general
  // loop's pure-donor, smooth-stencil branch at every face. That branch is written here as a
  // loop on plain pointers over the run, with the donor and its neighbours loaded on both sides
  // and selected by the flux's sign: it vectorises. The arithmetic per face is the general
  // loop's, to the bit. In a gas scene a run is a whole row (less the edge faces along x, whose
  // stencils reach the ghost cells); in a powder bed it is a stretch across a particle.
  const std::ptrdiff_t sweep_step = along_x ? 1 : g.cell_stride();
  // Shorter runs go to the general loop (the vector loop's set-up would not pay).
  constexpr int kMinRun = 8;
  const bool runs_allowed = nslot <= kMasked;  // every slot has a bit in flux_slots
  // The slot whose material alone fills face fi's stencil, or -1.
  auto stencil_slot = [&](int fi, int fj) __attribute__((always_inline)) {
    const signed char* ps = &pure_slot[g.c(fi, fj)];
    const signed char f = ps[-2 * sweep_step];
    const bool same = (f >= kAlone) & (ps[-sweep_step] == f) & (ps[0] == f) & (ps[sweep_step] == f);
    return same ? f - kAlone : -1;
  };
  auto pure_run_fluxes = [&](int fj, std::size_t m, int f_lo, int f_hi, auto with_strength)
      __attribute__((always_inline)) {
    constexpr bool kStrength = decltype(with_strength)::value;
    auto& s = slots_[m];
    const std::ptrdiff_t step = sweep_step;
    const std::size_t row = g.c(0, fj);
    const double* vf = &(along_x ? cf.vfx : cf.vfy)[row];
    const double* vol_lag = &cf.vol_lag[row];
    const double* vol = &s.vol[row];
    const double* rho = &s.rho[row];
    const double* e = &s.e[row];
    double* f_vol = &s.f_vol[row];
    double* f_mass = &s.f_mass[row];
    double* f_energy = &s.f_energy[row];
    double* f_void = &cf.f_void[row];
    double* m_flux = &(along_x ? cf.mfx : cf.mfy)[row];
    std::uint16_t* crossing = &flux_slots[row];
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << m);
    // Strength fields (kStrength only).
    const double* sxx = kStrength ? &s.sxx[row] : nullptr;
    const double* syy = kStrength ? &s.syy[row] : nullptr;
    const double* sxy = kStrength ? &s.sxy[row] : nullptr;
    const double* szz = kStrength ? &s.szz[row] : nullptr;
    const double* eps = kStrength ? &s.eps[row] : nullptr;
    double* f_sxx = kStrength ? &s.f_sxx[row] : nullptr;
    double* f_syy = kStrength ? &s.f_syy[row] : nullptr;
    double* f_sxy = kStrength ? &s.f_sxy[row] : nullptr;
    double* f_szz = kStrength ? &s.f_szz[row] : nullptr;
    double* f_eps = kStrength ? &s.f_eps[row] : nullptr;
#pragma omp simd
    for (int fi = f_lo; fi < f_hi; ++fi) {
      const double flux = vf[fi];
      const bool positive = flux > 0;
      // Donor d, acceptor a, upwind up: cells -1, 0, -2 for a positive flux, 0, -1, +1 else.
      const double vl_m1 = vol_lag[fi - step], vl_0 = vol_lag[fi];
      const double v_m1 = vol[fi - step], v_0 = vol[fi];
      const double vd = positive ? vl_m1 : vl_0;
      const double w = std::min(std::abs(flux) / vd, 1.0);
      const double aflux = std::abs(flux), sgn = positive ? 1.0 : -1.0;
      const double fv = std::min(aflux, positive ? v_m1 : v_0);
      // MUSCL face value: van Leer's slope through (up, d, a) for a positive flux, (a, d, up)
      // otherwise; the four cells are read whatever the sign.
      auto face = [&](const double* q) __attribute__((always_inline)) {
        const double q_m2 = q[fi - 2 * step], q_m1 = q[fi - step], q_0 = q[fi], q_p1 = q[fi + step];
        const double q_d = positive ? q_m1 : q_0;
        const double first = positive ? q_m2 : q_m1;
        const double last = positive ? q_0 : q_p1;
        const double slope = van_leer_slope_select(first, q_d, last);
        return q_d + 0.5 * (1.0 - w) * slope;
      };
      const double rho_f = face(rho);
      const double fm = fv * rho_f;
      f_vol[fi] = sgn * fv;
      f_mass[fi] = sgn * fm;
      f_energy[fi] = sgn * fm * face(e);
      if constexpr (kStrength) {
        f_sxx[fi] = sgn * fv * face(sxx);
        f_syy[fi] = sgn * fv * face(syy);
        f_sxy[fi] = sgn * fv * face(sxy);
        f_szz[fi] = sgn * fv * face(szz);
        f_eps[fi] = sgn * fm * face(eps);
      }
      // A face with no flux carries nothing: no bit, no void, no mass (the general loop's
      // first branch); its slot fluxes above are never read.
      const bool moving = flux != 0;
      crossing[fi] = moving ? bit : std::uint16_t{0};
      f_void[fi] = moving ? sgn * 0.0 : 0.0;
      m_flux[fi] = moving ? 0.0 + sgn * fm : 0.0;
    }
  };
#pragma omp parallel num_threads(threads_)
  {
    // Per row: the runs taken by pure_run_fluxes, as [start, end) pairs in face order.
    std::vector<int> run_bounds;
    // Per face of the general loop: PLIC shares and volumes given, per slot and void.
    std::vector<double> frac(nslot + 1), fvol_scratch(nslot + 1);
    const RowBalance::Share share(row_balance_, 0, fj_end);
    for (int fj = share.begin; fj < share.end; ++fj) {
      run_bounds.clear();
      if (runs_allowed) {
        int fi = 0;
        while (fi < fi_end) {
          const int m = stencil_slot(fi, fj);
          int end = fi + 1;
          if (m >= 0)
            while (end < fi_end && stencil_slot(end, fj) == m) ++end;
          if (m >= 0 && end - fi >= kMinRun) {
            const std::size_t slot = static_cast<std::size_t>(m);
            if (slots_[slot].has_strength())
              pure_run_fluxes(fj, slot, fi, end, std::true_type{});
            else
              pure_run_fluxes(fj, slot, fi, end, std::false_type{});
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
        const std::size_t cface = g.c(fi, fj);  // the face is the low face of this cell
        const double flux = along_x ? cf.vfx[cface] : cf.vfy[cface];
        // Neighbours along the sweep: offset k cells from the face's high-side cell.
        auto cell_at = [&](int k) { return along_x ? g.c(fi + k, fj) : g.c(fi, fj + k); };
        if (flux == 0) {
          flux_slots[cface] = 0;
          for (std::size_t m = kMasked; m < nslot; ++m) zero_fluxes(slots_[m], cface);
          cf.f_void[cface] = 0;
          (along_x ? cf.mfx : cf.mfy)[cface] = 0;
          continue;
        }
        const bool positive = flux > 0;
        const int kd = positive ? -1 : 0, ka = positive ? 0 : -1, ku = positive ? -2 : 1;
        const std::size_t d = cell_at(kd), a = cell_at(ka), up = cell_at(ku);
        const double vd = cf.vol_lag[d];
        const double w = std::min(std::abs(flux) / vd, 1.0);  // swept fraction of the donor
        // Youngs' normal from the 3x3 volume-fraction stencil around the donor.
        const int di = along_x ? fi + kd : fi, dj = along_x ? fj : fj + kd;
        auto strip = [&](auto&& vf_at) {
          const double f = vf_at(g.c(di, dj));
          if (f <= 0) return 0.0;
          if (f >= kPure) return 1.0;
          // The eight neighbours, each read once (a read is a division; the corners enter
          // both components).
          const double f_ne = vf_at(g.c(di + 1, dj + 1)), f_e = vf_at(g.c(di + 1, dj)),
                       f_se = vf_at(g.c(di + 1, dj - 1)), f_nw = vf_at(g.c(di - 1, dj + 1)),
                       f_w = vf_at(g.c(di - 1, dj)), f_sw = vf_at(g.c(di - 1, dj - 1)),
                       f_n = vf_at(g.c(di, dj + 1)), f_s = vf_at(g.c(di, dj - 1));
          const double gx = (f_ne + 2 * f_e + f_se - f_nw - 2 * f_w - f_sw) / (8 * g.dx);
          const double gy = (f_ne + 2 * f_n + f_nw - f_se - 2 * f_s - f_sw) / (8 * g.dy);
          // Outward normal (towards less material) in unit-cell coordinates.
          const double nx = -gx * g.dx, ny = -gy * g.dy;
          return along_x ? plic_strip_fraction(f, nx, ny, w, positive)
                         : plic_strip_fraction(f, ny, nx, w, positive);
        };
        const double aflux = std::abs(flux), sgn = positive ? 1.0 : -1.0;
        double* fvol = fvol_scratch.data();
        // A pure donor (one material full to within kPure, no other material, no void) gives
        // that material alone, at most what it holds: the sharing below reduces to exactly this
        // (a strip fraction of 1, nothing to renormalise or redistribute), and most faces of a
        // scene have a pure donor, so they skip its divisions.
        const bool pure = pure_slot[d] >= kAlone;
        const std::size_t only = pure ? static_cast<std::size_t>(pure_slot[d] - kAlone) : nslot;
        if (pure) {
          std::fill(fvol, fvol + nslot + 1, 0.0);
          fvol[only] = std::min(aflux, slots_[only].vol[d]);
        } else {
          double total = 0;
          for (std::size_t m = 0; m < nslot; ++m) {
            const auto& s = slots_[m];
            frac[m] = s.vol[d] > 0 ? strip([&](std::size_t c) { return vf_of(s, c); }) : 0.0;
            total += frac[m];
          }
          frac[nslot] = cf.void_vol[d] > 0 ? strip(void_vf) : 0.0;
          total += frac[nslot];
          if (total <= 0) {
            // Degenerate donor: share by volume fractions.
            total = 0;
            for (std::size_t m = 0; m < nslot; ++m) total += (frac[m] = vf_of(slots_[m], d));
            total += (frac[nslot] = void_vf(d));
            if (total <= 0) {
              // A donor with no volume left to share: what the face swept is void.
              std::fill(frac.begin(), frac.end(), 0.0);
              frac[nslot] = total = 1.0;
            }
          }
          for (std::size_t m = 0; m <= nslot; ++m) frac[m] /= total;
          // Volumes leaving the donor: the PLIC share of each material (void included), never more
          // than the donor holds; what the caps cut off goes to the materials that have room, in
          // proportion to that room. The shares then add up to the swept volume exactly, so no
          // cell is over- or under-filled.
          double taken = 0, room = 0;
          for (std::size_t m = 0; m <= nslot; ++m) {
            const double have = m < nslot ? slots_[m].vol[d] : cf.void_vol[d];
            fvol[m] = std::min(aflux * frac[m], have);
            taken += fvol[m];
            room += have - fvol[m];
          }
          const double deficit = aflux - taken;
          if (deficit > 0 && room > 0) {
            for (std::size_t m = 0; m <= nslot; ++m) {
              const double have = m < nslot ? slots_[m].vol[d] : cf.void_vol[d];
              fvol[m] += deficit * (have - fvol[m]) / room;
            }
          }
        }
        double mass_flux = 0;
        std::uint16_t crossing = 0;
        for (std::size_t m = 0; m < nslot; ++m) {
          auto& s = slots_[m];
          const double fv = fvol[m];
          if (fv <= 0) {
            if (m >= kMasked) zero_fluxes(s, cface);
            continue;
          }
          if (m < kMasked) crossing |= static_cast<std::uint16_t>(1u << m);
          // MUSCL face values where the three-cell stencil is pure in this material; the donor
          // value in mixed regions (a slope across an interface would mix unrelated states).
          const int mi = static_cast<int>(m);
          const bool smooth = full_slot(up) == mi && full_slot(d) == mi && full_slot(a) == mi;
          auto face = [&](const std::vector<double>& q) {
            if (!smooth) return q[d];
            const double slope =
                positive ? van_leer_slope(q[up], q[d], q[a]) : van_leer_slope(q[a], q[d], q[up]);
            return q[d] + 0.5 * (1.0 - w) * slope;
          };
          const double rho_f = face(s.rho);
          const double fm = fv * rho_f;
          s.f_vol[cface] = sgn * fv;
          s.f_mass[cface] = sgn * fm;
          s.f_energy[cface] = sgn * fm * face(s.e);
          if (s.has_strength()) {
            s.f_sxx[cface] = sgn * fv * face(s.sxx);
            s.f_syy[cface] = sgn * fv * face(s.syy);
            s.f_sxy[cface] = sgn * fv * face(s.sxy);
            s.f_szz[cface] = sgn * fv * face(s.szz);
            s.f_eps[cface] = sgn * fm * face(s.eps);
          }
          mass_flux += sgn * fm;
        }
        flux_slots[cface] = crossing;
        cf.f_void[cface] = sgn * fvol[nslot];
        (along_x ? cf.mfx : cf.mfy)[cface] = mass_flux;
      }
    }
  }

  // Boundary bookkeeping: mass and energy carried in through the mesh edges.
  double m_in = 0, e_in = 0;
  const double vp = piston_velocity_now();
  if (along_x) {
    for (int j = 0; j < j_end; ++j) {
      const std::size_t lo = g.c(0, j), hi = g.c(g.nx, j);
      for (std::size_t m = 0; m < nslot; ++m) {
        const auto& s = slots_[m];
        m_in += flux_at(s.f_mass, m, lo) - flux_at(s.f_mass, m, hi);
        e_in += flux_at(s.f_energy, m, lo) - flux_at(s.f_energy, m, hi);
      }
    }
  } else {
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t lo = g.c(i, 0), hi = g.c(i, g.ny);
      for (std::size_t m = 0; m < nslot; ++m) {
        const auto& s = slots_[m];
        const double mb = flux_at(s.f_mass, m, lo);
        m_in += mb;
        e_in += flux_at(s.f_energy, m, lo) + 0.5 * mb * vp * vp * (bottom_ == Boundary::kPiston);
        if (j_end == g.ny) {
          const double mt = flux_at(s.f_mass, m, hi);
          m_in -= mt;
          // Its kinetic energy is counted by remap_momentum, from the momentum fluxes that
          // leave the top nodes (a velocity that varies along the edge, as in a jet, carries
          // more than the face-mean velocity says).
          e_in -= flux_at(s.f_energy, m, hi);
        }
      }
    }
  }
  mass_in_ += m_in;
  energy_in_ += e_in;

  // Apply the fluxes to the interior cells. Removed slivers are summed per row and then in
  // row order, so the balance is the same whatever the thread count.
  const double vcell = g.cell_volume();
  std::vector<double> row_removed_mass(static_cast<std::size_t>(std::max(j_end, 1)), 0.0);
  std::vector<double> row_removed_energy(row_removed_mass.size(), 0.0);
  // One fluid (kSlots == 1, no strength): a row where the fluid fills every cell before and
  // after the sweep, and no cell's remainder is a sliver to remove, takes the general loop's
  // update as a row loop on plain pointers (it vectorises), to the bit. A first pass finds out
  // whether the row qualifies; it writes nothing, so a row that does not is left whole to the
  // general loop.
  // The new volume, mass and energy of a row go to row buffers first (they stay in cache); the
  // state arrays are read once and written once.
  auto single_fluid_row_update = [&](int j, double* vol_new, double* m_new, double* e_new)
      __attribute__((always_inline)) {
    auto& s = slots_[0];
    if (s.has_strength()) return false;
    const std::ptrdiff_t step = along_x ? 1 : g.cell_stride();
    const std::size_t row = g.c(0, j);
    const std::uint16_t* bits = &flux_slots[row];
    const double* f_vol = &s.f_vol[row];
    const double* f_mass = &s.f_mass[row];
    const double* f_energy = &s.f_energy[row];
    const double* f_void = &cf.f_void[row];
    const double* vf = &(along_x ? cf.vfx : cf.vfy)[row];
    double* vol = &s.vol[row];
    double* rho = &s.rho[row];
    double* e = &s.e[row];
    double* void_vol = &cf.void_vol[row];
    double* vol_lag = &cf.vol_lag[row];
    double* mass_post = &cf.mass_post[row];
    const double sliver = kSliver * vcell, density_floor = kMinDensityRatio * s.params.rho0;
    // A slot flux through a face, zero where the slot's bit is clear (its value is stale).
    auto through = [&](const double* f, std::ptrdiff_t k) __attribute__((always_inline)) {
      return (bits[k] & 1u) != 0 ? f[k] : 0.0;
    };
    int general = 0;
#pragma omp simd reduction(+ : general)
    for (int i = 0; i < g.nx; ++i) {
      const double dvol = through(f_vol, i) - through(f_vol, i + step);
      const double dmass = through(f_mass, i) - through(f_mass, i + step);
      const double m_old = rho[i] * vol[i];
      vol_new[i] = vol[i] + dvol;
      m_new[i] = m_old + dmass;
      e_new[i] = (m_old * e[i] + through(f_energy, i) - through(f_energy, i + step)) / m_new[i];
      const bool removed = (vol_new[i] <= sliver) | (m_new[i] <= density_floor * vol_new[i]);
      general += ((vol[i] > 0) & !removed) ? 0 : 1;
    }
    if (general > 0) return false;
#pragma omp simd
    for (int i = 0; i < g.nx; ++i) {
      vol[i] = vol_new[i];
      rho[i] = m_new[i] / vol_new[i];
      e[i] = e_new[i];
      void_vol[i] = std::max(0.0, void_vol[i] + f_void[i] - f_void[i + step]);
      vol_lag[i] += vf[i] - vf[i + step];
      mass_post[i] = 0.0 + m_new[i];
    }
    return true;
  };
#pragma omp parallel num_threads(threads_)
  {
    std::vector<double> vol_row(kSlots == 1 ? g.nx : 0), m_row(vol_row.size()),
        e_row(vol_row.size());
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      if constexpr (kSlots == 1) {
        if (single_fluid_row_update(j, vol_row.data(), m_row.data(), e_row.data())) continue;
      }
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.c(i, j);
        const std::size_t hi = along_x ? g.c(i + 1, j) : g.c(i, j + 1);
        double mass_post = 0;
        for (std::size_t m = 0; m < nslot; ++m) {
          auto& s = slots_[m];
          const bool in_lo = crosses(m, c), in_hi = crosses(m, hi);
          if (!in_lo && !in_hi && !(s.vol[c] > 0)) continue;  // absent, and nothing comes in
          // A flux array's value through the low face (in) and the high face (out), zero where
          // the slot does not cross; the sums below keep the order of a plain flux update.
          auto in = [&](const std::vector<double>& f) { return in_lo ? f[c] : 0.0; };
          auto out = [&](const std::vector<double>& f) { return in_hi ? f[hi] : 0.0; };
          const double dvol = in(s.f_vol) - out(s.f_vol);
          const double dmass = in(s.f_mass) - out(s.f_mass);
          if (s.vol[c] <= 0 && dvol <= 0) continue;
          // A material entering a cell it was absent from brings its whole state with it: the
          // stale values kept for an empty slot must not leak in (0 * inf is NaN).
          const bool had = s.vol[c] > 0;
          if (!had) {
            s.vol[c] = 0;
            s.e[c] = 0;
            if (s.has_strength()) s.sxx[c] = s.syy[c] = s.sxy[c] = s.szz[c] = s.eps[c] = 0;
          }
          const double m_old = had ? s.rho[c] * s.vol[c] : 0.0;
          const double vol_new = s.vol[c] + dvol;
          const double m_new = m_old + dmass;
          if (vol_new <= kSliver * vcell || m_new <= kMinDensityRatio * s.params.rho0 * vol_new) {
            const double e_gone =
                std::max(m_new, 0.0) *
                (m_new > 0 ? (m_old * s.e[c] + in(s.f_energy) - out(s.f_energy)) / m_new : 0.0);
            row_removed_mass[j] += std::max(m_new, 0.0);
            row_removed_energy[j] += e_gone;
            s.vol[c] = 0;
            continue;
          }
          const double e_new = (m_old * s.e[c] + in(s.f_energy) - out(s.f_energy)) / m_new;
          if (s.has_strength()) {
            const double v_old = s.vol[c];
            s.sxx[c] = (s.sxx[c] * v_old + in(s.f_sxx) - out(s.f_sxx)) / vol_new;
            s.syy[c] = (s.syy[c] * v_old + in(s.f_syy) - out(s.f_syy)) / vol_new;
            s.sxy[c] = (s.sxy[c] * v_old + in(s.f_sxy) - out(s.f_sxy)) / vol_new;
            s.szz[c] = (s.szz[c] * v_old + in(s.f_szz) - out(s.f_szz)) / vol_new;
            s.eps[c] = (s.eps[c] * m_old + in(s.f_eps) - out(s.f_eps)) / m_new;
          }
          s.vol[c] = vol_new;
          s.rho[c] = m_new / vol_new;
          s.e[c] = e_new;
          mass_post += m_new;
        }
        cf.void_vol[c] = std::max(0.0, cf.void_vol[c] + cf.f_void[c] - cf.f_void[hi]);
        cf.vol_lag[c] += (along_x ? cf.vfx[c] - cf.vfx[hi] : cf.vfy[c] - cf.vfy[hi]);
        cf.mass_post[c] = mass_post;
      }
    }
  }
  for (std::size_t j = 0; j < row_removed_mass.size(); ++j) {
    mass_in_ -= row_removed_mass[j];
    energy_in_ -= row_removed_energy[j];
    removed_mass_ += row_removed_mass[j];
  }
}

void Solver::remap_momentum(bool along_x) {
  // Compiled per direction: the index arithmetic of the direction folds away.
  if (along_x)
    remap_momentum_along<true>();
  else
    remap_momentum_along<false>();
}

template <bool kAlongX>
void Solver::remap_momentum_along() {
  constexpr bool along_x = kAlongX;
  const auto& g = grid_;
  auto& cf = cells_;
  auto& nf = nodes_;
  const int j_end = std::min(g.ny, active_rows_);
  const auto& mflux = along_x ? cf.mfx : cf.mfy;
  // Cells outside the updated region keep their mass; ghost cells then take the post-sweep
  // mass of the cells they mirror or copy, so wall nodes see a consistent mass.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, j_end, g.ny);
    for (int j = share.begin; j < share.end; ++j)
      for (int i = 0; i < g.nx; ++i) cf.mass_post[g.c(i, j)] = cf.mass[g.c(i, j)];
  }
  const int j_top = std::min(g.ny, j_end + 1);
  for (int j = 0; j < j_top; ++j)
    for (int k = 1; k <= Grid::kGhost; ++k) {
      cf.mass_post[g.c(-k, j)] = cf.mass_post[g.c(left_ == Boundary::kSymmetry ? k - 1 : 0, j)];
      cf.mass_post[g.c(g.nx - 1 + k, j)] =
          cf.mass_post[g.c(right_ == Boundary::kSymmetry ? g.nx - k : g.nx - 1, j)];
    }
  for (int i = -Grid::kGhost; i < g.nx + Grid::kGhost; ++i)
    for (int k = 1; k <= Grid::kGhost; ++k) {
      cf.mass_post[g.c(i, -k)] = cf.mass_post[g.c(i, bottom_ == Boundary::kSymmetry ? k - 1 : 0)];
      if (j_end == g.ny)
        cf.mass_post[g.c(i, g.ny - 1 + k)] =
            cf.mass_post[g.c(i, top_ == Boundary::kSymmetry ? g.ny - k : g.ny - 1)];
    }
  // Mass flux through a face. Outside the mesh the ghost cells' fluxes follow the ghost
  // cells' states: mirrored (and reversed) at a symmetry plane, copied elsewhere, so the dual
  // fluxes of wall nodes match the mass changes of the cells around them.
  const bool top_sym = j_end == g.ny && top_ == Boundary::kSymmetry;
  auto face_flux = [&](int i, int j) {
    double sign = 1;
    if (along_x) {
      j = std::clamp(j, 0, j_end - 1);
      if (i < 0) {
        if (left_ == Boundary::kSymmetry)
          sign = -1, i = -i;
        else
          i = 0;
      } else if (i > g.nx) {
        if (right_ == Boundary::kSymmetry)
          sign = -1, i = 2 * g.nx - i;
        else
          i = g.nx;
      }
    } else {
      i = std::clamp(i, 0, g.nx - 1);
      if (j < 0) {
        if (bottom_ == Boundary::kSymmetry)
          sign = -1, j = -j;
        else
          j = 0;
      } else if (j > j_end) {
        if (top_sym) {
          sign = -1, j = 2 * g.ny - j;
        } else if (j_end == g.ny) {
          // Above an open top the ghost row copies the top row after the sweep, so it gains
          // what the top row gains: the flux through its far face is the linear extrapolation
          // of the top row's two faces. (A copy of the top face's flux would give the ghost
          // half of the top nodes' dual cells a mass change other than the one the copy gives
          // it, and the top nodes would not conserve momentum.)
          return 2 * mflux[g.c(i, g.ny)] - mflux[g.c(i, g.ny - 1)];
        } else {
          j = j_end;
        }
      }
    }
    return sign * mflux[g.c(i, j)];
  };
  // Dual-mesh flux between node k and node k+1 along the sweep (through cell centre k).
  auto node_flux = [&](int i, int j) {
    if (along_x)
      return 0.25 * (face_flux(i, j - 1) + face_flux(i, j) + face_flux(i + 1, j - 1) +
                     face_flux(i + 1, j));
    return 0.25 *
           (face_flux(i - 1, j) + face_flux(i, j) + face_flux(i - 1, j + 1) + face_flux(i, j + 1));
  };
  // Sum of the post-sweep masses of the four cells around each node (four times its dual
  // mass), once per sweep: the limiter, the update and the heat deposit all read it.
  // The momentum remap's scratch reuses node arrays whose contents are dead until the next
  // Lagrange step rewrites them (NodeFields): the start-of-step velocities hold the summed
  // masses and the dual mass fluxes, the time-centred velocities the face velocities.
  auto& mass4 = nf.u0;
  auto& dual_flux = nf.v0;
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, -1, j_end + 1 + 1);
    for (int j = share.begin; j < share.end; ++j)
      for (int i = -1; i <= g.nx + 1; ++i)
        mass4[g.n(i, j)] = cf.mass_post[g.c(i - 1, j - 1)] + cf.mass_post[g.c(i, j - 1)] +
                           cf.mass_post[g.c(i - 1, j)] + cf.mass_post[g.c(i, j)];
  }
  // Index offset between neighbouring nodes along the sweep.
  const std::size_t off = along_x ? 1 : static_cast<std::size_t>(g.node_stride());
  const int ni_lo = along_x ? -1 : 0, ni_hi = along_x ? g.nx + 1 : g.nx + 1;
  const int nj_lo = along_x ? 0 : -1, nj_hi = along_x ? j_end + 1 : j_end + 1;
  // Node fluxes. Away from the mesh edges the four faces are read directly (the same sum as
  // node_flux); face_flux's clamps and mirrors are needed only at the edges.
  const int stride = g.cell_stride();
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, nj_lo, nj_hi);
    for (int j = share.begin; j < share.end; ++j) {
      const bool row_inside = along_x ? (j >= 1 && j <= j_end - 1) : (j >= 0 && j + 1 <= j_end);
      for (int i = ni_lo; i < ni_hi; ++i) {
        const bool inside =
            row_inside && (along_x ? (i >= 0 && i + 1 <= g.nx) : (i >= 1 && i <= g.nx - 1));
        if (!inside) {
          dual_flux[g.n(i, j)] = node_flux(i, j);
          continue;
        }
        if (along_x) {
          const double* f0 = &mflux[g.c(i, j - 1)];
          const double* f1 = f0 + stride;
          dual_flux[g.n(i, j)] = 0.25 * (f0[0] + f1[0] + f0[1] + f1[1]);
        } else {
          const double* f0 = &mflux[g.c(i - 1, j)];
          const double* f1 = f0 + stride;
          dual_flux[g.n(i, j)] = 0.25 * (f0[0] + f0[1] + f1[0] + f1[1]);
        }
      }
    }
  }
  // The limiter below reads one flux beyond each end of every line along the sweep (the
  // upwind flux of the end nodes' donors): it is zero there. The array is the start-of-step
  // velocity's, so the zeros are written, not inherited.
  if (along_x) {
    for (int j = nj_lo; j < nj_hi; ++j) dual_flux[g.n(ni_lo - 1, j)] = dual_flux[g.n(ni_hi, j)] = 0;
  } else {
    for (int i = ni_lo; i < ni_hi; ++i) dual_flux[g.n(i, nj_lo - 1)] = dual_flux[g.n(i, nj_hi)] = 0;
  }
  double full = 0;
  for (const auto& s : slots_) full = std::max(full, s.params.rho0);
  const double m_floor = 1e-6 * full * g.cell_volume();
  const double m_light = 1e-3 * full * g.cell_volume();
  // Symmetry planes hold the normal velocity component at zero.
  auto u_held = [&](int i) {
    return (i == 0 && left_ == Boundary::kSymmetry) || (i == g.nx && right_ == Boundary::kSymmetry);
  };
  auto v_held = [&](int j) {
    return (j == 0 && bottom_ == Boundary::kSymmetry) || (j == g.ny && top_ == Boundary::kSymmetry);
  };
  // Both velocity components move with the same dual mass fluxes, so they are limited and
  // updated in the same loops: the donor node, its Courant number and the dual masses are
  // found once for u and v. Each component's arithmetic is exactly that of a separate pass.
  // The face velocities are kept (ua_u, ua_v); the momentum and kinetic-energy fluxes are
  // f * ua and f * ua^2 / 2, formed where they are used.
  auto& ua_u = nf.uc;
  auto& ua_v = nf.vc;
  const auto& u = nf.u;
  const auto& v = nf.v;
  // Van Leer's monotone face value of one component (upwind, donor, downwind values).
  auto face_value = [](double q_up, double q_dn, double q_dw, double sigma) {
    const double duw = q_dn - q_up, ddw = q_dw - q_dn;
    double limiter = 0;
    if (duw * ddw > 0) {
      const double auw = std::abs(duw), adw = std::abs(ddw);
      const double wind = ddw > 0 ? 1.0 : -1.0;
      limiter = wind * std::min({((2 - sigma) * adw + (1 + sigma) * auw) / 6, auw, adw});
    }
    return q_dn + (1 - sigma) * limiter;
  };
  // Row by row through plain pointers. The donor's neighbours are read on both sides and
  // selected by the flux's sign (loads, then selects, where there were indexed loads): the loop
  // vectorises, and each node's arithmetic is what it was.
  const std::ptrdiff_t o = static_cast<std::ptrdiff_t>(off);
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, nj_lo, nj_hi);
    for (int j = share.begin; j < share.end; ++j) {
      const std::size_t row = g.n(0, j);
      const double* fl = &dual_flux[row];
      const double* m4 = &mass4[row];
      const double* ur = &u[row];
      const double* vr = &v[row];
      double* ua_ur = &ua_u[row];
      double* ua_vr = &ua_v[row];
#pragma omp simd
      for (int i = ni_lo; i < ni_hi; ++i) {
        const double f = fl[i];
        // The donor node dn is this node (f >= 0) or the next one along the sweep; up and dw are
        // its upwind and downwind neighbours.
        const bool positive = f >= 0;
        const double f_prev = fl[i - o], f_next = fl[i + o];
        const double m4_here = m4[i], m4_next = m4[i + o];
        const double m_donor_post = 0.25 * (positive ? m4_here : m4_next);
        const double m_donor_pre = m_donor_post - (positive ? f_prev : f) + (positive ? f : f_next);
        const double courant = std::min(std::abs(f) / m_donor_pre, 1.0);
        const double sigma = m_donor_pre > 0 ? courant : 0.0;
        auto limited = [&](const double* q, double* ua) {
          const double q_prev = q[i - o], q_here = q[i], q_next = q[i + o], q_far = q[i + 2 * o];
          ua[i] = face_value(positive ? q_prev : q_far, positive ? q_here : q_next,
                             positive ? q_next : q_here, sigma);
        };
        limited(ur, ua_ur);
        limited(vr, ua_vr);
      }
    }
  }
  auto ke_flux = [&](const std::vector<double>& ua, std::size_t n) {
    return 0.5 * dual_flux[n] * ua[n] * ua[n];
  };
  // Kinetic energy a component carries out through an open top. The balance counts of each
  // node the share of its dual mass that lies in the mesh: all of it inside, half on a side
  // wall, half on the top row and a quarter in a top corner; the ghost part of the top nodes
  // is refilled by copy, not by the fluxes. So the mesh keeps the top node's share s of the
  // flux B it receives from the node below and of the flux A it sends out, while the node
  // below (share 2s) gives all of its share of B: the mesh loses s (A + B).
  if (!along_x && j_end == g.ny && top_ != Boundary::kSymmetry) {
    for (const auto* ua : {&ua_u, &ua_v}) {
      double out = 0;
      for (int i = 0; i <= g.nx; ++i) {
        const double share = (i == 0 || i == g.nx) ? 0.25 : 0.5;
        out += share * (ke_flux(*ua, g.n(i, g.ny - 1)) + ke_flux(*ua, g.n(i, g.ny)));
      }
      energy_in_ -= out;
    }
  }
  auto& u_new = nf.u_new;
  auto& v_new = nf.v_new;
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, 0, j_end + 1);
    for (int j = share.begin; j < share.end; ++j) {
      // Plain pointers into node row j; index i is node (i, j), i - o and i + o its neighbours
      // along the sweep.
      const std::size_t row = g.n(0, j);
      const double* m4 = &mass4[row];
      const double* fl = &dual_flux[row];
      const double* ur = &u[row];
      const double* vr = &v[row];
      const double* ua_ur = &ua_u[row];
      const double* ua_vr = &ua_v[row];
      double* u_out = &u_new[row];
      double* v_out = &v_new[row];
      double* loss_out = &nf.ke_loss_specific[row];
      // The update of node i, whole: it reads only the sweep's inputs and writes only node i's
      // results, so a node may be updated again (the held end nodes below).
      auto update_node = [&](int i, bool u_is_held, bool v_is_held) {
        const double m_post = 0.25 * m4[i];
        const double f_in = fl[i - o], f_out = fl[i];
        const double m_pre = m_post - f_in + f_out;
        // Loss of this sweep (the deposit reads only these nodes).
        double loss = 0;
        // One component's conservative update; what it loses of the kinetic energy it carried
        // goes to the node's loss (heat, deposit_kinetic_energy_loss). The momentum flux is
        // f ua and the kinetic-energy flux f ua^2 / 2, as ke_flux forms it.
        auto update = [&](const double* q, const double* ua, bool held) {
          const double q_prev = q[i - o], qn = q[i], q_next = q[i + o];
          const double ua_in = ua[i - o], ua_out = ua[i];
          double un = (qn * m_pre + f_in * ua_in - f_out * ua_out) / m_post;
          // A light node (a sliver's, under 1e-3 of a full solid node) gets fluxes far larger
          // than its mass, and the ratio is not to be trusted: its velocity stays within the
          // range of the velocities it exchanges with (a top corner node of a steel bed
          // reached -53 km/s otherwise). What that clips is counted in the kinetic-energy loss.
          // (A select, as std::clamp would write it: the loop vectorises.)
          const double lo = std::min(std::min(q_prev, qn), q_next);
          const double hi = std::max(std::max(q_prev, qn), q_next);
          const double clipped = un < lo ? lo : (hi < un ? hi : un);
          un = m_post < m_light ? clipped : un;
          // A symmetry plane holds this component at zero: the plane takes the momentum, and
          // the kinetic energy that goes with it counts as lost here (eq 15).
          if (held) un = 0;
          loss += 0.5 * m_pre * qn * qn + 0.5 * f_in * ua_in * ua_in -
                  0.5 * f_out * ua_out * ua_out - 0.5 * m_post * un * un;
          return un;
        };
        u_out[i] = update(ur, ua_ur, u_is_held);
        v_out[i] = update(vr, ua_vr, v_is_held);
        // Per unit of the four cells' mass, as the deposit shares it.
        loss_out[i] = loss / m4[i];
        if (!(m_post > m_floor)) {
          // A node in void carries no momentum; what little its fluxes carried is dropped
          // rather than deposited as heat in the slivers of material around it. (Its values
          // above, divided by a zero mass, are overwritten.)
          u_out[i] = v_out[i] = 0;
          loss_out[i] = 0;
        }
      };
      if (v_held(j)) {
        for (int i = 0; i <= g.nx; ++i) update_node(i, u_held(i), true);
        continue;
      }
      // A row with no held v: every node as if nothing were held (this loop vectorises), then
      // the end nodes again where a symmetry plane holds u.
#pragma omp simd
      for (int i = 0; i <= g.nx; ++i) update_node(i, false, false);
      if (u_held(0)) update_node(0, true, false);
      if (u_held(g.nx)) update_node(g.nx, true, false);
    }
  }
  // The remapped velocities become the velocities by exchanging the arrays, not by copying.
  // The exchange is exact where the update wrote (nodes (0..nx, 0..j_end)); elsewhere the two
  // arrays agree or are rewritten at once: ghost nodes by apply_node_boundaries below, and the
  // nodes above the active rows are at rest in both (neither is ever written there).
  std::swap(nf.u, nf.u_new);
  std::swap(nf.v, nf.v_new);
  deposit_kinetic_energy_loss();  // also moves mass_post into mass, in the same pass
  apply_node_boundaries(nf.u, nf.v);
}

// The kinetic energy the momentum remap dissipates becomes heat where it was lost (the usual
// kinetic-energy fix of staggered Lagrange-remap codes), so the remap conserves total energy.
// Each node's loss goes to its interior cells in proportion to the mass they give the node.
MESOSHOCK_HOT_LOOPS void Solver::deposit_kinetic_energy_loss() {
  const auto& g = grid_;
  auto& nf = nodes_;
  auto& cf = cells_;
  const int j_end = std::min(g.ny, active_rows_);
  const bool driven_bottom = bottom_ == Boundary::kPiston;
  const std::size_t node_row = static_cast<std::size_t>(g.node_stride());
  const int nx = g.nx;
#pragma omp parallel num_threads(threads_)
  {
    std::vector<double> de_row(static_cast<std::size_t>(nx));
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      // Prescribed velocity on a driven bottom: nothing was lost at those nodes.
      const bool skip_bottom_nodes = j == 0 && driven_bottom;
      // Each node's loss is shared among its four cells in proportion to their masses, ghost
      // cells included (a wall node's loss belongs to the interior only in the share of mass
      // the interior gives it): the cell of mass m_c gains m_c * loss / (sum of the four
      // masses), i.e. the specific energy ke_loss_specific of each of its four nodes. Nodes in
      // the order (i, j), (i+1, j), (i, j+1), (i+1, j+1). Plain row loops: they vectorise.
      const double* loss_lo = &nf.ke_loss_specific[g.n(0, j)];
      const double* loss_hi = loss_lo + node_row;
      const std::size_t c0 = g.c(0, j);
      double* mass = &cf.mass[c0];
      const double* mass_post = &cf.mass_post[c0];
      double* de = de_row.data();
#pragma omp simd
      for (int i = 0; i < nx; ++i) {
        mass[i] = mass_post[i];  // the sweep's cell mass becomes the cell's mass
        double d = 0;
        if (!skip_bottom_nodes) d += loss_lo[i] + loss_lo[i + 1];
        d += loss_hi[i] + loss_hi[i + 1];
        // An empty cell gains nothing (and a zero gain leaves every energy as it was).
        de[i] = mass_post[i] > 0 ? d : 0.0;
      }
      for (auto& s : slots_) {
        double* e = &s.e[c0];
        const double* vol = &s.vol[c0];
#pragma omp simd
        for (int i = 0; i < nx; ++i) e[i] = ((vol[i] > 0) & (de[i] != 0)) ? e[i] + de[i] : e[i];
      }
    }
  }
}

}  // namespace mesoshock::solver
