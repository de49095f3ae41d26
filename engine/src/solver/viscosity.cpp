// Artificial viscosity: the quadratic (von Neumann-Richtmyer) and linear (Landshoff) terms of
// each compressing cell, from the divergence of the start-of-step velocity.
#include <algorithm>
#include <cmath>

#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {
// Artificial viscosity coefficients: quadratic (von Neumann-Richtmyer) 1.5, the usual
// hydrocode default, and linear (Landshoff) 0.15, above the common 0.06: behind an
// elastic-plastic front in ni-alloy-1 the elastic unloading rings without damping at 0.06
// (a +-10% pressure pattern on the 2000-cell slab), and 0.15 removes it with the plastic front
// still within 0.3% of its Hugoniot speed (tests/solver/slab_test.cpp).
constexpr double kQuadraticQ = 1.5;
constexpr double kLinearQ = 0.15;
}  // namespace

MESOSHOCK_HOT_LOOPS void Solver::compute_viscosity() {
  const auto& g = grid_;
  auto& cf = cells_;
  const auto& u = nodes_.u;
  const auto& v = nodes_.v;
  const double vcell = g.cell_volume();
  const double len = std::sqrt(g.dx * g.dy);
  const int j_end = std::min(g.ny, active_rows_);
  const double two_dx = 2 * g.dx, two_dy = 2 * g.dy;
  // Row by row through plain pointers, the branch as a select: the loop vectorises.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      const double* u_lo = &u[g.n(0, j)];
      const double* u_hi = &u[g.n(0, j + 1)];
      const double* v_lo = &v[g.n(0, j)];
      const double* v_hi = &v[g.n(0, j + 1)];
      const double* mass = &cf.mass[g.c(0, j)];
      const double* cs = &cf.cs[g.c(0, j)];
      const unsigned char* open = &cf.open[g.c(0, j)];
      double* q = &cf.q[g.c(0, j)];
#pragma omp simd
      for (int i = 0; i < g.nx; ++i) {
        const VelocityGradient gr = velocity_gradient(u_lo, u_hi, v_lo, v_hi, i, two_dx, two_dy);
        const double div = gr.dudx + gr.dvdy;
        const double rho = mass[i] / vcell;
        // No viscosity while the cell has open pore space: the mixed-cell closure closes the void
        // first, so the solid is not being compressed and there is no shock in it to spread.
        // (Otherwise the collapse of a nearly empty cell would deposit q dV in the sliver of
        // solid it holds, heating it without bound.) Dissipation comes when the pore has closed
        // and the solids meet.
        const double dl = len * div;
        const double q_shock = rho * (kQuadraticQ * dl * dl - kLinearQ * cs[i] * dl);
        q[i] = ((div < 0) & (rho > 0) & (open[i] == 0)) ? q_shock : 0.0;
      }
    }
  }
}
}  // namespace mesoshock::solver
