#pragma once
// The time loop shared by every kind of run: steps the solver to an end time or step count,
// checks the cancel token every step, reports progress and profile frames to the observer.
#include <functional>

#include "mesoshock/run.hpp"
#include "solver/solver.hpp"

namespace mesoshock::run {

struct LoopLimits {
  double end_time = 0;         // s
  std::int64_t max_steps = 0;  // 0: no limit
  int frames = 0;              // profile frames spread evenly over end_time
  int snapshot_every = 0;      // a field snapshot at every this many frames (0: none)
  // Optional early stop, asked after every step (e.g. the shock has crossed the bed).
  std::function<bool(const solver::Solver&)> done;
  // Optional measure of how far the run is towards `done`, 0..1, for the progress reports; the
  // larger of it and time / end_time is reported (end_time alone is only a bound when `done`
  // ends the run first).
  std::function<double(const solver::Solver&)> fraction;
};

struct LoopOutcome {
  bool cancelled = false;
  double wall_s = 0;
  std::vector<ProfileFrame> frames;
  std::vector<FieldSnapshot> snapshots;  // LoopLimits::snapshot_every
};

LoopOutcome run_loop(solver::Solver& s, const LoopLimits& lim, RunObserver* observer,
                     const CancelToken* cancel);

// Fills the stats common to every run from the solver and the loop outcome.
RunStats make_stats(const solver::Solver& s, const LoopOutcome& o);

}  // namespace mesoshock::run
