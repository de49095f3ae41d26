#pragma once
// The multi-material Eulerian solver of section 3.2 of the seed paper: a Lagrange step with
// artificial viscosity on a staggered grid, then a remap back to the fixed mesh with Youngs'
// PLIC volume-fraction fluxes and van Leer (1977) MUSCL transport of everything else,
// dimensionally split with alternating sweep order. One step reads as the phases below.
#include <cstdint>
#include <vector>

#include "hot_loops.hpp"
#include "mesoshock/boundary.hpp"
#include "mesoshock/timestep_control.hpp"
#include "solver/fields.hpp"
#include "solver/halo.hpp"
#include "solver/momentum_kernels.hpp"
#include "solver/remap_arrays.hpp"
#include "solver/row_balance.hpp"
#include "solver/velocity_gradient.hpp"

namespace mesoshock::solver {

struct Balance {
  double mass = 0;       // kg per unit depth inside the mesh
  double internal = 0;   // J per unit depth
  double kinetic = 0;    // J per unit depth (nodal)
  double mass_in = 0;    // mass that entered through the boundaries
  double energy_in = 0;  // energy that entered (boundary work + advected energy)
  // Energy that crossed the boundaries, gross: the sum over steps of |work| and |flux| of
  // each phase (Lagrange work, internal and kinetic energy advected, slivers removed). The
  // scale of the energy error.
  double energy_exchanged = 0;
};

class Solver {
 public:
  // materials: slot parameters; vf[slot][cell] initial volume fractions on the nx x ny
  // interior (index j*nx+i); state per slot: density, energy; vx, vy per slot initial velocity.
  struct SlotInit {
    MaterialParams params;
    std::vector<float> vf;       // nx*ny
    std::vector<float> density;  // nx*ny, kg/m^3 (0: rho0)
    std::vector<float> energy;   // nx*ny, J/kg
    bool diagnostic = true;
  };
  Solver(const Grid& grid, std::vector<SlotInit> slots, const std::vector<float>& vx,
         const std::vector<float>& vy, Boundary left, Boundary right, Boundary bottom, Boundary top,
         double piston_velocity, double ramp_time, TimestepControl timestep);

  // Advances one step; returns the step size taken.
  double step(double dt_max);
  // Frees the scratch arrays of the step (the remap's fluxes and flags, the Lagrange step's
  // face volumes and forces, the node arrays the Lagrange step and the momentum remap share):
  // about a third of the solver's memory, so that a run's result (snapshot, summary) does not
  // raise its peak. The state stays readable; the solver cannot step again (step throws).
  void release_scratch();
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double cell_updates() const { return cell_updates_; }
  const Grid& grid() const { return grid_; }
  const std::vector<MaterialSlot>& slots() const { return slots_; }
  const CellFields& cells() const { return cells_; }
  const NodeFields& nodes() const { return nodes_; }
  Balance balance() const;
  // Throws std::runtime_error naming the first cell or node whose state is not finite or whose
  // density or volume is negative. Cheap next to a step; the run loop calls it every step.
  void check_state() const;
  const Balance& initial_balance() const { return initial_; }
  double boundary_mass_in() const { return mass_in_; }
  double removed_mass() const { return removed_mass_; }
  double boundary_energy_in() const { return energy_in_; }
  double piston_velocity_now() const;
  // Cell-centred velocity (mean of the four nodes).
  void cell_velocity(int i, int j, double& u, double& v) const {
    // Inline: the time step calls it for every cell.
    const auto& g = grid_;
    u = 0.25 * (nodes_.u[g.n(i, j)] + nodes_.u[g.n(i + 1, j)] + nodes_.u[g.n(i, j + 1)] +
                nodes_.u[g.n(i + 1, j + 1)]);
    v = 0.25 * (nodes_.v[g.n(i, j)] + nodes_.v[g.n(i + 1, j)] + nodes_.v[g.n(i, j + 1)] +
                nodes_.v[g.n(i + 1, j + 1)]);
  }
  // Rows [0, active_rows) are advanced; the rest have not been reached by any wave yet.
  int active_rows() const { return active_rows_; }
  void set_threads(int n) {
    threads_ = n;
    row_balance_.reset(n);
  }
  // Skipping rows no wave has reached (on by default) changes no result, only the work; the
  // switch exists to show that. Call before the first step.
  void set_skip_quiet_rows(bool on) {
    skip_quiet_rows_ = on;
    if (!on) active_rows_ = grid_.ny;
  }
  // The fast paths (on by default) compute their general loop's arithmetic to the bit, only
  // faster: the bodies compiled for one slot, the row loops of the predictor, the corrector
  // and the sweep's cell update, the sweep's runs of pure faces, the momentum remap's interior
  // node fluxes and the strength model's vector loop. Off, every one of them falls back to its
  // general loop; the switch exists so that tests can hold each fast path to that contract
  // (tests/solver/fast_path_test.cpp).
  void set_fast_paths(bool on) { fast_paths_ = on; }
  bool fast_paths() const { return fast_paths_; }

