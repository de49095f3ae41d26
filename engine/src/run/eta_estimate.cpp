// Time left of a run. See eta_estimate.hpp.
#include "run/eta_estimate.hpp"

#include <algorithm>

namespace mesoshock::run {
namespace {
// Reports below this fraction carry the start-up (the first steps, the piston's ramp) more
// than the run's rate: left out of the fit.
constexpr double kMinFraction = 0.03;
}  // namespace

void EtaEstimate::add(double fraction, double wall_s) {
  if (fraction > kMinFraction && fraction <= 1.0) samples_.push_back({fraction, wall_s});
}

double EtaEstimate::remaining_s() const {
  if (samples_.empty()) return 0;
  const Sample& now = samples_.back();
  // Normal equations of W = a f + b f^2.
  double s2 = 0, s3 = 0, s4 = 0, t1 = 0, t2 = 0;
  for (const Sample& s : samples_) {
    const double f2 = s.f * s.f;
    s2 += f2;
    s3 += f2 * s.f;
    s4 += f2 * f2;
    t1 += s.wall * s.f;
    t2 += s.wall * f2;
  }
  const double det = s2 * s4 - s3 * s3;
  double a = t1 / s2, b = 0;  // the average rate: W = a f
  if (samples_.size() >= 3 && det > 1e-12 * s2 * s4) {
    const double bq = (s2 * t2 - s3 * t1) / det;
    if (bq > 0) {  // a falling cost per unit of progress is not extrapolated: W = a f then
      b = bq;
      a = (t1 * s4 - t2 * s3) / det;
    }
  }
  return std::max(0.0, a + b - now.wall);
}

}  // namespace mesoshock::run
