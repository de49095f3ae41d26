// mesoshock run: one scene, locally and in-process, recorded in a local SQLite database with
// the server's schema (so local and remote results are queried the same way).
//   mesoshock run [FILE.json] [--scene FILE.json] [scene flags] [-o|--output table|json]
//                 [--profiles FILE.csv] [--fields FILE.h5] [--png PREFIX] [--db PATH]
//                 [--no-record] [--no-skip-quiet] [--label K=V]...
// FILE.json / --scene is a JobSpec in the protobuf JSON mapping (a powder spec, a general
// scene under "scene", or a slab); flags override the file.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "figure_context.hpp"
#include "hdf5_provenance.hpp"
#include "local_jobs.hpp"
#include "log.hpp"
#include "mesoshock/figures.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/results_revision.hpp"
#include "mesoshock/run.hpp"
#include "mesoshock/units.hpp"
#include "output_flag.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"
#include "remote/scene_flags.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace mesoshock::cli {
namespace {

namespace fs = std::filesystem;
namespace u = mesoshock::units;

struct RunOptions {
  remote::SceneFlags scene;
  std::string positional_spec;
  std::string scene_file;
  std::string output = "table";
  std::string profiles_csv, fields_h5, png_prefix;
  int snapshots = 0;
  std::string db;
  bool no_record = false;
  bool no_skip_quiet = false;
  std::vector<std::string> labels;
};

// Progress on stderr when it is a terminal; frames are kept by the engine.
class TerminalProgress : public RunObserver {
 public:
  explicit TerminalProgress(bool enabled) : enabled_(enabled) {}
  void on_progress(const Progress& p) override {
    if (!enabled_) return;
    std::fprintf(stderr, "\r%s", remote::progress_bar(service::progress_to_proto(p)).c_str());
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool enabled_;
};

void print_powder_table(const PowderRunResult& r, const v1::JobResult& proto) {
  auto row = [](const char* k, double v, const char* unit) {
    std::printf("%-22s %12s %s\n", k, remote::format_number(v).c_str(), unit);
  };
  std::printf("%-22s %12s\n", "regime", regime_name(r.regime).c_str());
  row("rho_final", u::kg_m3_to_g_cc(r.rho_final), "g/cm^3");
  row("p_st", u::pa_to_gpa(r.p_st), "GPa (eq 38)");
  row("p_cal", u::pa_to_gpa(r.p_cal), "GPa");
  row("e_int", u::j_kg_to_kj_kg(r.e_int), "kJ/kg of solid at rho_s (the tables' measure)");
  row("e_int per mass", u::j_kg_to_kj_kg(r.e_int_per_mass), "kJ/kg");
  row("e_mkin (peak)", u::j_kg_to_kj_kg(r.e_mkin), "kJ/kg");
  row("e_d (Carroll-Holt)", u::j_kg_to_kj_kg(r.e_d), "kJ/kg");
  std::fflush(stdout);
  remote::print_regime_certainty(std::cout, proto);
  std::cout.flush();
  row("shock_width/d", r.shock_width_over_d, "");
  row("achieved_porosity", r.achieved_porosity, "");
  row("cells/diameter", r.cells_per_diameter, "(mesh as built: e_mkin depends on it)");
  row("front speed", u::m_s_to_km_s(r.us), "km/s");
  row("wall", r.stats.wall_s, "s");
  row("cell updates/s", r.stats.cell_updates_per_s, "");
  row("mass_error", r.stats.mass_error, "");
  row("energy_error", r.stats.energy_error, "");
  std::printf("%-22s %12d\n", "results_revision", kResultsRevision);
}

void write_outputs(const RunOptions& o, const v1::JobSpec& spec, const service::EngineJob& job,
                   const std::vector<ProfileFrame>& frames, const FieldSnapshot& fields,
                   double rho_solid, double mean_diameter,
                   const std::vector<FieldSnapshot>& earlier = {}) {
  if (!o.profiles_csv.empty()) {
    std::vector<v1::ProfileFrame> pf;
    for (const auto& f : frames) pf.push_back(service::frame_to_proto(f, rho_solid));
    const std::string tmp = o.profiles_csv + ".tmp";
    {
      std::ofstream out(tmp);
      if (!out) throw std::runtime_error("cannot write " + o.profiles_csv);
      remote::write_profiles_csv(out, pf);
    }
    fs::rename(tmp, o.profiles_csv);
  }
  if (!o.fields_h5.empty()) {
    std::vector<FieldSnapshot> series = earlier;  // the time series asked for, then the end
    series.push_back(fields);
    write_hdf5(o.fields_h5, series, frames, service::hdf5_provenance(spec, job));
  }
  if (!o.png_prefix.empty()) {
    FigureContext fig = service::figure_context(spec, mean_diameter);
    if (rho_solid > 0) fig.rho_solid = rho_solid;
    write_run_figures(o.png_prefix, &fields, frames, fig);
  }
}

int run_command(RunOptions& o) {
  const std::string file = !o.scene_file.empty() ? o.scene_file : o.positional_spec;
  v1::JobSpec spec;
  service::EngineJob job;
  try {
    spec = remote::build_job_spec(o.scene, file);
    for (const auto& kv : o.labels) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0)
        throw std::invalid_argument("--label must be KEY=VALUE (got " + kv + ")");
      (*spec.mutable_labels())[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    if (o.snapshots != 0) spec.set_snapshots(o.snapshots);
    job = service::spec_to_engine(spec);
    // Every cell advanced every step: the same results, the work of a code without the
    // skipping (the per-cell cost of the benchmarks, docs/performance.md).
    if (o.no_skip_quiet) job.powder.skip_quiet = job.scene.skip_quiet = false;
  } catch (const std::exception& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    return remote::kExitBadInput;
  }

  std::unique_ptr<service::Store> store;
  std::string id;
  if (!o.no_record) {
    const std::string db = o.db.empty() ? default_local_db() : o.db;
    fs::create_directories(fs::path(db).parent_path().empty() ? fs::path(".")
                                                              : fs::path(db).parent_path());
    store = std::make_unique<service::Store>(db);
    id = new_local_job_id();
    store->insert_job(id, spec, service::spec_hash(spec), service::now_iso());
    store->mark_running(id, service::now_iso());
  }

  TerminalProgress progress(isatty(STDERR_FILENO) && o.output != "json");
  nlohmann::json out;
  v1::JobResult proto;
  std::vector<ProfileFrame> frames;
  try {
    switch (job.kind) {
      case service::EngineJob::Kind::kPowder: {
        PowderRunResult r = run_powder(job.powder, &progress, nullptr);
        progress.finish();
        out = result_to_json(r);
        proto = service::result_to_proto(r);
        write_outputs(o, spec, job, r.frames, r.final_fields, r.rho_solid, r.mean_diameter,
                      r.snapshots);
        if (o.output != "json") print_powder_table(r, proto);
        frames = std::move(r.frames);
        break;
      }
      case service::EngineJob::Kind::kScene: {
        SceneRunResult r = run_scene(job.scene, &progress, nullptr);
        progress.finish();
        out = scene_result_to_json(r);
        proto = service::result_to_proto(r);
        write_outputs(o, spec, job, r.frames, r.final_fields,
                      job.rho_solid > 0 ? job.rho_solid : 1.0, 0);
        frames = std::move(r.frames);
        break;
      }
      case service::EngineJob::Kind::kSlab: {
        SlabRunOptions slab_options;
        slab_options.transits = job.slab.transits;
        slab_options.skip_quiet = !o.no_skip_quiet;
        SlabRunResult r = run_slab(job.slab.material, job.slab.velocity, job.slab.cells,
                                   slab_options, &progress, nullptr);
        progress.finish();
        // us_km_s is the main shock: the plastic wave of a material with strength (the
        // elastic wave only when the drive stays below the elastic limit).
        out = {{"p_cal_gpa", u::pa_to_gpa(r.p_cal)},
               {"us_km_s", u::m_s_to_km_s(r.us)},
               {"us_elastic_km_s", u::m_s_to_km_s(r.us_elastic)},
               {"us_plastic_km_s", u::m_s_to_km_s(r.us_plastic)},
               {"hel_gpa", u::pa_to_gpa(r.hel)},
               {"plateau_noise", r.plateau_noise},
               {"stats", stats_to_json(r.run.stats)},
               {"field_summary", field_summary_to_json(r.run.field_summary)}};
        proto = service::result_to_proto(r);
        write_outputs(o, spec, job, r.run.frames, r.run.final_fields, job.slab.material.rho0, 0);
        frames = std::move(r.run.frames);
        break;
      }
    }
  } catch (const std::exception& e) {
    progress.finish();
    if (store) store->finish_failed(id, e.what(), service::now_iso());
    std::cerr << "mesoshock: run failed: " << e.what() << "\n";
    return remote::kExitJobFailed;
  }
  out["results_revision"] = kResultsRevision;
  // Scenes and slabs have no table of their own: their result is printed as indented JSON.
  if (o.output != "json" && job.kind != service::EngineJob::Kind::kPowder)
    std::cout << out.dump(2) << "\n";
  if (store) {
    int seq = 0;
    for (const auto& f : frames)
      store->add_frame(id, seq++,
                       service::frame_to_proto(f, job.rho_solid > 0 ? job.rho_solid : 1.0));
    // Absolute, so that the record finds the file from any directory.
    const std::string h5 = o.fields_h5.empty() ? "" : fs::absolute(o.fields_h5).string();
    store->finish_succeeded(id, proto, h5, service::now_iso());
    out["job_id"] = id;
  }
  if (o.output == "json")
    std::cout << out.dump() << "\n";
  else if (store)
    std::printf("%-22s %12s\n", "job (local db)", id.c_str());
  return remote::kExitOk;
}

}  // namespace

void add_run_command(CLI::App& app, CliContext& ctx) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run one scene locally, in-process (powder bed, general scene or slab)");
  remote::add_scene_flags(sub, opts->scene, /*with_spec_option=*/false);
  sub->add_option("spec", opts->positional_spec, "JobSpec file (protobuf JSON mapping)");
  sub->add_option("--scene", opts->scene_file, "JobSpec file holding a general scene")
      ->check(CLI::ExistingFile);
  add_output_flag(sub, opts->output);
  sub->add_option("--profiles", opts->profiles_csv, "Write the profile frames as CSV");
  sub->add_option("--fields", opts->fields_h5, "Write fields and profiles to HDF5 (+ .xdmf)");
  sub->add_option("--snapshots", opts->snapshots,
                  "With --fields: up to N field snapshots over the run, the last at the end (an "
                  "XDMF time series, a movie in ParaView), [0, 100]; powder beds");
  sub->add_option("--png", opts->png_prefix,
                  "Write the figures: PREFIX_compaction.png (particle map and energy profiles, "
                  "Fig. 5), PREFIX_density_pressure.png (Fig. 4), PREFIX_spin.png (Fig. 15), "
                  "PREFIX_plastic_strain.png (Fig. 14)");
  sub->add_option("--db", opts->db,
                  "Local job database (default $MESOSHOCK_LOCAL_DB or "
                  "~/.local/share/mesoshock/local.db)");
  sub->add_flag("--no-record", opts->no_record, "Do not record the run in the local database");
  sub->add_option("--label", opts->labels, "Label KEY=VALUE (repeatable)");
  sub->add_flag("--no-skip-quiet", opts->no_skip_quiet,
                "Advance every cell every step, also the rows no wave has reached yet (the "
                "results are the same bit for bit; the work is a code's that does not skip)");
  sub->callback([opts, &ctx] { ctx.exit_code = run_command(*opts); });
}

}  // namespace mesoshock::cli
