// JobSpec validation and conversion to the engine's SI configuration; engine results back to
// protobuf in user units. See spec.hpp.
#include "spec.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "job_kind.hpp"
#include "mesoshock/results_revision.hpp"
#include "mesoshock/units.hpp"
#include "sha256.hpp"

namespace mesoshock::service {
namespace {

namespace env = envelope;
namespace u = units;
using Kind = SpecError::Kind;

// The engine's preset for a protocol value (unspecified: standard).
Fidelity engine_fidelity(v1::Fidelity f) {
  switch (f) {
    case v1::FIDELITY_FAST:
      return Fidelity::kFast;
    case v1::FIDELITY_FINE:
      return Fidelity::kFine;
    default:
      return Fidelity::kStandard;
  }
}

std::string num(double v) {
  return format_number(v);
}

constexpr double kWeightMin = 1e-6, kWeightMax = 1e6;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw SpecError(Kind::kInvalid, field, field + " " + what);
}

void check_int_range(long long v, long long lo, long long hi, const std::string& field) {
  if (v < lo || v > hi) {
    fail(field, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
                    std::to_string(v) + ")");
  }
}

// An int field where 0 selects a documented default.
int int_or_default(int v, int dflt, int lo, int hi, const std::string& field) {
  if (v == 0) return dflt;
  if (v < lo || v > hi) {
    fail(field, "must be 0 (default " + std::to_string(dflt) + ") or in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "] (got " + std::to_string(v) + ")");
  }
  return v;
}

std::string joined_material_names() {
  std::string out;
  for (const auto& n : material_names()) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

// Every double field of a message (one level) must be finite: the JSON mapping accepts "NaN"
// and "Infinity", which the engine must never see.
void check_finite_fields(const google::protobuf::Message& m, const std::string& prefix) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    if (f->cpp_type() != google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE || f->is_repeated()) {
      continue;
    }
    const double v = r->GetDouble(m, f);
    if (!std::isfinite(v))
      fail(prefix + "." + f->name(), "must be a finite number (got " + num(v) + ")");
  }
}

void check_labels(const v1::JobSpec& spec) {
  if (spec.labels_size() > env::kLabelsMax) {
    fail("labels", "must hold at most " + std::to_string(env::kLabelsMax) + " entries (got " +
                       std::to_string(spec.labels_size()) + ")");
  }
  for (const auto& [k, v] : spec.labels()) {
    if (k.empty() || k.size() > 64) {
      fail("labels", "keys must be 1 to 64 characters (got " + quote_input(k) + ")");
    }
    for (char c : k) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_' || c == '-' || c == '.' || c == '/';
      if (!ok) {
        fail("labels",
             "keys may use letters, digits and _ - . / only (got " + quote_input(k) + ")");
      }
    }
    if (v.size() > 256) {
      fail("labels[" + k + "]",
           "must be at most 256 characters (got " + std::to_string(v.size()) + ")");
    }
  }
}

void check_common(const v1::JobSpec& spec) {
  check_labels(spec);
  check_int_range(spec.priority(), env::kPriorityMin, env::kPriorityMax, "priority");
  check_int_range(spec.threads(), 0, env::kThreadsMax, "threads");
}

[[noreturn]] void too_large(const std::string& field, double cells, const SpecLimits& limits,
                            const std::string& hint) {
  throw SpecError(Kind::kTooLarge, field,
                  field + ": the estimated mesh of " + num(std::round(cells)) +
                      " cells exceeds the limit of " + num(limits.max_cells) + " cells per job; " +
                      hint);
}

