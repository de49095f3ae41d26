// The momentum remap of each sweep: nodal momentum moved conservatively on the dual mesh
// with the mass fluxes of the material sweep (remap.cpp), and the kinetic energy the remap
// dissipates deposited as heat in the cells around each node, so that the remap conserves
// total energy.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "solver/solver.hpp"

namespace mesoshock::solver {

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
  halo_.exchange({{&cf.mass_post, Centring::kCell}}, {std::min(g.ny, j_end + 1), j_end == g.ny});
  // Mass flux through a face. Outside the mesh the ghost cells' fluxes follow the ghost
  // cells' states, so the dual fluxes of edge nodes match the mass changes of the cells around
  // them: mirrored (and reversed) at a symmetry plane; beside an open side (transmitting or
  // driven) the ghost cell copies the edge cell after the sweep, so it gains what the edge
  // cell gains, and the flux through its far face is the linear extrapolation of the edge
  // cell's two faces. (A copy of the edge face's flux would give the ghost half of the edge
  // nodes' dual cells a mass change other than the one the copy gives it: the edge nodes
  // would not conserve momentum, nor the balance see the kinetic energy that crosses.)
  const bool top_sym = j_end == g.ny && top_ == Boundary::kSymmetry;
  auto face_flux = [&](int i, int j) {
    double sign = 1;
    if (along_x) {
      j = std::clamp(j, 0, j_end - 1);
      if (i < 0) {
        if (left_ == Boundary::kSymmetry) {
          sign = -1, i = -i;
        } else {
          return 2 * mflux[g.c(0, j)] - mflux[g.c(1, j)];
        }
      } else if (i > g.nx) {
        if (right_ == Boundary::kSymmetry) {
          sign = -1, i = 2 * g.nx - i;
        } else {
          return 2 * mflux[g.c(g.nx, j)] - mflux[g.c(g.nx - 1, j)];
        }
      }
    } else {
      i = std::clamp(i, 0, g.nx - 1);
      if (j < 0) {
        if (bottom_ == Boundary::kSymmetry) {
          sign = -1, j = -j;
        } else {
          return 2 * mflux[g.c(i, 0)] - mflux[g.c(i, 1)];
        }
      } else if (j > j_end) {
        if (top_sym) {
          sign = -1, j = 2 * g.ny - j;
        } else if (j_end == g.ny) {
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
  // The momentum remap's scratch: node arrays whose Lagrange-step contents are dead until the
  // next Lagrange step rewrites them (NodeFields::shared).
  const auto scratch = nf.momentum_remap();
  auto& mass4 = scratch.mass4;
  auto& dual_flux = scratch.dual_flux;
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
        // (The direct read is a fast path: off, every node takes node_flux; set_fast_paths.)
        const bool inside = fast_paths_ && row_inside &&
                            (along_x ? (i >= 0 && i + 1 <= g.nx) : (i >= 1 && i <= g.nx - 1));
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
  auto& ua_u = scratch.face_u;
  auto& ua_v = scratch.face_v;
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
  // Kinetic energy carried through the mesh edges by this sweep. The balance counts of node k
  // the share r(k) of its dual mass that lies in the mesh: r = rx(i) ry(j), each factor 1/2 on
  // an edge line of nodes and 1 inside. (Ghost cells mirror or copy the cells inside, so a
  // node's pre- and post-sweep dual masses and the heat it deposits inside split in that same
  // share.) Along a line of nodes k = lo..hi, node k takes F(k - 1) - F(k) less its loss, with
  // F the kinetic-energy flux to the next node and the loss deposited as heat; so the mesh
  // gains sum_k r(k) (F(k - 1) - F(k)) = r(lo) F(lo - 1) - r(hi) F(hi)
  // + sum_k (r(k + 1) - r(k)) F(k), whose last sum has terms only next to the ends. This holds
  // on every side whatever its condition (at a symmetry plane the mirrored fluxes cancel to
  // round-off). A piston's nodes are not updated but prescribed: their kinetic energy changes
  // by vp^2/2 times the change of their mass in the mesh (a quarter of each bottom cell's
  // mass goes to each of its two bottom nodes), and they pass F(0) to the next row.
  {
    auto f_node = [&](std::size_t n) { return ke_flux(ua_u, n) + ke_flux(ua_v, n); };
    const int n_lines = along_x ? g.nx : g.ny;  // nodes of a line: 0..n_lines
    auto r_line = [&](int k) { return (k == 0 || k == n_lines) ? 0.5 : 1.0; };
    const bool piston = bottom_ == Boundary::kPiston;
    // The gain of one line, its nodes at(k) for k in [lo - 1, hi]; prescribed_lo: node lo is
    // a piston node (counted apart).
    auto line_gain = [&](auto at, int hi, bool prescribed_lo) {
      const int k0 = prescribed_lo ? 1 : 0;
      double gain = prescribed_lo ? r_line(1) * f_node(at(0)) : r_line(0) * f_node(at(-1));
      // r changes only next to the ends: k = k0 and k = hi - 1 hold every nonzero term.
      auto term = [&](int k) { return (r_line(k + 1) - r_line(k)) * f_node(at(k)); };
      if (k0 <= hi - 1) gain += term(k0);
      if (hi - 1 > k0) gain += term(hi - 1);
      return gain - r_line(hi) * f_node(at(hi));
    };
    double gain = 0;
    if (along_x) {
      // Node rows 0..j_end; the rows above have not been reached. A piston's row 0 is
      // prescribed: its nodes exchange only with each other along x.
      for (int j = piston ? 1 : 0; j <= j_end; ++j) {
        const double ry = (j == 0 || j == g.ny) ? 0.5 : 1.0;
        gain += ry * line_gain([&](int i) { return g.n(i, j); }, g.nx, false);
      }
    } else {
      // Until the top is reached a line ends at node row j_end, inside the mesh (share 1),
      // where the fluxes are zero.
      for (int i = 0; i <= g.nx; ++i) {
        const double rx = (i == 0 || i == g.nx) ? 0.5 : 1.0;
        gain += rx * line_gain([&](int j) { return g.n(i, j); }, j_end, piston);
      }
    }
    if (piston) {
      const double vp = piston_velocity_now();
      double dm = 0;
      for (int i = 0; i < g.nx; ++i) dm += cf.mass_post[g.c(i, 0)] - cf.mass[g.c(i, 0)];
      gain += 0.25 * vp * vp * dm;
    }
    energy_in_ += gain;
    energy_exchanged_ += std::abs(gain);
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
