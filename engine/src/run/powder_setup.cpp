#include "run/powder_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mesoshock/theory.hpp"
#include "run/fidelity.hpp"

namespace mesoshock::run {
namespace {
// The piston layer: at least this many rows of dense material below the bed, and half a
// diameter.
constexpr int kPistonRowsMin = 4;
// The automatic end time in transit times of the front (the done test usually stops it first).
constexpr int kEndInCrossings = 3;
// The solver keeps a slot's membership of a cell in a signed char with a flag bit
// (solver/fields.hpp), so a scene holds at most 64 slots: the piston and 63 particle colours.
constexpr int kMaxParticleSlots = 63;
// Memory the solver and the rasterised bed may take, bytes: refused up front beyond it.
constexpr double kMaxMemoryBytes = 16.0 * (1u << 30);
// Bytes per cell shared by all slots (cell and node fields of solver/fields.hpp, ~26 doubles,
// plus the snapshot and profiles at the end) and per cell and slot (17 doubles of a slot's
// state and fluxes, the float volume fraction of the rasterised bed and of the slot's
// initialisation, and the interface normals). Measured peaks stay below this estimate.
constexpr double kBytesPerCell = 320, kBytesPerCellSlot = 200;

[[noreturn]] void refuse(const std::string& what) {
  throw std::invalid_argument(what);
}

// The bed's colouring and mesh against the solver's limits, before anything large is allocated;
// the message names what the user set.
void check_scene_size(const PowderRunConfig& c, const Packing& pk, std::int64_t cells) {
  if (pk.n_slots > kMaxParticleSlots) {
    std::ostringstream os;
    os << "sizes: this size distribution packs into a bed whose touching particles need "
       << pk.n_slots << " material colours, more than the " << kMaxParticleSlots
       << " a scene holds; narrow the spread of d_min_um..d_max_um";
    refuse(os.str());
  }
  const double bytes =
      static_cast<double>(cells) * (kBytesPerCell + kBytesPerCellSlot * (pk.n_slots + 1));
  if (bytes > kMaxMemoryBytes) {
    std::ostringstream os;
    os.precision(3);
    os << "particles_across x particles_along x cells_per_diameter: the mesh of " << cells
       << " cells (" << c.particles_across << " x " << c.particles_along << " particles) with "
       << pk.n_slots + 1 << " material slots needs about " << bytes / (1u << 30)
       << " GiB, more than the " << kMaxMemoryBytes / (1u << 30)
       << " GiB allowed; lower cells_per_diameter (or the fidelity) or the particle counts";
    refuse(os.str());
  }
}
}  // namespace

PowderSetup build_powder_setup(const PowderRunConfig& c) {
  validate_powder_config(c);
  const FidelityPreset preset = fidelity_preset(c.fidelity);
  const double cpd = c.cells_per_diameter > 0 ? c.cells_per_diameter : preset.cells_per_diameter;
  PowderSetup ps;
  ps.frames = c.frames > 0 ? c.frames : preset.frames;

  // 1. The bed (section 3.1).
  PackingRequest req;
  req.sizes = c.sizes;
  req.porosity = c.porosity;
  req.particles_across = c.particles_across;
  req.particles_along = c.particles_along;
  req.seed = c.seed;
  req.sides = c.bed_sides;
  ps.packing = generate_packing(req);
  const Packing& pk = ps.packing;
  ps.mean_diameter = pk.mean_diameter > 0 ? pk.mean_diameter : c.sizes[0].d_min;

  // 2. The mesh: square cells of d_mean / cpd; a dense piston layer of the same material below
  //    the bed, driven from the bottom boundary (the driven inflow brings in more of it).
  solver::Grid g;
  g.nx = std::max(2, static_cast<int>(std::lround(pk.width * cpd / ps.mean_diameter)));
  g.dx = pk.width / g.nx;
  g.dy = g.dx;
  const int piston_rows = std::max(kPistonRowsMin, static_cast<int>(std::lround(0.5 * cpd)));
  const int bed_rows = std::max(2, static_cast<int>(std::lround(pk.height / g.dy)));
  g.ny = piston_rows + bed_rows;
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.ny;
  check_scene_size(c, pk, static_cast<std::int64_t>(n));
  std::vector<solver::Solver::SlotInit> slots;
  {
    const SlotFractions sf = rasterise(pk, g.nx, g.ny, 0.0, -piston_rows * g.dy, g.dx, g.dy, 8);
    solver::Solver::SlotInit piston;
    piston.params = c.material;
    piston.params.name = c.material.name + " (piston)";
    piston.vf.assign(n, 0.f);
    piston.diagnostic = false;
    for (int j = 0; j < piston_rows; ++j)
      for (int i = 0; i < g.nx; ++i) piston.vf[static_cast<std::size_t>(j) * g.nx + i] = 1.f;
    slots.push_back(std::move(piston));
    for (int s = 0; s < sf.n_slots; ++s) {
      solver::Solver::SlotInit slot;
      slot.params = c.material;
      slot.vf.assign(n, 0.f);
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          slot.vf[static_cast<std::size_t>(j) * g.nx + i] = sf.at(s, i, j);
      slots.push_back(std::move(slot));
    }
  }

  // 3. End condition: the compaction front crosses the bed at about the snowplow porous
  //    Hugoniot's speed Us = u / phi (full densification); stop when it is 85% of the way. Only
  //    the run's time scale (end time, frame spacing, ramp) is read from it, so the estimate
  //    is kept as the reported results were made with it.
  ps.rho_00 = (1.0 - pk.achieved_porosity) * c.material.rho0;
  const HugoniotState ph = c.porosity > 0.005
                               ? porous_hugoniot(c.material, pk.achieved_porosity,
                                                 c.piston_velocity, PorousModel::kSnowplow)
                               : solid_hugoniot(c.material, c.piston_velocity);
  ps.bed_bottom = piston_rows * g.dy;
  ps.bed_top = g.ny * g.dy;
  ps.t_cross = 0.85 * (ps.bed_top - ps.bed_bottom) / ph.us;
  ps.end_time = c.end_time > 0 ? c.end_time : kEndInCrossings * ps.t_cross;
  // Frames: the preset's count over the user's end time, or per transit time over the automatic
  // one. Counted, not computed from end_time / t_cross, whose round-off depends on the size.
  ps.total_frames = c.end_time > 0 ? ps.frames : kEndInCrossings * ps.frames;
  // Eq (14): t_blend is the first output step.
  ps.ramp_time = ps.t_cross / ps.frames;

  const std::vector<float> zero(n, 0.f);
  ps.solver = std::make_unique<solver::Solver>(
      g, std::move(slots), zero, zero, Boundary::kSymmetry, Boundary::kSymmetry, Boundary::kPiston,
      Boundary::kTransmitting, c.piston_velocity, ps.ramp_time, c.timestep);
  ps.solver->set_threads(std::max(1, c.threads));
  ps.solver->set_skip_quiet_rows(c.skip_quiet);
  return ps;
}

}  // namespace mesoshock::run
