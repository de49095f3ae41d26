#pragma once
// The one place where a validated job runs the engine: the server's local pool, the Slurm
// worker (`mesoshock worker`) and the CLI's `mesoshock run` call this, so a spec gives the
// same numbers wherever it runs.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mesoshock/field_snapshot.hpp"
#include "mesoshock/run.hpp"
#include "mesoshock/v1/mesoshock.pb.h"
#include "spec.hpp"

namespace mesoshock::service {

// What a run gives back: the result in user units, the fields to write, the frames.
struct EngineRunOutput {
  v1::JobResult result;
  // The engine's own JSON of the result (result_to_json and its scene and slab kin): what
  // `mesoshock run` prints, with the keys the API's JobResult does not carry.
  nlohmann::json engine_json;
  std::vector<FieldSnapshot> snapshots;
  std::vector<ProfileFrame> frames;
  // Powder beds: the dense density the frames are expressed against and the mean particle
  // diameter, for the figures (0 for scenes and slabs).
  double rho_solid = 0;
  double mean_diameter = 0;
  bool cancelled = false;
  std::string error;  // non-empty: the engine threw; result is empty
};

// Runs the job with the observer and the cancel token (either may be null). Never throws for
// an engine failure: the message is in .error.
EngineRunOutput run_engine_job(const EngineJob& job, RunObserver* observer,
                               const CancelToken* cancel);

// Density the profile frames of this job are expressed against (kJ/kg of dense material).
double frame_density(const EngineJob& job);

}  // namespace mesoshock::service
