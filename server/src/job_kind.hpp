#pragma once
// What kind of job a JobSpec asks for, decided in one place, and the spec's two forms:
//
//  - the oneof JobSpec.kind (powder, scene, solid_slab), which the code reads;
//  - the flat form, the powder and slab fields at the top of JobSpec and slab: true for a slab,
//    in which every spec was written before the kind was a oneof (stored jobs, spec files, older
//    clients), people still write specs, JSON is printed and specs are hashed.
//
// Everything that takes a spec in (the scheduler, the JSON reader, the store) reads it through
// upgraded_spec; everything that needs the kind asks job_kind.
#include <google/protobuf/message.h>

#include <string>

#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::service {

enum class JobKind { kPowder, kScene, kSlab };

// The oneof's member; a spec without one is in the flat form: a slab with slab: true, else a
// powder bed (an empty spec too, whose checks then name the missing powder fields).
JobKind job_kind(const v1::JobSpec& spec);
// "powder", "scene", "slab": the store's kind column and the job table's kind row.
const char* job_kind_name(JobKind kind);

// The spec with its flat fields moved into the oneof member of its kind (a flat spec without a
// kind becomes a powder bed). A spec that sets its member already is returned as it is; flat
// fields set beside a member, or that its kind does not have (porosity on a slab), stay where
// they are, for check_kind_fields to name. upgraded_spec(upgraded_spec(s)) == upgraded_spec(s).
v1::JobSpec upgraded_spec(const v1::JobSpec& spec);
// The other way: the member's fields written flat (slab: true for a slab), the member cleared.
// flat_spec(upgraded_spec(s)) holds the same fields as a flat s, bit for bit.
v1::JobSpec flat_spec(const v1::JobSpec& spec);

// Throws SpecError naming the first flat field left in an upgraded spec: one its kind does not
// have ("porosity is used only with powder beds (got 0.4)"), a second kind ("slab and scene are
// exclusive: set one of them"), or a field given both flat and in the member.
void check_kind_fields(const v1::JobSpec& upgraded);
// Clears those fields instead. For stored specs only: the service before the oneof ran a slab
// or a scene without looking at a powder field left beside it, and hashed it without, so such a
// job still shows and runs as it ran.
void clear_stray_fields(v1::JobSpec* upgraded);

// Every JobSpec in m, at any depth (a Job's spec, a study's base, a list of jobs), to the flat
// form, or upgraded. The flat form is what leaves a process, JSON and replies alike, so that a
// reader built before the oneof reads it; what comes in is upgraded.
void flatten_specs_in(google::protobuf::Message* m);
void upgrade_specs_in(google::protobuf::Message* m);
// Whether messages of this type can hold a JobSpec (so that the two above can skip the rest).
bool can_hold_spec(const google::protobuf::Descriptor* d);

}  // namespace mesoshock::service
