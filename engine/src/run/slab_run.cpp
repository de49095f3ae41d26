// Solid slab impact: one column of cells (a slab is one-dimensional), the material at rest,
// driven from the bottom at the piston velocity. Measures the shock speed from the front's
// travel between two frames and the mean pressure behind it.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mesoshock/general_scene.hpp"
#include "mesoshock/theory.hpp"

namespace mesoshock {
namespace {

constexpr double kSlabLength = 1e-3;  // m; the answer is scale-free, any length would do

// Highest cell centre where the longitudinal stress exceeds the threshold.
double front_position(const ProfileFrame& f, double threshold) {
  for (std::size_t k = f.y_m.size(); k-- > 0;)
    if (f.pressure_pa[k] > threshold) {
      if (k + 1 < f.y_m.size()) {
        // Interpolate between the last cell above and the first below the threshold.
        const double p0 = f.pressure_pa[k], p1 = f.pressure_pa[k + 1];
        const double t = (p0 - threshold) / (p0 - p1);
        return f.y_m[k] + t * (f.y_m[k + 1] - f.y_m[k]);
      }
      return f.y_m[k];
    }
  return 0;
}

}  // namespace

SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells, RunObserver* observer,
                       const CancelToken* cancel) {
  validate_material(m);
  if (!(velocity > 0 && velocity <= 2e4 && std::isfinite(velocity)))
    throw std::invalid_argument("velocity must be in (0, 20] km/s");
  if (cells < 20 || cells > 1000000)
    throw std::invalid_argument("cells must be in [20, 1000000] (got " + std::to_string(cells) + ")");
  const HugoniotState h = solid_hugoniot(m, velocity);
  // The fastest signal: the elastic precursor when the material has strength.
  double c_fast = h.us;
  if (m.has_strength()) {
    const double k_bulk = m.rho0 * m.c0 * m.c0;
    c_fast = std::max(c_fast, std::sqrt((k_bulk + 4.0 * m.g0 / 3.0) / m.rho0));
  }
  GeneralSceneConfig c;
  c.width = kSlabLength / cells;
  c.height = kSlabLength;
  c.nx = 1;
  c.ny = cells;
  c.materials = {m};
  c.background = {0, m.rho0, 0.0, 0.0, 0.0};
  c.left = c.right = Boundary::kSymmetry;
  c.bottom = Boundary::kPiston;
  c.top = Boundary::kTransmitting;
  c.piston_velocity = velocity;
  // The fronts cross 80% of the slab; the ramp of eq (14) lasts 2% of that.
  c.end_time = 0.8 * kSlabLength / c_fast;
  c.ramp_time = 0.02 * c.end_time;
  c.frames = 10;
  c.subsamples = 1;
  SlabRunResult r;
  r.run = run_scene(c, observer, cancel);
  if (r.run.cancelled || r.run.frames.size() < 2) return r;
  const ProfileFrame& late = r.run.frames.back();
  const ProfileFrame& early = r.run.frames[r.run.frames.size() / 2];
  // Plateau behind the shock: mean pressure over the middle of the shocked region.
  auto plateau = [&](const ProfileFrame& f, double y_front) {
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < f.y_m.size(); ++k)
      if (f.y_m[k] > 0.25 * y_front && f.y_m[k] < 0.75 * y_front) {
        sum += f.pressure_pa[k];
        ++n;
      }
    return n ? sum / n : 0.0;
  };
  double p_est = h.p;
  if (m.has_strength()) {
    // Elastic precursor: the stress jump at the fastest front (longitudinal stress is the
    // pressure minus s_yy; the profile carries the mean pressure, the field the deviator).
    const double k_bulk = m.rho0 * m.c0 * m.c0;
    const double hel_theory = (k_bulk + 4.0 * m.g0 / 3.0) * m.y0 / (2.0 * m.g0);
    p_est = std::max(p_est, 2 * hel_theory);
  }
  const double y_late = front_position(late, 0.5 * plateau(late, front_position(late, 0.5 * p_est)));
  const double y_early =
      front_position(early, 0.5 * plateau(early, front_position(early, 0.5 * p_est)));
  r.p_cal = plateau(late, y_late);
  r.us = (y_late - y_early) / (late.time_s - early.time_s);
  return r;
}

}  // namespace mesoshock
