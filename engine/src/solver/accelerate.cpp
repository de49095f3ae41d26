// The accelerate kernel of the Lagrange step: nodal forces from the stress of the cells around
// each node, the new nodal velocities, and the energy the boundaries put in; and the ghost
// cells' half-step pressure and viscosity that the forces of the edge nodes read.
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {
// Nodes whose mass is below this fraction of a full solid node carry no velocity of their own:
// they sit in void and are reset to rest.
constexpr double kVoidNodeMassFraction = 1e-6;
}  // namespace

void Solver::fill_force_halo() {
  const auto& g = grid_;
  auto& cf = cells_;
  const auto& nf = nodes_;
  const double vcell = g.cell_volume();
  const int j_end = std::min(g.ny, active_rows_);
  // Ghost rows and columns take the half-step pressure and the viscosity of the cells they
  // image, on the predictor's rows (one beyond the active region too).
  const int j_pred = std::min(g.ny, j_end + 1);
  halo_.exchange({{&cf.p_force, Centring::kCell}, {&cf.q, Centring::kCell}},
                 {j_pred, j_end == g.ny});
  // A transmitting top is closed instead by the impedance pressure of the outgoing wave
  // (non-reflecting for normal incidence): p = p0 + rho c v, with neither viscosity nor
  // deviator.
  if (j_end < g.ny || top_ == Boundary::kSymmetry) return;
  for (int i = -Grid::kGhost; i < g.nx + Grid::kGhost; ++i) {
    const int ii = std::clamp(i, 0, g.nx - 1);
    const std::size_t top = g.c(ii, g.ny - 1);
    for (int k = 1; k <= Grid::kGhost; ++k) {
      const std::size_t gc = g.c(i, g.ny - 1 + k);
      const double vn = 0.5 * (nf.v[g.n(ii, g.ny)] + nf.v[g.n(ii + 1, g.ny)]);
      const double rho = cf.mass[top] / vcell;
      cf.p_force[gc] = top_p0_ + rho * cf.cs[top] * (vn - top_v0_);
      cf.q[gc] = 0;
      cf.sxx[gc] = cf.syy[gc] = cf.sxy[gc] = 0;
    }
  }
}

