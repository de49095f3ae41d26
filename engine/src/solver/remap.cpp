// The remap back to the fixed mesh, dimensionally split with alternating sweep order. Each
// sweep moves, through every face, the volume the face swept in the Lagrange step: the share
// of each material comes from Youngs' PLIC reconstruction in the donor cell, and the density,
// energy, stress and plastic strain it carries from van Leer's (1977) monotonic MUSCL
// reconstruction. Nodal momentum is remapped after each material sweep (remap_momentum.cpp).
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include "solver/plic.hpp"
#include "solver/remap_cell.hpp"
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
  // (The one-slot body is a fast path: see set_fast_paths.)
  const bool one = slots_.size() == 1 && fast_paths_;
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
  // Every slot must have a bit in flux_slots; and the runs are a fast path (set_fast_paths).
  const bool runs_allowed = nslot <= kMasked && fast_paths_;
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
        // The donor's share of what it holds that may leave through this face: all of it, or,
        // when its other face along the sweep takes volume out too, the part in proportion to
        // the volumes the two faces sweep. Each face capped alone at all the donor holds let
        // the two together take more than that, and the remainder went negative (mass was
        // created when it was cleared).
        const double* vf_row = &(along_x ? cf.vfx : cf.vfy)[cface];
        const double other_out =
            positive ? std::max(0.0, -vf_row[-sweep_step]) : std::max(0.0, vf_row[sweep_step]);
        const double out_share = donor_out_share(std::abs(flux), other_out);
        const std::size_t d = cell_at(kd), a = cell_at(ka), up = cell_at(ku);
        const double vd = cf.vol_lag[d];
        const double w = swept_fraction(std::abs(flux), vd);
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
          fvol[only] = std::min(aflux, out_share * slots_[only].vol[d]);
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
            const double have = out_share * (m < nslot ? slots_[m].vol[d] : cf.void_vol[d]);
            fvol[m] = std::min(aflux * frac[m], have);
            taken += fvol[m];
            room += have - fvol[m];
          }
          // (A donor sharing its content between two outgoing faces may have less room than
          // the deficit: then each material gives its whole share, and the face sweeps less;
          // the acceptor's shortfall becomes void, as remap() says.)
          const double deficit = std::min(aflux - taken, room);
          if (deficit > 0 && room > 0) {
            for (std::size_t m = 0; m <= nslot; ++m) {
              const double have = out_share * (m < nslot ? slots_[m].vol[d] : cf.void_vol[d]);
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
            return positive ? muscl_face_value(q[up], q[d], q[a], w)
                            : muscl_face_value(q[a], q[d], q[up], w);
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

  // Boundary bookkeeping: mass and internal energy carried in through the mesh edges (the
  // kinetic energy that crosses them is counted by remap_momentum, from the dual fluxes).
  double m_in = 0, e_in = 0;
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
      const AdvectedState a =
          advected_state(vol[i], rho[i] * vol[i], e[i], through(f_vol, i), through(f_vol, i + step),
                         through(f_mass, i), through(f_mass, i + step), through(f_energy, i),
                         through(f_energy, i + step));
      vol_new[i] = a.vol;
      m_new[i] = a.mass;
      e_new[i] = a.e;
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
          const AdvectedState next =
              advected_state(s.vol[c], m_old, s.e[c], in(s.f_vol), out(s.f_vol), in(s.f_mass),
                             out(s.f_mass), in(s.f_energy), out(s.f_energy));
          const double vol_new = next.vol, m_new = next.mass;
          if (vol_new <= kSliver * vcell || m_new <= kMinDensityRatio * s.params.rho0 * vol_new) {
            const double e_gone = std::max(m_new, 0.0) * (m_new > 0 ? next.e : 0.0);
            row_removed_mass[j] += std::max(m_new, 0.0);
            // Its kinetic energy goes with it: the cell gave each of its four nodes a quarter
            // of its mass, at the nodes' velocities before this sweep's momentum remap (which
            // no longer sees the mass).
            const auto& nu = nodes_.u;
            const auto& nv = nodes_.v;
            double u2 = 0;
            for (const std::size_t n : {g.n(i, j), g.n(i + 1, j), g.n(i, j + 1), g.n(i + 1, j + 1)})
              u2 += nu[n] * nu[n] + nv[n] * nv[n];
            row_removed_energy[j] += e_gone + std::max(m_new, 0.0) * 0.125 * u2;
            s.vol[c] = 0;
            continue;
          }
          const double e_new = next.e;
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
    energy_exchanged_ += std::abs(row_removed_energy[j]);
    removed_mass_ += row_removed_mass[j];
  }
}

}  // namespace mesoshock::solver
