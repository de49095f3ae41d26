// The spec's limits table (spec_limits.hpp): its texts and checks.
#include "mesoshock/spec_limits.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mesoshock::limits {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace

const std::vector<Limit>& all() {
  static const std::vector<Limit> a = {
      kPorosity,       kVelocity,         kDiameter,  kSizeIntervals, kParticlesAcross,
      kParticlesAlong, kCellsPerDiameter, kMeshCells, kSeed,          kEndTime,
      kFrames,         kSnapshots,        kThreads,   kSlabCells,     kSlabTransits,
      kLabels,         kPriority};
  return a;
}

std::string range_text(const Limit& l) {
  std::string s = "[" + num(l.min) + ", " + num(l.max) + "]";
  if (*l.unit) s += std::string(" ") + l.unit;
  return s;
}

std::string help_text(const Limit& l) {
  std::string s = std::string(l.what) + ", " + range_text(l);
  if (!std::isnan(l.default_value)) s += " (default " + num(l.default_value) + ")";
  return s;
}

bool within(const Limit& l, double v) {
  // A relative slack of 1e-12 at each bound, so that a value converted between units on its
  // way here (1e-3 m is 1000.0000000000001 µm) is not refused at the bound it was given at.
  const double slack = 1e-12;
  return std::isfinite(v) && v >= l.min - slack * std::abs(l.min) &&
         v <= l.max + slack * std::abs(l.max);
}

void require(const Limit& l, double v, const std::string& field) {
  if (within(l, v)) return;
  throw std::invalid_argument((field.empty() ? std::string(l.field) : field) + " must be in " +
                              range_text(l) + " (got " + num(v) + ")");
}

int int_default(const Limit& l, int v) {
  return v != 0 ? v : static_cast<int>(l.default_value);
}

}  // namespace mesoshock::limits