MESOSHOCK_HOT_LOOPS void Solver::accelerate(double dt) {
  const auto& g = grid_;
  auto& cf = cells_;
  auto& nf = nodes_;
  const auto step = nf.lagrange();
  const double vcell = g.cell_volume();
  const int j_end = std::min(g.ny, active_rows_);

  // 2. Accelerate: nodal forces from the stress of the four surrounding cells, F = -int sigma
  //    grad N dA for bilinear N; sigma = -(p + q) I + s. Without a material with strength the
  //    cell deviators s are zero everywhere (update_eos writes them so), and the forces are
  //    those of the pressure alone: -(-pq ax + 0 ay) is pq ax, the same value.
  const bool deviators = any_strength();
  double full_node_mass = 0;
  for (const auto& s : slots_) full_node_mass = std::max(full_node_mass, s.params.rho0);
  full_node_mass *= vcell;
  const double m_floor = kVoidNodeMassFraction * full_node_mass;
  double injected = 0;
  // Row by row through plain pointers: the loops vectorise. Node (i, j) sums over its cells
  // (i-1, j-1), (i, j-1), (i-1, j), (i, j), whose face-normal halves (ax, ay) are
  // (+dy/2, +dx/2), (-dy/2, +dx/2), (+dy/2, -dx/2), (-dy/2, -dx/2).
  const double hx = 0.5 * g.dx, hy = 0.5 * g.dy;
  // One node row. Inlined into the parallel loops below, so that it is compiled with them
  // (MESOSHOCK_HOT_LOOPS).
  auto accelerate_row = [&](int j, auto with_deviators) __attribute__((always_inline)) {
    constexpr bool kDeviators = decltype(with_deviators)::value;
    // Rows of the cells below (lo) and above (hi) the node row; index i is cell i - 1.
    const std::size_t lo = g.c(-1, j - 1), hi = g.c(-1, j);
    const double* p_force = cf.p_force.data();
    const double* q = cf.q.data();
    const double* sxx = cf.sxx.data();
    const double* syy = cf.syy.data();
    const double* sxy = cf.sxy.data();
    const double* m_lo = &cf.mass[lo];
    const double* m_hi = &cf.mass[hi];
    const double* u0 = &step.u0[g.n(0, j)];
    const double* v0 = &step.v0[g.n(0, j)];
    double* u = &nf.u[g.n(0, j)];
    double* v = &nf.v[g.n(0, j)];
#pragma omp simd
    for (int i = 0; i <= g.nx; ++i) {
      double fx = 0, fy = 0;
      auto add_cell = [&](std::size_t c, double ax, double ay) {
        const double pq = p_force[c] + q[c];
        if constexpr (kDeviators) {
          const double sxx_c = sxx[c] - pq, syy_c = syy[c] - pq, sxy_c = sxy[c];
          fx += -(sxx_c * ax + sxy_c * ay);
          fy += -(sxy_c * ax + syy_c * ay);
        } else {
          fx += pq * ax;
          fy += pq * ay;
        }
      };
      add_cell(lo + i, hy, hx);
      add_cell(lo + i + 1, -hy, hx);
      add_cell(hi + i, hy, -hx);
      add_cell(hi + i + 1, -hy, -hx);
      // Nodal mass: a quarter of each surrounding cell's (ghost cells included).
      const double m = 0.25 * (m_lo[i] + m_lo[i + 1] + m_hi[i] + m_hi[i + 1]);
      // A node without mass is set to rest. Written as arithmetic on selects of constants so
      // that the compiler cannot sink the force sums into a branch (it would not then
      // vectorise): keep * x + 0.0 is x where the node moves (x + 0.0 only turns -0 into +0)
      // and +0 where it does not.
      const bool moves = m > m_floor;
      const double keep = moves ? 1.0 : 0.0, m_div = moves ? m : 1.0;
      u[i] = keep * (u0[i] + dt * fx / m_div) + 0.0;
      v[i] = keep * (v0[i] + dt * fy / m_div) + 0.0;
    }
  };
  if (deviators) {
#pragma omp parallel num_threads(threads_)
    {
      const RowBalance::Share share(row_balance_, 0, j_end + 1);
      for (int j = share.begin; j < share.end; ++j) accelerate_row(j, std::true_type{});
    }
  } else {
#pragma omp parallel num_threads(threads_)
    {
      const RowBalance::Share share(row_balance_, 0, j_end + 1);
      for (int j = share.begin; j < share.end; ++j) accelerate_row(j, std::false_type{});
    }
  }
  apply_node_boundaries(nf.u, nf.v);
  // The time-centred velocity feeds only the strain rate (centred_gradient) of the deviators'
  // work below (the strength update takes the end-of-step velocity): a scene without strength
  // has no use for it.
  if (deviators) {
#pragma omp parallel num_threads(threads_)
    {
      const RowBalance::Share share(row_balance_, 0, j_end + 1);
      for (int j = share.begin; j < share.end; ++j)
        for (int i = 0; i <= g.nx; ++i) {
          const std::size_t n = g.n(i, j);
          step.uc[n] = 0.5 * (step.u0[n] + nf.u[n]);
          step.vc[n] = 0.5 * (step.v0[n] + nf.v[n]);
        }
    }
  }
  // Energy put in by the boundaries during the Lagrange step: the change of nodal kinetic
  // energy not paid for by the interior cells' forces (prescribed and externally loaded nodes).
  for (int j = 0; j <= j_end; ++j) {
    // Boundary nodes only: the whole bottom and top rows, the two end nodes of the others.
    const bool edge_row = j == 0 || j == g.ny;
    for (int i = 0; i <= g.nx; i += (edge_row || i == g.nx) ? 1 : g.nx) {
      double m_in = 0, fx_in = 0, fy_in = 0;
      const int cis[4] = {i - 1, i, i - 1, i};
      const int cjs[4] = {j - 1, j - 1, j, j};
      const double sxs[4] = {+1, -1, +1, -1};
      const double sys[4] = {+1, +1, -1, -1};
      for (int k = 0; k < 4; ++k) {
        if (cis[k] < 0 || cjs[k] < 0 || cis[k] >= g.nx || cjs[k] >= g.ny) continue;
        const std::size_t c = g.c(cis[k], cjs[k]);
        m_in += 0.25 * cf.mass[c];
        const double pq = cf.p_force[c] + cf.q[c];
        const double sxx = cf.sxx[c] - pq, syy = cf.syy[c] - pq, sxy = cf.sxy[c];
        const double ax = sxs[k] * 0.5 * g.dy, ay = sys[k] * 0.5 * g.dx;
        fx_in += -(sxx * ax + sxy * ay);
        fy_in += -(sxy * ax + syy * ay);
      }
      const std::size_t n = g.n(i, j);
      const double ub = 0.5 * (step.u0[n] + nf.u[n]), vb = 0.5 * (step.v0[n] + nf.v[n]);
      const double dke = 0.5 * m_in *
                         (nf.u[n] * nf.u[n] + nf.v[n] * nf.v[n] - step.u0[n] * step.u0[n] -
                          step.v0[n] * step.v0[n]);
      injected += dke - dt * (fx_in * ub + fy_in * vb);
    }
  }
  energy_in_ += injected;
  energy_exchanged_ += std::abs(injected);
}

}  // namespace mesoshock::solver