EngineJob powder_job(const v1::PowderJob& spec, int threads, const SpecLimits& limits) {
  EngineJob job;
  job.kind = EngineJob::Kind::kPowder;
  PowderRunConfig& c = job.powder;
  c.material = material_from_ref(spec.material(), "material");

  check_range(spec.porosity(), env::kPorosityMin, env::kPorosityMax, "porosity");
  c.porosity = spec.porosity();

  if (spec.sizes_size() == 0) {
    fail("sizes", "must hold at least one interval {d_min_um, d_max_um} with " +
                      num(env::kDiameterMin) +
                      " <= d_min_um <= d_max_um <= " + num(env::kDiameterMax));
  }
  if (spec.sizes_size() > env::kSizeIntervalsMax) {
    fail("sizes", "must hold at most " + std::to_string(env::kSizeIntervalsMax) +
                      " intervals (got " + std::to_string(spec.sizes_size()) + ")");
  }
  for (int i = 0; i < spec.sizes_size(); ++i) {
    const auto& s = spec.sizes(i);
    const std::string f = "sizes[" + std::to_string(i) + "]";
    check_range(s.d_min_um(), env::kDiameterMin, env::kDiameterMax, f + ".d_min_um");
    if (!std::isfinite(s.d_max_um()) || s.d_max_um() < s.d_min_um() ||
        s.d_max_um() > env::kDiameterMax) {
      fail(f + ".d_max_um", "must be in [d_min_um = " + num(s.d_min_um()) + ", " +
                                num(env::kDiameterMax) + "] (got " + num(s.d_max_um()) + ")");
    }
    // A weight is relative to the others; below 1e-6 it is indistinguishable from none, and a
    // denormal one makes the normalised distribution infinite.
    if (!std::isfinite(s.weight()) ||
        (s.weight() != 0 && (s.weight() < kWeightMin || s.weight() > kWeightMax))) {
      fail(f + ".weight", "must be 0 (default 1) or in [" + num(kWeightMin) + ", " +
                              num(kWeightMax) + "] (got " + num(s.weight()) + ")");
    }
    SizeInterval si;
    si.d_min = u::um_to_m(s.d_min_um());
    si.d_max = u::um_to_m(s.d_max_um());
    si.weight = s.weight() == 0 ? 1.0 : s.weight();
    c.sizes.push_back(si);
  }

  check_range(spec.velocity_km_s(), env::kVelocityMin, env::kVelocityMax, "velocity_km_s");
  c.piston_velocity = u::km_s_to_m_s(spec.velocity_km_s());

  c.particles_across = int_or_default(
      spec.particles_across(), static_cast<int>(mesoshock::limits::kParticlesAcross.default_value),
      env::kAcrossMin, env::kAcrossMax, "particles_across");
  c.particles_along = int_or_default(
      spec.particles_along(), static_cast<int>(mesoshock::limits::kParticlesAlong.default_value),
      env::kAlongMin, env::kAlongMax, "particles_along");

  const double cpd = spec.cells_per_diameter();
  if (!std::isfinite(cpd) ||
      (cpd != 0 && (cpd < env::kCellsPerDiameterMin || cpd > env::kCellsPerDiameterMax))) {
    fail("cells_per_diameter", "must be 0 (from the fidelity preset) or in [" +
                                   num(env::kCellsPerDiameterMin) + ", " +
                                   num(env::kCellsPerDiameterMax) + "] (got " + num(cpd) + ")");
  }
  c.cells_per_diameter = cpd;

  if (!v1::Fidelity_IsValid(spec.fidelity())) {
    fail("fidelity", "must be one of FIDELITY_FAST, FIDELITY_STANDARD, FIDELITY_FINE (got " +
                         std::to_string(spec.fidelity()) + ")");
  }
  c.fidelity = engine_fidelity(spec.fidelity());

  if (!v1::BedSides_IsValid(spec.bed_sides())) {
    fail("bed_sides", "must be one of BED_SIDES_WALLS, BED_SIDES_CUT (got " +
                          std::to_string(spec.bed_sides()) + ")");
  }
  c.bed_sides = spec.bed_sides() == v1::BED_SIDES_CUT ? BedSides::kCut : BedSides::kWalls;

  c.seed = spec.seed() == 0 ? 1 : spec.seed();
  check_range(spec.end_time_us(), 0, env::kEndTimeMaxUs, "end_time_us");
  c.end_time = spec.end_time_us() * 1e-6;
  check_int_range(spec.frames(), 0, env::kFramesMax, "frames");
  c.frames = spec.frames();
  check_int_range(spec.snapshots(), 0, 100, "snapshots");
  c.snapshots = spec.snapshots();
  c.threads = threads == 0 ? 1 : threads;

  job.estimated_cells =
      estimate_powder_cells(c.particles_across, c.particles_along, cpd, spec.fidelity());
  if (job.estimated_cells > limits.max_cells) {
    too_large("cells_per_diameter", job.estimated_cells, limits,
              "(particles_across*cells_per_diameter) x (particles_along*cells_per_diameter*1.5) "
              "must stay below it: reduce particles_across, particles_along or "
              "cells_per_diameter");
  }
  job.rho_solid = c.material.rho0;

  try {
    validate_powder_config(c);
  } catch (const std::invalid_argument& e) {
    throw SpecError(Kind::kInvalid, "spec", e.what());
  }
  return job;
}

