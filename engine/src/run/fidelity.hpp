#pragma once
// Fidelity presets: the speed/accuracy choice a user makes per job. Cells per mean particle
// diameter set the cost (cost ~ cells_per_diameter^3: cells^2 times steps); the paper ran
// about 10 (100 elements across 10 particles) and checked 20 (200 elements) for convergence,
// so `standard` is the paper's 10, `fine` its check at 20, and `fast` 6. docs/accuracy.md
// measures what each costs and how far it is from the finest runs.
#include "mesoshock/run.hpp"

namespace mesoshock::run {

struct FidelityPreset {
  double cells_per_diameter;
  int frames;  // profile frames over the run
};

inline FidelityPreset fidelity_preset(Fidelity f) {
  switch (f) {
    case Fidelity::kFast:
      return {6, 20};
    case Fidelity::kFine:
      return {20, 60};
    case Fidelity::kStandard:
    default:
      return {10, 40};
  }
}

}  // namespace mesoshock::run
