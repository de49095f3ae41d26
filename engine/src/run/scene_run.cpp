// General scenes: rasterise the background, rectangles and disks into per-material volume
// fractions and states, run the solver, summarise.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mesoshock/general_scene.hpp"
#include "run/run_loop.hpp"
#include "run/scene_solver.hpp"
#include "solver/diagnostics.hpp"

namespace mesoshock {
namespace {

[[noreturn]] void bad(const std::string& field, const std::string& range, double got) {
  std::ostringstream os;
  os << field << " must be " << range << " (got " << got << ")";
  throw std::invalid_argument(os.str());
}

bool inside(const SceneShape& s, double x, double y) {
  if (s.kind == SceneShape::Kind::kRect) return x >= s.x0 && x <= s.x1 && y >= s.y0 && y <= s.y1;
  const double dx = x - s.cx, dy = y - s.cy;
  return dx * dx + dy * dy <= s.r * s.r;
}

void check_state(const GeneralSceneConfig& c, const RegionState& st, const std::string& where) {
  const int nm = static_cast<int>(c.materials.size());
  if (st.material < -1 || st.material >= nm)
    bad(where + ".material", "-1 (void) or an index below " + std::to_string(nm), st.material);
  if (st.material >= 0 && !(st.density > 0 && std::isfinite(st.density)))
    bad(where + ".density", "> 0", st.density);
  if (!std::isfinite(st.energy)) bad(where + ".energy", "finite", st.energy);
  if (!std::isfinite(st.vx) || std::abs(st.vx) > 2e4)
    bad(where + ".vx", "in [-20, 20] km/s", st.vx);
  if (!std::isfinite(st.vy) || std::abs(st.vy) > 2e4)
    bad(where + ".vy", "in [-20, 20] km/s", st.vy);
}

}  // namespace

void validate_scene(const GeneralSceneConfig& c) {
  if (!(c.width > 0 && std::isfinite(c.width))) bad("scene.width", "> 0", c.width);
  if (!(c.height > 0 && std::isfinite(c.height))) bad("scene.height", "> 0", c.height);
  if (c.nx < 1 || c.nx > 1000000) bad("scene.cells_x", "in [1, 1000000]", c.nx);
  if (c.ny < 1 || c.ny > 1000000) bad("scene.cells_y", "in [1, 1000000]", c.ny);
  if (static_cast<double>(c.nx) * c.ny > 2e7)
    bad("scene.cells_x * scene.cells_y", "<= 2e7", static_cast<double>(c.nx) * c.ny);
  if (c.materials.empty() || c.materials.size() > 32)
    bad("scene.materials", "a list of 1 to 32 materials", static_cast<double>(c.materials.size()));
  for (const auto& m : c.materials) validate_material(m);
  check_state(c, c.background, "scene.background");
  for (std::size_t k = 0; k < c.shapes.size(); ++k)
    check_state(c, c.shapes[k].state, "scene.regions[" + std::to_string(k) + "]");
  if (!(c.end_time > 0 && std::isfinite(c.end_time)) && c.max_steps <= 0)
    bad("scene.end_time_us", "> 0 (or max_steps > 0)", c.end_time);
  if (c.frames < 0 || c.frames > 1000) bad("scene.frames", "in [0, 1000]", c.frames);
  if (c.timestep) {
    if (!(c.timestep->sound > 0 && c.timestep->sound <= 0.9))
      bad("scene.timestep.sound", "in (0, 0.9]", c.timestep->sound);
    if (!(c.timestep->flow > 0 && c.timestep->flow <= 0.9))
      bad("scene.timestep.flow", "in (0, 0.9]", c.timestep->flow);
  }
  if (c.bottom == Boundary::kPiston && !std::isfinite(c.piston_velocity))
    bad("scene.piston_velocity_km_s", "finite", c.piston_velocity);
  if (c.left == Boundary::kPiston || c.right == Boundary::kPiston || c.top == Boundary::kPiston)
    throw std::invalid_argument("scene: a piston boundary is supported on the bottom side only");
}

TimestepControl scene_timestep(const GeneralSceneConfig& c) {
  if (c.timestep) return *c.timestep;
  const bool strength = std::any_of(c.materials.begin(), c.materials.end(),
                                    [](const MaterialParams& m) { return m.has_strength(); });
  return strength ? TimestepControl::summed(kSummedSafety)
                  : TimestepControl::separate(kSeparateSoundSafety, kSeparateFlowSafety);
}

namespace run {

solver::Solver build_scene_solver(const GeneralSceneConfig& c) {
  validate_scene(c);
  solver::Grid g;
  g.nx = c.nx;
  g.ny = c.ny;
  g.dx = c.width / c.nx;
  g.dy = c.height / c.ny;
  const std::size_t n = static_cast<std::size_t>(c.nx) * c.ny;
  std::vector<solver::Solver::SlotInit> slots(c.materials.size());
  for (std::size_t m = 0; m < slots.size(); ++m) {
    slots[m].params = c.materials[m];
    slots[m].vf.assign(n, 0.f);
    slots[m].density.assign(n, 0.f);
    slots[m].energy.assign(n, 0.f);
  }
  std::vector<float> vx(n, 0.f), vy(n, 0.f);
  const int ss = std::max(1, c.subsamples);
  std::vector<double> w(c.materials.size()), rho(c.materials.size()), e(c.materials.size());
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i) {
      std::fill(w.begin(), w.end(), 0.0);
      std::fill(rho.begin(), rho.end(), 0.0);
      std::fill(e.begin(), e.end(), 0.0);
      double mom_x = 0, mom_y = 0, mass = 0;
      for (int b = 0; b < ss; ++b)
        for (int a = 0; a < ss; ++a) {
          const double x = (i + (a + 0.5) / ss) * g.dx, y = (j + (b + 0.5) / ss) * g.dy;
          const RegionState* st = &c.background;
          for (const auto& sh : c.shapes)
            if (inside(sh, x, y)) st = &sh.state;
          if (st->material < 0) continue;
          const auto m = static_cast<std::size_t>(st->material);
          w[m] += 1;
          rho[m] += st->density;
          e[m] += st->density * st->energy;
          mom_x += st->density * st->vx;
          mom_y += st->density * st->vy;
          mass += st->density;
        }
      const std::size_t k = static_cast<std::size_t>(j) * c.nx + i;
      for (std::size_t m = 0; m < slots.size(); ++m) {
        if (w[m] <= 0) continue;
        slots[m].vf[k] = static_cast<float>(w[m] / (ss * ss));
        slots[m].density[k] = static_cast<float>(rho[m] / w[m]);
        slots[m].energy[k] = static_cast<float>(e[m] / rho[m]);
      }
      if (mass > 0) {
        vx[k] = static_cast<float>(mom_x / mass);
        vy[k] = static_cast<float>(mom_y / mass);
      }
    }
  return solver::Solver(g, std::move(slots), vx, vy, c.left, c.right, c.bottom, c.top,
                        c.piston_velocity, c.ramp_time, scene_timestep(c));
}

}  // namespace run

