#include "run/powder_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mesoshock::run {
namespace {

// Running mean over a window of +-half cells: the bed's row averages swing between particle
// centres and gaps, so a front is read on the profile smoothed over one particle diameter.
std::vector<double> smooth(const std::vector<double>& q, int half) {
  std::vector<double> out(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) {
    const std::size_t a = k >= static_cast<std::size_t>(half) ? k - half : 0;
    const std::size_t b = std::min(q.size() - 1, k + half);
    double s = 0;
    for (std::size_t m = a; m <= b; ++m) s += q[m];
    out[k] = s / static_cast<double>(b - a + 1);
  }
  return out;
}

double mean_in(const ProfileFrame& f, const std::vector<double>& q, double y0, double y1) {
  double s = 0;
  int n = 0;
  for (std::size_t k = 0; k < f.y_m.size(); ++k)
    if (f.y_m[k] >= y0 && f.y_m[k] <= y1) {
      s += q[k];
      ++n;
    }
  return n ? s / n : 0.0;
}

}  // namespace

double compaction_front(const ProfileFrame& f, double porosity0) {
  if (f.y_m.empty()) return 0;
  if (porosity0 < 0.01) {
    // Solid bed: the highest row at more than half the peak pressure.
    double pmax = 0;
    for (double p : f.pressure_pa) pmax = std::max(pmax, p);
    for (std::size_t k = f.y_m.size(); k-- > 0;)
      if (f.pressure_pa[k] > 0.5 * pmax) return f.y_m[k];
    return f.y_m.front();
  }
  // Skip the piston rows (dense, no void), then walk up through the compacted powder.
  std::size_t k = 0;
  while (k < f.y_m.size() && f.density_kg_m3[k] <= 0) ++k;
  for (; k < f.y_m.size(); ++k)
    if (f.porosity[k] > 0.5 * porosity0) return f.y_m[k];
  return f.y_m.back();
}

double closed_porosity(double porosity0) {
  return std::max(0.01, 0.02 * porosity0);
}

std::optional<std::size_t> complete_densification_row(const ProfileFrame& f, double porosity0,
                                                      double y_front, double y_floor) {
  const double closed = closed_porosity(porosity0);
  for (std::size_t k = f.y_m.size(); k-- > 0;)
    if (f.y_m[k] < y_front && f.y_m[k] > y_floor && f.porosity[k] <= closed) return k;
  return std::nullopt;
}

