// A powder scene end to end: packing (section 3.1), rasterisation, the solver driven by a
// piston (eq 14), the mesoscale diagnostics of section 3.3 and the regime label.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mesoshock/run.hpp"
#include "mesoshock/spec_limits.hpp"
#include "mesoshock/units.hpp"
#include "run/fidelity.hpp"
#include "run/powder_diagnostics.hpp"
#include "run/powder_setup.hpp"
#include "run/run_loop.hpp"
#include "run/similarity.hpp"
#include "solver/diagnostics.hpp"

namespace mesoshock {
namespace {

// The series before the end state, n - 1 snapshots at t_end k / n (k = 1 ... n - 1): of those
// taken, the nearest to each of these times, each used once.
std::vector<FieldSnapshot> thin_series(std::vector<FieldSnapshot> all, int n, double t_end) {
  std::vector<FieldSnapshot> out;
  std::vector<bool> used(all.size(), false);
  for (int k = 1; k < n; ++k) {
    const double t = t_end * k / n;
    std::size_t best = all.size();
    for (std::size_t m = 0; m < all.size(); ++m)
      if (!used[m] && all[m].time_s < t_end &&
          (best == all.size() || std::abs(all[m].time_s - t) < std::abs(all[best].time_s - t)))
        best = m;
    if (best == all.size()) break;
    used[best] = true;
    out.push_back(std::move(all[best]));
  }
  std::sort(out.begin(), out.end(),
            [](const FieldSnapshot& a, const FieldSnapshot& b) { return a.time_s < b.time_s; });
  return out;
}

[[noreturn]] void bad(const std::string& field, const std::string& range, double got) {
  std::ostringstream os;
  os << field << " must be " << range << " (got " << got << ")";
  throw std::invalid_argument(os.str());
}

// Quantile q of sorted values, linear between neighbours (the median of an even count is the
// mean of the middle two). The values must not be empty.
double quantile(const std::vector<double>& sorted, double q) {
  const double at = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (at - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// How the per-frame peak of E_mkin spreads over the frames whose mean is e_mkin_kj_kg.
nlohmann::json frame_peaks_to_json(std::vector<double> peaks) {
  nlohmann::json j = {{"frames", peaks.size()}};
  if (peaks.empty()) return j;
  std::sort(peaks.begin(), peaks.end());
  using units::j_kg_to_kj_kg;
  j["min"] = j_kg_to_kj_kg(peaks.front());
  j["p25"] = j_kg_to_kj_kg(quantile(peaks, 0.25));
  j["median"] = j_kg_to_kj_kg(quantile(peaks, 0.5));
  j["p75"] = j_kg_to_kj_kg(quantile(peaks, 0.75));
  j["max"] = j_kg_to_kj_kg(peaks.back());
  return j;
}

}  // namespace

double fidelity_cells_per_diameter(Fidelity f) {
  return run::fidelity_preset(f).cells_per_diameter;
}

void validate_powder_config(const PowderRunConfig& c) {
  validate_material(c.material);
  if (c.material.eos != EosKind::kMieGruneisen)
    throw std::invalid_argument("material must be a Mie-Grueneisen solid for a powder scene");
  // The supported envelope (spec_limits.hpp; docs/method.md, "Supported envelope"): outside it
  // a run is refused up front.
  limits::require(limits::kPorosity, c.porosity);
  limits::require(limits::kVelocity, units::m_s_to_km_s(c.piston_velocity));
  if (c.sizes.empty()) throw std::invalid_argument("sizes must hold at least one interval");
  for (std::size_t k = 0; k < c.sizes.size(); ++k) {
    const auto& s = c.sizes[k];
    const std::string f = "sizes[" + std::to_string(k) + "]";
    limits::require(limits::kDiameter, units::m_to_um(s.d_min), f + ".d_min_um");
    limits::require(limits::kDiameter, units::m_to_um(s.d_max), f + ".d_max_um");
    if (!(s.d_max >= s.d_min)) bad(f + ".d_max_um", ">= d_min_um", units::m_to_um(s.d_max));
    if (!(s.weight > 0 && std::isfinite(s.weight))) bad(f + ".weight", "> 0", s.weight);
  }
  limits::require(limits::kParticlesAcross, c.particles_across);
  limits::require(limits::kParticlesAlong, c.particles_along);
  if (c.cells_per_diameter != 0) limits::require(limits::kCellsPerDiameter, c.cells_per_diameter);
  limits::require(limits::kEndTime, c.end_time * 1e6);
  limits::require(limits::kFrames, c.frames);
  limits::require(limits::kSnapshots, c.snapshots);
  limits::require(limits::kThreads, c.threads);
  const double cpd = c.cells_per_diameter > 0 ? c.cells_per_diameter
                                              : run::fidelity_preset(c.fidelity).cells_per_diameter;
  // The bed is about across x along mean diameters, scaled by S ~ 1.1 at porosity 0.4.
  const double cells = 1.5 * (c.particles_across * cpd) * ((c.particles_along + 1) * cpd);
  limits::require(limits::kMeshCells, cells);
}

PowderRunResult run_powder(const PowderRunConfig& user, RunObserver* user_observer,
                           const CancelToken* cancel) {
  // The bed is run at the reference size and its dimensional outputs scaled back
  // (run/similarity.hpp): the results do not depend on the particle size.
  validate_powder_config(user);
  const run::ReferenceRun ref = run::to_reference_size(user);
  const PowderRunConfig& c = ref.config;
  run::ScalingObserver scaling(user_observer, ref.k);
  RunObserver* observer = user_observer ? &scaling : nullptr;
  // Steps 1-3 (the bed, the mesh, the end condition): run/powder_setup.cpp.
  run::PowderSetup ps = run::build_powder_setup(c);
  const Packing& pk = ps.packing;
  solver::Solver& s = *ps.solver;
  const double d_mean = ps.mean_diameter, rho_s = c.material.rho0, rho_00 = ps.rho_00;
  const double bed_bottom = ps.bed_bottom, bed_top = ps.bed_top;
  const double end_time = ps.end_time, ramp_time = ps.ramp_time;

  run::LoopLimits lim;
  lim.end_time = end_time;
  lim.frames = ps.total_frames;
  // ps.frames frames span the run's nominal length (end_time, or one crossing of the bed, which
  // an automatic stop cuts short): snapshots at twice the asked rate, thinned at the end to
  // the ones nearest an even spacing of the time the run actually took.
  if (c.snapshots > 1) lim.snapshot_every = std::max(1, ps.frames / (2 * c.snapshots));
  const double front_stop = bed_bottom + 0.85 * (bed_top - bed_bottom);
  double front = bed_bottom;  // the compaction front as last measured by `done`
  if (c.end_time <= 0) {
    lim.done = [&, every = std::int64_t{0}](const solver::Solver& sv) mutable {
      if (++every % 16 != 0) return false;
      front = run::compaction_front(solver::compute_profiles(sv), pk.achieved_porosity);
      return front >= front_stop;
    };
    // The run ends when the front reaches front_stop, long before end_time (a bound of
    // kEndInCrossings bed crossings): progress is the front's way across the bed.
    lim.fraction = [&](const solver::Solver&) {
      return std::clamp((front - bed_bottom) / (front_stop - bed_bottom), 0.0, 1.0);
    };
  }
  run::LoopOutcome o = run::run_loop(s, lim, observer, cancel);

  // 4. Diagnostics (section 3.3) and the regime.
  PowderRunResult r;
  r.cancelled = o.cancelled;
  r.achieved_porosity = pk.achieved_porosity;
  r.mean_diameter = d_mean;
  r.cells_per_diameter = d_mean / s.grid().dx;
  r.rho_solid = rho_s;
  r.bed_bottom = bed_bottom;
  r.bed_top = bed_top;
  r.stats = run::make_stats(s, o);
  // The run is over: its scratch goes before the result's arrays are made (peak memory).
  s.release_scratch();
  r.field_summary = solver::summarise(s);
  r.final_fields = solver::snapshot(s);
  r.snapshots = thin_series(std::move(o.snapshots), c.snapshots, r.final_fields.time_s);
  run::PowderMeasures pm = run::measure_powder(o.frames, pk.achieved_porosity, rho_s,
                                               c.piston_velocity, bed_bottom, d_mean, ramp_time);
  r.rho_final = pm.rho_final;
  r.p_cal = pm.p_cal;
  r.e_int = pm.e_int;
  r.e_int_per_mass = pm.e_int_per_mass;
  r.e_mkin = pm.e_mkin_peak;
  r.e_int_behind = pm.e_int_behind;
  r.e_mkin_collapse = pm.e_mkin_collapse;
  r.e_mkin_frame_peaks = std::move(pm.e_mkin_frame_peaks);
  r.shock_width_over_d = pm.width_over_d;
  r.us = pm.front_speed;
  r.p_st = pm.rho_final > rho_00
               ? stationary_shock_pressure(pm.rho_final, rho_00, c.piston_velocity)
               : 0;
  r.e_d = c.porosity > 0 ? e_ds_carroll_holt(c.material.y0, rho_s, pk.achieved_porosity) : 0;
  r.regime = classify_regime(r.e_mkin, c.material, std::max(pk.achieved_porosity, 1e-6));
  r.e_mkin_over_e_ds = classifier_ratio(r.e_mkin, c.material, std::max(pk.achieved_porosity, 1e-6));
  if (std::isfinite(r.e_mkin_over_e_ds) && r.e_mkin_over_e_ds > 0) {
    const RegimeMargin m = regime_margin(r.e_mkin_over_e_ds);
    r.regime_margin = m.log_margin;
    r.regime_threshold = m.threshold;
    r.near_threshold = m.near_threshold;
  } else {
    r.regime_margin = r.regime_threshold = std::numeric_limits<double>::quiet_NaN();
  }
  r.frames = std::move(o.frames);
  run::scale_result(r, ref.k);
  return r;
}

namespace {
nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

std::string regime_certainty_of(const PowderRunResult& r) {
  if (!std::isfinite(r.regime_margin)) return "no threshold (no strength: always dynamic)";
  RegimeMargin m;
  m.near_threshold = r.near_threshold;
  return regime_certainty(m);
}

nlohmann::json result_to_json(const PowderRunResult& r) {
  using namespace units;
  // NaN (a material without strength) as null.
  const nlohmann::json ratio = finite_or_null(r.e_mkin_over_e_ds);
  return {{"regime", regime_name(r.regime)},
          {"rho_final_g_cc", kg_m3_to_g_cc(r.rho_final)},
          {"p_st_gpa", pa_to_gpa(r.p_st)},
          {"p_cal_gpa", pa_to_gpa(r.p_cal)},
          {"e_int_kj_kg", j_kg_to_kj_kg(r.e_int)},
          {"e_int_per_mass_kj_kg", j_kg_to_kj_kg(r.e_int_per_mass)},
          {"e_mkin_kj_kg", j_kg_to_kj_kg(r.e_mkin)},
          {"e_d_kj_kg", j_kg_to_kj_kg(r.e_d)},
          {"e_mkin_over_e_ds", ratio},
          {"regime_margin", finite_or_null(r.regime_margin)},
          {"regime_threshold", finite_or_null(r.regime_threshold)},
          {"regime_certainty", regime_certainty_of(r)},
          {"e_int_behind_kj_kg", j_kg_to_kj_kg(r.e_int_behind)},
          {"e_mkin_collapse_kj_kg", j_kg_to_kj_kg(r.e_mkin_collapse)},
          {"e_mkin_frames_kj_kg", frame_peaks_to_json(r.e_mkin_frame_peaks)},
          {"shock_width_over_d", r.shock_width_over_d},
          {"achieved_porosity", r.achieved_porosity},
          {"cells_per_diameter", r.cells_per_diameter},
          {"us_km_s", m_s_to_km_s(r.us)},
          {"cancelled", r.cancelled},
          {"stats", stats_to_json(r.stats)},
          {"field_summary", field_summary_to_json(r.field_summary)}};
}

}  // namespace mesoshock
