#pragma once
// Studies (StudySpec): an ensemble over packing seeds (and meshes), the transition finder, and
// the porosity x velocity regime map. The same code drives a study in the CLI (its runs in
// process) and on the server (its runs as jobs): a StudyExecutor runs a batch of specs, the
// study reads their results and decides what, if anything, to run next.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesoshock/regime_map.hpp"
#include "mesoshock/transition_finder.hpp"
#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::service {

// Defaults of a study: seeds 4, rel_width 0.05, max_runs 48.
inline constexpr int kStudyDefaultSeeds = 4;
inline constexpr int kStudySeedsMax = 64;
inline constexpr int kStudyMaxRunsLimit = 2000;
inline constexpr int kStudyGridMax = 64;  // porosities, velocities of a map

// Checks the spec (throws SpecError naming the field and its range) and makes the defaults
// explicit (kind's defaults, seeds, the base's fidelity as the only fidelity).
v1::StudySpec normalise_study(const v1::StudySpec& spec);

// The run of one condition: the base at this porosity, velocity (rounded to 0.1 m/s), seed and
// fidelity, its labels kept.
v1::JobSpec study_child_spec(const v1::StudySpec& spec, double porosity, double velocity_km_s,
                             std::uint64_t seed, v1::Fidelity fidelity);

// Nesterenko's P_c1, P_c2 and the velocities of eq (1) at the base's material and a porosity.
v1::NesterenkoCriterion nesterenko_criterion(const v1::StudySpec& spec, double porosity);

class StudyExecutor {
 public:
  virtual ~StudyExecutor() = default;
  // Runs every spec (in any order, in parallel if it can) and returns their jobs in the same
  // order, finished (succeeded, failed or cancelled).
  virtual std::vector<v1::Job> run(const std::vector<v1::JobSpec>& specs) = 0;
  // Checked between batches: a cancelled study stops (StudyCancelled).
  virtual bool cancelled() { return false; }
};

class StudyCancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The study's state after each batch (runs done so far, the current estimate).
using StudyProgress = std::function<void(const v1::StudyResult&)>;

// Runs the study to its end. A failed run fails the study (std::runtime_error naming the run).
v1::StudyResult run_study(const v1::StudySpec& spec, StudyExecutor& exec,
                          const StudyProgress& progress = {});

// The ensemble of these jobs (all of one condition, succeeded).
v1::EnsembleSummary summarise_ensemble(const std::vector<v1::Job>& jobs);

// Whether a (normalised or stored) map's transition points come from the finder (a transition
// study at each porosity, in the result's map_boundaries) rather than the grid's crossings.
bool finder_transitions(const v1::StudySpec& spec);
// The same for a map's answer as stored (a map stored before the choice existed has it unset).
bool finder_transitions(const v1::StudySpec& spec, const v1::StudyResult& result);

// The map's data for a drawing function (mesoshock/regime_map.hpp): its transitions the
// finder's boundaries found, or map_transitions's crossings for a grid map.
RegimeMapData regime_map_data(const v1::StudySpec& spec, const v1::StudyResult& result);
// The transition points a map's grid shows: per porosity, where the median classifier ratio of
// neighbouring velocities crosses a threshold (u* interpolated in log-log, the interval the two
// velocities). A finder map's bracket at each porosity.
std::vector<RegimeMapTransition> map_transitions(const RegimeMapData& d);

// The CLI's --output json of each kind (docs/studies.md lists the keys).
nlohmann::ordered_json study_result_json(const v1::StudySpec& spec, const v1::StudyResult& r);
// The table of each kind.
std::string study_result_table(const v1::StudySpec& spec, const v1::StudyResult& r);

// The names in the JSON: Regime's protobuf names (REGIME_DYNAMIC, as a run's "regime"); the
// fidelity's is fidelity_key (spec.hpp).
std::string regime_key(v1::Regime r);

}  // namespace mesoshock::service
