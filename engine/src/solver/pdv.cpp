// The PdV step of the Lagrange step (CloverLeaf's PdV kernel, predictor and corrector): the
// volumes the faces sweep, the mixed-cell closure that shares a cell's volume change among its
// materials, the predictor's half-step states and pressure, and the corrector that updates
// volumes and energies with the time-centred velocities. The step in order:
// lagrange_step_slots. The nodal forces and the cell work use the same discrete gradients, so
// the step conserves total energy exactly.
#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/lagrange_cell.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {

MESOSHOCK_HOT_LOOPS void Solver::face_volume_fluxes(double dt) {
  // Volume swept by each face during the step, with the time-centred nodal velocities.
  const auto& g = grid_;
  auto& cf = cells_;
  const auto step = nodes_.lagrange();
  const auto& u0 = step.u0;
  const auto& v0 = step.v0;
  const auto& u1 = nodes_.u;
  const auto& v1 = nodes_.v;
  const int j_end = std::min(g.ny, active_rows_);
  const double kx = 0.25 * dt * g.dy, ky = 0.25 * dt * g.dx;
  // Two plain row loops (x faces of rows [0, j_end), y faces of rows [0, j_end]): they
  // vectorise.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, 0, j_end + 1);
    for (int j = share.begin; j < share.end; ++j) {
      if (j < j_end) {
        const double* u0_lo = &u0[g.n(0, j)];
        const double* u1_lo = &u1[g.n(0, j)];
        const double* u0_hi = &u0[g.n(0, j + 1)];
        const double* u1_hi = &u1[g.n(0, j + 1)];
        double* vfx = &cf.vfx[g.c(0, j)];
#pragma omp simd
        for (int i = 0; i <= g.nx; ++i) vfx[i] = kx * (u0_lo[i] + u1_lo[i] + u0_hi[i] + u1_hi[i]);
      }
      const double* v0_row = &v0[g.n(0, j)];
      const double* v1_row = &v1[g.n(0, j)];
      double* vfy = &cf.vfy[g.c(0, j)];
#pragma omp simd
      for (int i = 0; i < g.nx; ++i)
        vfy[i] = ky * (v0_row[i] + v1_row[i] + v0_row[i + 1] + v1_row[i + 1]);
    }
  }
}

// Mixed-cell closure: how a cell's volume change is shared among its materials. Void takes
// compression first (a pore closes before the solid around it is compressed) and takes all
// expansion while present (a solid does not go into tension next to open pore space); what is
// left is shared by the solids in proportion to their volumes (equal volumetric strain, which
// keeps sum p_m dV_m = p dV in void-free cells so each material does its own PdV work).
// Inline (called per cell by the predictor and the corrector, both in this file); kSlots as
// for lagrange_step_slots.
template <std::size_t kSlots>
inline void Solver::partition_volume_change(std::size_t c, double d_vol, double* d_vol_m,
                                            double& d_void, std::size_t& sole) const {
  const std::size_t nslot = kSlots > 0 ? kSlots : slots_.size();
  const double vvoid = cells_.void_vol[c];
  double rest = d_vol;
  d_void = 0;
  if (vvoid > 0) {
    // Void takes compression until it is gone; it takes all expansion of a cell with open
    // pore space; a closed cell (void below kOpenPoreFraction) expands with its solids.
    const bool open = cells_.open[c];
    if (d_vol < 0)
      d_void = std::max(d_vol, -vvoid);
    else
      d_void = open ? d_vol : 0.0;
    rest = d_vol - d_void;
  }
  double vs = 0;
  std::size_t present = 0, last = 0;
  for (std::size_t m = 0; m < nslot; ++m) {
    const double v = slots_[m].vol[c];
    vs += v;
    if (v > 0) ++present, last = m;
  }
  sole = present == 1 ? last : nslot;
  if (present == 1) {
    // A single solid takes the whole change (exactly: no share to round). One loop with a
    // select, not a zeroing loop and a store: the compiler made the zeroing a memset call per
    // cell.
    for (std::size_t m = 0; m < nslot; ++m) d_vol_m[m] = m == last ? rest : 0.0;
  } else {
    const double share = vs > 0 ? rest / vs : 0.0;  // one division per cell, not per slot
    for (std::size_t m = 0; m < nslot; ++m) d_vol_m[m] = slots_[m].vol[c] * share;
  }
  if (vs <= 0) d_void = d_vol;
}

