#include "run/run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "run/eta_estimate.hpp"
#include "solver/diagnostics.hpp"

namespace mesoshock::run {

LoopOutcome run_loop(solver::Solver& s, const LoopLimits& lim, RunObserver* observer,
                     const CancelToken* cancel) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_progress = t0;
  LoopOutcome out;
  const double frame_dt = lim.frames > 0 ? lim.end_time / lim.frames : 0;
  double next_frame = frame_dt;
  constexpr double kCollapseRatio = 1e-4;
  double dt_largest = 0;
  int collapsed_steps = 0;
  EtaEstimate eta;
  auto emit_frame = [&] {
    out.frames.push_back(solver::compute_profiles(s));
    if (observer) observer->on_frame(out.frames.back());
    // Snapshots read the state and change nothing in it.
    if (lim.snapshot_every > 0 && out.frames.size() % lim.snapshot_every == 0)
      out.snapshots.push_back(solver::snapshot(s));
  };
  while (s.time() < lim.end_time * (1 - 1e-12)) {
    if (lim.max_steps > 0 && s.steps() >= lim.max_steps) break;
    if (cancel && cancel->cancelled()) {
      out.cancelled = true;
      break;
    }
    double dt_max = lim.end_time - s.time();
    if (frame_dt > 0) dt_max = std::min(dt_max, next_frame - s.time());
    const double dt = s.step(std::max(dt_max, 1e-300));
    if (!std::isfinite(dt) || dt <= 0)
      throw std::runtime_error("solver produced a non-finite time step");
    s.check_state();
    // A time step that collapses four orders of magnitude below the largest one taken marks a
    // local instability (a cell whose signal speed runs away): stop with a clear error instead
    // of crawling on for hours. Physical changes of the step (a shock arriving) are a factor of
    // a few.
    dt_largest = std::max(dt_largest, dt);
    if (s.steps() > 50 && dt < kCollapseRatio * dt_largest && dt < dt_max) {
      if (++collapsed_steps > 20) {
        char msg[160];
        std::snprintf(msg, sizeof msg,
                      "time step collapsed to %.3e s from %.3e s by step %lld: the run is "
                      "numerically unstable",
                      dt, dt_largest, static_cast<long long>(s.steps()));
        throw std::runtime_error(msg);
      }
    } else {
      collapsed_steps = 0;
    }
    // A step that ends a sliver short of the frame time (within a thousandth of itself: the
    // step landed there by chance, or round-off left 1e-18 s) emits the frame now rather than
    // taking a step of that sliver.
    if (frame_dt > 0 &&
        (s.time() >= next_frame * (1 - 1e-9) || next_frame - s.time() <= 1e-3 * dt)) {
      emit_frame();
      next_frame += frame_dt;
    }
    const auto now = clock::now();
    if (observer && now - last_progress > std::chrono::milliseconds(250)) {
      last_progress = now;
      Progress p;
      p.time_s = s.time();
      p.steps = s.steps();
      p.fraction = std::min(1.0, s.time() / lim.end_time);
      if (lim.fraction) p.fraction = std::clamp(lim.fraction(s), p.fraction, 1.0);
      p.cell_updates = s.cell_updates();
      const double wall = std::chrono::duration<double>(now - t0).count();
      p.cell_updates_per_s = wall > 0 ? s.cell_updates() / wall : 0;
      eta.add(p.fraction, wall);
      p.eta_s = eta.remaining_s();
      observer->on_progress(p);
    }
    if (lim.done && lim.done(s)) break;
  }
  if (frame_dt <= 0 || out.frames.empty() || out.frames.back().time_s < s.time()) emit_frame();
  out.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
  if (observer && !out.cancelled) {
    // The run is over: the last report says so, whichever condition ended it.
    Progress p;
    p.time_s = s.time();
    p.steps = s.steps();
    p.fraction = 1.0;
    p.cell_updates = s.cell_updates();
    p.cell_updates_per_s = out.wall_s > 0 ? s.cell_updates() / out.wall_s : 0;
    p.eta_s = 0;
    observer->on_progress(p);
  }
  return out;
}

RunStats make_stats(const solver::Solver& s, const LoopOutcome& o) {
  RunStats st;
  st.wall_s = o.wall_s;
  st.steps = s.steps();
  st.cells = static_cast<std::int64_t>(s.grid().nx) * s.grid().ny;
  st.cell_updates = s.cell_updates();
  st.cell_updates_per_s = o.wall_s > 0 ? s.cell_updates() / o.wall_s : 0;
  st.cells_advanced_fraction =
      st.steps > 0 ? s.cell_updates() / (static_cast<double>(st.cells) * st.steps) : 0;
  solver::balance_errors(s, st.mass_error, st.energy_error);
  st.material_slots = static_cast<int>(s.slots().size());
  const double m = s.balance().mass;
  st.removed_mass_fraction = m > 0 ? s.removed_mass() / m : 0;
  return st;
}

}  // namespace mesoshock::run