 private:
  // Phases of one step, in order.
  void update_eos();
  template <std::size_t kSlots>
  MESOSHOCK_HOT_LOOPS void update_eos_slots();
  MESOSHOCK_HOT_LOOPS void mix_one_fluid_row(int j, const double* cs_row);
  void compute_viscosity();
  double compute_timestep();
  // The largest per-cell bound of the time-step control over the active cells (timestep.cpp;
  // not const: the row balance times its threads).
  template <bool kSeparate>
  double fastest_signal();
  void lagrange_step(double dt);
  // The Lagrange step's body for a fixed slot count (kSlots > 0) or any (kSlots == 0), as
  // sweep_slots: its kernels in order (pdv.cpp, accelerate.cpp).
  template <std::size_t kSlots>
  MESOSHOCK_HOT_LOOPS void lagrange_step_slots(double dt);
  // 1. Predictor: half-step states and the pressure p_force that accelerates the nodes.
  template <std::size_t kSlots>
  MESOSHOCK_HOT_LOOPS void predict_half_step(double dt);
  // The ghost cells' p_force and q, for the edge nodes' forces; a transmitting top's impedance.
  void fill_force_halo();
  // 2. Nodal forces and velocities, the boundaries' work.
  void accelerate(double dt);
  // 3. Corrector: volumes and energies with the time-centred velocities.
  template <std::size_t kSlots>
  MESOSHOCK_HOT_LOOPS void correct(double dt);
  void update_strength(double dt);
  void remap(bool x_first);
  void sweep(bool along_x);
  // The sweep's body: its kernels in order (remap_kernels.hpp), compiled for a fixed slot
  // count (kSlots > 0: the slot loops are unrolled and the mask tests fold away) or for any
  // (kSlots == 0), and for one direction; the same arithmetic either way.
  template <std::size_t kSlots, bool kAlongX>
  MESOSHOCK_HOT_LOOPS void sweep_slots();
  // The sweep's view of the cell arrays (remap_arrays.hpp), with the slots' views `slots`.
  SweepArrays sweep_arrays(bool along_x, const SlotArrays* slots);
  // The mass and internal energy the sweep's fluxes carry through the mesh edges.
  void count_edge_fluxes(const SweepArrays& sw, bool along_x);
  void remap_momentum(bool along_x);
  // The momentum sweep's body per direction: its kernels in order (momentum_kernels.hpp).
  template <bool kAlongX>
  MESOSHOCK_HOT_LOOPS void remap_momentum_along();
  // The momentum sweep's view of the node arrays.
  MomentumArrays momentum_arrays(bool along_x);
  // The kinetic energy the momentum sweep carries through the mesh edges, into the balance.
  void count_edge_kinetic_energy(const MomentumArrays& ma, bool along_x);
  // The momentum remap's kinetic-energy loss as heat in the cells around each node; in the
  // same pass the sweep's cell masses (mass_post) become the cells' masses.
  void deposit_kinetic_energy_loss();
  // The ghost layers of the slots' state (halo_), on the rows advanced.
  void apply_cell_boundaries();
  // The ghost nodes of a velocity field (halo_), and the piston's nodes held at its velocity.
  void apply_node_boundaries(std::vector<double>& u, std::vector<double>& v) const;
  void update_active_rows();
  void update_active_rows_initial();
  double cell_mass(std::size_t c) const;
  // Whether any material has strength: without, every deviator is zero and stays so.
  bool any_strength() const {
    for (const auto& s : slots_)
      if (s.has_strength()) return true;
    return false;
  }
  double closing_volume(int i, int j) const;

  // Cell (i, j)'s gradient of the time-centred velocity (NodeFields::uc, vc): the corrector's
  // deviator work reads it.
  VelocityGradient centred_gradient(int i, int j) const {
    const auto& g = grid_;
    const std::size_t lo = g.n(0, j), hi = g.n(0, j + 1);
    const auto step = nodes_.lagrange();
    return velocity_gradient(&step.uc[lo], &step.uc[hi], &step.vc[lo], &step.vc[hi],
                             static_cast<std::size_t>(i), 2 * g.dx, 2 * g.dy);
  }
  void face_volume_fluxes(double dt);
  template <std::size_t kSlots>
  // sole: the one material present, or the slot count when none or several are.
  void partition_volume_change(std::size_t c, double d_vol, double* d_vol_m, double& d_void,
                               std::size_t& sole) const;

  Grid grid_;
  std::vector<MaterialSlot> slots_;
  CellFields cells_;
  NodeFields nodes_;
  Boundary left_, right_, bottom_, top_;
  Halo halo_;  // fills every ghost layer, from the four boundaries
  double piston_velocity_, ramp_time_;
  TimestepControl timestep_;
  double time_ = 0;
  // The step the controller allowed last (stability limit and growth cap), before the
  // caller's limit cut it: the growth cap and the closing-pore estimate start from it.
  double dt_allowed_ = 0;
  std::int64_t steps_ = 0;
  double cell_updates_ = 0;
  double mass_in_ = 0, energy_in_ = 0, energy_exchanged_ = 0;
  double removed_mass_ = 0;  // slivers removed by the remap (counted out of mass_in_)
  int active_rows_ = 0;
  int threads_ = 1;
  // Which rows each thread takes in the parallel loops, from the threads' measured speeds.
  RowBalance row_balance_;
  bool skip_quiet_rows_ = true;
  bool fast_paths_ = true;
  bool scratch_released_ = false;
  double top_p0_ = 0;  // ambient pressure outside a transmitting top boundary
  double top_v0_ = 0;  // ambient normal velocity there
  Balance initial_;
};

}  // namespace mesoshock::solver
