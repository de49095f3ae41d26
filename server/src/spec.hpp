#pragma once
// The one place where a JobSpec (protobuf, user units) is checked and turned into the engine's
// plain SI configuration, and where engine results and frames are turned back into protobuf
// messages in user units. The server, the queue and the local `mesoshock run` all go through
// these functions, so a spec means the same thing everywhere.
//
// Units at this edge: km/s -> m/s, um -> m, g/cm^3 -> kg/m^3, kJ/kg -> J/kg, us -> s, GPa -> Pa.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "job_kind.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/run.hpp"
#include "mesoshock/spec_limits.hpp"
#include "mesoshock/v1/mesoshock.pb.h"
#include "proto_json.hpp"

namespace mesoshock::service {

// A spec that cannot be run. kInvalid maps to INVALID_ARGUMENT, kTooLarge to RESOURCE_EXHAUSTED.
// The message names the field, the allowed range and the value given.
class SpecError : public std::invalid_argument {
 public:
  enum class Kind { kInvalid, kTooLarge };
  SpecError(Kind kind, std::string field, const std::string& message)
      : std::invalid_argument(message), kind_(kind), field_(std::move(field)) {}
  Kind kind() const { return kind_; }
  const std::string& field() const { return field_; }

 private:
  Kind kind_;
  std::string field_;
};

struct SpecLimits {
  // Estimated mesh size above which a job is refused (RESOURCE_EXHAUSTED).
  double max_cells = 4.0e6;
};

// The supported envelope of a spec (user units), under the names the checks use: every number
// is the one table's, engine/include/mesoshock/spec_limits.hpp.
namespace envelope {
namespace l = limits;
inline constexpr double kPorosityMin = l::kPorosity.min, kPorosityMax = l::kPorosity.max;
inline constexpr double kVelocityMin = l::kVelocity.min, kVelocityMax = l::kVelocity.max;
inline constexpr double kDiameterMin = l::kDiameter.min, kDiameterMax = l::kDiameter.max;
inline constexpr int kAcrossMin = static_cast<int>(l::kParticlesAcross.min),
                     kAcrossMax = static_cast<int>(l::kParticlesAcross.max);
inline constexpr int kAlongMin = static_cast<int>(l::kParticlesAlong.min),
                     kAlongMax = static_cast<int>(l::kParticlesAlong.max);
inline constexpr double kCellsPerDiameterMin = l::kCellsPerDiameter.min,
                        kCellsPerDiameterMax = l::kCellsPerDiameter.max;
inline constexpr int kFramesMax = static_cast<int>(l::kFrames.max);
inline constexpr double kEndTimeMaxUs = l::kEndTime.max;
inline constexpr int kThreadsMax = static_cast<int>(l::kThreads.max);
inline constexpr int kSizeIntervalsMax = static_cast<int>(l::kSizeIntervals.max);
inline constexpr int kSlabCellsMin = static_cast<int>(l::kSlabCells.min),
                     kSlabCellsMax = static_cast<int>(l::kSlabCells.max);
inline constexpr double kSlabTransitsMin = l::kSlabTransits.min,
                        kSlabTransitsMax = l::kSlabTransits.max;
inline constexpr int kLabelsMax = static_cast<int>(l::kLabels.max);
inline constexpr int kPriorityMin = static_cast<int>(l::kPriority.min),
                     kPriorityMax = static_cast<int>(l::kPriority.max);
}  // namespace envelope

// Throws SpecError "FIELD must be in [lo, hi] (got v)"; NaN and infinities are named as such.
void check_range(double v, double lo, double hi, const std::string& field);
// Shortest readable form of a number for messages: 0.9, 4e+06, nan, inf.
std::string format_number(double v);

// A solid slab driven from below (JobSpec.solid_slab).
struct SlabJob {
  MaterialParams material;
  double velocity = 0;  // m/s
  int cells = 0;
  double transits = limits::kSlabTransits.default_value;  // SlabRunOptions::transits
  bool skip_quiet = true;                                 // SlabRunOptions::skip_quiet
};

// What a validated spec asks the engine to run.
struct EngineJob {
  enum class Kind { kPowder, kScene, kSlab };
  Kind kind = Kind::kPowder;
  PowderRunConfig powder;
  GeneralSceneConfig scene;
  SlabJob slab;
  // Density used to express per-volume profile energies as kJ/kg of fully dense material.
  double rho_solid = 0;  // kg/m^3
  double estimated_cells = 0;
};

// Checks every field of the spec (either form, job_kind.hpp) and converts it; throws SpecError
// naming the first bad field.
// The engine's own validate_powder_config / validate_scene run last, on the converted config.
EngineJob spec_to_engine(const v1::JobSpec& spec, const SpecLimits& limits = {});
// spec_to_engine for its checks only.
inline void validate_spec(const v1::JobSpec& spec, const SpecLimits& limits = {}) {
  (void)spec_to_engine(spec, limits);
}

// Estimated cells of a powder mesh: (across * cpd) * (along * cpd * 1.5), the 1.5 leaving room
// ahead of the bed. cells_per_diameter 0 uses the preset's resolution.
double estimate_powder_cells(int particles_across, int particles_along, double cells_per_diameter,
                             v1::Fidelity fidelity);
// Cells per diameter a fidelity preset stands for, for size estimates only (the engine applies
// the preset itself when cells_per_diameter is 0).
double preset_cells_per_diameter(v1::Fidelity fidelity);

// A MaterialRef resolved: a library name, or parameters checked by the engine's loader.
// `field` prefixes error messages ("material", "scene.materials[1]").
MaterialParams material_from_ref(const v1::MaterialRef& ref, const std::string& field);
v1::MaterialParams material_to_proto(const MaterialParams& m);

// Canonical hash of what determines a result: the spec with labels, priority and fresh cleared
// and documented defaults made explicit (seed 0 -> 1, ...), in the flat form (job_kind.hpp),
// serialised deterministically, SHA-256 as 64 hex digits. Identical hashes mean identical runs;
// a spec hashes as it did before the kind was a oneof, in either of its forms.
std::string spec_hash(const v1::JobSpec& spec);
// The spec with defaults made explicit and non-result fields cleared, in the flat form (what
// spec_hash hashes).
v1::JobSpec canonical_spec(const v1::JobSpec& spec);

std::string spec_to_json(const v1::JobSpec& spec, bool pretty = true);
v1::JobSpec spec_from_json(const std::string& json);
v1::JobSpec spec_from_json_file(const std::string& path);

// Engine results (SI) to protobuf (user units).
v1::Regime regime_to_proto(Regime r);
// The label of a protobuf regime as regime_name spells it ("dynamic"); "" for UNSPECIFIED.
std::string regime_label(v1::Regime r);
// A regime's short name in tables and maps: QS, QDL, D; "?" for UNSPECIFIED.
std::string short_regime(v1::Regime r);
// A fidelity's name in tables, JSON and SQL: fast, standard (also an unset one), fine.
std::string fidelity_key(v1::Fidelity f);
v1::JobResult result_to_proto(const PowderRunResult& r);
v1::JobResult result_to_proto(const SceneRunResult& r);
v1::JobResult result_to_proto(const SlabRunResult& r);
// Energies J/m^3 -> kJ/kg of dense material (value / rho_solid / 1000), Pa -> GPa,
// kg/m^3 -> g/cm^3, m -> um, s -> us, 1/s -> 1/us, m/s -> km/s.
v1::ProfileFrame frame_to_proto(const ProfileFrame& f, double rho_solid);
v1::Progress progress_to_proto(const Progress& p);

}  // namespace mesoshock::service
