// Time left of a run. See eta_estimate.hpp.
#include "run/eta_estimate.hpp"

#include <algorithm>

namespace mesoshock::run {
namespace {
// Reports below this fraction carry the start-up (the first steps, the piston's ramp) more
// than the run's rate: left out.
constexpr double kMinFraction = 0.03;
// Reports a line needs; with fewer in the recent half, the earlier ones are taken too.
constexpr std::size_t kMinSamples = 3;
}  // namespace

void EtaEstimate::add(double fraction, double wall_s) {
  if (fraction > kMinFraction && fraction <= 1.0) samples_.push_back({fraction, wall_s});
}

double EtaEstimate::remaining_s() const {
  if (samples_.empty()) return 0;
  const Sample& now = samples_.back();
  // The reports from half the current fraction on (samples_ is in order of time, and the
  // fraction never falls).
  auto first = samples_.end();
  std::size_t n = 0;
  while (first != samples_.begin() && (n < kMinSamples || (first - 1)->f >= 0.5 * now.f)) {
    --first;
    ++n;
  }
  double sf = 0, sw = 0, sff = 0, sfw = 0;
  for (auto it = first; it != samples_.end(); ++it) {
    sf += it->f;
    sw += it->wall;
    sff += it->f * it->f;
    sfw += it->f * it->wall;
  }
  const double m = static_cast<double>(n);
  const double var = sff - sf * sf / m;
  // The slope of W = w0 + a f; the average rate W / f when the reports cannot give one (a
  // single fraction, or a wall time that did not grow).
  double a = now.wall / now.f;
  if (n >= 2 && var > 1e-12 * sff) {
    const double slope = (sfw - sf * sw / m) / var;
    if (slope > 0) a = slope;
  }
  return std::max(0.0, a * (1.0 - now.f));
}

}  // namespace mesoshock::run