EngineJob slab_job(const v1::SolidSlabJob& spec, const SpecLimits& limits) {
  EngineJob job;
  job.kind = EngineJob::Kind::kSlab;
  job.slab.material = material_from_ref(spec.material(), "material");
  check_range(spec.velocity_km_s(), env::kVelocityMin, env::kVelocityMax, "velocity_km_s");
  job.slab.velocity = u::km_s_to_m_s(spec.velocity_km_s());
  check_int_range(spec.cells(), env::kSlabCellsMin, env::kSlabCellsMax, "cells");
  job.slab.cells = spec.cells();
  if (spec.slab_transits() != 0) {
    check_range(spec.slab_transits(), env::kSlabTransitsMin, env::kSlabTransitsMax,
                "slab_transits");
    job.slab.transits = spec.slab_transits();
  }
  // A run longer than the default transits lengthens the mesh in proportion.
  job.estimated_cells =
      spec.cells() *
      std::max(1.0, job.slab.transits / mesoshock::limits::kSlabTransits.default_value);
  if (job.estimated_cells > limits.max_cells)
    too_large("cells", job.estimated_cells, limits, "reduce cells");
  job.rho_solid = job.slab.material.rho0;
  return job;
}

Boundary boundary_from_proto(int b, Boundary dflt, const std::string& field) {
  if (!v1::BoundaryKind_IsValid(b)) {
    fail(field, "must be one of BOUNDARY_SYMMETRY, BOUNDARY_TRANSMITTING, BOUNDARY_PISTON (got " +
                    std::to_string(b) + ")");
  }
  switch (b) {
    case v1::BOUNDARY_SYMMETRY:
      return Boundary::kSymmetry;
    case v1::BOUNDARY_TRANSMITTING:
      return Boundary::kTransmitting;
    case v1::BOUNDARY_PISTON:
      return Boundary::kPiston;
    default:
      return dflt;
  }
}

RegionState region_state(const v1::SceneRegion& r, int n_materials, const std::string& field) {
  RegionState s;
  if (r.material() < -1 || r.material() >= n_materials) {
    fail(field + ".material", "must be -1 (void) or an index in [0, " +
                                  std::to_string(n_materials - 1) + "] into scene.materials (got " +
                                  std::to_string(r.material()) + ")");
  }
  s.material = r.material();
  if (s.material >= 0) {
    if (!std::isfinite(r.density_g_cc()) || r.density_g_cc() <= 0 || r.density_g_cc() > 100) {
      fail(field + ".density_g_cc", "must be in (0, 100] (got " + num(r.density_g_cc()) + ")");
    }
  } else {
    check_range(r.density_g_cc(), 0, 0, field + ".density_g_cc");
  }
  check_range(r.energy_kj_kg(), 0, 1e6, field + ".energy_kj_kg");
  check_range(r.velocity_x_km_s(), -20, 20, field + ".velocity_x_km_s");
  check_range(r.velocity_y_km_s(), -20, 20, field + ".velocity_y_km_s");
  s.density = u::g_cc_to_kg_m3(r.density_g_cc());
  s.energy = u::kj_kg_to_j_kg(r.energy_kj_kg());
  s.vx = u::km_s_to_m_s(r.velocity_x_km_s());
  s.vy = u::km_s_to_m_s(r.velocity_y_km_s());
  return s;
}

