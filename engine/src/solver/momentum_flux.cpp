// The momentum flux kernel of a sweep: the dual mesh's masses and mass fluxes from the material
// sweep's cell masses and face mass fluxes, and the velocities the fluxes carry, van Leer's
// monotone face values of u and v. The momentum flux through a dual face is then
// dual_flux * face_u (face_v), the kinetic-energy flux dual_flux * face_u^2 / 2 (+ v).
#include <algorithm>
#include <cmath>

#include "hot_loops.hpp"
#include "solver/momentum_kernels.hpp"

namespace mesoshock::solver {
namespace {

// Mass flux through face (i, j) (the low face of cell (i, j) along the sweep), also beyond the
// mesh edges. Outside the mesh the ghost cells' fluxes follow the ghost cells' states, so the
// dual fluxes of edge nodes match the mass changes of the cells around them: mirrored (and
// reversed) at a symmetry plane; beside an open side (transmitting or driven) the ghost cell
// copies the edge cell after the sweep, so it gains what the edge cell gains, and the flux
// through its far face is the linear extrapolation of the edge cell's two faces. (A copy of
// the edge face's flux would give the ghost half of the edge nodes' dual cells a mass change
// other than the one the copy gives it: the edge nodes would not conserve momentum, nor the
// balance see the kinetic energy that crosses.) Across the sweep the edge rows' fluxes
// continue; above the rows advanced (j_end) nothing moves.
template <bool kAlongX>
double edge_face_flux(const MomentumArrays& ma, const MomentumEdges& e, int i, int j) {
  const Grid& g = ma.grid;
  const double* mflux = ma.mflux;
  const bool top_sym = e.j_end == g.ny && e.top == Boundary::kSymmetry;
  double sign = 1;
  if (kAlongX) {
    j = std::clamp(j, 0, e.j_end - 1);
    if (i < 0) {
      if (e.left == Boundary::kSymmetry) {
        sign = -1, i = -i;
      } else {
        return 2 * mflux[g.c(0, j)] - mflux[g.c(1, j)];
      }
    } else if (i > g.nx) {
      if (e.right == Boundary::kSymmetry) {
        sign = -1, i = 2 * g.nx - i;
      } else {
        return 2 * mflux[g.c(g.nx, j)] - mflux[g.c(g.nx - 1, j)];
      }
    }
  } else {
    i = std::clamp(i, 0, g.nx - 1);
    if (j < 0) {
      if (e.bottom == Boundary::kSymmetry) {
        sign = -1, j = -j;
      } else {
        return 2 * mflux[g.c(i, 0)] - mflux[g.c(i, 1)];
      }
    } else if (j > e.j_end) {
      if (top_sym) {
        sign = -1, j = 2 * g.ny - j;
      } else if (e.j_end == g.ny) {
        return 2 * mflux[g.c(i, g.ny)] - mflux[g.c(i, g.ny - 1)];
      } else {
        j = e.j_end;
      }
    }
  }
  return sign * mflux[g.c(i, j)];
}

// Van Leer's monotone face value of one component (upwind, donor, downwind values) for a dual
// face of Courant number sigma.
inline double face_value(double q_up, double q_dn, double q_dw, double sigma) {
  const double duw = q_dn - q_up, ddw = q_dw - q_dn;
  double limiter = 0;
  if (duw * ddw > 0) {
    const double auw = std::abs(duw), adw = std::abs(ddw);
    const double wind = ddw > 0 ? 1.0 : -1.0;
    limiter = wind * std::min({((2 - sigma) * adw + (1 + sigma) * auw) / 6, auw, adw});
  }
  return q_dn + (1 - sigma) * limiter;
}

}  // namespace

MESOSHOCK_HOT_LOOPS void node_mass4_row(const MomentumArrays& ma, int j, int i_lo, int i_hi) {
  const Grid& g = ma.grid;
  const double* m = ma.mass_post;
  for (int i = i_lo; i < i_hi; ++i)
    ma.mass4[g.n(i, j)] = m[g.c(i - 1, j - 1)] + m[g.c(i, j - 1)] + m[g.c(i - 1, j)] + m[g.c(i, j)];
}

template <bool kAlongX>
MESOSHOCK_HOT_LOOPS void dual_flux_row(const MomentumArrays& ma, const MomentumEdges& edges, int j,
                                       int i_lo, int i_hi, bool direct) {
  const Grid& g = ma.grid;
  const int stride = g.cell_stride();
  const double* mflux = ma.mflux;
  auto face = [&](int i, int jj) { return edge_face_flux<kAlongX>(ma, edges, i, jj); };
  // Dual-mesh flux between node k and node k+1 along the sweep (through cell centre k): the
  // mean of the four faces around it.
  const bool row_inside =
      kAlongX ? (j >= 1 && j <= edges.j_end - 1) : (j >= 0 && j + 1 <= edges.j_end);
  for (int i = i_lo; i < i_hi; ++i) {
    // Away from the mesh edges the four faces are read directly (the same sum);
    // edge_face_flux's clamps and mirrors are needed only at the edges.
    const bool inside =
        direct && row_inside && (kAlongX ? (i >= 0 && i + 1 <= g.nx) : (i >= 1 && i <= g.nx - 1));
    double& f = ma.dual_flux[g.n(i, j)];
    if (!inside) {
      f = kAlongX ? 0.25 * (face(i, j - 1) + face(i, j) + face(i + 1, j - 1) + face(i + 1, j))
                  : 0.25 * (face(i - 1, j) + face(i, j) + face(i - 1, j + 1) + face(i, j + 1));
    } else if (kAlongX) {
      const double* f0 = &mflux[g.c(i, j - 1)];
      const double* f1 = f0 + stride;
      f = 0.25 * (f0[0] + f1[0] + f0[1] + f1[1]);
    } else {
      const double* f0 = &mflux[g.c(i - 1, j)];
      const double* f1 = f0 + stride;
      f = 0.25 * (f0[0] + f0[1] + f1[0] + f1[1]);
    }
  }
}

template <bool kAlongX>
MESOSHOCK_HOT_LOOPS void face_velocity_row(const MomentumArrays& ma, int j, int i_lo, int i_hi) {
  const Grid& g = ma.grid;
  const std::ptrdiff_t o = kAlongX ? 1 : ma.off;
  // Plain pointers into node row j. The donor's neighbours are read on both sides and selected
  // by the flux's sign (loads, then selects): the loop vectorises.
  const std::size_t row = g.n(0, j);
  const double* fl = ma.dual_flux + row;
  const double* m4 = ma.mass4 + row;
  const double* ur = ma.u + row;
  const double* vr = ma.v + row;
  double* ua_ur = ma.face_u + row;
  double* ua_vr = ma.face_v + row;
  // Both components move with the same dual fluxes: the donor node, its Courant number and
  // the dual masses are found once for u and v; each component's arithmetic is that of a
  // separate pass.
#pragma omp simd
  for (int i = i_lo; i < i_hi; ++i) {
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

template void dual_flux_row<false>(const MomentumArrays&, const MomentumEdges&, int, int, int,
                                   bool);
template void dual_flux_row<true>(const MomentumArrays&, const MomentumEdges&, int, int, int, bool);
template void face_velocity_row<false>(const MomentumArrays&, int, int, int);
template void face_velocity_row<true>(const MomentumArrays&, int, int, int);

}  // namespace mesoshock::solver
