#pragma once
// Fidelity presets: the speed/accuracy choice a user makes per job. Cells per mean particle
// diameter set the cost (cost ~ cells_per_diameter^3: cells^2 times steps); the paper ran
// about 10 (100 elements across 10 particles) and checked 20 (200 elements) for convergence,
// so `standard` is the paper's 10 and `fine` its check at 20. `fast` is 8: on the 22
// validation scenes it gives fine's regime label on all 22 at 16x (at least 11.6x) fewer cell
// updates; 6 was 37x cheaper but got 6 labels wrong (its E_mkin was half of fine's), and 7 one
// (docs/presets.md). docs/accuracy.md measures the mesh convergence.
#include "mesoshock/run.hpp"

namespace mesoshock::run {

struct FidelityPreset {
  double cells_per_diameter;
  int frames;  // profile frames over the run
};

inline FidelityPreset fidelity_preset(Fidelity f) {
  switch (f) {
    case Fidelity::kFast:
      return {8, 20};
    case Fidelity::kFine:
      return {20, 60};
    case Fidelity::kStandard:
    default:
      return {10, 40};
  }
}

}  // namespace mesoshock::run
