#pragma once
// The solver of a general scene, built from its config (rasterised shapes, slots, boundaries)
// but not run: run_scene() steps it; tests and benchmarks step it on their own.
#include "mesoshock/general_scene.hpp"
#include "solver/solver.hpp"

namespace mesoshock::run {

solver::Solver build_scene_solver(const GeneralSceneConfig& c);

}  // namespace mesoshock::run
