// The kind of a JobSpec and its two forms. See job_kind.hpp.
#include "job_kind.hpp"

#include <google/protobuf/descriptor.h>

#include <functional>
#include <set>
#include <vector>

#include "spec.hpp"

namespace mesoshock::service {
namespace {

using google::protobuf::FieldDescriptor;
using Spec = v1::JobSpec;

// A flat field is one of the member messages' fields (the same name and number at the top of
// JobSpec), or the slab marker. The other fields outside the oneof (labels, priority, fresh,
// threads, advance_every_cell) are the job's own, whatever its kind.
const FieldDescriptor* powder_field(const FieldDescriptor* flat) {
  return v1::PowderJob::descriptor()->FindFieldByName(flat->name());
}
const FieldDescriptor* slab_field(const FieldDescriptor* flat) {
  return v1::SolidSlabJob::descriptor()->FindFieldByName(flat->name());
}
bool is_slab_marker(const FieldDescriptor* f) {
  return f->number() == Spec::kSlabFieldNumber;
}
bool is_flat(const FieldDescriptor* f) {
  return f->containing_oneof() == nullptr &&
         (powder_field(f) || slab_field(f) || is_slab_marker(f));
}

const char* member_name(JobKind k) {
  switch (k) {
    case JobKind::kPowder:
      return "powder";
    case JobKind::kScene:
      return "scene";
    case JobKind::kSlab:
      return "solid_slab";
  }
  return "";
}

// The value of a set flat field for a message: " (got 0.4)"; "" for a message.
std::string got(const Spec& s, const FieldDescriptor* f) {
  const auto* r = s.GetReflection();
  if (f->is_repeated()) return " (got " + std::to_string(r->FieldSize(s, f)) + " entries)";
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return " (got " + format_number(r->GetDouble(s, f)) + ")";
    case FieldDescriptor::CPPTYPE_INT32:
      return " (got " + std::to_string(r->GetInt32(s, f)) + ")";
    case FieldDescriptor::CPPTYPE_UINT64:
      return " (got " + std::to_string(r->GetUInt64(s, f)) + ")";
    case FieldDescriptor::CPPTYPE_ENUM:
      return " (got " + r->GetEnum(s, f)->name() + ")";
    default:
      return "";
  }
}

// Why a flat field left in an upgraded spec of this kind cannot be run.
std::string stray_message(const Spec& s, const FieldDescriptor* f, JobKind kind) {
  const std::string name = f->name();
  if (is_slab_marker(f)) {
    return name + " and " + member_name(kind) + " are exclusive: set one of them";
  }
  const bool kind_has_it =
      (kind == JobKind::kPowder && powder_field(f)) || (kind == JobKind::kSlab && slab_field(f));
  if (kind_has_it) {
    return name + " is given both flat and in " + member_name(kind) +
           ": write the spec in one form" + got(s, f);
  }
  if (powder_field(f) && slab_field(f)) {
    // A scene names its own: material and piston velocity.
    return name + " is used only with powder beds and slab: true; a scene has " +
           (name == "material" ? "scene.materials" : "scene.piston_velocity_km_s") + got(s, f);
  }
  if (slab_field(f)) return name + " is used only with slab: true" + got(s, f);
  return name + " is used only with powder beds" + got(s, f);
}

// The flat fields set in an upgraded spec, in field-number order.
std::vector<const FieldDescriptor*> stray_fields(const Spec& s) {
  std::vector<const FieldDescriptor*> set;
  s.GetReflection()->ListFields(s, &set);
  std::vector<const FieldDescriptor*> out;
  for (const auto* f : set)
    if (is_flat(f)) out.push_back(f);
  return out;
}

bool can_hold_spec(const google::protobuf::Descriptor* d,
                   std::set<const google::protobuf::Descriptor*>& seen) {
  if (d == Spec::descriptor()) return true;
  if (!seen.insert(d).second) return false;
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && can_hold_spec(f->message_type(), seen))
      return true;
  }
  return false;
}

bool can_hold_spec_type(const google::protobuf::Descriptor* d) {
  std::set<const google::protobuf::Descriptor*> seen;
  return can_hold_spec(d, seen);
}

void for_each_spec(google::protobuf::Message* m, const std::function<void(Spec*)>& act) {
  if (auto* s = google::protobuf::DynamicCastToGenerated<Spec>(m)) {
    act(s);
    return;
  }
  const auto* d = m->GetDescriptor();
  const auto* r = m->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    if (f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE || !can_hold_spec_type(f->message_type()))
      continue;
    if (f->is_repeated()) {
      for (int k = 0; k < r->FieldSize(*m, f); ++k)
        for_each_spec(r->MutableRepeatedMessage(m, f, k), act);
    } else if (r->HasField(*m, f)) {
      for_each_spec(r->MutableMessage(m, f), act);
    }
  }
}

}  // namespace