// A region the mesh never sees is a mistake in its coordinates (the domain is [0, width] x
// [0, height] um), not something to skip silently. Touching an edge is outside too: it covers
// no area of any cell.
void check_region_overlaps_domain(const v1::SceneRegion& r, double width_um, double height_um,
                                  const std::string& field) {
  const std::string domain = "the domain [0, " + num(width_um) + "] x [0, " + num(height_um) +
                             "] um (scene.width_um x scene.height_um)";
  if (r.has_rect()) {
    const auto& q = r.rect();
    if (q.x_max_um() <= 0 || q.x_min_um() >= width_um || q.y_max_um() <= 0 ||
        q.y_min_um() >= height_um) {
      fail(field + ".rect", "lies wholly outside " + domain);
    }
  } else {
    const auto& d = r.disk();
    // Distance from the centre to the nearest point of the domain.
    const double dx = d.x_um() - std::clamp(d.x_um(), 0.0, width_um);
    const double dy = d.y_um() - std::clamp(d.y_um(), 0.0, height_um);
    if (std::hypot(dx, dy) >= d.radius_um()) fail(field + ".disk", "lies wholly outside " + domain);
  }
}

// A scene of void alone has no mass: its run would "succeed" with nothing in it.
void check_not_all_void(const v1::GeneralScene& s) {
  if (s.background().material() >= 0) return;
  for (const auto& r : s.regions()) {
    if (r.material() >= 0) return;
  }
  fail("scene.regions",
       "must place some material: the background is void (material -1) and " +
           std::string(s.regions_size() == 0 ? "there are no regions" : "so is every region"));
}

EngineJob scene_job(const v1::GeneralScene& s, int threads, const SpecLimits& limits) {
  EngineJob job;
  job.kind = EngineJob::Kind::kScene;
  GeneralSceneConfig& c = job.scene;
  check_range(s.width_um(), 1e-3, 1e6, "scene.width_um");
  check_range(s.height_um(), 1e-3, 1e6, "scene.height_um");
  c.width = u::um_to_m(s.width_um());
  c.height = u::um_to_m(s.height_um());
  check_int_range(s.cells_x(), 1, 100000, "scene.cells_x");
  check_int_range(s.cells_y(), 1, 100000, "scene.cells_y");
  c.nx = s.cells_x();
  c.ny = s.cells_y();
  job.estimated_cells = static_cast<double>(c.nx) * c.ny;
  if (job.estimated_cells > limits.max_cells) {
    too_large("scene.cells_x", job.estimated_cells, limits, "reduce scene.cells_x * scene.cells_y");
  }
  if (s.materials_size() < 1 || s.materials_size() > 16) {
    fail("scene.materials",
         "must hold 1 to 16 materials (got " + std::to_string(s.materials_size()) + ")");
  }
  for (int i = 0; i < s.materials_size(); ++i) {
    c.materials.push_back(
        material_from_ref(s.materials(i), "scene.materials[" + std::to_string(i) + "]"));
  }
  const int nm = s.materials_size();
  c.background = region_state(s.background(), nm, "scene.background");
  if (s.regions_size() > 10000) {
    fail("scene.regions",
         "must hold at most 10000 regions (got " + std::to_string(s.regions_size()) + ")");
  }
  for (int i = 0; i < s.regions_size(); ++i) {
    const auto& r = s.regions(i);
    const std::string f = "scene.regions[" + std::to_string(i) + "]";
    SceneShape shape;
    if (r.has_rect()) {
      const auto& q = r.rect();
      shape.kind = SceneShape::Kind::kRect;
      check_range(q.x_min_um(), -1e6, 1e6, f + ".rect.x_min_um");
      check_range(q.y_min_um(), -1e6, 1e6, f + ".rect.y_min_um");
      check_range(q.x_max_um(), -1e6, 1e6, f + ".rect.x_max_um");
      check_range(q.y_max_um(), -1e6, 1e6, f + ".rect.y_max_um");
      if (q.x_max_um() <= q.x_min_um())
        fail(f + ".rect.x_max_um", "must be > x_min_um (got " + num(q.x_max_um()) + ")");
      if (q.y_max_um() <= q.y_min_um())
        fail(f + ".rect.y_max_um", "must be > y_min_um (got " + num(q.y_max_um()) + ")");
      shape.x0 = u::um_to_m(q.x_min_um());
      shape.y0 = u::um_to_m(q.y_min_um());
      shape.x1 = u::um_to_m(q.x_max_um());
      shape.y1 = u::um_to_m(q.y_max_um());
    } else if (r.has_disk()) {
      const auto& d = r.disk();
      shape.kind = SceneShape::Kind::kDisk;
      check_range(d.x_um(), -1e6, 1e6, f + ".disk.x_um");
      check_range(d.y_um(), -1e6, 1e6, f + ".disk.y_um");
      if (!std::isfinite(d.radius_um()) || d.radius_um() <= 0 || d.radius_um() > 1e6) {
        fail(f + ".disk.radius_um", "must be in (0, 1e6] (got " + num(d.radius_um()) + ")");
      }
      shape.cx = u::um_to_m(d.x_um());
      shape.cy = u::um_to_m(d.y_um());
      shape.r = u::um_to_m(d.radius_um());
    } else {
      fail(f, "must have a shape: rect or disk");
    }
    shape.state = region_state(r, nm, f);
    check_region_overlaps_domain(r, s.width_um(), s.height_um(), f);
    c.shapes.push_back(shape);
  }
  check_not_all_void(s);
  c.left = boundary_from_proto(s.left(), Boundary::kSymmetry, "scene.left");
  c.right = boundary_from_proto(s.right(), Boundary::kSymmetry, "scene.right");
  c.bottom = boundary_from_proto(s.bottom(), Boundary::kPiston, "scene.bottom");
  c.top = boundary_from_proto(s.top(), Boundary::kTransmitting, "scene.top");
  check_range(s.piston_velocity_km_s(), 0, 10, "scene.piston_velocity_km_s");
  c.piston_velocity = u::km_s_to_m_s(s.piston_velocity_km_s());
  check_range(s.ramp_time_us(), 0, env::kEndTimeMaxUs, "scene.ramp_time_us");
  c.ramp_time = s.ramp_time_us() * 1e-6;
  if (!std::isfinite(s.end_time_us()) || s.end_time_us() <= 0 ||
      s.end_time_us() > env::kEndTimeMaxUs) {
    fail("scene.end_time_us",
         "must be in (0, " + num(env::kEndTimeMaxUs) + "] (got " + num(s.end_time_us()) + ")");
  }
  c.end_time = s.end_time_us() * 1e-6;
  check_int_range(s.max_steps(), 0, 1000000000LL, "scene.max_steps");
  c.max_steps = s.max_steps();
  check_int_range(s.frames(), 0, env::kFramesMax, "scene.frames");
  c.frames = s.frames();
  c.threads = threads == 0 ? 1 : threads;

  // Energies of the profiles are per kg of the first material's dense state; an ideal gas has
  // no reference density, then the background density stands in.
  job.rho_solid = c.materials.front().rho0 > 0 ? c.materials.front().rho0 : c.background.density;
  if (!(job.rho_solid > 0)) job.rho_solid = 1.0;

  try {
    validate_scene(c);
  } catch (const std::invalid_argument& e) {
    throw SpecError(Kind::kInvalid, "scene", e.what());
  }
  return job;
}

