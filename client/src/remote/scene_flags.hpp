#pragma once
// The scene flags shared by `mesoshock submit` and the local `mesoshock run`: a JobSpec from an
// optional spec file (--spec FILE.json, the protobuf JSON mapping) with flags given on the
// command line taking precedence over the file's values.
//
//   --material NAME|FILE  --porosity PHI  --d-min UM  --d-max UM  --velocity KM_S
//   --particles-across N  --particles-along N  --cells-per-diameter N  --seed N
//   --fidelity fast|standard|fine  --end-time-us T  --frames N  --threads N
//   --slab --cells N --transits T  --spec FILE.json
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "mesoshock/spec_limits.hpp"
#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::cli::remote {

// Cells of a slab when --cells is not given: 400 resolve the shock state of the library's
// materials to within 2% of the Hugoniot (tests/cli SlabReportsHugoniotPressureAndShockSpeed)
// in about a second, with the elastic and plastic waves of a strength model apart. The table's
// default (spec_limits.hpp).
inline constexpr int kDefaultSlabCells = static_cast<int>(limits::kSlabCells.default_value);

struct SceneFlags {
  std::optional<std::string> material;
  std::optional<double> porosity, d_min_um, d_max_um, velocity_km_s;
  std::optional<int> particles_across, particles_along;
  std::optional<double> cells_per_diameter;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> fidelity, bed_sides;
  std::optional<double> end_time_us;
  std::optional<int> frames, threads;
  bool slab = false;
  std::optional<int> cells;
  std::optional<double> transits;  // slab: JobSpec.slab_transits
  std::string spec_file;
};

// Adds the flags above to `app`. with_spec_option: also --spec FILE (a command that takes the
// file as a positional argument passes false).
void add_scene_flags(CLI::App* app, SceneFlags& flags, bool with_spec_option = true);

// The spec: the file's content if any (flags.spec_file or `spec_file`), overridden by the flags
// given, upgraded (job_kind.hpp). --d-max defaults to --d-min. A --material that names an existing
// file is read as a full material (the keys of `mesoshock materials --output json`). Throws
// std::invalid_argument naming the flag or file; the field checks themselves happen in the
// service's validation.
v1::JobSpec build_job_spec(const SceneFlags& flags, const std::string& spec_file = "");

}  // namespace mesoshock::cli::remote