bool can_hold_spec(const google::protobuf::Descriptor* d) {
  return can_hold_spec_type(d);
}

void flatten_specs_in(google::protobuf::Message* m) {
  for_each_spec(m, [](Spec* s) { *s = flat_spec(*s); });
}

void upgrade_specs_in(google::protobuf::Message* m) {
  for_each_spec(m, [](Spec* s) { *s = upgraded_spec(*s); });
}

JobKind job_kind(const Spec& spec) {
  switch (spec.kind_case()) {
    case Spec::kPowder:
      return JobKind::kPowder;
    case Spec::kScene:
      return JobKind::kScene;
    case Spec::kSolidSlab:
      return JobKind::kSlab;
    case Spec::KIND_NOT_SET:
      break;
  }
  return spec.slab() ? JobKind::kSlab : JobKind::kPowder;
}

const char* job_kind_name(JobKind kind) {
  switch (kind) {
    case JobKind::kPowder:
      return "powder";
    case JobKind::kScene:
      return "scene";
    case JobKind::kSlab:
      return "slab";
  }
  return "";
}

Spec upgraded_spec(const Spec& spec) {
  Spec s = spec;
  if (s.kind_case() == Spec::kSolidSlab) s.clear_slab();  // slab: true says the same again
  if (s.kind_case() != Spec::KIND_NOT_SET) return s;
  if (job_kind(s) == JobKind::kSlab) {
    v1::SolidSlabJob& m = *s.mutable_solid_slab();
    if (s.has_material()) m.mutable_material()->Swap(s.mutable_material());
    m.set_velocity_km_s(s.velocity_km_s());
    m.set_cells(s.cells());
    m.set_slab_transits(s.slab_transits());
    s.clear_slab();
    s.clear_material();
    s.clear_velocity_km_s();
    s.clear_cells();
    s.clear_slab_transits();
    return s;
  }
  v1::PowderJob& p = *s.mutable_powder();
  if (s.has_material()) p.mutable_material()->Swap(s.mutable_material());
  p.set_porosity(s.porosity());
  p.mutable_sizes()->Swap(s.mutable_sizes());
  p.set_velocity_km_s(s.velocity_km_s());
  p.set_particles_across(s.particles_across());
  p.set_particles_along(s.particles_along());
  p.set_cells_per_diameter(s.cells_per_diameter());
  p.set_fidelity(s.fidelity());
  p.set_seed(s.seed());
  p.set_end_time_us(s.end_time_us());
  p.set_frames(s.frames());
  p.set_bed_sides(s.bed_sides());
  p.set_snapshots(s.snapshots());
  s.clear_material();
  s.clear_porosity();
  s.clear_velocity_km_s();
  s.clear_particles_across();
  s.clear_particles_along();
  s.clear_cells_per_diameter();
  s.clear_fidelity();
  s.clear_seed();
  s.clear_end_time_us();
  s.clear_frames();
  s.clear_bed_sides();
  s.clear_snapshots();
  return s;
}

Spec flat_spec(const Spec& spec) {
  Spec f = spec;
  if (spec.kind_case() == Spec::kPowder) {
    const v1::PowderJob& p = spec.powder();
    if (p.has_material()) *f.mutable_material() = p.material();
    f.set_porosity(p.porosity());
    *f.mutable_sizes() = p.sizes();
    f.set_velocity_km_s(p.velocity_km_s());
    f.set_particles_across(p.particles_across());
    f.set_particles_along(p.particles_along());
    f.set_cells_per_diameter(p.cells_per_diameter());
    f.set_fidelity(p.fidelity());
    f.set_seed(p.seed());
    f.set_end_time_us(p.end_time_us());
    f.set_frames(p.frames());
    f.set_bed_sides(p.bed_sides());
    f.set_snapshots(p.snapshots());
    f.clear_powder();
  } else if (spec.kind_case() == Spec::kSolidSlab) {
    const v1::SolidSlabJob& m = spec.solid_slab();
    f.set_slab(true);
    if (m.has_material()) *f.mutable_material() = m.material();
    f.set_velocity_km_s(m.velocity_km_s());
    f.set_cells(m.cells());
    f.set_slab_transits(m.slab_transits());
    f.clear_solid_slab();
  }
  return f;
}

void check_kind_fields(const Spec& upgraded) {
  const auto stray = stray_fields(upgraded);
  if (stray.empty()) return;
  // Two kinds at once is named first: the other fields are wrong only for one of them.
  const FieldDescriptor* f = stray.front();
  for (const auto* g : stray)
    if (is_slab_marker(g)) f = g;
  throw SpecError(SpecError::Kind::kInvalid, f->name(),
                  stray_message(upgraded, f, job_kind(upgraded)));
}

void clear_stray_fields(Spec* upgraded) {
  for (const auto* f : stray_fields(*upgraded)) upgraded->GetReflection()->ClearField(upgraded, f);
}

}  // namespace mesoshock::service
