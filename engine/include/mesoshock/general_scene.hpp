#pragma once
// A general scene for the solver: a background state plus rectangles and disks on a uniform
// mesh, boundary conditions per side, an end time. Verification problems (Sod, planar impacts,
// interface transport) are such scenes; the powder run builds one from a packing. SI units.
#include <cstdint>
#include <optional>
#include <vector>

#include "mesoshock/material.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/run.hpp"

namespace mesoshock {

enum class Boundary { kSymmetry, kTransmitting, kPiston };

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
  double cfl = 0.5;
  bool skip_quiet = true;  // skip rows no wave has reached (results unchanged, less work)
};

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
// column of `cells` cells (a slab scene is one-dimensional). p_cal is the mean pressure behind
// the shock, us the measured shock speed.
struct SlabRunResult {
  double p_cal = 0;  // Pa
  double us = 0;     // m/s
  double hel = 0;    // Pa, elastic precursor amplitude when the material has strength (0 if none)
  SceneRunResult run;
};
SlabRunResult run_slab(const MaterialParams& m, double velocity, int cells, RunObserver* observer,
                       const CancelToken* cancel);

// JSON of a scene run: field_summary{volume, mass, density, pressure, internal_energy,
// kinetic_energy, total_energy} and stats{...}.
nlohmann::json scene_result_to_json(const SceneRunResult& r);

}  // namespace mesoshock
