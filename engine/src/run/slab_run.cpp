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

// Highest position where the profile exceeds the threshold, interpolated between cells.
double front_position(const std::vector<double>& q, const std::vector<double>& y,
                      double threshold) {
  for (std::size_t k = q.size(); k-- > 0;)
    if (q[k] > threshold) {
      if (k + 1 < q.size()) {
        const double t = (q[k] - threshold) / (q[k] - q[k + 1]);
        return y[k] + t * (y[k + 1] - y[k]);
      }
      return y[k];
    }
  return 0;
}

double max_of(const std::vector<double>& q) {
  double m = 0;
  for (double v : q) m = std::max(m, v);
  return m;
}

}  // namespace

SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells, RunObserver* observer,
                       const CancelToken* cancel) {
  validate_material(m);
  if (!(velocity > 0 && velocity <= 2e4 && std::isfinite(velocity)))
    throw std::invalid_argument("velocity must be in (0, 20] km/s");
  if (cells < 20 || cells > 1000000)
    throw std::invalid_argument("cells must be in [20, 1000000] (got " + std::to_string(cells) +
                                ")");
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
  // The shocked state next to the piston sets the plateau; fronts are found by thresholds on
  // the longitudinal stress, measured, not assumed.
  auto plateau = [&](const ProfileFrame& f, double y_front) {
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < f.y_m.size(); ++k)
      if (f.y_m[k] > 0.25 * y_front && f.y_m[k] < 0.75 * y_front) {
        sum += f.stress_yy_pa[k];
        ++n;
      }
    return n ? sum / n : 0.0;
  };
  auto plastic_front = [&](const ProfileFrame& f) {
    // Iterate: front at half the plateau, plateau behind the front.
    double y = front_position(f.stress_yy_pa, f.y_m, 0.01 * max_of(f.stress_yy_pa));
    for (int it = 0; it < 4; ++it) y = front_position(f.stress_yy_pa, f.y_m, 0.5 * plateau(f, y));
    return y;
  };
  const double y_late = plastic_front(late), y_early = plastic_front(early);
  double psum = 0;
  int pn = 0;
  for (std::size_t k = 0; k < late.y_m.size(); ++k)
    if (late.y_m[k] > 0.25 * y_late && late.y_m[k] < 0.75 * y_late) {
      psum += late.pressure_pa[k];
      ++pn;
    }
  r.p_cal = pn ? psum / pn : 0.0;
  r.us = (y_late - y_early) / (late.time_s - early.time_s);
  if (m.has_strength()) {
    // Elastic precursor: the stress plateau between the plastic front and the elastic front.
    const double y_elastic =
        front_position(late.stress_yy_pa, late.y_m, 0.01 * max_of(late.stress_yy_pa));
    const double gap = y_elastic - y_late;
    std::vector<double> between;
    for (std::size_t k = 0; k < late.y_m.size(); ++k)
      if (late.y_m[k] > y_late + 0.3 * gap && late.y_m[k] < y_elastic - 0.3 * gap)
        between.push_back(late.stress_yy_pa[k]);
    if (!between.empty()) {
      std::nth_element(between.begin(), between.begin() + between.size() / 2, between.end());
      r.hel = between[between.size() / 2];
    }
  }
  return r;
}

}  // namespace mesoshock
