// mesoshock plot: figures of a job, a server's or a local run's.
//   mesoshock plot ID [--server ADDR | --db PATH] [--out PREFIX] [-o table|json]
//   mesoshock plot --chart FILE.json --out FILE.png [--width PX] [--height PX]
// Writes the figures of mesoshock/figures.hpp (PREFIX_compaction.png: the particle map beside
// the energy profiles, as Fig. 5; PREFIX_density_pressure.png, Fig. 4; PREFIX_spin.png,
// Fig. 15) from the job's last profile frame and the material map of its last field snapshot,
// which the server reads from its HDF5 file and sends (GetParticleMap): the client need not
// share a file system with the server. A server that predates that call, or a job without
// fields, still gets its profiles drawn, with a note. With --chart, a chart described in JSON
// (mesoshock/figures.hpp, chart_from_json; {"panels": [...]} for several side by side) is drawn
// locally: scripts draw their figures with the same library and font as the CLI.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "figure_context.hpp"
#include "local_jobs.hpp"
#include "mesoshock/figures.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/run.hpp"
#include "particle_map.hpp"
#include "remote/command_support.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"

namespace mesoshock::cli {
namespace {

using namespace remote;

struct PlotOptions {
  std::string id;
  std::string chart;
  int width = 1000, height = 700;
  std::string prefix;
  std::string output = "table";
  std::string db;  // local runs (l-...)
  ConnectionFlags conn;
};

// User units (proto) back to SI: energies kJ/kg of dense material -> J/m^3.
ProfileFrame frame_from_proto(const v1::ProfileFrame& f, double rho_solid) {
  ProfileFrame out;
  out.time_s = f.time_us() * 1e-6;
  const double per_m3 = 1000.0 * rho_solid;
  for (double v : f.y_um()) out.y_m.push_back(v * 1e-6);
  for (double v : f.e_tkin_kj_kg()) out.e_tkin.push_back(v * per_m3);
  for (double v : f.e_int_kj_kg()) out.e_int.push_back(v * per_m3);
  for (double v : f.e_mkin_kj_kg()) out.e_mkin.push_back(v * per_m3);
  for (double v : f.e_macro_kj_kg()) out.e_macro.push_back(v * per_m3);
  for (double v : f.pressure_gpa()) out.pressure_pa.push_back(v * 1e9);
  for (double v : f.density_g_cc()) out.density_kg_m3.push_back(v * 1000.0);
  for (double v : f.spin_1_us()) out.spin_1_s.push_back(v * 1e6);
  for (double v : f.porosity()) out.porosity.push_back(v);
  for (double v : f.velocity_km_s()) out.velocity_m_s.push_back(v * 1000.0);
  return out;
}

// The job's particle map from the server; nullopt, with the reason in *why, when the server
// has none to give (an older server without the call, a job without fields or not finished).
std::optional<v1::ParticleMap> fetch_particle_map(Connection& conn, const v1::Job& job,
                                                  std::string* why) {
  v1::GetParticleMapRequest req;
  req.set_id(job.id());
  v1::ParticleMap map;
  auto ctx = conn.context(120);
  const grpc::Status st = conn.stub().GetParticleMap(ctx.get(), req, &map);
  if (st.ok()) return map;
  switch (st.error_code()) {
    case grpc::StatusCode::UNIMPLEMENTED:
      *why = "the server at " + conn.server() + " does not send particle maps (it predates them)";
      if (!job.result().hdf5_path().empty())
        *why += "; the cell fields are in " + job.result().hdf5_path() +
                " (with .xdmf beside it) on the server";
      return std::nullopt;
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::FAILED_PRECONDITION:
      *why = st.error_message();
      return std::nullopt;
    default:
      conn.check(st, "particle map of " + job.id());
      return std::nullopt;  // not reached: check throws
  }
}

int chart_command(const PlotOptions& o) {
  if (o.prefix.empty()) {
    std::cerr << "mesoshock: plot --chart needs --out FILE.png\n";
    return kExitBadInput;
  }
  std::vector<Chart> panels;
  try {
    std::ifstream in(o.chart);
    if (!in) throw std::invalid_argument("cannot read " + o.chart);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.is_object() && j.contains("panels")) {
      if (!j["panels"].is_array() || j["panels"].empty())
        throw std::invalid_argument("chart: panels must be a non-empty array of charts");
      for (const auto& p : j["panels"]) panels.push_back(chart_from_json(p));
    } else {
      panels.push_back(chart_from_json(j));
    }
  } catch (const std::exception& e) {  // parse errors and bad keys alike
    std::cerr << "mesoshock: " << o.chart << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  write_charts_png(o.prefix, panels, o.width, o.height);
  if (o.output == "json")
    std::cout << nlohmann::json{{"figures", {o.prefix}}}.dump() << "\n";
  else
    std::cout << o.prefix << "\n";
  return kExitOk;
}

// What the figures are drawn from: the job, its profile frames and, when there is one, its
// particle map (else why not).
struct PlotSource {
  v1::Job job;
  std::vector<v1::ProfileFrame> frames;
  std::optional<FieldSnapshot> fields;
  std::string why;
};

PlotSource remote_source(const PlotOptions& o) {
  PlotSource src;
  auto conn = connect(o.conn);
  src.job = get_job(*conn, o.id);
  v1::GetProfilesRequest preq;
  preq.set_id(o.id);
  auto ctx = conn->context(120);
  auto reader = conn->stub().GetProfiles(ctx.get(), preq);
  v1::ProfileFrame f;
  while (reader->Read(&f)) src.frames.push_back(f);
  conn->check(reader->Finish(), "profiles " + o.id);
  if (!src.frames.empty()) {
    if (const auto map = fetch_particle_map(*conn, src.job, &src.why))
      src.fields = service::particle_map_from_proto(*map);
  }
  return src;
}

// A local run (l-...): the job and its frames from the local database, the particle map from
// its fields file (mesoshock run --fields), read here as the server reads its own.
PlotSource local_source(const PlotOptions& o) {
  PlotSource src;
  src.job = local_job(o.id, o.db);
  src.frames = local_frames(o.id, o.db);
  const std::string& h5 = src.job.result().hdf5_path();
  std::error_code ec;
  if (src.job.state() != v1::JOB_STATE_SUCCEEDED || h5.empty()) {
    src.why =
        "local run " + o.id + " has no fields file (mesoshock run --fields FILE.h5 writes one)";
  } else if (!std::filesystem::is_regular_file(h5, ec)) {
    src.why = "local run " + o.id + ": its fields file " + h5 + " is no longer there";
  } else {
    try {
      src.fields = service::particle_map_from_proto(
          service::particle_map_to_proto(o.id, read_hdf5_last_fields(h5, {"material"})));
    } catch (const std::runtime_error& e) {
      src.why = "local run " + o.id + ": " + h5 + ": " + e.what();
    }
  }
  return src;
}

int plot_command(const PlotOptions& o) {
  const PlotSource src = is_local_job_id(o.id) ? local_source(o) : remote_source(o);
  if (src.frames.empty()) {
    throw RemoteError(kExitJobFailed, "job " + o.id + " (" + state_text(src.job.state()) +
                                          ") has no profile frames yet");
  }
  const FigureContext fig = service::figure_context(src.job.spec());
  std::vector<ProfileFrame> engine_frames;
  for (const auto& pf : src.frames) engine_frames.push_back(frame_from_proto(pf, fig.rho_solid));
  const std::string prefix = o.prefix.empty() ? "./" + o.id : o.prefix;

  if (!src.fields) std::cerr << "mesoshock: particle map not drawn: " << src.why << "\n";
  const std::vector<std::string> paths =
      write_run_figures(prefix, src.fields ? &*src.fields : nullptr, engine_frames, fig);

  if (o.output == "json") {
    nlohmann::ordered_json j;
    j["id"] = o.id;
    j["figures"] = paths;
    if (!src.fields) j["particles_not_drawn"] = src.why;
    std::cout << j.dump() << "\n";
  } else {
    for (const std::string& p : paths) std::cout << p << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_plot_command(CLI::App& app, CliContext& ctx) {
  auto o = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand(
      "plot",
      "write a job's figures (a server's job, or a local run's l-... id): PREFIX_compaction.png "
      "(particle map and energy profiles, "
      "Fig. 5), PREFIX_density_pressure.png (Fig. 4), PREFIX_spin.png (Fig. 15)");
  auto* id = sub->add_option("id", o->id, "job id (l-...: a local run of mesoshock run)");
  auto* chart = sub->add_option("--chart", o->chart,
                                "draw the chart described in this JSON file (no job) to --out")
                    ->check(CLI::ExistingFile);
  id->excludes(chart);
  sub->add_option("--out", o->prefix, "output prefix (default ./ID); with --chart, the PNG");
  sub->add_option("--width", o->width, "--chart: figure width, px [200, 8000]")
      ->check(CLI::Range(200, 8000));
  sub->add_option("--height", o->height, "--chart: figure height, px [150, 8000]")
      ->check(CLI::Range(150, 8000));
  sub->add_option("-o,--output", o->output,
                  "output format: table (default; the paths, one a line) or json")
      ->check(CLI::IsMember({"table", "json"}));
  sub->add_option("--db", o->db,
                  "local database of l-... ids (default $MESOSHOCK_LOCAL_DB or "
                  "~/.local/share/mesoshock/local.db)");
  add_connection_flags(sub, o->conn);
  sub->callback([o, &ctx] {
    run_guarded(ctx, [&] {
      if (o->chart.empty() && o->id.empty()) {
        std::cerr << "mesoshock: plot needs a job id, or --chart FILE\n";
        return kExitBadInput;
      }
      return o->chart.empty() ? plot_command(*o) : chart_command(*o);
    });
  });
}

}  // namespace mesoshock::cli
