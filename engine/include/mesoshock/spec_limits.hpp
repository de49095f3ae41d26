#pragma once
// The limits and defaults of a run's spec, in one table: the engine's validation, the server's
// spec checks, the CLI's help and the error messages all read these entries, so a number is
// written once. User units (the JobSpec's): km/s, µm, µs. A default is what an unset (0) field
// means; NaN where the field has none (it must be given).
#include <limits>
#include <string>
#include <vector>

namespace mesoshock::limits {

struct Limit {
  const char* field;  // the JobSpec field, as errors name it
  const char* unit;   // "" for a pure number
  double min, max;
  double default_value;
  const char* what;  // for help texts
};

inline constexpr double kNoDefault = std::numeric_limits<double>::quiet_NaN();

// Powder beds.
inline constexpr Limit kPorosity{"porosity", "", 0.0, 0.7, 0.4, "initial porosity of the bed"};
inline constexpr Limit kVelocity{"velocity_km_s", "km/s", 0.02, 5.0, kNoDefault, "piston velocity"};
inline constexpr Limit kDiameter{"d_min_um, d_max_um", "µm", 0.1, 1000.0, kNoDefault,
                                 "particle diameter"};
inline constexpr Limit kSizeIntervals{"sizes", "intervals", 1,
                                      16,      kNoDefault,  "particle size intervals"};
inline constexpr Limit kParticlesAcross{
    "particles_across", "", 2, 100, 10, "particles across the shock direction"};
inline constexpr Limit kParticlesAlong{
    "particles_along", "", 1, 100, 5, "particles along the shock direction"};
// Default 0: from the fidelity preset (fast 8, standard 10, fine 20).
inline constexpr Limit kCellsPerDiameter{"cells_per_diameter",          "", 4, 64, 0,
                                         "mesh cells per mean diameter"};
// The mesh a powder run may build (the engine's own ceiling; a server may refuse less).
inline constexpr Limit kMeshCells{
    "cells (particles x cells_per_diameter)", "", 1, 2.0e7, kNoDefault, "estimated mesh cells"};
inline constexpr Limit kSeed{"seed", "", 0, 1.8446744073709552e19, 1, "packing seed"};
// Default 0: until the shock has crossed the bed.
inline constexpr Limit kEndTime{"end_time_us", "µs", 0, 1.0e6, 0, "simulated time"};
// Default 0: from the preset.
inline constexpr Limit kFrames{"frames", "", 0, 1000, 0, "profile frames over the run"};
inline constexpr Limit kSnapshots{
    "snapshots", "", 0, 100, 0, "field snapshots over the run (HDF5 time series)"};
// 0 means one thread per core of the machine.
inline constexpr Limit kThreads{"threads", "", 0, 64, 1, "engine threads for this job"};
// Slabs.
inline constexpr Limit kSlabCells{"cells", "",  20,
                                  100000,  400, "slab: cells along the shock direction"};
inline constexpr Limit kSlabTransits{
    "slab_transits", "", 0.1, 20.0, 0.8, "slab: run length in transit times at the fastest wave"};
// Jobs.
inline constexpr Limit kLabels{"labels", "entries", 0, 32, 0, "labels of a job"};
inline constexpr Limit kPriority{"priority", "", -1000, 1000, 0, "queue priority"};

// Every entry above, in this order (for docs and `--help`).
const std::vector<Limit>& all();

// "[0, 0.7]" or "[0.02, 5] km/s".
std::string range_text(const Limit& l);
// "initial porosity of the bed, [0, 0.7] (default 0.4)"; the default is left out without one.
std::string help_text(const Limit& l);
// min <= v <= max (to a relative 1e-12, for values converted between units), and v finite.
bool within(const Limit& l, double v);
// Throws std::invalid_argument "FIELD must be in [min, max] UNIT (got V)" unless within().
// `field` overrides the entry's name (e.g. "sizes[1].d_min_um").
void require(const Limit& l, double v, const std::string& field = "");
// As an int default: `v` if it is not 0, else the entry's default.
int int_default(const Limit& l, int v);

}  // namespace mesoshock::limits