SceneRunResult run_scene(const GeneralSceneConfig& c, RunObserver* observer,
                         const CancelToken* cancel) {
  solver::Solver s = run::build_scene_solver(c);
  s.set_threads(std::max(1, c.threads));
  s.set_skip_quiet_rows(c.skip_quiet);
  run::LoopLimits lim;
  lim.end_time = c.end_time > 0 ? c.end_time : 1e30;
  lim.max_steps = c.max_steps;
  lim.frames = c.end_time > 0 ? c.frames : 0;
  run::LoopOutcome o = run::run_loop(s, lim, observer, cancel);
  SceneRunResult r;
  r.cancelled = o.cancelled;
  r.stats = run::make_stats(s, o);
  s.release_scratch();  // the run is over: free the step's scratch before the result's arrays
  r.field_summary = solver::summarise(s);
  r.frames = std::move(o.frames);
  r.final_fields = solver::snapshot(s);
  r.time = s.time();
  return r;
}

nlohmann::json field_summary_to_json(const FieldSummary& f) {
  return {{"volume", f.volume},
          {"mass", f.mass},
          {"density", f.density},
          {"pressure", f.pressure},
          {"internal_energy", f.internal_energy},
          {"kinetic_energy", f.kinetic_energy},
          {"total_energy", f.total_energy}};
}

nlohmann::json stats_to_json(const RunStats& s) {
  return {{"wall_s", s.wall_s},
          {"steps", s.steps},
          {"cells", s.cells},
          {"cell_updates", s.cell_updates},
          {"cell_updates_per_s", s.cell_updates_per_s},
          {"cells_advanced_fraction", s.cells_advanced_fraction},
          {"mass_error", s.mass_error},
          {"energy_error", s.energy_error},
          {"material_slots", s.material_slots},
          {"removed_mass_fraction", s.removed_mass_fraction}};
}

nlohmann::json scene_result_to_json(const SceneRunResult& r) {
  return {{"cancelled", r.cancelled},
          {"time_us", r.time * 1e6},
          {"field_summary", field_summary_to_json(r.field_summary)},
          {"stats", stats_to_json(r.stats)}};
}

}  // namespace mesoshock
