// One step of the solver, read top to bottom as its phases (after CloverLeaf's hydro cycle):
// equation of state -> viscosity -> time step -> Lagrange step (predict, accelerate, correct)
// -> strength -> remap (alternating sweep order) -> boundaries.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {
// Rows of margin kept active above the highest disturbed row. A physical signal crosses at
// most one cell per step at the CFL numbers used, but one step's stencils reach further (the
// nodal forces and the deviator update a row each, the remap's donor and slope cells two per
// sweep). Four rows proved short for a bed with strength (Powder.SkippingQuietRowsChangesNoResult,
// which holds skipping to the bit, then differed in the sixth digit); eight hold it.
constexpr int kActiveMargin = 8;
}  // namespace

double Solver::step(double dt_max) {
  if (scratch_released_) throw std::logic_error("Solver::step after release_scratch()");
  // The constructor and every step end with the boundaries applied and the EOS evaluated on
  // the current state, and nothing changes the state between steps.
  if (steps_ == 0) {
    apply_cell_boundaries();
    update_eos();
  }
  compute_viscosity();
  double dt = compute_timestep();
  // Let the step grow by at most 10% a step, and not past the caller's limit. The growth is
  // counted from the step the controller allowed, not from the one taken: a step cut short to
  // land on an output time (by a remainder that can be 1e-18 s) must not hold the steps after
  // it to 1.1x its size (a run at 24 cells per diameter crawled at 1e-17 s steps after a
  // frame and was stopped as unstable).
  if (dt_allowed_ > 0) dt = std::min(dt, 1.1 * dt_allowed_);
  dt_allowed_ = dt;
  dt = std::min(dt, dt_max);
  lagrange_step(dt);
  update_strength(dt);
  apply_cell_boundaries();
  remap(steps_ % 2 == 0);
  time_ += dt;
  ++steps_;
  cell_updates_ += static_cast<double>(grid_.nx) * std::min(active_rows_, grid_.ny);
  update_active_rows();
  apply_cell_boundaries();
  update_eos();
  row_balance_.rebalance();
  return dt;
}

// Cells the first wave has not reached are at rest in a uniform state: they need no update.
// The active region is every row up to the highest row with a moving node, plus a margin.
void Solver::update_active_rows() {
  if (active_rows_ >= grid_.ny) return;
  const auto& g = grid_;
  int highest = -1;
  for (int j = active_rows_; j >= 0; --j) {
    bool moving = false;
    for (int i = 0; i <= g.nx && !moving; ++i)
      moving = nodes_.u[g.n(i, j)] != 0 || nodes_.v[g.n(i, j)] != 0;
    if (moving) {
      highest = j;
      break;
    }
  }
  active_rows_ = std::min(g.ny, std::max(active_rows_, highest + kActiveMargin));
}

void Solver::update_active_rows_initial() {
  const auto& g = grid_;
  const auto& cf = cells_;
  // A cell is quiet when nothing can accelerate its nodes: no pressure or stress at all (a
  // powder bed at ambient), or the same pressure as each neighbour (a uniform gas).
  auto cell_quiet = [&](int i, int j) {
    const std::size_t c = g.c(i, j);
    if (cf.pressure[c] == 0 && cf.sxx[c] == 0 && cf.syy[c] == 0 && cf.sxy[c] == 0) return true;
    for (const std::size_t o : {g.c(std::max(i - 1, 0), j), g.c(std::min(i + 1, g.nx - 1), j),
                                g.c(i, std::max(j - 1, 0)), g.c(i, std::min(j + 1, g.ny - 1))})
      if (cf.pressure[o] != cf.pressure[c] || cf.sxx[o] != cf.sxx[c] || cf.syy[o] != cf.syy[c] ||
          cf.sxy[o] != cf.sxy[c])
        return false;
    return true;
  };
  auto row_quiet = [&](int j) {
    for (int i = 0; i <= g.nx; ++i)
      if (nodes_.u[g.n(i, j)] != 0 || nodes_.v[g.n(i, j)] != 0 || nodes_.u[g.n(i, j + 1)] != 0 ||
          nodes_.v[g.n(i, j + 1)] != 0)
        return false;
    for (int i = 0; i < g.nx; ++i)
      if (!cell_quiet(i, j)) return false;
    return true;
  };
  int j = g.ny - 1;
  while (j >= 0 && row_quiet(j)) --j;
  // Rows above j are quiet; a driven bottom boundary disturbs row 0 from the first step.
  const int disturbed = std::max(j, bottom_ == Boundary::kPiston ? 0 : -1);
  active_rows_ = std::min(g.ny, disturbed + 1 + kActiveMargin);
  if (!skip_quiet_rows_) active_rows_ = g.ny;
}

}  // namespace mesoshock::solver
