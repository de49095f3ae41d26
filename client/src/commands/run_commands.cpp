// mesoshock run: one scene, locally and in-process, through the server's scheduler and job
// runner on a local SQLite database with the server's schema (so local and remote results are
// recorded and queried the same way).
//   mesoshock run [FILE.json] [--scene FILE.json] [scene flags] [-o|--output table|json]
//                 [--profiles FILE.csv] [--fields FILE.h5] [--png PREFIX] [--db PATH]
//                 [--no-record] [--no-skip-quiet] [--label K=V]...
// FILE.json / --scene is a JobSpec in the protobuf JSON mapping (a powder spec, a general
// scene under "scene", or a slab); flags override the file.
#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>

#include "commands.hpp"
#include "figure_context.hpp"
#include "hdf5_provenance.hpp"
#include "job_runner.hpp"
#include "local_jobs.hpp"
#include "log.hpp"
#include "mesoshock/figures.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/results_revision.hpp"
#include "mesoshock/run.hpp"
#include "output_flag.hpp"
#include "queue.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"
#include "remote/scene_flags.hpp"
#include "spec.hpp"
#include "store.hpp"

namespace mesoshock::cli {
namespace {

namespace fs = std::filesystem;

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

// Progress on stderr when it is a terminal.
class TerminalProgress {
 public:
  explicit TerminalProgress(bool enabled) : enabled_(enabled) {}
  void show(const v1::Progress& p) {
    if (!enabled_ || p.steps() == 0 || p.steps() == shown_steps_) return;
    shown_steps_ = p.steps();
    std::fprintf(stderr, "\r%s", remote::progress_bar(p).c_str());
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool enabled_;
  std::int64_t shown_steps_ = 0;
};

// The powder table from the engine's JSON of the result (result_to_json: user units).
void print_powder_table(const nlohmann::json& r, const v1::JobResult& proto) {
  auto row = [](const char* k, const nlohmann::json& v, const char* unit) {
    std::printf("%-22s %12s %s\n", k, remote::format_number(v.get<double>()).c_str(), unit);
  };
  const nlohmann::json& stats = r.at("stats");
  std::printf("%-22s %12s\n", "regime", r.at("regime").get<std::string>().c_str());
  row("rho_final", r.at("rho_final_g_cc"), "g/cm^3");
  row("p_st", r.at("p_st_gpa"), "GPa (eq 38)");
  row("p_cal", r.at("p_cal_gpa"), "GPa");
  row("e_int", r.at("e_int_kj_kg"), "kJ/kg of solid at rho_s (the tables' measure)");
  row("e_int per mass", r.at("e_int_per_mass_kj_kg"), "kJ/kg");
  row("e_mkin (peak)", r.at("e_mkin_kj_kg"), "kJ/kg");
  row("e_d (Carroll-Holt)", r.at("e_d_kj_kg"), "kJ/kg");
  std::fflush(stdout);
  remote::print_regime_certainty(std::cout, proto, 12);
  std::cout.flush();
  row("shock_width/d", r.at("shock_width_over_d"), "");
  row("achieved_porosity", r.at("achieved_porosity"), "");
  row("cells/diameter", r.at("cells_per_diameter"), "(mesh as built: e_mkin depends on it)");
  row("front speed", r.at("us_km_s"), "km/s");
  row("wall", stats.at("wall_s"), "s");
  row("cell updates/s", stats.at("cell_updates_per_s"), "");
  row("mass_error", stats.at("mass_error"), "");
  row("energy_error", stats.at("energy_error"), "");
  std::printf("%-22s %12d\n", "results_revision", kResultsRevision);
}

// The profiles CSV and the figures of the run (the fields file is the job runner's).
void write_outputs(const RunOptions& o, const v1::JobSpec& spec, const service::EngineJob& job,
                   const service::EngineRunOutput& run) {
  double rho_solid = 1.0;
  double mean_diameter = 0;
  switch (job.kind) {
    case service::EngineJob::Kind::kPowder:
      rho_solid = run.rho_solid;
      mean_diameter = run.mean_diameter;
      break;
    case service::EngineJob::Kind::kScene:
      rho_solid = service::frame_density(job);
      break;
    case service::EngineJob::Kind::kSlab:
      rho_solid = job.slab.material.rho0;
      break;
  }
  if (!o.profiles_csv.empty()) {
    std::vector<v1::ProfileFrame> pf;
    for (const auto& f : run.frames) pf.push_back(service::frame_to_proto(f, rho_solid));
    const std::string tmp = o.profiles_csv + ".tmp";
    {
      std::ofstream out(tmp);
      if (!out) throw std::runtime_error("cannot write " + o.profiles_csv);
      remote::write_profiles_csv(out, pf);
    }
    fs::rename(tmp, o.profiles_csv);
  }
  if (!o.png_prefix.empty() && !run.snapshots.empty()) {
    FigureContext fig = service::figure_context(spec, mean_diameter);
    if (rho_solid > 0) fig.rho_solid = rho_solid;
    write_run_figures(o.png_prefix, &run.snapshots.back(), run.frames, fig);
  }
}

// A file the run is to write must have a writable directory to go to; checked before the run,
// so that a mistyped path costs no run. Throws std::invalid_argument naming the flag.
void check_output_path(const char* flag, const std::string& path) {
  if (path.empty()) return;
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw std::invalid_argument(std::string(flag) + ": cannot write " + path + ": " + dir.string() +
                                " is not a directory");
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::invalid_argument(std::string(flag) + ": cannot write " + path + ": " + dir.string() +
                                " is not writable");
}

// A directory of its own for a run that is not recorded (--no-record): its database lives
// there for the run only.
class ScratchDir {
 public:
  ScratchDir() {
    std::string templ = (fs::temp_directory_path() / "mesoshock-run-XXXXXX").string();
    if (!::mkdtemp(templ.data())) throw std::runtime_error("cannot create a temporary directory");
    path_ = templ;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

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
    if (o.snapshots != 0) {
      // A flag is a flat field (remote::build_job_spec): written so, then upgraded.
      spec = service::flat_spec(spec);
      spec.set_snapshots(o.snapshots);
      spec = service::upgraded_spec(spec);
    }
    check_output_path("--profiles", o.profiles_csv);
    check_output_path("--fields", o.fields_h5);
    check_output_path("--png", o.png_prefix);
    // Every cell advanced every step: the same results, the work of a code without the
    // skipping (the per-cell cost of the benchmarks, docs/performance.md).
    if (o.no_skip_quiet) spec.set_advance_every_cell(true);
    job = service::spec_to_engine(spec);
  } catch (const std::exception& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    return remote::kExitBadInput;
  }
  // A local run is a run: its printed wall time, the engine's own keys of its JSON and its
  // files are those of this run, so an identical stored result does not answer it.
  spec.set_fresh(true);