// MaterialParams (proto) as the engine's material JSON. The proto selects an ideal gas by
// ideal_gamma > 0, the engine by "eos": "ideal-gas" with "gamma". Every Mie-Grueneisen field is
// written, zeros included (a fluid has y0_gpa = 0), except t_ref_k = 0, which proto3 cannot tell
// from "not given": the engine's default reference temperature applies then.
nlohmann::json params_to_engine_json(const v1::MaterialParams& p) {
  const std::string name = p.name().empty() ? "custom" : p.name();
  if (p.ideal_gamma() < 0) {
    // proto3 cannot tell an unset field from 0, so 0 selects Mie-Grueneisen; a negative
    // value is a mistaken ideal gas, not a Mie-Grueneisen material missing its density.
    throw std::invalid_argument(
        "ideal_gamma must be > 1 for an ideal gas, or 0 (unset) for "
        "Mie-Grueneisen parameters (got " +
        format_number(p.ideal_gamma()) + ")");
  }
  if (p.ideal_gamma() > 0) {
    v1::MaterialParams rest = p;
    rest.clear_name();
    rest.clear_ideal_gamma();
    if (rest.ByteSizeLong() != 0) {
      throw std::invalid_argument(
          "an ideal gas (ideal_gamma > 0) takes only name and ideal_gamma; other fields are set");
    }
    return {{"name", name}, {"eos", "ideal-gas"}, {"gamma", p.ideal_gamma()}};
  }
  google::protobuf::util::JsonPrintOptions opts;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = true;
  std::string text;
  const auto st = google::protobuf::util::MessageToJsonString(p, &text, opts);
  if (!st.ok()) throw std::invalid_argument(st.ToString());
  nlohmann::json j = nlohmann::json::parse(text);
  j.erase("ideal_gamma");
  if (p.t_ref_k() == 0) j.erase("t_ref_k");
  j["name"] = name;
  return j;
}

}  // namespace

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// "porosity must be in [0, 0.7] (got 0.9)"; NaN and infinities are named as such.
void check_range(double v, double lo, double hi, const std::string& field) {
  if (!std::isfinite(v)) {
    fail(field,
         "must be a finite number in [" + num(lo) + ", " + num(hi) + "] (got " + num(v) + ")");
  }
  if (v < lo || v > hi) {
    fail(field, "must be in [" + num(lo) + ", " + num(hi) + "] (got " + num(v) + ")");
  }
}

