#pragma once
// A general scene for the solver: a background state plus rectangles and disks on a uniform
// mesh, boundary conditions per side, an end time. Verification problems (Sod, planar impacts,
// interface transport) are such scenes; the powder run builds one from a packing. SI units.
#include <cstdint>
#include <optional>
#include <vector>

#include "mesoshock/boundary.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/run.hpp"
#include "mesoshock/timestep_control.hpp"

namespace mesoshock {

struct RegionState {
  int material = 0;       // index into GeneralSceneConfig::materials; -1 = void
  double density = 0;     // kg/m^3
  double energy = 0;      // J/kg
  double vx = 0, vy = 0;  // m/s
};

struct SceneShape {
  enum class Kind { kRect, kDisk } kind = Kind::kRect;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // rect corners, m
  double cx = 0, cy = 0, r = 0;           // disk, m
  RegionState state;
};

struct GeneralSceneConfig {
  double width = 0, height = 0;  // m; mesh spans [0, width] x [0, height]
  int nx = 0, ny = 0;
  std::vector<MaterialParams> materials;
  RegionState background;
  std::vector<SceneShape> shapes;  // painted in order over the background
  Boundary left = Boundary::kSymmetry, right = Boundary::kSymmetry;
  Boundary bottom = Boundary::kSymmetry, top = Boundary::kTransmitting;
  double piston_velocity = 0;  // m/s, for a kPiston side (bottom only)
  double ramp_time = 0;        // t_blend of eq (14), s
  double end_time = 0;         // s
  std::int64_t max_steps = 0;  // 0: no limit
  int frames = 0;              // profile frames over the run
  int subsamples = 8;          // volume-fraction sampling of shapes per cell edge
  int threads = 1;
  // Unset: chosen by the scene's kind (scene_timestep).
  std::optional<TimestepControl> timestep;
  bool skip_quiet = true;  // skip rows no wave has reached (results unchanged, less work)
};

// The scene's time-step control: its own if set, else by its kind: separate limits
// (kSeparateSoundSafety, kSeparateFlowSafety) when no material has strength, the summed limit
// (kSummedSafety) otherwise (mesoshock/timestep_control.hpp says why).
TimestepControl scene_timestep(const GeneralSceneConfig& c);

// Throws std::invalid_argument naming the field and its allowed range.
void validate_scene(const GeneralSceneConfig& c);

struct SceneRunResult {
  bool cancelled = false;
  RunStats stats;
  FieldSummary field_summary;
  std::vector<ProfileFrame> frames;
  FieldSnapshot final_fields;  // density, pressure, internal_energy, velocity_x, velocity_y,
                               // material (dominant material + 1, 0 = void)
  double time = 0;             // s reached
};

SceneRunResult run_scene(const GeneralSceneConfig& c, RunObserver* observer,
                         const CancelToken* cancel);

// Solid slab impact: the material at rest, driven from the bottom at `velocity` (m/s), one
// column of cells (a slab scene is one-dimensional), `cells` cells per slab length (1 mm).
struct SlabRunOptions {
  // How long the run lasts, in transit times of the slab at its fastest wave speed (the
  // elastic precursor when the material has strength). The default 0.8 ends as that front has
  // crossed 80% of the slab; a longer run lengthens the mesh at the same cell size, so the
  // fronts stay within 80% of it. Default and range: limits::kSlabTransits.
  double transits = limits::kSlabTransits.default_value;
  bool skip_quiet = true;  // skip rows no wave has reached (results unchanged, less work)
};

// What a slab run measures, every value from the last frame and the one at half the run
// (fronts by thresholds on the longitudinal stress). With strength, the two waves apart: the
// elastic precursor (us_elastic, its amplitude hel) and the plastic wave behind it
// (us_plastic); us is the main (plastic) shock, the wave that carries the piston's velocity.
// A wave alone is reported as what it is: the elastic wave of a drive below the Hugoniot
// elastic limit (us_plastic = 0, hel = 0) or an overdriven plastic shock (us_elastic = 0,
// hel = 0); a fluid's shock is its us_plastic.
struct SlabRunResult {
  double p_cal = 0;       // Pa, mean pressure over the middle half of the plateau behind us
  double us = 0;          // m/s, the main shock: us_plastic, or us_elastic if there is no other
  double us_elastic = 0;  // m/s, elastic precursor speed (0 if none)
  double us_plastic = 0;  // m/s, plastic (or strengthless) shock speed (0 if none)
  double hel = 0;         // Pa, elastic precursor amplitude (longitudinal stress; 0 if none)
  // Standard deviation of the pressure over the middle half of the plateau behind the main
  // wave, relative to its mean: the noise a stable scheme keeps near zero.
  double plateau_noise = 0;
  SceneRunResult run;
};
SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells,
                       const SlabRunOptions& options, RunObserver* observer,
                       const CancelToken* cancel);
// The same with the default options.
SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells, RunObserver* observer,
                       const CancelToken* cancel);

// JSON of a scene run: field_summary{volume, mass, density, pressure, internal_energy,
// kinetic_energy, total_energy} and stats{...}.
nlohmann::json scene_result_to_json(const SceneRunResult& r);

}  // namespace mesoshock