  // The run goes through the server's scheduler and job runner, on the local database (or, not
  // recorded, on one of its own for the run's time): the same record of the run, the same
  // failures (an engine error, a fields file that cannot be written, a full disk).
  std::unique_ptr<ScratchDir> scratch;
  std::string db;
  if (o.no_record) {
    scratch = std::make_unique<ScratchDir>();
    db = (scratch->path() / "run.db").string();
  } else {
    db = o.db.empty() ? default_local_db() : o.db;
    fs::create_directories(fs::path(db).parent_path().empty() ? fs::path(".")
                                                              : fs::path(db).parent_path());
  }
  service::set_log_enabled(false);  // the scheduler's log is the server's; the CLI prints its own
  service::Store store(db);
  service::SchedulerOptions so = local_scheduler_options(db, 1, !o.fields_h5.empty());
  // Absolute, so that the record finds the file from any directory.
  const std::string h5 = o.fields_h5.empty() ? "" : fs::absolute(o.fields_h5).string();
  so.fields_path = [h5](const std::string&) { return h5; };
  std::mutex output_mu;
  std::optional<service::EngineRunOutput> output;
  so.on_run_output = [&](const std::string&, service::EngineRunOutput&& run) {
    std::lock_guard lock(output_mu);
    output = std::move(run);
  };
  service::Scheduler scheduler(store, so);
  scheduler.start();
  std::string id;
  try {
    id = scheduler.submit(spec).id;
  } catch (const service::OutOfSpace& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    return remote::kExitResourceExhausted;
  } catch (const std::exception& e) {
    std::cerr << "mesoshock: " << e.what() << "\n";
    return remote::kExitBadInput;
  }

  TerminalProgress progress(isatty(STDERR_FILENO) && o.output != "json");
  std::optional<service::JobRecord> rec;
  std::uint64_t seen = 0;
  auto last_check = std::chrono::steady_clock::time_point{};
  for (;;) {
    seen = scheduler.wait_change(id, seen, std::chrono::milliseconds(200));
    if (auto p = scheduler.live_progress(id)) progress.show(*p);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check < std::chrono::milliseconds(200)) continue;
    last_check = now;
    rec = store.get(id);
    if (!rec || service::is_terminal(rec->state)) break;
    if (auto why = scheduler.out_of_space()) {
      progress.finish();
      scheduler.shutdown(service::ShutdownMode::kRequeue);
      std::cerr << "mesoshock: run failed: " << *why << "\n";
      return remote::kExitResourceExhausted;
    }
  }
  scheduler.shutdown(service::ShutdownMode::kFinish);
  progress.finish();
  if (!rec || rec->state != service::JobState::kSucceeded || !output) {
    std::cerr << "mesoshock: run failed: " << (rec ? rec->error : "the run was not recorded")
              << "\n";
    return remote::kExitJobFailed;
  }
  try {
    write_outputs(o, spec, job, *output);
  } catch (const std::exception& e) {
    // The run itself succeeded and its row says so; what is missing is a file of this command.
    std::cerr << "mesoshock: the run succeeded"
              << (o.no_record ? "" : " (recorded as " + id + " in " + db + ")")
              << ", but its output files could not all be written: " << e.what() << "\n";
    return remote::kExitJobFailed;
  }
  nlohmann::json out = std::move(output->engine_json);
  if (o.output != "json" && job.kind == service::EngineJob::Kind::kPowder)
    print_powder_table(out, output->result);
  out["results_revision"] = kResultsRevision;
  // Scenes and slabs have no table of their own: their result is printed as indented JSON.
  if (o.output != "json" && job.kind != service::EngineJob::Kind::kPowder)
    std::cout << out.dump(2) << "\n";
  if (!o.no_record) out["job_id"] = id;
  if (o.output == "json")
    std::cout << out.dump() << "\n";
  else if (!o.no_record)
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
