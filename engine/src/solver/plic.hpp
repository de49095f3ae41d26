#pragma once
// Youngs' piecewise-linear interface calculation (PLIC, Youngs 1982): the interface in a mixed
// cell is a straight line normal to the volume-fraction gradient, placed so the cell holds the
// right volume. The fraction of a flux strip that is the material follows exactly, so material
// boundaries are transported without numerical diffusion of the volume fractions. Inline: the
// remap calls them per mixed face.
#include <algorithm>
#include <cmath>

namespace mesoshock::solver {

// Below this a normal component or a strip width counts as zero.
inline constexpr double kPlicTiny = 1e-14;

// Fraction of the unit square below the line m1 x + m2 y = alpha (m1, m2 >= 0, m1 + m2 = 1),
// after Scardovelli and Zaleski's closed forms; alpha outside [0, 1] clamps to 0 or 1.
inline double plic_fraction_unit(double m1, double m2, double alpha) {
  if (alpha <= 0) return 0;
  if (alpha >= 1) return 1;
  const double lo = std::min(m1, m2), hi = std::max(m1, m2);
  if (lo < kPlicTiny) return alpha;  // interface parallel to a side
  if (alpha < lo) return alpha * alpha / (2 * lo * hi);
  if (alpha <= hi) return alpha / hi - lo / (2 * hi);
  const double r = 1 - alpha;
  return 1 - r * r / (2 * lo * hi);
}

// Inverse: alpha giving fraction f of the unit square.
inline double plic_alpha_unit(double m1, double m2, double f) {
  if (f <= 0) return 0;
  if (f >= 1) return 1;
  const double lo = std::min(m1, m2), hi = std::max(m1, m2);
  if (lo < kPlicTiny) return f;
  const double f1 = lo / (2 * hi);
  if (f < f1) return std::sqrt(2 * lo * hi * f);
  if (f <= 1 - f1) return f * hi + lo / 2;
  return 1 - std::sqrt(2 * lo * hi * (1 - f));
}

// Fraction of a flux strip that is material. The donor cell (unit square in its own
// coordinates) holds volume fraction f with interface normal (nx, ny) in unit-cell coordinates
// pointing out of the material (towards decreasing volume fraction). The strip is the part of
// the cell with x in [1 - w, 1] (flux out of the +x face) when positive_side, else [0, w].
// Sweeps in y call it with the coordinates swapped.
inline double plic_strip_fraction(double f, double nx, double ny, double w, bool positive_side) {
  if (f <= 0) return 0;
  if (f >= 1) return 1;
  if (w <= 0) return f;
  w = std::min(w, 1.0);
  // Material lies where n.x is small: region {n.x <= const}. Mirror each axis so both normal
  // components are >= 0; mirroring x moves the strip to the other side.
  bool strip_high = positive_side;
  if (nx < 0) {
    nx = -nx;
    strip_high = !strip_high;
  }
  if (ny < 0) ny = -ny;
  const double norm = nx + ny;
  if (norm < kPlicTiny) return f;  // no gradient: fall back to the mean fraction
  const double m1 = nx / norm, m2 = ny / norm;
  const double alpha = plic_alpha_unit(m1, m2, f);
  // Strip x in [x0, x0 + w]: shift and stretch it into a unit square.
  const double x0 = strip_high ? 1 - w : 0;
  const double a_shift = alpha - m1 * x0;
  const double s1 = m1 * w, s2 = m2;
  const double s = s1 + s2;
  if (s < kPlicTiny) return f;
  return plic_fraction_unit(s1 / s, s2 / s, a_shift / s);
}

}  // namespace mesoshock::solver
