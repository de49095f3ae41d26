#pragma once
// Mesoscale diagnostics of section 3.3: profiles along the shock direction averaged across it
// (eq 31) of the energies (32), (33), (36), pressure and density (34), spin (37), porosity and
// mean velocity; a snapshot of the cell fields; the field summary of a run.
#include "mesoshock/output.hpp"
#include "mesoshock/run.hpp"
#include "solver/solver.hpp"

namespace mesoshock::solver {

ProfileFrame compute_profiles(const Solver& s);
FieldSnapshot snapshot(const Solver& s);
FieldSummary summarise(const Solver& s);
// Mass and energy balance errors of the run so far (relative; see RunStats).
void balance_errors(const Solver& s, double& mass_error, double& energy_error);

}  // namespace mesoshock::solver
