// Cost estimate of a job. See cost_estimate.hpp.
#include "cost_estimate.hpp"

#include <algorithm>
#include <cmath>

#include "job_kind.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/theory.hpp"

namespace mesoshock::service {
namespace {

// The fastest signal in a material moving at up behind a shock it carries, as the two speeds
// the engine's time-step control bounds (mesoshock/timestep_control.hpp): sound, the
// longitudinal speed sqrt(c_b^2 + 4G/3rho), and flow, the cell's own speed. The bulk speed behind
// a shock of the linear Us-up law rises as c0 + 2 s1 up (the slope of the Hugoniot, dP/drho, to
// first order in up). An ideal gas: c^2 = gamma (gamma - 1) e, and the flow a pressure jump sets
// off moves at up to about c itself (a Riemann problem's rarefaction).
struct SignalSpeeds {
  double sound = 0, flow = 0;  // m/s
};

SignalSpeeds signal_speeds(const MaterialParams& m, double up, double energy) {
  if (m.eos == EosKind::kIdealGas) {
    const double g = m.ideal_gamma;
    const double c = std::sqrt(std::max(0.0, g * (g - 1.0) * energy));
    return {c, c + up};
  }
  const double cb = m.c0 + 2.0 * m.s1 * up;
  const double shear = m.rho0 > 0 ? 4.0 * m.g0 / (3.0 * m.rho0) : 0.0;
  return {std::sqrt(cb * cb + shear), up};
}

SignalSpeeds fastest_of(const SignalSpeeds& a, const SignalSpeeds& b) {
  return {std::max(a.sound, b.sound), std::max(a.flow, b.flow)};
}

// Steps to end_time at the step the engine's control takes for these speeds.
double steps_to(double end_time, double h, const SignalSpeeds& s, const TimestepControl& tc) {
  const double dt = tc.limit == TimestepControl::Limit::kSummed
                        ? tc.sound * h / (s.sound + s.flow)
                        : h / std::max(s.sound / tc.sound, s.flow / tc.flow);
  if (!(dt > 0) || !std::isfinite(dt)) return 1;
  return std::ceil(end_time / dt);
}

// Mean diameter of the size mixture (intervals weighted by their weights), m.
double mean_diameter(const std::vector<SizeInterval>& sizes) {
  double sum = 0, w = 0;
  for (const auto& s : sizes) {
    sum += s.weight * 0.5 * (s.d_min + s.d_max);
    w += s.weight;
  }
  return w > 0 ? sum / w : 0;
}

CostEstimate powder_cost(const EngineJob& job) {
  const PowderRunConfig& c = job.powder;
  CostEstimate e;
  e.cells = job.estimated_cells;
  const double cpd =
      c.cells_per_diameter > 0 ? c.cells_per_diameter : fidelity_cells_per_diameter(c.fidelity);
  const double d = mean_diameter(c.sizes);
  const double h = d / cpd;
  // The engine's automatic end: the compaction front has crossed 85% of the bed, at the
  // porous-Hugoniot speed (eq 12), where run_powder stops (its cap, three times that, is
  // reached only by a front that stalls); the bed as tall as particles_along diameters over
  // the square root of the solid fraction (disks packed to porosity phi).
  const double up = c.piston_velocity;
  const HugoniotState ph = c.porosity > 0.005 ? porous_hugoniot(c.material, c.porosity, up)
                                              : solid_hugoniot(c.material, up);
  const double bed_height = c.particles_along * d / std::sqrt(1.0 - c.porosity);
  e.end_time_s = c.end_time > 0 ? c.end_time : 0.85 * bed_height / ph.us;
  e.steps = steps_to(e.end_time_s, h, signal_speeds(c.material, up, 0.0), c.timestep);
  e.cell_updates = e.cells * e.steps;
  return e;
}

CostEstimate slab_cost(const EngineJob& job) {
  const SlabJob& s = job.slab;
  CostEstimate e;
  // run_slab: a 1 mm slab, run for `transits` times its crossing at the faster of the shock
  // and the elastic precursor; beyond 0.8 transits the mesh is lengthened at the same cell size.
  e.cells = s.cells * std::max(1.0, s.transits / 0.8);
  constexpr double kLength = 1e-3;
  const HugoniotState hs = solid_hugoniot(s.material, s.velocity);
  double c_fast = hs.us;
  if (s.material.has_strength()) {
    const double k = s.material.rho0 * s.material.c0 * s.material.c0;
    c_fast = std::max(c_fast, std::sqrt((k + 4.0 * s.material.g0 / 3.0) / s.material.rho0));
  }
  e.end_time_s = s.transits * kLength / c_fast;
  // run_slab's control (engine/src/run/slab_run.cpp).
  e.steps = steps_to(e.end_time_s, kLength / s.cells, signal_speeds(s.material, s.velocity, 0.0),
                     TimestepControl::summed(kSummedSafety));
  e.cell_updates = e.cells * e.steps;
  return e;
}

CostEstimate scene_cost(const EngineJob& job) {
  const GeneralSceneConfig& c = job.scene;
  CostEstimate e;
  e.cells = static_cast<double>(c.nx) * c.ny;
  e.end_time_s = c.end_time;
  const double h = std::min(c.width / c.nx, c.height / c.ny);
  // The fastest of every region's state, each moving at its own speed plus the piston's.
  SignalSpeeds fastest;
  auto consider = [&](const RegionState& r) {
    if (r.material < 0 || r.material >= static_cast<int>(c.materials.size())) return;
    const double u = std::hypot(r.vx, r.vy) + c.piston_velocity;
    fastest = fastest_of(fastest,
                         signal_speeds(c.materials[static_cast<size_t>(r.material)], u, r.energy));
  };
  consider(c.background);
  for (const auto& s : c.shapes) consider(s.state);
  e.steps = steps_to(e.end_time_s, h, fastest, scene_timestep(c));
  if (c.max_steps > 0) e.steps = std::min(e.steps, static_cast<double>(c.max_steps));
  e.cell_updates = e.cells * e.steps;
  return e;
}

}  // namespace

CostEstimate estimate_cost(const EngineJob& job) {
  switch (job.kind) {
    case EngineJob::Kind::kPowder:
      return powder_cost(job);
    case EngineJob::Kind::kSlab:
      return slab_cost(job);
    case EngineJob::Kind::kScene:
      return scene_cost(job);
  }
  return {};
}

void check_cost(const CostEstimate& cost, double max_cell_updates, const v1::JobSpec& spec) {
  if (max_cell_updates <= 0 || cost.cell_updates <= max_cell_updates) return;
  const JobKind kind = job_kind(spec);
  const std::string field = kind == JobKind::kScene  ? "scene.end_time_us"
                            : kind == JobKind::kSlab ? "cells"
                                                     : "end_time_us";
  throw SpecError(SpecError::Kind::kTooLarge, field,
                  "the job's estimated cost of " + format_number(cost.cell_updates) +
                      " cell updates (" + format_number(cost.cells) + " cells x " +
                      format_number(cost.steps) +
                      " time steps to t = " + format_number(cost.end_time_s * 1e6) +
                      " us) exceeds this server's limit of " + format_number(max_cell_updates) +
                      " cell updates per job (--max-cell-updates); shorten " + field +
                      " or make the mesh coarser");
}

}  // namespace mesoshock::service