PowderMeasures measure_powder(const std::vector<ProfileFrame>& frames, double porosity0,
                              double rho_solid, double velocity, double bed_bottom,
                              double mean_diameter, double ramp_time) {
  PowderMeasures pm;
  if (frames.empty()) return pm;
  const double dy = frames[0].y_m.size() > 1 ? frames[0].y_m[1] - frames[0].y_m[0] : mean_diameter;
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * mean_diameter / dy)));
  std::vector<double> t, yf;
  // Frames count once two diameters are compacted (before that the wave is still forming at
  // the piston), or, in a bed shorter than five diameters, 40% of its height.
  const double bed_height = frames[0].y_m.empty() ? 0 : frames[0].y_m.back() - bed_bottom;
  const double min_len = std::min(2.0 * mean_diameter, 0.4 * bed_height);
  double sum_rho = 0, sum_pcal = 0, sum_eint = 0, sum_eint_per_mass = 0, sum_width = 0,
         sum_behind = 0;
  double sum_mkin_collapse = 0;
  int n = 0, n_width = 0;
  for (const ProfileFrame& f : frames) {
    // The piston face: eq (14) moves it u (t - 2 t_blend / 3) once the ramp is over.
    const double shift = f.time_s > ramp_time ? velocity * (f.time_s - 2.0 * ramp_time / 3.0)
                                              : velocity * f.time_s * f.time_s * f.time_s /
                                                    (3.0 * ramp_time * ramp_time);
    const double y_piston = bed_bottom + shift;
    const double y_front = compaction_front(f, porosity0);
    const double len = y_front - y_piston;
    if (len < min_len) continue;
    t.push_back(f.time_s);
    yf.push_back(y_front);
    const double y_lo = y_piston + 0.2 * len, y_hi = y_piston + 0.6 * len;
    const double rho_f = mean_in(f, f.density_kg_m3, y_lo, y_hi);
    double pmax = -1e300, pmin = 1e300;
    for (std::size_t k = 0; k < f.y_m.size(); ++k)
      if (f.y_m[k] >= y_lo && f.y_m[k] <= y_hi) {
        pmax = std::max(pmax, f.pressure_pa[k]);
        pmin = std::min(pmin, f.pressure_pa[k]);
      }
    // Internal energy where the pores have just closed: the row nearest the front, behind it,
    // whose porosity is below 2% of the initial one (or 0.01).
    double e_collapse = mean_in(f, f.e_int, y_lo, y_hi);
    double rho_collapse = rho_f;
    double mkin_collapse = mean_in(f, f.e_mkin, y_lo, y_hi);
    if (const auto k =
            complete_densification_row(f, porosity0, y_front, y_piston + mean_diameter)) {
      e_collapse = f.e_int[*k];
      rho_collapse = f.density_kg_m3[*k];
      mkin_collapse = f.e_mkin[*k];
    }
    // Peak microkinetic energy across the front, away from the piston's start-up layer.
    double mkin = 0;
    for (std::size_t k = 0; k < f.y_m.size(); ++k)
      if (f.y_m[k] > y_piston + mean_diameter && f.y_m[k] < y_front + mean_diameter)
        mkin = std::max(mkin, f.e_mkin[k]);
    sum_rho += rho_f;
    // Stationary-shock check (section 3.3.1): specific internal energy behind the front.
    const double ie = mean_in(f, f.e_int, y_lo, y_hi);
    sum_behind += rho_f > 0 ? ie / rho_f : 0.0;
    sum_pcal += 0.5 * (pmax + pmin);
    sum_eint += e_collapse / rho_solid;
    sum_eint_per_mass += rho_collapse > 0 ? e_collapse / rho_collapse : 0.0;
    pm.e_mkin_frame_peaks.push_back(mkin / rho_solid);
    sum_mkin_collapse += mkin_collapse / rho_solid;
    ++n;
    // Front thickness: the 0.1-0.9 rise of the mean particle velocity across the front
    // (Table 18's Delta), read on the profile smoothed over half a diameter. The velocity is
    // zero ahead of the front, so the 0.1 point is not confused by the bed's row-to-row
    // density swings.
    const std::vector<double> vs = smooth(f.velocity_m_s, std::max(1, half / 2));
    double y10 = 0, y90 = 0;
    bool have10 = false, have90 = false;
    for (std::size_t k = f.y_m.size(); k-- > 0;) {
      if (f.y_m[k] < y_piston) break;
      if (!have10 && vs[k] >= 0.1 * velocity) {
        y10 = f.y_m[k];
        have10 = true;
      }
      if (!have90 && vs[k] >= 0.9 * velocity) {
        y90 = f.y_m[k];
        have90 = true;
        break;
      }
    }
    if (have10 && have90) {
      sum_width += (y10 - y90) / mean_diameter;
      ++n_width;
    }
  }
  pm.frames_used = n;
  if (n == 0) return pm;
  pm.rho_final = sum_rho / n;
  pm.p_cal = sum_pcal / n;
  pm.e_int = sum_eint / n;
  pm.e_int_per_mass = sum_eint_per_mass / n;
  // The mean of the frames' peaks, summed in frame order.
  pm.e_mkin_peak =
      std::accumulate(pm.e_mkin_frame_peaks.begin(), pm.e_mkin_frame_peaks.end(), 0.0) / n;
  pm.e_int_behind = sum_behind / n;
  pm.e_mkin_collapse = sum_mkin_collapse / n;
  pm.width_over_d = n_width ? sum_width / n_width : 0;
  if (t.size() >= 2) {
    // Least-squares slope of the front position against time.
    const double tm = std::accumulate(t.begin(), t.end(), 0.0) / t.size();
    const double ym = std::accumulate(yf.begin(), yf.end(), 0.0) / yf.size();
    double num = 0, den = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      num += (t[k] - tm) * (yf[k] - ym);
      den += (t[k] - tm) * (t[k] - tm);
    }
    pm.front_speed = den > 0 ? num / den : 0;
  }
  return pm;
}

}  // namespace mesoshock::run