double preset_cells_per_diameter(v1::Fidelity fidelity) {
  return fidelity_cells_per_diameter(engine_fidelity(fidelity));
}

double estimate_powder_cells(int particles_across, int particles_along, double cells_per_diameter,
                             v1::Fidelity fidelity) {
  const double cpd =
      cells_per_diameter > 0 ? cells_per_diameter : preset_cells_per_diameter(fidelity);
  return (particles_across * cpd) * (particles_along * cpd * 1.5);
}

EngineJob spec_to_engine(const v1::JobSpec& given, const SpecLimits& limits) {
  const v1::JobSpec spec = upgraded_spec(given);
  check_common(spec);
  check_kind_fields(spec);
  EngineJob job;
  switch (job_kind(spec)) {
    case JobKind::kPowder:
      job = powder_job(spec.powder(), spec.threads(), limits);
      break;
    case JobKind::kScene:
      job = scene_job(spec.scene(), spec.threads(), limits);
      break;
    case JobKind::kSlab:
      job = slab_job(spec.solid_slab(), limits);
      break;
  }
  // The rows no wave has reached are skipped unless asked otherwise; results are the same.
  if (spec.advance_every_cell())
    job.powder.skip_quiet = job.scene.skip_quiet = job.slab.skip_quiet = false;
  return job;
}

MaterialParams material_from_ref(const v1::MaterialRef& ref, const std::string& field) {
  switch (ref.kind_case()) {
    case v1::MaterialRef::kName: {
      if (auto m = find_material(ref.name())) return *m;
      fail(field + ".name", quote_input(ref.name()) + " is not a library material (known: " +
                                joined_material_names() + ")");
    }
    case v1::MaterialRef::kParams: {
      check_finite_fields(ref.params(), field + ".params");
      try {
        return mesoshock::material_from_json(params_to_engine_json(ref.params()));
      } catch (const std::exception& e) {
        throw SpecError(Kind::kInvalid, field + ".params", field + ".params: " + e.what());
      }
    }
    default:
      fail(field, "must be set: a library material name (known: " + joined_material_names() +
                      ") or params");
  }
}

