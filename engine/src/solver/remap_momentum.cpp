// The momentum remap of each sweep: nodal momentum moved conservatively on the dual mesh
// with the mass fluxes of the material sweep (remap.cpp), and the kinetic energy the remap
// dissipates deposited as heat in the cells around each node, so that the remap conserves
// total energy. The kernels: momentum_kernels.hpp.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "solver/momentum_kernels.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {

void Solver::remap_momentum(bool along_x) {
  // Compiled per direction: the index arithmetic of the direction folds away.
  if (along_x)
    remap_momentum_along<true>();
  else
    remap_momentum_along<false>();
}

MomentumArrays Solver::momentum_arrays(bool along_x) {
  auto& cf = cells_;
  auto& nf = nodes_;
  // The momentum remap's scratch: node arrays whose Lagrange-step contents are dead until the
  // next Lagrange step rewrites them (NodeFields::shared).
  const auto scratch = nf.momentum_remap();
  return {grid_,
          along_x ? 1 : grid_.node_stride(),
          (along_x ? cf.mfx : cf.mfy).data(),
          cf.mass_post.data(),
          nf.u.data(),
          nf.v.data(),
          scratch.mass4.data(),
          scratch.dual_flux.data(),
          scratch.face_u.data(),
          scratch.face_v.data(),
          nf.u_new.data(),
          nf.v_new.data(),
          nf.ke_loss_specific.data()};
}

// The sweep's kernels in order, each over the rows of its parallel loop.
template <bool kAlongX>
void Solver::remap_momentum_along() {
  const auto& g = grid_;
  auto& cf = cells_;
  const int j_end = std::min(g.ny, active_rows_);
  // Cells outside the updated region keep their mass; ghost cells then take the post-sweep
  // mass of the cells they mirror or copy, so wall nodes see a consistent mass.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, j_end, g.ny);
    for (int j = share.begin; j < share.end; ++j)
      for (int i = 0; i < g.nx; ++i) cf.mass_post[g.c(i, j)] = cf.mass[g.c(i, j)];
  }
  halo_.exchange({{&cf.mass_post, Centring::kCell}}, {std::min(g.ny, j_end + 1), j_end == g.ny});
  const MomentumArrays ma = momentum_arrays(kAlongX);
  const MomentumEdges edges{left_, right_, bottom_, top_, j_end};
  // 1. Four times each node's dual mass, once per sweep: the limiter, the update and the heat
  //    deposit all read it.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, -1, j_end + 1 + 1);
    for (int j = share.begin; j < share.end; ++j) node_mass4_row(ma, j, -1, g.nx + 2);
  }
  // 2. The dual fluxes of the nodes (and one beyond each end of every line along the sweep).
  const int ni_lo = kAlongX ? -1 : 0, ni_hi = g.nx + 1;
  const int nj_lo = kAlongX ? 0 : -1, nj_hi = j_end + 1;
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, nj_lo, nj_hi);
    for (int j = share.begin; j < share.end; ++j)
      dual_flux_row<kAlongX>(ma, edges, j, ni_lo, ni_hi, fast_paths_);
  }
  // The limiter reads one flux beyond each end of every line along the sweep (the upwind flux
  // of the end nodes' donors): it is zero there. The array is shared with the Lagrange step
  // (NodeFields::shared), so the zeros are written, not inherited.
  double* dual_flux = ma.dual_flux;
  if (kAlongX) {
    for (int j = nj_lo; j < nj_hi; ++j) dual_flux[g.n(ni_lo - 1, j)] = dual_flux[g.n(ni_hi, j)] = 0;
  } else {
    for (int i = ni_lo; i < ni_hi; ++i) dual_flux[g.n(i, nj_lo - 1)] = dual_flux[g.n(i, nj_hi)] = 0;
  }
  // 3. The face velocities the dual fluxes carry.
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, nj_lo, nj_hi);
    for (int j = share.begin; j < share.end; ++j) face_velocity_row<kAlongX>(ma, j, ni_lo, ni_hi);
  }
  count_edge_kinetic_energy(ma, kAlongX);
  // 4. The nodes' new velocities. Symmetry planes hold the normal velocity component at zero.
  double full = 0;
  for (const auto& s : slots_) full = std::max(full, s.params.rho0);
  const NodeMassLimits limits{1e-6 * full * g.cell_volume(), 1e-3 * full * g.cell_volume()};
  const bool u_held_lo = left_ == Boundary::kSymmetry, u_held_hi = right_ == Boundary::kSymmetry;
#pragma omp parallel num_threads(threads_)
  {
    const RowBalance::Share share(row_balance_, 0, j_end + 1);
    for (int j = share.begin; j < share.end; ++j) {
      const bool v_held =
          (j == 0 && bottom_ == Boundary::kSymmetry) || (j == g.ny && top_ == Boundary::kSymmetry);
      update_node_row<kAlongX>(ma, j, limits, v_held, u_held_lo, u_held_hi);
    }
  }
  // The remapped velocities become the velocities by exchanging the arrays, not by copying.
  // The exchange is exact where the update wrote (nodes (0..nx, 0..j_end)); elsewhere the two
  // arrays agree or are rewritten at once: ghost nodes by apply_node_boundaries below, and the
  // nodes above the active rows are at rest in both (neither is ever written there).
  auto& nf = nodes_;
  std::swap(nf.u, nf.u_new);
  std::swap(nf.v, nf.v_new);
  deposit_kinetic_energy_loss();  // also moves mass_post into mass, in the same pass
  apply_node_boundaries(nf.u, nf.v);
}

// The kinetic energy carried through the mesh edges by this sweep. The balance counts of node k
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
void Solver::count_edge_kinetic_energy(const MomentumArrays& ma, bool along_x) {
  const auto& g = grid_;
  const auto& cf = cells_;
  const int j_end = std::min(g.ny, active_rows_);
  // The kinetic-energy flux from node n to the next along the sweep, f ua^2 / 2 per component.
  auto ke_flux = [&](const double* ua, std::size_t n) {
    return 0.5 * ma.dual_flux[n] * ua[n] * ua[n];
  };
  auto f_node = [&](std::size_t n) { return ke_flux(ma.face_u, n) + ke_flux(ma.face_v, n); };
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
