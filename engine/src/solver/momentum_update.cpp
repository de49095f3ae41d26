// The node update kernel of a momentum sweep: each node's momentum changes by the momentum its
// dual faces carry (conservative on the dual mesh), and what the update loses of the kinetic
// energy the node had and received is kept per node, to become heat in the cells around it
// (Solver::deposit_kinetic_energy_loss), so that the remap conserves total energy.
#include <algorithm>
#include <cmath>

#include "hot_loops.hpp"
#include "solver/momentum_kernels.hpp"

namespace mesoshock::solver {

template <bool kAlongX>
MESOSHOCK_HOT_LOOPS void update_node_row(const MomentumArrays& ma, int j, NodeMassLimits limits,
                                         bool v_held, bool u_held_lo, bool u_held_hi) {
  const Grid& g = ma.grid;
  const std::ptrdiff_t o = kAlongX ? 1 : ma.off;
  // Plain pointers into node row j; index i is node (i, j), i - o and i + o its neighbours
  // along the sweep.
  const std::size_t row = g.n(0, j);
  const double* m4 = ma.mass4 + row;
  const double* fl = ma.dual_flux + row;
  const double* ur = ma.u + row;
  const double* vr = ma.v + row;
  const double* ua_ur = ma.face_u + row;
  const double* ua_vr = ma.face_v + row;
  double* u_out = ma.u_new + row;
  double* v_out = ma.v_new + row;
  double* loss_out = ma.ke_loss + row;
  const double m_floor = limits.m_floor, m_light = limits.m_light;
  // The update of node i, whole: it reads only the sweep's inputs and writes only node i's
  // results, so a node may be updated again (the held end nodes below).
  auto update_node = [&](int i, bool u_is_held, bool v_is_held) {
    const double m_post = 0.25 * m4[i];
    const double f_in = fl[i - o], f_out = fl[i];
    const double m_pre = m_post - f_in + f_out;
    // Loss of this sweep (the deposit reads only these nodes).
    double loss = 0;
    // One component's conservative update; what it loses of the kinetic energy it carried
    // goes to the node's loss. The momentum flux is f ua and the kinetic-energy flux
    // f ua^2 / 2, as the balance (Solver::count_edge_kinetic_energy) forms it.
    auto update = [&](const double* q, const double* ua, bool held) {
      const double q_prev = q[i - o], qn = q[i], q_next = q[i + o];
      const double ua_in = ua[i - o], ua_out = ua[i];
      double un = (qn * m_pre + f_in * ua_in - f_out * ua_out) / m_post;
      // A light node (a sliver's, under 1e-3 of a full solid node) gets fluxes far larger
      // than its mass, and the ratio is not to be trusted: its velocity stays within the
      // range of the velocities it exchanges with (a top corner node of a steel bed reached
      // -53 km/s otherwise). What that clips is counted in the kinetic-energy loss. (A
      // select, as std::clamp would write it: the loop vectorises.)
      const double lo = std::min(std::min(q_prev, qn), q_next);
      const double hi = std::max(std::max(q_prev, qn), q_next);
      const double clipped = un < lo ? lo : (hi < un ? hi : un);
      un = m_post < m_light ? clipped : un;
      // A symmetry plane holds this component at zero: the plane takes the momentum, and the
      // kinetic energy that goes with it counts as lost here (eq 15).
      if (held) un = 0;
      loss += 0.5 * m_pre * qn * qn + 0.5 * f_in * ua_in * ua_in - 0.5 * f_out * ua_out * ua_out -
              0.5 * m_post * un * un;
      return un;
    };
    u_out[i] = update(ur, ua_ur, u_is_held);
    v_out[i] = update(vr, ua_vr, v_is_held);
    // Per unit of the four cells' mass, as the deposit shares it.
    loss_out[i] = loss / m4[i];
    if (!(m_post > m_floor)) {
      // A node in void carries no momentum; what little its fluxes carried is dropped rather
      // than deposited as heat in the slivers of material around it. (Its values above,
      // divided by a zero mass, are overwritten.)
      u_out[i] = v_out[i] = 0;
      loss_out[i] = 0;
    }
  };
  if (v_held) {
    for (int i = 0; i <= g.nx; ++i)
      update_node(i, (i == 0 && u_held_lo) || (i == g.nx && u_held_hi), true);
    return;
  }
  // A row with no held v: every node as if nothing were held (this loop vectorises), then the
  // end nodes again where a symmetry plane holds u.
#pragma omp simd
  for (int i = 0; i <= g.nx; ++i) update_node(i, false, false);
  if (u_held_lo) update_node(0, true, false);
  if (u_held_hi) update_node(g.nx, true, false);
}

template void update_node_row<false>(const MomentumArrays&, int, NodeMassLimits, bool, bool, bool);
template void update_node_row<true>(const MomentumArrays&, int, NodeMassLimits, bool, bool, bool);

}  // namespace mesoshock::solver
