#pragma once
// A powder scene up to its first step: the bed (section 3.1), the mesh with the piston layer
// below the bed, the material slots, the solver driven by the piston (eq 14), and the end
// condition. run_powder() runs it; the benchmarks step the same solver on its own.
#include <memory>

#include "mesoshock/run.hpp"
#include "mesoshock/scene.hpp"
#include "solver/solver.hpp"

namespace mesoshock::run {

struct PowderSetup {
  Packing packing;
  double mean_diameter = 0;  // m
  double bed_bottom = 0;     // y of the bed's lower edge (the piston face at t = 0), m
  double bed_top = 0;        // y of the mesh top, m
  double rho_00 = 0;         // initial bed density (1 - phi) rho_s, kg/m^3
  double t_cross = 0;        // time the compaction front needs for 85% of the bed, s
  double end_time = 0;       // the config's end time, or 3 t_cross
  double ramp_time = 0;      // t_blend of eq (14): the first output step, t_cross / frames
  int frames = 0;            // profile frames per t_cross (the preset's or the config's)
  int total_frames = 0;      // profile frames over the whole run
  std::unique_ptr<solver::Solver> solver;
};

// Validates the config (validate_powder_config) and builds the scene.
PowderSetup build_powder_setup(const PowderRunConfig& c);

}  // namespace mesoshock::run
