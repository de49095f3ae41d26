#pragma once
// The particle map of a job between the engine's field snapshot and the API's ParticleMap: one
// byte per cell, so that the largest job the server runs (--max-cells, 4e6 by default) fits a
// message of the default size (4 MiB).
#include <string>

#include "mesoshock/field_snapshot.hpp"
#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::service {

// The "material" field of s as a ParticleMap (lengths in um, time in us). Throws
// std::runtime_error when s has no material field or a value is not a whole number in [0, 255].
v1::ParticleMap particle_map_to_proto(const std::string& id, const FieldSnapshot& s);
// Back to a snapshot with one field, "material", in SI units (what the figures' maps take).
// Throws std::invalid_argument when the sizes disagree.
FieldSnapshot particle_map_from_proto(const v1::ParticleMap& m);

}  // namespace mesoshock::service