void Solver::lagrange_step(double dt) {
  // A single-material scene takes a body compiled for one slot (a fast path: see
  // set_fast_paths).
  if (slots_.size() == 1 && fast_paths_)
    lagrange_step_slots<1>(dt);
  else
    lagrange_step_slots<0>(dt);
}
template <std::size_t kSlots>
void Solver::lagrange_step_slots(double dt) {
  predict_half_step<kSlots>(dt);
  fill_force_halo();
  accelerate(dt);
  correct<kSlots>(dt);
}

template <std::size_t kSlots>
void Solver::predict_half_step(double dt) {
  const auto& g = grid_;
  auto& cf = cells_;
  auto& nf = nodes_;
  const auto step = nf.lagrange();
  const double vcell = g.cell_volume();
  const int j_end = std::min(g.ny, active_rows_);
  const std::size_t nslot = kSlots > 0 ? kSlots : slots_.size();

  // 1. Predictor: half-step material states with the start-of-step velocities, to centre the
  //    pressure that accelerates the nodes.
  // Start-of-step velocities, on the active rows (with the ghost nodes around them): the rest
  // of the mesh is at rest, and no loop reads u0, v0 there.
  const int jn_end = std::min(g.ny + Grid::kGhost, j_end + Grid::kGhost);
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, -Grid::kGhost, jn_end + 1);
    for (int j = share.begin; j < share.end; ++j) {
      const std::size_t n0 = g.n(-Grid::kGhost, j), n1 = g.n(g.nx + Grid::kGhost, j) + 1;
      std::copy(nf.u.begin() + n0, nf.u.begin() + n1, step.u0.begin() + n0);
      std::copy(nf.v.begin() + n0, nf.v.begin() + n1, step.v0.begin() + n0);
    }
  }
  face_volume_fluxes(0.5 * dt);
  // One row beyond the active region too: its (resting) pressure loads the top active nodes.
  const int j_pred = std::min(g.ny, j_end + 1);
  // Row by row: the volume change of every cell shared among its materials, then each
  // material's half-step state through one EOS call per material and row on the cells that
  // hold it, then the cells' pressure (eq 34).
