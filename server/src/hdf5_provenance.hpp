#pragma once
// What a job's HDF5 file says about itself (mesoshock/output.hpp's Hdf5Provenance): its spec as
// the protobuf JSON mapping and the material table the engine ran with.
#include "mesoshock/output.hpp"
#include "mesoshock/v1/mesoshock.pb.h"
#include "spec.hpp"

namespace mesoshock::service {

Hdf5Provenance hdf5_provenance(const v1::JobSpec& spec, const EngineJob& job);

// The field series of a powder result for its file: the snapshots before the end, then the end
// state, moved out of r.
std::vector<FieldSnapshot> field_series(PowderRunResult& r);

}  // namespace mesoshock::service
