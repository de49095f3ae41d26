#include "run/similarity.hpp"

#include <algorithm>
#include <cmath>

namespace mesoshock::run {
namespace {

// x / l rounded to the nearest multiple of 2^-40: exact for ratios of 1 (a monodisperse bed).
double ratio_on_grid(double x, double l) {
  constexpr double kGrid = 1099511627776.0;  // 2^40
  return std::nearbyint(x / l * kGrid) / kGrid;
}

}  // namespace

ReferenceRun to_reference_size(const PowderRunConfig& c) {
  ReferenceRun out;
  out.config = c;
  double l = 0;
  for (const SizeInterval& s : c.sizes) l = std::max(l, s.d_max);
  if (!(l > 0)) return out;  // validation rejects it with the user's field
  out.k = l / kReferenceDiameter;
  for (SizeInterval& s : out.config.sizes) {
    s.d_min = ratio_on_grid(s.d_min, l) * kReferenceDiameter;
    s.d_max = ratio_on_grid(s.d_max, l) * kReferenceDiameter;
  }
  out.config.end_time = c.end_time / out.k;
  return out;
}

void scale_frame(ProfileFrame& f, double k) {
  f.time_s *= k;
  for (double& y : f.y_m) y *= k;
}

void scale_result(PowderRunResult& r, double k) {
  for (ProfileFrame& f : r.frames) scale_frame(f, k);
  r.final_fields.time_s *= k;
  r.final_fields.dx *= k;
  r.final_fields.dy *= k;
  for (FieldSnapshot& f : r.snapshots) {
    f.time_s *= k;
    f.dx *= k;
    f.dy *= k;
  }
  // Per unit depth: volume m^2, mass kg/m, energies J/m all go with the area.
  FieldSummary& s = r.field_summary;
  const double k2 = k * k;
  s.volume *= k2;
  s.mass *= k2;
  s.internal_energy *= k2;
  s.kinetic_energy *= k2;
  s.total_energy *= k2;
  r.mean_diameter *= k;
  r.bed_bottom *= k;
  r.bed_top *= k;
}

void ScalingObserver::on_progress(const Progress& p) {
  if (!inner_) return;
  Progress q = p;
  q.time_s *= k_;
  inner_->on_progress(q);
}

void ScalingObserver::on_frame(const ProfileFrame& f) {
  if (!inner_) return;
  ProfileFrame g = f;
  scale_frame(g, k_);
  inner_->on_frame(g);
}

}  // namespace mesoshock::run