#pragma omp parallel num_threads(threads_)
  {
    const std::size_t nx = static_cast<std::size_t>(g.nx);
    std::vector<double> dvm(nslot);
    // Per material, its cells of the row and their half-step state ([slot][k]).
    std::vector<std::size_t> at(nslot * nx), count(nslot), sole_row(nx);
    std::vector<double> rho_h(nslot * nx), e_h(nslot * nx), p_h(nslot * nx), c_h(nslot * nx);
    // One material (kSlots == 1): a row where it fills every cell, with no void, takes the
    // loops below as row loops on plain pointers (they vectorise) and one EOS call on the whole
    // row, to the bit: its volume change is the cell's (partition_volume_change with one
    // material present and no void). A row that does not qualify goes to the general loops,
    // which rewrite the row buffers.
    auto single_material_row = [&](int j) __attribute__((always_inline)) {
      auto& s = slots_[0];
      const std::size_t c0 = g.c(0, j);
      const std::ptrdiff_t up = g.cell_stride();
      const double* vfx = &cf.vfx[c0];
      const double* vfy = &cf.vfy[c0];
      const double* void_vol = &cf.void_vol[c0];
      const double* vol = &s.vol[c0];
      const double* rho = &s.rho[c0];
      const double* e = &s.e[c0];
      const double* p = &s.p[c0];
      const double* q = &cf.q[c0];
      double* rho_half = rho_h.data();
      double* e_half = e_h.data();
      int general = 0;
#pragma omp simd reduction(+ : general)
      for (int i = 0; i < g.nx; ++i) {
        const double d = cell_volume_change(vfx + i, vfy + i, up);
        const HalfStepState h = half_step_state(rho[i], vol[i], e[i], p[i], q[i], d);
        rho_half[i] = h.rho;
        e_half[i] = h.e;
        general += ((vol[i] > 0) & !(void_vol[i] > 0)) ? 0 : 1;
      }
      if (general > 0) return false;
      // The half-step pressure replaces the start-of-step one, which nothing reads after the
      // predictor (update_eos recomputes it at the end of the step).
      double* p_half = &s.p[c0];
      s.eos->pressure_soundspeed(nx, rho_half, e_half, p_half, c_h.data());
      const unsigned char* open = &cf.open[c0];
      double* p_force = &cf.p_force[c0];
#pragma omp simd
      for (int i = 0; i < g.nx; ++i)
        p_force[i] = open[i] ? 0.0 : (0.0 + p_half[i] * vol[i]) / vcell;
      return true;
    };
    const RowBalance::Share share(row_balance_, 0, j_pred);
    for (int j = share.begin; j < share.end; ++j) {
      if constexpr (kSlots == 1) {
        if (single_material_row(j)) continue;
      }
      // Each cell's half-step state goes straight to the list of each material it holds (a cell
      // of one material, most of them, to that material's alone); absent materials get no
      // half-step pressure.
      std::fill(count.begin(), count.end(), std::size_t{0});
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.c(i, j);
        const double dv = cell_volume_change(&cf.vfx[c], &cf.vfy[c], g.cell_stride());
        double dvoid;
        std::size_t sole;
        partition_volume_change<kSlots>(c, dv, dvm.data(), dvoid, sole);
        sole_row[i] = sole;
        auto half_step = [&](std::size_t m) __attribute__((always_inline)) {
          auto& s = slots_[m];
          const HalfStepState h =
              half_step_state(s.rho[c], s.vol[c], s.e[c], s.p[c], cf.q[c], dvm[m]);
          const std::size_t k = m * nx + count[m]++;
          rho_h[k] = h.rho;
          e_h[k] = h.e;
          at[k] = c;
        };
        if (sole < nslot) {
          half_step(sole);
        } else {
          for (std::size_t m = 0; m < nslot; ++m)
            if (slots_[m].vol[c] > 0) half_step(m);
        }
      }
      for (std::size_t m = 0; m < nslot; ++m) {
        const std::size_t k = count[m];
        if (k == 0) continue;
        auto& s = slots_[m];
        const std::size_t o = m * nx;
        s.eos->pressure_soundspeed(k, &rho_h[o], &e_h[o], &p_h[o], &c_h[o]);
        for (std::size_t q = 0; q < k; ++q) s.p[at[o + q]] = p_h[o + q];
      }
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.c(i, j);
        double p = 0;
        const std::size_t sole = sole_row[i];
        if (sole < nslot) {
          p += slots_[sole].p[c] * slots_[sole].vol[c];
        } else {
          for (std::size_t m = 0; m < nslot; ++m) {
            const auto& s = slots_[m];
            if (s.vol[c] > 0) p += s.p[c] * s.vol[c];
          }
        }
        // Open pore space: no stress on the nodes (kOpenPoreFraction).
        cf.p_force[c] = cf.open[c] ? 0.0 : p / vcell;
      }
    }
  }
}

