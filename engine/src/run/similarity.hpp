#pragma once
// Similarity of powder runs. Nothing in the model sets a length scale (no rate dependence, no
// conduction, section 3.3.3), so a bed of diameters k d behaves as the bed of diameters d with
// every length and time multiplied by k, and every intensive result (density, pressure,
// specific energies, speeds, front thickness over d, the regime) is the same. Run in SI at the
// user's size, the arithmetic rounds differently at each size (a factor of 10 is not exact in
// binary) and the flow amplifies that round-off: the same bed at 0.74-0.88 and 74-88 um gave
// U_s 4% and E_mkin 0.8% apart (docs/accuracy.md, "The envelope"). So every
// powder bed is run at one reference size, its largest diameter mapped to kReferenceDiameter,
// and only the dimensional outputs are scaled back: the results are then the same, bit for bit,
// for any size whose diameters have the same ratios.
#include "mesoshock/run.hpp"

namespace mesoshock::run {

inline constexpr double kReferenceDiameter = 1e-6;  // m, the size every bed is run at

// The config at the reference size and the factor k (user size over reference) that maps the
// reference run back. The diameters' ratios to the largest are rounded to 2^-40 (1e-12
// relative), so two requests whose decimal sizes differ only by a power of ten give the same
// reference bed although their ratios differ in the last bits.
struct ReferenceRun {
  PowderRunConfig config;
  double k = 1;
};
ReferenceRun to_reference_size(const PowderRunConfig& c);

// Lengths and times of a frame (y_m, time_s) multiplied by k; the profiles are intensive.
void scale_frame(ProfileFrame& f, double k);
// Every dimensional part of a reference run's result mapped to the user's size.
void scale_result(PowderRunResult& r, double k);

// Passes frames and progress on with their lengths and times at the user's size.
class ScalingObserver : public RunObserver {
 public:
  ScalingObserver(RunObserver* inner, double k) : inner_(inner), k_(k) {}
  void on_progress(const Progress& p) override;
  void on_frame(const ProfileFrame& f) override;

 private:
  RunObserver* inner_;
  double k_;
};

}  // namespace mesoshock::run
