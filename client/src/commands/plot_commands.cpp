// mesoshock plot: figures of a remote job.
//   mesoshock plot ID [--server ADDR] [-o PREFIX] [--output table|json]
// Writes PREFIX_profiles.png (e_tkin, e_int, e_mkin against y/d, as Fig. 5b) from the job's
// last profile frame and PREFIX_particles.png (the deformed particles, as Fig. 5a) from the
// material map of its last field snapshot, which the server reads from its HDF5 file and sends
// (GetParticleMap): the client need not share a file system with the server. A server that
// predates that call, or a job without fields, still gets its profiles drawn, with a note.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mesoshock/material.hpp"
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
  std::string prefix;
  std::string output = "table";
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

// kg/m^3 of the job's material; 0 when the spec names none (general scenes).
double solid_density(const v1::JobSpec& spec) {
  const auto& ref = spec.has_material()                 ? spec.material()
                    : spec.scene().materials_size() > 0 ? spec.scene().materials(0)
                                                        : v1::MaterialRef{};
  if (ref.has_params()) return ref.params().rho0_g_cc() * 1000.0;
  if (!ref.name().empty()) {
    if (auto m = find_material(ref.name())) return m->rho0;
  }
  return 0;
}

// m: the mean of the spec's size intervals' midpoints, weighted; 1 um when there are none, so
// the plot's axis reads in um.
double mean_diameter(const v1::JobSpec& spec) {
  double sum = 0, wsum = 0;
  for (const auto& s : spec.sizes()) {
    const double w = s.weight() > 0 ? s.weight() : 1.0;
    sum += w * 0.5 * (s.d_min_um() + s.d_max_um());
    wsum += w;
  }
  return (wsum > 0 && sum > 0 ? sum / wsum : 1.0) * 1e-6;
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

int plot_command(const PlotOptions& o) {
  auto conn = connect(o.conn);
  const v1::Job job = get_job(*conn, o.id);
  v1::GetProfilesRequest preq;
  preq.set_id(o.id);
  auto ctx = conn->context(120);
  auto reader = conn->stub().GetProfiles(ctx.get(), preq);
  std::vector<v1::ProfileFrame> frames;
  v1::ProfileFrame f;
  while (reader->Read(&f)) frames.push_back(f);
  conn->check(reader->Finish(), "profiles " + o.id);
  if (frames.empty()) {
    throw RemoteError(kExitJobFailed, "job " + o.id + " (" + state_text(job.state()) +
                                          ") has no profile frames yet");
  }
  double rho_solid = solid_density(job.spec());
  if (!(rho_solid > 0)) rho_solid = 1000.0;  // energies then read per g/cc of 1
  const std::string prefix = o.prefix.empty() ? "./" + o.id : o.prefix;
  const std::string profiles_path = prefix + "_profiles.png";
  write_profiles_png(profiles_path, frame_from_proto(frames.back(), rho_solid), rho_solid,
                     mean_diameter(job.spec()));

  std::string why;
  std::string particles_path;
  if (const auto map = fetch_particle_map(*conn, job, &why)) {
    particles_path = prefix + "_particles.png";
    write_material_png(particles_path, service::particle_map_from_proto(*map));
  } else {
    std::cerr << "mesoshock: particle map not drawn: " << why << "\n";
  }

  if (o.output == "json") {
    nlohmann::ordered_json j;
    j["id"] = o.id;
    j["profiles_png"] = profiles_path;
    if (particles_path.empty()) {
      j["particles_png"] = nullptr;
      j["particles_not_drawn"] = why;
    } else {
      j["particles_png"] = particles_path;
    }
    std::cout << j.dump() << "\n";
  } else {
    std::cout << profiles_path << "\n";
    if (!particles_path.empty()) std::cout << particles_path << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_plot_command(CLI::App& app, CliContext& ctx) {
  auto o = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand(
      "plot",
      "write PREFIX_profiles.png (energy profiles of the last frame) and PREFIX_particles.png "
      "(the particle material map at the end) of a remote job");
  sub->add_option("id", o->id, "job id")->required();
  sub->add_option("-o,--out", o->prefix, "output prefix (default ./ID)");
  sub->add_option("--output", o->output,
                  "output format: table (default; the paths, one a line) or json")
      ->check(CLI::IsMember({"table", "json"}));
  add_connection_flags(sub, o->conn);
  sub->callback([o, &ctx] { run_guarded(ctx, [&] { return plot_command(*o); }); });
}

}  // namespace mesoshock::cli
