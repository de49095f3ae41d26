// mesoshock ensemble | transition | map: studies of one condition over packing seeds (and
// meshes), run on a server when --server is given, else locally in process.
//   mesoshock ensemble   [condition flags] --velocity U [--seeds N] [--fidelities f,g]
//   mesoshock transition [condition flags] [--seeds N] [--low U --high U] [--rel-width W]
//                        [--max-runs N] [--fidelities f,g]
//   mesoshock map        [condition flags] --porosities a,b --velocities u,v [--seeds N]
//                        [--transitions finder|grid] [--rel-width W] [--max-runs N] [--png F]
// Each with [-o|--output table|json] [--parallel N] [--name NAME] [--server ADDR] [--no-wait].
// Exit codes: 0 done, 1 a run failed, 2 bad input, 3 server unreachable.
#include <unistd.h>

#include <atomic>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "commands/local_executor.hpp"
#include "mesoshock/figures.hpp"
#include "mesoshock/run.hpp"
#include "remote/command_support.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"
#include "remote/scene_flags.hpp"
#include "spec.hpp"
#include "study.hpp"

namespace mesoshock::cli {
namespace {

using namespace remote;

struct StudyOptions {
  v1::StudyKind kind = v1::STUDY_KIND_ENSEMBLE;
  SceneFlags scene;
  int seeds = 0;
  std::vector<std::string> fidelities;
  double low = 0, high = 0, rel_width = 0;
  int max_runs = 0;
  std::vector<double> porosities, velocities;
  std::string name;
  int parallel = 1;
  std::string output = "table";
  ConnectionFlags conn;
  bool no_wait = false;
  std::string png;                     // map: the regime map's PNG
  std::string transitions = "finder";  // map: where its transition points come from
  std::string db;                      // local: the job database to record the runs in
};

v1::Fidelity fidelity_of(const std::string& f) {
  if (f == "fast") return v1::FIDELITY_FAST;
  if (f == "standard") return v1::FIDELITY_STANDARD;
  if (f == "fine") return v1::FIDELITY_FINE;
  throw std::invalid_argument("--fidelities: each must be fast, standard or fine (got '" + f +
                              "')");
}

v1::StudySpec build_study(const StudyOptions& o) {
  v1::StudySpec s;
  s.set_kind(o.kind);
  *s.mutable_base() = build_job_spec(o.scene);
  s.set_seeds(o.seeds);
  for (const auto& f : o.fidelities) s.add_fidelities(fidelity_of(f));
  s.set_low_km_s(o.low);
  s.set_high_km_s(o.high);
  s.set_rel_width(o.rel_width);
  s.set_max_runs(o.max_runs);
  for (double p : o.porosities) s.add_porosities(p);
  for (double v : o.velocities) s.add_velocities_km_s(v);
  s.set_name(o.name);
  if (o.kind == v1::STUDY_KIND_MAP)
    s.set_map_transitions(o.transitions == "grid" ? v1::STUDY_MAP_TRANSITIONS_GRID
                                                  : v1::STUDY_MAP_TRANSITIONS_FINDER);
  return s;
}

void print_result(const StudyOptions& o, const v1::StudySpec& s, const v1::StudyResult& r) {
  if (o.output == "json")
    std::cout << service::study_result_json(s, r).dump() << "\n";
  else
    std::cout << service::study_result_table(s, r);
  if (!o.png.empty()) {
    write_regime_map_png(o.png, service::regime_map_data(s, r));
    std::cerr << "mesoshock: wrote " << o.png << "\n";
  }
}

int run_remote(const StudyOptions& o, const v1::StudySpec& spec) {
  auto conn = connect(o.conn);
  v1::SubmitStudyRequest req;
  *req.mutable_spec() = spec;
  service::flatten_specs_in(&req);  // the form every server reads
  v1::Study study;
  {
    auto ctx = conn->context();
    conn->check(conn->stub().SubmitStudy(ctx.get(), req, &study), "submit study");
  }
  std::cerr << "mesoshock: study " << study.id() << " submitted to " << conn->server() << "\n";
  if (o.no_wait) {
    std::cout << (o.output == "json" ? "{\"id\":\"" + study.id() + "\"}" : study.id()) << "\n";
    return kExitOk;
  }
  v1::WatchStudyRequest wreq;
  wreq.set_id(study.id());
  auto ctx = conn->context(0);
  auto reader = conn->stub().WatchStudy(ctx.get(), wreq);
  v1::Study s;
  int last_runs = -1;
  while (reader->Read(&s)) {
    study = s;
    if (s.runs_done() != last_runs) {
      last_runs = s.runs_done();
      std::cerr << "mesoshock: study " << s.id() << ": " << s.runs_done() << "/"
                << s.runs_submitted() << " runs done\n";
    }
  }
  conn->check(reader->Finish(), "watch study " + study.id());
  if (study.state() != v1::STUDY_STATE_SUCCEEDED) {
    std::cerr << "mesoshock: study " << study.id() << " " << v1::StudyState_Name(study.state())
              << (study.error().empty() ? "" : ": " + study.error()) << "\n";
    return kExitJobFailed;
  }
  print_result(o, study.spec(), study.result());
  return kExitOk;
}

int study_command(const StudyOptions& o) {
  const v1::StudySpec spec = service::normalise_study(build_study(o));
  if (!o.conn.server.empty()) {
    if (!o.db.empty())
      throw std::invalid_argument("--db records the runs of a local study: it takes no --server");
    return run_remote(o, spec);
  }
  LocalExecutor exec(o.parallel, isatty(STDERR_FILENO) || o.output != "json", o.db);
  const v1::StudyResult r = service::run_study(spec, exec, [&](const v1::StudyResult& now) {
    if (o.kind == v1::STUDY_KIND_TRANSITION || service::finder_transitions(spec))
      std::cerr << "mesoshock: " << now.runs() << " runs so far\n";
  });
  print_result(o, spec, r);
  return kExitOk;
}

void add_study_flags(CLI::App* sub, StudyOptions& o) {
  add_scene_flags(sub, o.scene);
  sub->add_option("--seeds", o.seeds, "packings (seeds 1..N) per condition, [1, 64] (default 4)");
  sub->add_option("--fidelities", o.fidelities,
                  "repeat at each mesh preset, e.g. fast,standard,fine (default: --fidelity)")
      ->delimiter(',');
  sub->add_option("--parallel", o.parallel, "local runs at once (default 1)");
  sub->add_option("--db", o.db,
                  "local: record each run in this job database (as `mesoshock run` does; list, "
                  "show and result read it) and answer a run stored there from it (default: "
                  "not recorded)");
  sub->add_option("--name", o.name, "label the study's runs study_name=NAME");
  sub->add_option("-o,--output", o.output, "output format: table (default) or json")
      ->check(CLI::IsMember({"table", "json"}));
  add_connection_flags(sub, o.conn);
  sub->add_flag("--no-wait", o.no_wait, "with --server: submit and print the study's id");
}

}  // namespace

void add_study_commands(CLI::App& app, CliContext& ctx) {
  auto ens = std::make_shared<StudyOptions>();
  auto* e = app.add_subcommand(
      "ensemble",
      "one condition over N packings: each quantity's median, quartiles and 90% bootstrap "
      "interval, the label shares and the majority");
  add_study_flags(e, *ens);
  e->callback([ens, &ctx] { run_guarded(ctx, [&] { return study_command(*ens); }); });

  auto tr = std::make_shared<StudyOptions>();
  tr->kind = v1::STUDY_KIND_TRANSITION;
  auto* t = app.add_subcommand(
      "transition",
      "the piston velocity u* (and P_st) of each regime boundary, with a 90% interval, beside "
      "Nesterenko's P_c1 and P_c2");
  add_study_flags(t, *tr);
  t->add_option("--low", tr->low, "starting bracket's low velocity, km/s (default from P_c1)");
  t->add_option("--high", tr->high, "starting bracket's high velocity, km/s (default from P_c2)");
  t->add_option("--rel-width", tr->rel_width,
                "stop when every interval is this narrow relative to u* (default 0.05)");
  t->add_option("--max-runs", tr->max_runs, "run budget per fidelity (default 48)");
  t->callback([tr, &ctx] { run_guarded(ctx, [&] { return study_command(*tr); }); });

  auto mp = std::make_shared<StudyOptions>();
  mp->kind = v1::STUDY_KIND_MAP;
  auto* m = app.add_subcommand(
      "map",
      "the regime map: a porosity x velocity grid of ensembles, each cell's majority label and "
      "share, with P_c1 and P_c2 per porosity and each porosity's transitions (u*, 90% "
      "interval, P_st) from the transition finder");
  add_study_flags(m, *mp);
  m->add_option("--porosities", mp->porosities, "porosities, e.g. 0.2,0.4")
      ->delimiter(',')
      ->required();
  m->add_option("--velocities", mp->velocities, "piston velocities, km/s, e.g. 0.3,0.5,0.75")
      ->delimiter(',')
      ->required();
  m->add_option("--transitions", mp->transitions,
                "the transition points: finder (default: a transition study at each porosity, "
                "bracketed by the grid and reading its runs) or grid (the grid's crossings)")
      ->check(CLI::IsMember({"finder", "grid"}));
  m->add_option("--rel-width", mp->rel_width,
                "finder: stop when every interval is this narrow relative to u* (default 0.05)");
  m->add_option("--max-runs", mp->max_runs,
                "finder: run budget per porosity beyond the grid's runs there (default 48)");
  m->add_option("--png", mp->png,
                "write the map as a PNG: porosity x velocity, each point's majority label and "
                "share, P_c1 and P_c2 as curves, the transitions with their intervals");
  m->callback([mp, &ctx] { run_guarded(ctx, [&] { return study_command(*mp); }); });
}

}  // namespace mesoshock::cli
