// Solid slab impact: one column of cells (a slab is one-dimensional), the material at rest,
// driven from the bottom at the piston velocity. Measures the wave speeds from the fronts'
// travel between two frames, the precursor's amplitude and the mean pressure behind the main
// shock.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mesoshock/general_scene.hpp"
#include "mesoshock/theory.hpp"

namespace mesoshock {
namespace {

constexpr double kSlabLength = 1e-3;  // m; the answer is scale-free, any length would do
// The default run ends as the fastest front has crossed this fraction of the slab.
constexpr double kDefaultTransits = 0.8;
// Two waves are told apart when the plastic wave adds at least this fraction of the
// precursor's stress and trails it by at least this fraction of the elastic front's travel.
constexpr double kMinPlasticRise = 0.05;
constexpr double kMinWaveGap = 0.02;

// The linear-elastic estimate of the Hugoniot elastic limit, (K + 4 G0 / 3) Y0 / (2 G0) with
// K = rho0 c0^2: it only tells a lone elastic wave from a lone plastic one, which differ by far
// more than its 1-2% (pressure hardening, the Hugoniot's curvature).
double elastic_limit_estimate(const MaterialParams& m) {
  const double k_bulk = m.rho0 * m.c0 * m.c0;
  return (k_bulk + 4.0 * m.g0 / 3.0) * m.y0 / (2.0 * m.g0);
}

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

// Values of q at the positions in (lo, hi).
std::vector<double> values_between(const ProfileFrame& f, const std::vector<double>& q, double lo,
                                   double hi) {
  std::vector<double> out;
  for (std::size_t k = 0; k < f.y_m.size(); ++k)
    if (f.y_m[k] > lo && f.y_m[k] < hi) out.push_back(q[k]);
  return out;
}

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The two-wave structure of one frame: fronts, precursor and plateau stresses.
struct Waves {
  double y_elastic = 0, y_plastic = 0;  // m
  double precursor = 0, plateau = 0;    // Pa, longitudinal stress
  bool two = false;                     // a precursor and a plastic wave behind it
};

Waves find_waves(const ProfileFrame& f, bool strength) {
  Waves w;
  const auto& s = f.stress_yy_pa;
  // The fastest front at 1% of the peak stress; the plateau next to the piston, which every
  // wave has passed (the plastic wave runs at 0.78-0.86 of the precursor's speed from the
  // Hugoniot elastic limit to 0.3 km/s, and faster above).
  const double y_fast = front_position(s, f.y_m, 0.01 * max_of(s));
  w.plateau = mean_of(values_between(f, s, 0.1 * y_fast, 0.5 * y_fast));
  w.y_elastic = w.y_plastic = front_position(s, f.y_m, 0.5 * w.plateau);
  if (!strength) return w;
  // The precursor: the median stress between the fronts, away from both, the plastic front
  // at the midpoint between precursor and plateau; iterated from a first guess just behind
  // the fastest front.
  double precursor = median_of(values_between(f, s, 0.93 * y_fast, 0.97 * y_fast));
  // A single wave (a drive below the elastic limit, or an overdriven shock) has its plateau
  // just behind its front already.
  if (!(w.plateau > (1 + kMinPlasticRise) * precursor)) return w;
  double y_p = y_fast;
  for (int it = 0; it < 4; ++it) {
    y_p = front_position(s, f.y_m, 0.5 * (precursor + w.plateau));
    const double gap = y_fast - y_p;
    if (gap <= 0) break;
    precursor = median_of(values_between(f, s, y_p + 0.3 * gap, y_fast - 0.3 * gap));
  }
  w.two = w.plateau > (1 + kMinPlasticRise) * precursor && y_fast - y_p > kMinWaveGap * y_fast;
  if (!w.two) return w;
  w.precursor = precursor;
  w.y_plastic = y_p;
  w.y_elastic = front_position(s, f.y_m, 0.5 * precursor);
  return w;
}

}  // namespace

SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells, RunObserver* observer,
                       const CancelToken* cancel) {
  return run_slab(m, velocity, cells, SlabRunOptions{}, observer, cancel);
}

SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells,
                       const SlabRunOptions& options, RunObserver* observer,
                       const CancelToken* cancel) {
  validate_material(m);
  if (!(velocity > 0 && velocity <= 2e4 && std::isfinite(velocity)))
    throw std::invalid_argument("velocity must be in (0, 20] km/s");
  if (cells < 20 || cells > 1000000)
    throw std::invalid_argument("cells must be in [20, 1000000] (got " + std::to_string(cells) +
                                ")");
  if (!(options.transits >= 0.1 && options.transits <= 20))
    throw std::invalid_argument("transits must be in [0.1, 20] (got " +
                                std::to_string(options.transits) + ")");
  const HugoniotState h = solid_hugoniot(m, velocity);
  // The fastest signal: the elastic precursor when the material has strength.
  double c_fast = h.us;
  if (m.has_strength()) {
    const double k_bulk = m.rho0 * m.c0 * m.c0;
    c_fast = std::max(c_fast, std::sqrt((k_bulk + 4.0 * m.g0 / 3.0) / m.rho0));
  }
  // A run longer than the default lengthens the mesh at the slab's cell size.
  const double stretch = std::max(1.0, options.transits / kDefaultTransits);
  const int ny = static_cast<int>(std::ceil(cells * stretch - 1e-9));
  if (ny > 1000000)
    throw std::invalid_argument("cells x transits / 0.8 must be at most 1000000 (got " +
                                std::to_string(ny) + ")");
  GeneralSceneConfig c;
  c.width = kSlabLength / cells;
  c.height = c.width * ny;
  c.nx = 1;
  c.ny = ny;
  c.materials = {m};
  c.background = {0, m.rho0, 0.0, 0.0, 0.0};
  c.left = c.right = Boundary::kSymmetry;
  c.bottom = Boundary::kPiston;
  c.top = Boundary::kTransmitting;
  c.piston_velocity = velocity;
  c.end_time = options.transits * kSlabLength / c_fast;
  // The ramp of eq (14) lasts 2% of the default run, whatever the run's length.
  c.ramp_time = 0.02 * kDefaultTransits * kSlabLength / c_fast;
  c.frames = 10;
  c.subsamples = 1;
  c.skip_quiet = options.skip_quiet;
  // A slab keeps the summed limit whatever its material: its wave speeds and HEL are checked
  // against references to 1% (tests/solver/slab_*), measured at this step.
  c.timestep = TimestepControl::summed(kSummedSafety);
  SlabRunResult r;
  r.run = run_scene(c, observer, cancel);
  if (r.run.cancelled || r.run.frames.size() < 2) return r;
  const ProfileFrame& late = r.run.frames.back();
  const ProfileFrame& early = r.run.frames[r.run.frames.size() / 2];
  const double dt = late.time_s - early.time_s;
  const Waves wl = find_waves(late, m.has_strength());
  // The early frame's fronts at the late frame's thresholds: the same points of the profiles.
  auto speed = [&](double threshold) {
    return (front_position(late.stress_yy_pa, late.y_m, threshold) -
            front_position(early.stress_yy_pa, early.y_m, threshold)) /
           dt;
  };
  if (wl.two) {
    r.us_elastic = speed(0.5 * wl.precursor);
    r.us_plastic = speed(0.5 * (wl.precursor + wl.plateau));
    r.hel = wl.precursor;
  } else if (m.has_strength() && wl.plateau < elastic_limit_estimate(m)) {
    r.us_elastic = speed(0.5 * wl.plateau);  // a drive below the elastic limit
  } else {
    r.us_plastic = speed(0.5 * wl.plateau);  // a fluid's shock, or an overdriven one
  }
  r.us = r.us_plastic > 0 ? r.us_plastic : r.us_elastic;
  const std::vector<double> p =
      values_between(late, late.pressure_pa, 0.25 * wl.y_plastic, 0.75 * wl.y_plastic);
  r.p_cal = mean_of(p);
  double var = 0;
  for (double x : p) var += (x - r.p_cal) * (x - r.p_cal);
  if (!p.empty() && r.p_cal != 0)
    r.plateau_noise = std::sqrt(var / static_cast<double>(p.size())) / std::abs(r.p_cal);
  return r;
}

}  // namespace mesoshock
