// Scene flags -> JobSpec. See scene_flags.hpp.
#include "remote/scene_flags.hpp"

#include <filesystem>
#include <stdexcept>

#include "commands/material_arg.hpp"
#include "mesoshock/material.hpp"
#include "spec.hpp"

namespace mesoshock::cli::remote {

void add_scene_flags(CLI::App* app, SceneFlags& f, bool with_spec_option) {
  app->add_option("--material", f.material,
                  "library material (see `mesoshock materials`) or a JSON file of one material");
  namespace l = mesoshock::limits;
  app->add_option("--porosity", f.porosity, l::help_text(l::kPorosity));
  app->add_option("--d-min", f.d_min_um, "smallest " + l::help_text(l::kDiameter));
  app->add_option("--d-max", f.d_max_um,
                  "largest " + l::help_text(l::kDiameter) + " (default: --d-min)");
  app->add_option("--velocity", f.velocity_km_s, l::help_text(l::kVelocity));
  app->add_option("--particles-across", f.particles_across, l::help_text(l::kParticlesAcross));
  app->add_option("--particles-along", f.particles_along, l::help_text(l::kParticlesAlong));
  app->add_option("--cells-per-diameter", f.cells_per_diameter,
                  std::string(l::kCellsPerDiameter.what) + ", " +
                      l::range_text(l::kCellsPerDiameter) + " (default: from --fidelity)");
  app->add_option("--seed", f.seed, "packing seed (default 1)");
  app->add_option("--fidelity", f.fidelity, "resolution preset: fast, standard (default), fine")
      ->check(CLI::IsMember({"fast", "standard", "fine"}));
  app->add_option("--bed-sides", f.bed_sides,
                  "the bed's side edges: walls (the deposition box, default) or cut (from the "
                  "middle of a wider deposition, bulk packing at the sides)")
      ->check(CLI::IsMember({"walls", "cut"}));
  app->add_option("--end-time-us", f.end_time_us,
                  std::string(l::kEndTime.what) + ", " + l::range_text(l::kEndTime) +
                      " (default: until the shock has crossed the bed)");
  app->add_option("--frames", f.frames,
                  std::string(l::kFrames.what) + ", " + l::range_text(l::kFrames) +
                      " (default: from the preset)");
  app->add_option("--threads", f.threads, l::help_text(l::kThreads));
  app->add_flag("--slab", f.slab, "a solid slab of the material (1D) instead of a powder bed");
  app->add_option("--cells", f.cells, l::help_text(l::kSlabCells));
  app->add_option("--transits", f.transits,
                  l::help_text(l::kSlabTransits) + "; longer runs lengthen the mesh");
  if (with_spec_option) {
    app->add_option("--spec", f.spec_file,
                    "JobSpec JSON file (protobuf JSON mapping); flags override its values");
  }
}

v1::JobSpec build_job_spec(const SceneFlags& f, const std::string& spec_file) {
  const std::string file = !spec_file.empty() ? spec_file : f.spec_file;
  // The flags are the flat form's fields (job_kind.hpp): they are written over the file's spec in
  // that form, and the spec is upgraded once they are all in, its kind decided there.
  v1::JobSpec s;
  if (!file.empty()) {
    try {
      const v1::JobSpec given = service::spec_from_json_file(file);
      service::check_kind_fields(given);  // before flattening merges a second kind into one
      s = service::flat_spec(given);
    } catch (const std::exception& e) {
      throw std::invalid_argument(e.what());
    }
  }
  if (f.material) {
    const std::string& m = *f.material;
    if (find_material(m)) {
      s.mutable_material()->set_name(m);
    } else if (std::filesystem::is_regular_file(m)) {
      *s.mutable_material()->mutable_params() = service::material_to_proto(resolve_material(m));
    } else {
      // Left to the validation, whose message lists the library.
      s.mutable_material()->set_name(m);
    }
  }
  if (f.porosity) s.set_porosity(*f.porosity);
  if (f.d_min_um || f.d_max_um) {
    if (!f.d_min_um && s.sizes_size() == 0) {
      throw std::invalid_argument("--d-max needs --d-min (or sizes in the spec file)");
    }
    s.clear_sizes();
    auto* iv = s.add_sizes();
    iv->set_d_min_um(f.d_min_um ? *f.d_min_um : *f.d_max_um);
    iv->set_d_max_um(f.d_max_um ? *f.d_max_um : *f.d_min_um);
  }
  if (f.velocity_km_s) s.set_velocity_km_s(*f.velocity_km_s);
  if (f.particles_across) s.set_particles_across(*f.particles_across);
  if (f.particles_along) s.set_particles_along(*f.particles_along);
  if (f.cells_per_diameter) s.set_cells_per_diameter(*f.cells_per_diameter);
  if (f.seed) s.set_seed(*f.seed);
  if (f.fidelity) {
    if (*f.fidelity == "fast") s.set_fidelity(v1::FIDELITY_FAST);
    if (*f.fidelity == "standard") s.set_fidelity(v1::FIDELITY_STANDARD);
    if (*f.fidelity == "fine") s.set_fidelity(v1::FIDELITY_FINE);
  }
  if (f.bed_sides) s.set_bed_sides(*f.bed_sides == "cut" ? v1::BED_SIDES_CUT : v1::BED_SIDES_WALLS);
  if (f.end_time_us) s.set_end_time_us(*f.end_time_us);
  if (f.frames) s.set_frames(*f.frames);
  if (f.threads) s.set_threads(*f.threads);
  if (f.slab) s.set_slab(true);
  if (f.cells) s.set_cells(*f.cells);
  if (f.transits) s.set_slab_transits(*f.transits);
  s = service::upgraded_spec(s);
  const service::JobKind kind = service::job_kind(s);
  if (kind == service::JobKind::kSlab && s.solid_slab().cells() == 0)
    s.mutable_solid_slab()->set_cells(kDefaultSlabCells);
  // A powder bed needs its particle sizes; say so as the flag the user leaves out, before the
  // spec's own check would name its field (sizes).
  if (kind == service::JobKind::kPowder && s.powder().sizes_size() == 0) {
    throw std::invalid_argument(
        "--d-min is required for a powder bed: the smallest particle diameter, um (--d-max "
        "defaults to it), or sizes in the spec file; --slab runs a solid slab instead");
  }
  return s;
}

}  // namespace mesoshock::cli::remote