v1::JobSpec canonical_spec(const v1::JobSpec& spec) {
  v1::JobSpec c = upgraded_spec(spec);
  // Fields this build does not know cannot change what it runs; a spec that carries some (from
  // a newer client, or damaged bytes) hashes as the same spec without them.
  c.DiscardUnknownFields();
  c.clear_labels();
  c.clear_priority();
  c.clear_fresh();
  c.clear_threads();  // an execution resource like priority: does not change the result
  // The canonical spec is in the flat form, the form every spec was hashed in before the kind
  // was a oneof: an unchanged job keeps its hash, and its stored result still answers it.
  switch (job_kind(c)) {
    case JobKind::kScene: {
      v1::JobSpec only;
      *only.mutable_scene() = c.scene();
      return only;
    }
    case JobKind::kSlab: {
      const v1::SolidSlabJob& m = c.solid_slab();
      v1::JobSpec only;
      v1::SolidSlabJob& o = *only.mutable_solid_slab();
      *o.mutable_material() = m.material();
      o.set_velocity_km_s(m.velocity_km_s() + 0.0);
      o.set_cells(m.cells());
      o.set_slab_transits(m.slab_transits() + 0.0);
      return flat_spec(only);
    }
    case JobKind::kPowder:
      break;
  }
  // Documented defaults made explicit, so that 0 and the default hash alike; + 0.0 turns -0.0
  // into 0.0, which serialise differently.
  v1::PowderJob& p = *c.mutable_powder();
  if (p.seed() == 0) p.set_seed(1);
  if (p.particles_across() == 0) p.set_particles_across(10);
  if (p.particles_along() == 0) p.set_particles_along(5);
  if (p.fidelity() == v1::FIDELITY_UNSPECIFIED) p.set_fidelity(v1::FIDELITY_STANDARD);
  // The default the other way round: explicit walls hash as the unset field, so the specs
  // stored before the field existed keep their hashes.
  if (p.bed_sides() == v1::BED_SIDES_WALLS) p.set_bed_sides(v1::BED_SIDES_UNSPECIFIED);
  for (auto& s : *p.mutable_sizes()) {
    if (s.weight() == 0) s.set_weight(1.0);
    s.set_d_min_um(s.d_min_um() + 0.0);
    s.set_d_max_um(s.d_max_um() + 0.0);
  }
  p.set_porosity(p.porosity() + 0.0);
  p.set_velocity_km_s(p.velocity_km_s() + 0.0);
  p.set_cells_per_diameter(p.cells_per_diameter() + 0.0);
  p.set_end_time_us(p.end_time_us() + 0.0);
  return flat_spec(c);
}

std::string spec_hash(const v1::JobSpec& spec) {
  const v1::JobSpec c = canonical_spec(spec);
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream sos(&bytes);
    google::protobuf::io::CodedOutputStream cos(&sos);
    cos.SetSerializationDeterministic(true);  // map entries in key order
    c.SerializeToCodedStream(&cos);
  }
  return sha256_hex(bytes);
}

v1::Regime regime_to_proto(Regime r) {
  switch (r) {
    case Regime::kQuasistatic:
      return v1::REGIME_QUASISTATIC;
    case Regime::kQuasistaticDynamicLocally:
      return v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY;
    case Regime::kDynamic:
      return v1::REGIME_DYNAMIC;
  }
  return v1::REGIME_UNSPECIFIED;
}

std::string regime_label(v1::Regime r) {
  switch (r) {
    case v1::REGIME_QUASISTATIC:
      return regime_name(Regime::kQuasistatic);
    case v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY:
      return regime_name(Regime::kQuasistaticDynamicLocally);
    case v1::REGIME_DYNAMIC:
      return regime_name(Regime::kDynamic);
    default:
      return "";
  }
}

std::string short_regime(v1::Regime r) {
  switch (r) {
    case v1::REGIME_QUASISTATIC:
      return "QS";
    case v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY:
      return "QDL";
    case v1::REGIME_DYNAMIC:
      return "D";
    default:
      return "?";
  }
}

std::string fidelity_key(v1::Fidelity f) {
  switch (f) {
    case v1::FIDELITY_FAST:
      return "fast";
    case v1::FIDELITY_FINE:
      return "fine";
    default:
      return "standard";
  }
}

namespace {

void stats_to_proto(const RunStats& s, v1::RunStats* out) {
  out->set_wall_s(s.wall_s);
  out->set_steps(s.steps);
  out->set_cells(s.cells);
  out->set_cell_updates(s.cell_updates);
  out->set_cell_updates_per_s(s.cell_updates_per_s);
  out->set_cells_advanced_fraction(s.cells_advanced_fraction);
  out->set_mass_error(s.mass_error);
  out->set_energy_error(s.energy_error);
  out->set_material_slots(s.material_slots);
}

// FieldSummary stays in the engine's SI (per metre of depth): the proto names no units there.
void summary_to_proto(const FieldSummary& s, v1::FieldSummary* out) {
  out->set_volume(s.volume);
  out->set_mass(s.mass);
  out->set_density(s.density);
  out->set_pressure(s.pressure);
  out->set_internal_energy(s.internal_energy);
  out->set_kinetic_energy(s.kinetic_energy);
  out->set_total_energy(s.total_energy);
}

}  // namespace

