#pragma once
// Fidelity presets: the speed/accuracy choice a user makes per job. Cells per mean particle
// diameter set the cost (cost ~ cells_per_diameter^3: cells^2 times steps); the paper ran
// about 10 (100 elements across 10 particles) and checked 20, so `standard` is the paper's 10
// and `fast` 6. `fine` is 14, the highest resolution that currently runs stable (20 goes
// unstable; see validate_powder_config).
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
      return {14, 60};
    case Fidelity::kStandard:
    default:
      return {10, 40};
  }
}

}  // namespace mesoshock::run
