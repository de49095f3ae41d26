// The time step: the CFL limit of the fastest signal (sound, elastic shear, viscosity, and the
// material's own motion) over the active cells.
#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/solver.hpp"

namespace mesoshock::solver {

// The step's inverse-time bound of one cell: its signal speed and its own speed, combined as the
// time-step control says (mesoshock/timestep_control.hpp). Summed: c + |u| (the safety factor is
// applied once at the end, so that this form's step is exactly what it was before the separate
// form existed); separate: the larger of c / sound and |u| / flow.
template <bool kSeparate>
inline double cell_speed(double c, double u, double inv_sound, double inv_flow) {
  if constexpr (kSeparate) return std::max(c * inv_sound, u * inv_flow);
  return c + u;
}

template <bool kSeparate>
MESOSHOCK_HOT_LOOPS double Solver::fastest_signal() {
  const auto& g = grid_;
  const auto& cf = cells_;
  const double vcell = g.cell_volume();
  const double inv_sound = 1.0 / timestep_.sound, inv_flow = 1.0 / timestep_.flow;
  double fastest = 0;
  const int j_end = std::min(g.ny, active_rows_);
  // Row by row through plain pointers, an empty cell as a zero speed: the loop vectorises.
  // (Every speed is >= 0, so a zero changes no maximum.)
#pragma omp parallel reduction(max : fastest) num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      const double* mass = &cf.mass[g.c(0, j)];
      const double* cs = &cf.cs[g.c(0, j)];
      const double* shear2 = &cf.shear_speed2[g.c(0, j)];
      const double* q = &cf.q[g.c(0, j)];
      const double* u_lo = &nodes_.u[g.n(0, j)];
      const double* u_hi = &nodes_.u[g.n(0, j + 1)];
      const double* v_lo = &nodes_.v[g.n(0, j)];
      const double* v_hi = &nodes_.v[g.n(0, j + 1)];
      double row_fastest = 0;
#pragma omp simd reduction(max : row_fastest)
      for (int i = 0; i < g.nx; ++i) {
        const double rho = mass[i] / vcell;
        // Cells with open pore space carry no stress (cs = 0 there): only their motion counts.
        // Signal speed: sound, elastic shear stiffening (4G/3 rho) and viscosity (2q/rho).
        const double c2 = cs[i] * cs[i] + shear2[i] + 2.0 * q[i] / rho;
        // The cell's velocity: the mean of its four nodes (cell_velocity).
        const double uc = 0.25 * (u_lo[i] + u_lo[i + 1] + u_hi[i] + u_hi[i + 1]);
        const double vc = 0.25 * (v_lo[i] + v_lo[i + 1] + v_hi[i] + v_hi[i + 1]);
        const double speed =
            cell_speed<kSeparate>(std::sqrt(c2), std::sqrt(uc * uc + vc * vc), inv_sound, inv_flow);
        row_fastest = std::max(row_fastest, mass[i] > 0 ? speed : 0.0);
      }
      fastest = std::max(fastest, row_fastest);
    }
  }
  return fastest;
}

double Solver::compute_timestep() {
  // The largest signal speed, then one division: h / max(s) is exactly min(h / s), since a
  // correctly rounded division is monotonic in its divisor.
  const double h = std::min(grid_.dx, grid_.dy);
  const bool separate = timestep_.limit == TimestepControl::Limit::kSeparate;
  const double fastest = separate ? fastest_signal<true>() : fastest_signal<false>();
  const double dt = fastest > 0 ? h / fastest : std::numeric_limits<double>::max();
  return separate ? dt : timestep_.sound * dt;
}
}  // namespace mesoshock::solver
