#pragma once
// How the time step follows the CFL limit (section 3.2 of the seed paper: an explicit step
// bounded by the fastest signal across a cell). Two forms, chosen per kind of scene from
// measurements of accuracy against steps (docs/performance.md, "The time step"):
//   summed:   dt = safety * h / max(c_s + |u|)
//   separate: dt = h / max(max(c_s / sound, |u| / flow))
// with h the smaller cell side, c_s the signal speed (sound, elastic shear stiffening and
// viscosity) and |u| the cell's speed. The separate form is CloverLeaf's: sound and flow limit
// the step apart, each with its own safety factor.
#include <cstdint>

namespace mesoshock {

struct TimestepControl {
  enum class Limit : std::uint8_t { kSummed, kSeparate };
  Limit limit = Limit::kSummed;
  double sound = 0.5;  // safety factor on the sound limit (the only one when summed)
  double flow = 0.5;   // safety factor on the flow limit (separate only)

  static TimestepControl summed(double safety) { return {Limit::kSummed, safety, safety}; }
  static TimestepControl separate(double sound, double flow) {
    return {Limit::kSeparate, sound, flow};
  }
};

// Powder beds, slabs and every scene with strength: one summed limit at 0.5. The separate
// limits at 0.7/0.5 move a fast bed's E_mkin by +2.2% and +4.1% from its small-step value at
// 0.75 km/s (two packings; the summed 0.5: +0.8% and -1.7%), as much as packings differ.
inline constexpr double kSummedSafety = 0.5;
// Scenes without strength (gases, fluids): sound at 0.7 and flow at 0.5, CloverLeaf's own
// factors. Against the exact solutions they are more accurate than the summed 0.5 (L1(rho) on
// Sod 5.14e-3 against 5.55e-3 at 100 cells, planar Noh 1.92e-2 against 1.98e-2), in 0.46 to
// 0.72x the steps; a larger flow factor (0.7) worsens Noh to 2.30e-2.
inline constexpr double kSeparateSoundSafety = 0.7;
inline constexpr double kSeparateFlowSafety = 0.5;

}  // namespace mesoshock
