#pragma once
// What a job will cost before it runs: mesh cells times time steps, the steps from the CFL
// condition (dt = CFL h / s, s the fastest signal: sound with elastic stiffening plus the
// material's speed) and the end time (the spec's, or the engine's automatic one). The server
// refuses a job whose estimate exceeds --max-cell-updates and keeps the estimate in its row.
#include "spec.hpp"

namespace mesoshock::service {

struct CostEstimate {
  double cells = 0;         // mesh cells
  double steps = 0;         // time steps to the end time
  double cell_updates = 0;  // cells x steps
  double end_time_s = 0;    // the end time the steps are counted to
};

// The estimate of a validated job (spec_to_engine's output).
CostEstimate estimate_cost(const EngineJob& job);

// Throws SpecError (kTooLarge, RESOURCE_EXHAUSTED) when the estimate exceeds the limit, its
// message the estimate, its factors and the limit. A limit <= 0 is no limit.
void check_cost(const CostEstimate& cost, double max_cell_updates, const v1::JobSpec& spec);

}  // namespace mesoshock::service
