#pragma once
// mesoshock_bench --timestep-study: accuracy against steps of the time-step controls
// (mesoshock/timestep_control.hpp) on the gas problems and on powder beds; docs/performance.md
// ("The time step") shows its table.
namespace mesoshock::bench {
int timestep_study();
}
