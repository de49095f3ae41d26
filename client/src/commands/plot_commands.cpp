// mesoshock plot: figures of a remote job's last profile frame.
//   mesoshock plot ID [--server ADDR] [-o PREFIX]
// Writes PREFIX_profiles.png (e_tkin, e_int, e_mkin against y/d, as Fig. 5b) from the job's
// last profile frame. The particle map (Fig. 5a) needs the job's cell fields, which stay in the
// server's HDF5 file and are not read here; `mesoshock run --png PREFIX` draws both locally.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/run.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"

namespace mesoshock::cli {
namespace {

using namespace remote;

struct PlotOptions {
  std::string id;
  std::string prefix;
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

int plot_command(const PlotOptions& o) {
  auto conn = std::make_unique<Connection>(resolve_connection(o.conn));
  conn->ensure_connected();
  v1::GetJobRequest jreq;
  jreq.set_id(o.id);
  v1::Job job;
  {
    auto ctx = conn->context();
    conn->check(conn->stub().GetJob(ctx.get(), jreq, &job), "job " + o.id);
  }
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
  const std::string path = prefix + "_profiles.png";
  write_profiles_png(path, frame_from_proto(frames.back(), rho_solid), rho_solid,
                     mean_diameter(job.spec()));
  std::cout << path << "\n";
  if (!job.result().hdf5_path().empty()) {
    std::cerr << "mesoshock: particle map not drawn; the cell fields are in "
              << job.result().hdf5_path() << " (with .xdmf beside it) on the server\n";
  }
  return kExitOk;
}

}  // namespace

void add_plot_command(CLI::App& app, CliContext& ctx) {
  auto o = std::make_shared<PlotOptions>();
  auto* sub = app.add_subcommand(
      "plot",
      "write PREFIX_profiles.png of a remote job's last profile frame (the particle map is not "
      "drawn for remote jobs: their fields stay in the server's HDF5 file; use `mesoshock run "
      "--png` locally)");
  sub->add_option("id", o->id, "job id")->required();
  sub->add_option("-o,--out", o->prefix, "output prefix (default ./ID)");
  sub->add_option("--server", o->conn.server,
                  "server HOST:PORT (env MESOSHOCK_SERVER, ~/.config/mesoshock/config "
                  "server=...; default 127.0.0.1:50051)");
  sub->add_option("--token-file", o->conn.token_file,
                  "file holding the server's token (env MESOSHOCK_TOKEN_FILE)");
  sub->add_option("--tls-ca", o->conn.tls_ca,
                  "PEM file of the CA that signed the server's certificate (env MESOSHOCK_TLS_CA)");
  sub->callback([o, &ctx] {
    try {
      ctx.exit_code = plot_command(*o);
    } catch (const RemoteError& e) {
      std::cerr << "mesoshock: " << e.what() << "\n";
      ctx.exit_code = e.exit_code();
    } catch (const std::invalid_argument& e) {
      std::cerr << "mesoshock: " << e.what() << "\n";
      ctx.exit_code = kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "mesoshock: " << e.what() << "\n";
      ctx.exit_code = kExitJobFailed;
    }
  });
}

}  // namespace mesoshock::cli