template <std::size_t kSlots>
void Solver::correct(double dt) {
  const auto& g = grid_;
  auto& cf = cells_;
  const double vcell = g.cell_volume();
  const int j_end = std::min(g.ny, active_rows_);
  const std::size_t nslot = kSlots > 0 ? kSlots : slots_.size();
  const bool deviators = any_strength();

  // 3. Corrector: volumes and energies with the time-centred velocities.
  face_volume_fluxes(dt);
  // One fluid (kSlots == 1, no deviators): a row where every cell holds the fluid with mass and
  // no void takes the loop below as a row loop on plain pointers (it vectorises), to the bit:
  // the whole volume change is the fluid's (partition_volume_change with one material present
  // and no void) and there is no deviator work. The new state goes to row buffers first; a row
  // that does not qualify is left to the general loop, which rewrites all that was stored.
  auto single_fluid_row = [&](int j, double* vol_new, double* rho_new, double* e_new)
      __attribute__((always_inline)) {
    auto& s = slots_[0];
    const std::size_t c0 = g.c(0, j);
    const std::ptrdiff_t up = g.cell_stride();
    const double* vfx = &cf.vfx[c0];
    const double* vfy = &cf.vfy[c0];
    const double* mass = &cf.mass[c0];
    const double* p_force = &cf.p_force[c0];
    const double* q = &cf.q[c0];
    const double* void_vol = &cf.void_vol[c0];
    const double* p_half = &s.p[c0];  // half-step pressure since the predictor
    double* vol = &s.vol[c0];
    double* rho = &s.rho[c0];
    double* e = &s.e[c0];
    double* vol_lag = &cf.vol_lag[c0];
    int general = 0;
#pragma omp simd reduction(+ : general)
    for (int i = 0; i < g.nx; ++i) {
      const double dv = cell_volume_change(vfx + i, vfy + i, up);
      const double w_cell = cell_pdv_work(p_force[i], q[i], dv);
      const double w = -p_half[i] * dv;
      const CorrectedState m = corrected_state(vol[i], rho[i], e[i], dv, w);
      vol_new[i] = m.vol;
      rho_new[i] = m.rho;
      // The rest of the cell's work as the general loop shares it (w_own: the sum, from zero,
      // of the materials' own work).
      const double w_own = 0.0 + w;
      e_new[i] = m.e + (w_cell - w_own) / mass[i];
      // The general loop writes the same Lagrangian volume, so it may be stored already.
      vol_lag[i] = vcell + dv;
      general += ((mass[i] > 0) & (vol[i] > 0) & !(void_vol[i] > 0)) ? 0 : 1;
    }
    if (general > 0) return false;
#pragma omp simd
    for (int i = 0; i < g.nx; ++i) {
      vol[i] = vol_new[i];
      rho[i] = rho_new[i];
      e[i] = e_new[i];
    }
    return true;
  };
#pragma omp parallel num_threads(threads_)
  {
    std::vector<double> vol_row(kSlots == 1 && !deviators ? g.nx : 0), rho_row(vol_row.size()),
        e_row(vol_row.size());
    std::vector<double> dvm(nslot);  // a cell's volume change per material
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      if constexpr (kSlots == 1) {
        if (!deviators && single_fluid_row(j, vol_row.data(), rho_row.data(), e_row.data()))
          continue;
      }
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.c(i, j);
        const double dv = cell_volume_change(&cf.vfx[c], &cf.vfy[c], g.cell_stride());
        cf.vol_lag[c] = vcell + dv;
        const double mass = cf.mass[c];
        if (mass <= 0) {
          cf.void_vol[c] += dv;
          continue;
        }
        // Cell work: -(p + q) dV + s:d V dt, exactly what the nodal forces did. The deviator's
        // part needs the time-centred strain rate, the same discrete gradient as the nodal
        // forces; without deviators it is zero (and so is every material's, below).
        double w_cell = cell_pdv_work(cf.p_force[c], cf.q[c], dv);
        double dudx = 0, dvdy = 0, dxy = 0;
        if (deviators) {
          const VelocityGradient gr = centred_gradient(i, j);
          dudx = gr.dudx;
          dvdy = gr.dvdy;
          dxy = 0.5 * (gr.dudy + gr.dvdx);
          w_cell += (cf.sxx[c] * dudx + cf.syy[c] * dvdy + 2 * cf.sxy[c] * dxy) * vcell * dt;
        }
        double dvoid;
        std::size_t sole;
        partition_volume_change<kSlots>(c, dv, dvm.data(), dvoid, sole);
        double w_own = 0;
        const bool open = cf.open[c];
        auto material_work = [&](std::size_t m) __attribute__((always_inline)) {
          auto& s = slots_[m];
          double w = -s.p[c] * dvm[m];  // half-step pressure
          if (s.has_strength() && !open)
            w += (s.sxx[c] * dudx + s.syy[c] * dvdy + 2 * s.sxy[c] * dxy) * s.vol[c] * dt;
          const CorrectedState next = corrected_state(s.vol[c], s.rho[c], s.e[c], dvm[m], w);
          s.vol[c] = next.vol;
          s.rho[c] = next.rho;
          s.e[c] = next.e;
          w_own += w;
        };
        // A cell of one material (most of them) visits that slot alone; the loop would skip
        // the others, which hold no volume (and still hold none after it).
        if (sole < nslot) {
          material_work(sole);
        } else {
          for (std::size_t m = 0; m < nslot; ++m)
            if (slots_[m].vol[c] > 0) material_work(m);
        }
        // What the materials' own work does not account for (viscous heating; a cell whose void
        // ran out within the step) is shared by mass, so the cell's energy matches the work its
        // nodes did.
        const double rest = (w_cell - w_own) / mass;
        if (sole < nslot) {
          slots_[sole].e[c] += rest;
        } else {
          for (std::size_t m = 0; m < nslot; ++m)
            if (slots_[m].vol[c] > 0) slots_[m].e[c] += rest;
        }
        cf.void_vol[c] += dvoid;
      }
    }
  }
}

}  // namespace mesoshock::solver