v1::JobResult result_to_proto(const PowderRunResult& r) {
  v1::JobResult out;
  out.set_regime(regime_to_proto(r.regime));
  out.set_rho_final_g_cc(u::kg_m3_to_g_cc(r.rho_final));
  out.set_p_st_gpa(u::pa_to_gpa(r.p_st));
  out.set_p_cal_gpa(u::pa_to_gpa(r.p_cal));
  out.set_e_int_kj_kg(u::j_kg_to_kj_kg(r.e_int));
  out.set_e_int_per_mass_kj_kg(u::j_kg_to_kj_kg(r.e_int_per_mass));
  out.set_e_mkin_kj_kg(u::j_kg_to_kj_kg(r.e_mkin));
  out.set_e_d_kj_kg(u::j_kg_to_kj_kg(r.e_d));
  out.set_e_mkin_over_e_ds(r.e_mkin_over_e_ds);
  out.set_regime_margin(r.regime_margin);
  out.set_regime_threshold(r.regime_threshold);
  out.set_regime_certainty(regime_certainty_of(r));
  out.set_shock_width_over_d(r.shock_width_over_d);
  out.set_achieved_porosity(r.achieved_porosity);
  out.set_us_km_s(u::m_s_to_km_s(r.us));
  out.set_results_revision(kResultsRevision);
  stats_to_proto(r.stats, out.mutable_stats());
  summary_to_proto(r.field_summary, out.mutable_field_summary());
  return out;
}

v1::JobResult result_to_proto(const SceneRunResult& r) {
  v1::JobResult out;
  out.set_results_revision(kResultsRevision);
  stats_to_proto(r.stats, out.mutable_stats());
  summary_to_proto(r.field_summary, out.mutable_field_summary());
  return out;
}

v1::JobResult result_to_proto(const SlabRunResult& r) {
  v1::JobResult out = result_to_proto(r.run);
  out.set_p_cal_gpa(u::pa_to_gpa(r.p_cal));
  out.set_us_km_s(u::m_s_to_km_s(r.us));
  out.set_hel_gpa(u::pa_to_gpa(r.hel));
  out.set_us_elastic_km_s(u::m_s_to_km_s(r.us_elastic));
  out.set_us_plastic_km_s(u::m_s_to_km_s(r.us_plastic));
  out.set_plateau_noise(r.plateau_noise);
  return out;
}

v1::ProfileFrame frame_to_proto(const ProfileFrame& f, double rho_solid) {
  v1::ProfileFrame out;
  out.set_time_us(f.time_s * 1e6);
  const double per_kg = 1.0 / (rho_solid * u::kJkgPerKJkg);  // J/m^3 -> kJ/kg of dense material
  for (double v : f.y_m) out.add_y_um(u::m_to_um(v));
  for (double v : f.e_tkin) out.add_e_tkin_kj_kg(v * per_kg);
  for (double v : f.e_int) out.add_e_int_kj_kg(v * per_kg);
  for (double v : f.e_mkin) out.add_e_mkin_kj_kg(v * per_kg);
  for (double v : f.e_macro) out.add_e_macro_kj_kg(v * per_kg);
  for (double v : f.pressure_pa) out.add_pressure_gpa(u::pa_to_gpa(v));
  for (double v : f.density_kg_m3) out.add_density_g_cc(u::kg_m3_to_g_cc(v));
  for (double v : f.spin_1_s) out.add_spin_1_us(v * 1e-6);
  for (double v : f.porosity) out.add_porosity(v);
  for (double v : f.velocity_m_s) out.add_velocity_km_s(u::m_s_to_km_s(v));
  return out;
}

v1::Progress progress_to_proto(const Progress& p) {
  v1::Progress out;
  out.set_fraction(p.fraction);
  out.set_time_us(p.time_s * 1e6);
  out.set_steps(p.steps);
  out.set_cell_updates(p.cell_updates);
  out.set_cell_updates_per_s(p.cell_updates_per_s);
  out.set_eta_s(p.eta_s);
  return out;
}

}  // namespace mesoshock::service
