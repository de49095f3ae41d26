// mesoshock campaign: a grid of powder jobs on a mesoshock-server and its regime map.
//   mesoshock campaign [FILE.json] [--materials a,b] [--porosities 0.2,0.4]
//                      [--velocities 0.22,0.75,1.1] [--sizes 0.74-0.88,2.22-2.64] [--seeds N|a,b]
//                      [--fidelity fast|standard|fine] [--particles-across N]
//                      [--particles-along N] [--bed-sides walls|cut] [--name NAME]
//                      [--server ADDR] [--no-wait]
//                      [-o|--output table|json]
// FILE.json: {"name", "materials", "porosities", "velocities_km_s", "sizes_um": [[dmin, dmax]],
// "seeds", "fidelity", "particles_across", "particles_along", "bed_sides": "walls"|"cut"};
// flags override the file.
// The grid is materials x porosities x velocities x sizes x seeds, one job each, labelled
// campaign=NAME, material=..., porosity=..., velocity=.... --seeds N runs packings 1..N (a list
// names the seeds); each cell then shows its majority label and share over the packings.
// Exit codes: 0 all jobs succeeded, 1 some failed, 2 bad input, 3 server unreachable.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "commands/local_executor.hpp"
#include "commands/material_arg.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/study_statistics.hpp"
#include "mesoshock/theory.hpp"
#include "output_flag.hpp"
#include "remote/command_support.hpp"
#include "remote/connection.hpp"
#include "remote/format.hpp"
#include "spec.hpp"

namespace mesoshock::cli {
namespace {

using namespace remote;

struct SizeRange {
  double d_min = 0, d_max = 0;  // um
};

struct CampaignOptions {
  std::string file;
  std::vector<std::string> materials;
  std::vector<double> porosities, velocities;
  std::vector<std::string> sizes;
  std::vector<std::uint64_t> seeds;
  std::optional<std::string> fidelity, bed_sides;
  std::optional<int> particles_across, particles_along;
  std::string name;
  ConnectionFlags conn;
  bool no_wait = false;
  std::string output = "table";
  bool local = false;  // run in this process
  int parallel = 1;
  std::string db;  // with --local: the job database to record the runs in
};

// The campaign after the file and the flags are merged.
struct Campaign {
  std::string name;
  std::vector<std::string> materials;
  std::vector<double> porosities, velocities;
  std::vector<SizeRange> sizes;
  std::vector<std::uint64_t> seeds{1};
  std::string fidelity = "standard";
  int particles_across = 0, particles_along = 0;
  std::string bed_sides = "walls";
};

struct CampaignJob {
  std::string id;
  std::size_t material = 0, porosity = 0, velocity = 0, size = 0;
  std::uint64_t seed = 1;
  v1::Job job;  // last state seen
};

std::string short_number(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

SizeRange parse_size(const std::string& text) {
  const auto dash = text.find('-', 1);
  try {
    std::size_t used = 0;
    SizeRange r;
    if (dash == std::string::npos) {
      r.d_min = r.d_max = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument("");
    } else {
      const std::string a = text.substr(0, dash), b = text.substr(dash + 1);
      r.d_min = std::stod(a, &used);
      if (used != a.size()) throw std::invalid_argument("");
      r.d_max = std::stod(b, &used);
      if (used != b.size()) throw std::invalid_argument("");
    }
    if (!(r.d_min > 0) || !(r.d_max >= r.d_min)) throw std::invalid_argument("");
    return r;
  } catch (const std::exception&) {
    throw std::invalid_argument(
        "--sizes: each size must be DMIN-DMAX or D in um with 0 < DMIN <= "
        "DMAX (got '" +
        text + "')");
  }
}

// --seeds N: the packings 1..N.
std::vector<std::uint64_t> seeds_1_to_n(std::int64_t n) {
  if (n < 1 || n > 64)
    throw std::invalid_argument("--seeds N must be in [1, 64] (got " + std::to_string(n) + ")");
  std::vector<std::uint64_t> s;
  for (std::int64_t i = 1; i <= n; ++i) s.push_back(static_cast<std::uint64_t>(i));
  return s;
}

Regime engine_regime(v1::Regime r) {
  if (r == v1::REGIME_QUASISTATIC) return Regime::kQuasistatic;
  if (r == v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY) return Regime::kQuasistaticDynamicLocally;
  return Regime::kDynamic;
}

// A cell's packings: the majority label and its share over the succeeded runs.
struct CellLabels {
  int runs = 0, failed = 0, pending = 0;
  study::LabelSummary labels;
};
template <class Jobs>
CellLabels cell_labels(const Jobs& cell) {
  CellLabels c;
  std::vector<Regime> labels;
  std::vector<double> ratios;
  for (const auto* j : cell) {
    if (j->job.state() == v1::JOB_STATE_SUCCEEDED) {
      labels.push_back(engine_regime(j->job.result().regime()));
      ratios.push_back(j->job.result().e_mkin_over_e_ds());
    } else if (j->job.state() == v1::JOB_STATE_FAILED ||
               j->job.state() == v1::JOB_STATE_CANCELLED) {
      ++c.failed;
    } else {
      ++c.pending;
    }
  }
  c.runs = static_cast<int>(labels.size());
  if (!labels.empty()) c.labels = study::summarise_labels(labels, ratios);
  return c;
}

v1::Fidelity parse_fidelity(const std::string& f) {
  if (f == "fast") return v1::FIDELITY_FAST;
  if (f == "standard") return v1::FIDELITY_STANDARD;
  if (f == "fine") return v1::FIDELITY_FINE;
  throw std::invalid_argument("fidelity must be fast, standard or fine (got '" + f + "')");
}

Campaign load_campaign(const CampaignOptions& o) {
  Campaign c;
  if (!o.file.empty()) {
    std::ifstream in(o.file);
    if (!in) throw std::invalid_argument("cannot read " + o.file);
    nlohmann::json j;
    try {
      in >> j;
      if (!j.is_object()) throw std::invalid_argument("not a JSON object");
      for (const auto& [key, value] : j.items()) {
        if (key == "name") {
          c.name = value.get<std::string>();
        } else if (key == "materials") {
          c.materials = value.get<std::vector<std::string>>();
        } else if (key == "porosities") {
          c.porosities = value.get<std::vector<double>>();
        } else if (key == "velocities_km_s") {
          c.velocities = value.get<std::vector<double>>();
        } else if (key == "sizes_um") {
          for (const auto& s : value) {
            const auto pair = s.get<std::vector<double>>();
            if (pair.size() != 2 || !(pair[0] > 0) || !(pair[1] >= pair[0]))
              throw std::invalid_argument(
                  "sizes_um entries must be [dmin, dmax], 0 < dmin <= dmax");
            c.sizes.push_back({pair[0], pair[1]});
          }
        } else if (key == "seeds") {
          c.seeds = value.is_number() ? seeds_1_to_n(value.get<std::int64_t>())
                                      : value.get<std::vector<std::uint64_t>>();
        } else if (key == "fidelity") {
          c.fidelity = value.get<std::string>();
        } else if (key == "particles_across") {
          c.particles_across = value.get<int>();
        } else if (key == "particles_along") {
          c.particles_along = value.get<int>();
        } else if (key == "bed_sides") {
          c.bed_sides = value.get<std::string>();
          if (c.bed_sides != "walls" && c.bed_sides != "cut")
            throw std::invalid_argument("bed_sides must be \"walls\" or \"cut\" (got \"" +
                                        c.bed_sides + "\")");
        } else {
          throw std::invalid_argument("unknown key '" + key + "'");
        }
      }
    } catch (const std::exception& e) {
      throw std::invalid_argument(o.file + ": " + e.what());
    }
  }
  if (!o.name.empty()) c.name = o.name;
  if (!o.materials.empty()) c.materials = o.materials;
  if (!o.porosities.empty()) c.porosities = o.porosities;
  if (!o.velocities.empty()) c.velocities = o.velocities;
  if (!o.sizes.empty()) {
    c.sizes.clear();
    for (const auto& s : o.sizes) c.sizes.push_back(parse_size(s));
  }
  if (o.seeds.size() == 1) {
    c.seeds = seeds_1_to_n(static_cast<std::int64_t>(o.seeds[0]));
  } else if (!o.seeds.empty()) {
    c.seeds = o.seeds;
  }
  if (o.fidelity) c.fidelity = *o.fidelity;
  if (o.particles_across) c.particles_across = *o.particles_across;
  if (o.particles_along) c.particles_along = *o.particles_along;
  if (o.bed_sides) c.bed_sides = *o.bed_sides;

  if (c.materials.empty()) throw std::invalid_argument("no materials (--materials a,b)");
  if (c.porosities.empty()) throw std::invalid_argument("no porosities (--porosities 0.2,0.4)");
  if (c.velocities.empty()) throw std::invalid_argument("no velocities (--velocities 0.22,1.1)");
  if (c.sizes.empty()) throw std::invalid_argument("no sizes (--sizes 0.74-0.88)");
  if (c.seeds.empty()) throw std::invalid_argument("no seeds (--seeds 1,2)");
  (void)parse_fidelity(c.fidelity);
  if (c.name.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
    c.name = std::string("campaign-") + buf;
  }
  return c;
}

v1::MaterialRef material_ref(const std::string& name) {
  v1::MaterialRef ref;
  if (find_material(name)) {
    ref.set_name(name);
  } else {
    *ref.mutable_params() = service::material_to_proto(resolve_material(name, "--materials"));
  }
  return ref;
}

std::string regime_abbrev(const v1::Job& job) {
  if (job.state() == v1::JOB_STATE_FAILED || job.state() == v1::JOB_STATE_CANCELLED)
    return "FAILED";
  if (job.state() != v1::JOB_STATE_SUCCEEDED) return "...";
  return service::short_regime(job.result().regime());
}

bool finished(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

// Nesterenko's transition pressures beside the map: eq (1)'s E = E_ds / K read on the
// Mie-Grueneisen-consistent porous Hugoniot (theory.hpp, PorousModel).
constexpr PorousModel kCampaignPorousModel = PorousModel::kConsistent;

std::string pad(const std::string& s, std::size_t w) {
  return s.size() >= w ? s : s + std::string(w - s.size(), ' ');
}

void print_tables(std::ostream& out, const Campaign& c, const std::vector<MaterialParams>& mats,
                  const std::vector<CampaignJob>& jobs) {
  for (std::size_t m = 0; m < c.materials.size(); ++m) {
    for (std::size_t s = 0; s < c.sizes.size(); ++s) {
      out << "\n"
          << c.materials[m] << ", d = " << short_number(c.sizes[s].d_min) << "-"
          << short_number(c.sizes[s].d_max)
          << " um: regime and P_st (GPa) per cell; P_c1, P_c2 (GPa) analytic, on the "
          << porous_model_name(kCampaignPorousModel) << " porous Hugoniot\n";
      std::vector<std::vector<std::string>> rows;
      const std::string model = " (" + porous_model_name(kCampaignPorousModel) + ")";
      std::vector<std::string> header{"porosity", "P_c1" + model, "P_c2" + model};
      for (double v : c.velocities) header.push_back(short_number(v) + " km/s");
      rows.push_back(header);
      for (std::size_t p = 0; p < c.porosities.size(); ++p) {
        const Prediction pr = predict(mats[m], c.porosities[p], std::nan(""), kCampaignPorousModel);
        std::vector<std::string> row{short_number(c.porosities[p]), format_number(pr.p_c1 * 1e-9),
                                     format_number(pr.p_c2 * 1e-9)};
        for (std::size_t v = 0; v < c.velocities.size(); ++v) {
          std::string cell;
          std::vector<const CampaignJob*> in_cell;
          for (const auto& j : jobs) {
            if (j.material != m || j.size != s || j.porosity != p || j.velocity != v) continue;
            in_cell.push_back(&j);
          }
          if (in_cell.size() > 1) {
            // Several packings: the majority, its share, and the median P_st.
            const CellLabels cl = cell_labels(in_cell);
            std::vector<double> pst;
            for (const auto* j : in_cell)
              if (j->job.state() == v1::JOB_STATE_SUCCEEDED)
                pst.push_back(j->job.result().p_st_gpa());
            if (cl.runs > 0)
              cell = service::short_regime(service::regime_to_proto(cl.labels.majority)) + " " +
                     std::to_string(
                         static_cast<int>(std::lround(cl.labels.majority_share * cl.runs))) +
                     "/" + std::to_string(cl.runs) + " " + format_number(study::median(pst), 3);
            if (cl.failed > 0)
              cell += (cell.empty() ? "" : " ") + std::to_string(cl.failed) + " FAILED";
            if (cl.pending > 0) cell += (cell.empty() ? "" : " ") + std::string("...");
          } else {
            for (const auto* j : in_cell) {
              cell += regime_abbrev(j->job);
              if (j->job.state() == v1::JOB_STATE_SUCCEEDED)
                cell += " " + format_number(j->job.result().p_st_gpa(), 3);
            }
          }
          row.push_back(cell);
        }
        rows.push_back(row);
      }
      std::vector<std::size_t> width(header.size(), 0);
      for (const auto& r : rows)
        for (std::size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
      for (const auto& r : rows) {
        std::string line;
        for (std::size_t k = 0; k < r.size(); ++k)
          line += (k ? "  " : "") + pad(r[k], k + 1 < r.size() ? width[k] : 0);
        out << line << "\n";
      }
    }
  }
}

nlohmann::ordered_json campaign_json(const Campaign& c, const std::vector<MaterialParams>& mats,
                                     const std::vector<CampaignJob>& jobs) {
  nlohmann::ordered_json out;
  out["campaign"] = c.name;
  out["jobs"] = nlohmann::ordered_json::array();
  for (const auto& j : jobs) {
    nlohmann::ordered_json e;
    e["id"] = j.id;
    e["material"] = c.materials[j.material];
    e["porosity"] = c.porosities[j.porosity];
    e["velocity_km_s"] = c.velocities[j.velocity];
    e["d_min_um"] = c.sizes[j.size].d_min;
    e["d_max_um"] = c.sizes[j.size].d_max;
    e["seed"] = j.seed;
    e["state"] = state_text(j.job.state());
    if (j.job.state() == v1::JOB_STATE_SUCCEEDED) {
      e["regime"] = service::regime_label(j.job.result().regime());
      e["p_st_gpa"] = j.job.result().p_st_gpa();
      e["e_mkin_kj_kg"] = j.job.result().e_mkin_kj_kg();
    } else {
      e["regime"] = nullptr;
      e["p_st_gpa"] = nullptr;
      e["e_mkin_kj_kg"] = nullptr;
    }
    if (!j.job.error().empty()) e["error"] = j.job.error();
    out["jobs"].push_back(e);
  }
  // One entry per cell: the majority label and its share over the packings that succeeded.
  out["cells"] = nlohmann::ordered_json::array();
  for (std::size_t m = 0; m < c.materials.size(); ++m)
    for (std::size_t s = 0; s < c.sizes.size(); ++s)
      for (std::size_t p = 0; p < c.porosities.size(); ++p)
        for (std::size_t v = 0; v < c.velocities.size(); ++v) {
          std::vector<const CampaignJob*> in_cell;
          for (const auto& j : jobs)
            if (j.material == m && j.size == s && j.porosity == p && j.velocity == v)
              in_cell.push_back(&j);
          const CellLabels cl = cell_labels(in_cell);
          nlohmann::ordered_json e{{"material", c.materials[m]},
                                   {"porosity", c.porosities[p]},
                                   {"velocity_km_s", c.velocities[v]},
                                   {"d_min_um", c.sizes[s].d_min},
                                   {"d_max_um", c.sizes[s].d_max},
                                   {"runs", cl.runs},
                                   {"failed", cl.failed}};
          if (cl.runs > 0) {
            e["majority"] = service::regime_label(service::regime_to_proto(cl.labels.majority));
            e["majority_share"] = cl.labels.majority_share;
            nlohmann::ordered_json probs = nlohmann::ordered_json::object();
            for (const auto& [r, pr] : cl.labels.probabilities)
              probs[service::regime_label(service::regime_to_proto(r))] = pr;
            e["label_probabilities"] = probs;
          } else {
            e["majority"] = nullptr;
            e["majority_share"] = nullptr;
          }
          out["cells"].push_back(e);
        }
  out["predict"] = nlohmann::ordered_json::array();
  for (std::size_t m = 0; m < c.materials.size(); ++m) {
    for (double phi : c.porosities) {
      const Prediction pr = predict(mats[m], phi, std::nan(""), kCampaignPorousModel);
      out["predict"].push_back(
          nlohmann::ordered_json{{"material", c.materials[m]},
                                 {"porosity", phi},
                                 {"porous_model", porous_model_name(pr.porous_model)},
                                 {"p_c1_gpa", pr.p_c1 * 1e-9},
                                 {"p_c2_gpa", pr.p_c2 * 1e-9}});
    }
  }
  return out;
}

int finish_campaign(const CampaignOptions& o, const Campaign& c,
                    const std::vector<MaterialParams>& mats, const std::vector<CampaignJob>& jobs);

int campaign_command(const CampaignOptions& o) {
  const Campaign c = load_campaign(o);
  std::vector<MaterialParams> mats;
  for (const auto& m : c.materials) mats.push_back(resolve_material(m, "--materials"));

  // Build and check every spec before anything is submitted.
  std::vector<CampaignJob> jobs;
  std::vector<v1::JobSpec> specs;
  for (std::size_t m = 0; m < c.materials.size(); ++m)
    for (std::size_t p = 0; p < c.porosities.size(); ++p)
      for (std::size_t v = 0; v < c.velocities.size(); ++v)
        for (std::size_t s = 0; s < c.sizes.size(); ++s)
          for (std::uint64_t seed : c.seeds) {
            v1::JobSpec spec;
            v1::PowderJob& bed = *spec.mutable_powder();
            *bed.mutable_material() = material_ref(c.materials[m]);
            bed.set_porosity(c.porosities[p]);
            bed.set_velocity_km_s(c.velocities[v]);
            auto* size = bed.add_sizes();
            size->set_d_min_um(c.sizes[s].d_min);
            size->set_d_max_um(c.sizes[s].d_max);
            bed.set_seed(seed);
            bed.set_fidelity(parse_fidelity(c.fidelity));
            if (c.particles_across > 0) bed.set_particles_across(c.particles_across);
            if (c.particles_along > 0) bed.set_particles_along(c.particles_along);
            if (c.bed_sides == "cut") bed.set_bed_sides(v1::BED_SIDES_CUT);
            auto& labels = *spec.mutable_labels();
            labels["campaign"] = c.name;
            labels["material"] = c.materials[m];
            labels["porosity"] = short_number(c.porosities[p]);
            labels["velocity"] = short_number(c.velocities[v]);
            service::validate_spec(spec);
            specs.push_back(spec);
            CampaignJob j;
            j.material = m;
            j.porosity = p;
            j.velocity = v;
            j.size = s;
            j.seed = seed;
            jobs.push_back(j);
          }

  const bool json = o.output == "json";
  if (o.local) {
    // In this process, --parallel runs at a time; recorded only with --db.
    if (!o.conn.server.empty() || o.no_wait)
      throw std::invalid_argument(
          "--local runs in this process: it takes no --server or --no-wait");
    std::cerr << "mesoshock: campaign " << c.name << ": " << jobs.size()
              << " runs in this process\n";
    LocalExecutor exec(o.parallel, isatty(STDERR_FILENO) || !json, o.db);
    const std::vector<v1::Job> done = exec.run(specs);
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      jobs[k].job = done[k];
      jobs[k].id = done[k].id();
    }
    return finish_campaign(o, c, mats, jobs);
  }
  if (!o.db.empty())
    throw std::invalid_argument(
        "--db records the runs of a --local campaign: give --local with it");
  auto conn = connect(o.conn);
  for (std::size_t k = 0; k < specs.size(); ++k) {
    v1::SubmitJobRequest req;
    *req.mutable_spec() = service::flat_spec(specs[k]);  // the form every server reads
    auto ctx = conn->context();
    conn->check(conn->stub().SubmitJob(ctx.get(), req, &jobs[k].job), "submit");
    jobs[k].id = jobs[k].job.id();
  }
  std::cerr << "mesoshock: campaign " << c.name << ": " << jobs.size() << " jobs submitted\n";
  if (o.no_wait) {
    if (json) {
      std::cout << campaign_json(c, mats, jobs).dump() << "\n";
    } else {
      for (const auto& j : jobs) std::cout << j.id << "\n";
    }
    return kExitOk;
  }

  const bool tty = isatty(STDERR_FILENO);
  auto last_line = std::chrono::steady_clock::now();
  bool bar_shown = false;
  while (true) {
    std::size_t done = 0, running = 0, failed = 0;
    for (auto& j : jobs) {
      if (!finished(j.job.state())) j.job = get_job(*conn, j.id);
      if (finished(j.job.state())) ++done;
      if (j.job.state() == v1::JOB_STATE_RUNNING) ++running;
      if (j.job.state() == v1::JOB_STATE_FAILED || j.job.state() == v1::JOB_STATE_CANCELLED)
        ++failed;
    }
    std::ostringstream line;
    line << "campaign " << c.name << ": " << done << "/" << jobs.size() << " done, " << running
         << " running, " << failed << " failed";
    const bool all_done = done == jobs.size();
    if (tty) {
      std::cerr << "\r\033[K" << line.str() << std::flush;
      bar_shown = true;
    } else if (all_done ||
               std::chrono::steady_clock::now() - last_line >= std::chrono::seconds(10)) {
      last_line = std::chrono::steady_clock::now();
      std::cerr << line.str() << "\n" << std::flush;
    }
    if (all_done) break;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  if (bar_shown) std::cerr << "\n";
  return finish_campaign(o, c, mats, jobs);
}

// The tables or the JSON of a finished campaign, and its exit code.
int finish_campaign(const CampaignOptions& o, const Campaign& c,
                    const std::vector<MaterialParams>& mats, const std::vector<CampaignJob>& jobs) {
  const bool json = o.output == "json";
  bool any_failed = false;
  for (const auto& j : jobs) any_failed |= j.job.state() != v1::JOB_STATE_SUCCEEDED;
  if (json) {
    std::cout << campaign_json(c, mats, jobs).dump() << "\n";
  } else {
    print_tables(std::cout, c, mats, jobs);
    for (const auto& j : jobs)
      if (j.job.state() != v1::JOB_STATE_SUCCEEDED)
        std::cout << "job " << j.id << " " << state_text(j.job.state())
                  << (j.job.error().empty() ? "" : ": " + j.job.error()) << "\n";
  }
  return any_failed ? kExitJobFailed : kExitOk;
}

}  // namespace

void add_campaign_command(CLI::App& app, CliContext& ctx) {
  auto o = std::make_shared<CampaignOptions>();
  auto* sub = app.add_subcommand(
      "campaign",
      "submit a grid of powder jobs (materials x porosities x velocities x sizes x seeds) to the "
      "server, wait for them and print the regime map with P_c1, P_c2 and P_st");
  sub->add_option("file", o->file,
                  "campaign file (JSON: name, materials, porosities, velocities_km_s, sizes_um, "
                  "seeds, fidelity, particles_across, particles_along, bed_sides); flags "
                  "override it")
      ->check(CLI::ExistingFile);
  sub->add_option("--materials", o->materials, "materials (library names or files), a,b")
      ->delimiter(',');
  sub->add_option("--porosities", o->porosities, "porosities, e.g. 0.2,0.4")->delimiter(',');
  sub->add_option("--velocities", o->velocities, "piston velocities, km/s, e.g. 0.22,0.75,1.1")
      ->delimiter(',');
  sub->add_option("--sizes", o->sizes, "size ranges DMIN-DMAX in um, e.g. 0.74-0.88,2.22-2.64")
      ->delimiter(',');
  sub->add_option("--seeds", o->seeds,
                  "packings per cell: N runs seeds 1..N, a list a,b names them (default 1); "
                  "with several, each cell shows its majority label and share")
      ->delimiter(',');
  sub->add_option("--fidelity", o->fidelity, "fast, standard (default) or fine")
      ->check(CLI::IsMember({"fast", "standard", "fine"}));
  sub->add_option("--particles-across", o->particles_across, "particles across the bed");
  sub->add_option("--particles-along", o->particles_along, "particles along the shock");
  sub->add_option("--bed-sides", o->bed_sides, "the beds' side edges: walls (default) or cut")
      ->check(CLI::IsMember({"walls", "cut"}));
  sub->add_option("--name", o->name, "campaign label (default campaign-<UTC timestamp>)");
  add_connection_flags(sub, o->conn);
  sub->add_flag("--no-wait", o->no_wait, "submit and print the job ids, do not wait");
  sub->add_flag("--local", o->local,
                "run the grid in this process instead of on a server (not recorded unless --db)");
  sub->add_option("--parallel", o->parallel, "with --local: runs at once (default 1)");
  sub->add_option("--db", o->db,
                  "with --local: record each run in this job database and answer a run stored "
                  "there from it");
  add_output_flag(sub, o->output);
  sub->callback([o, &ctx] { run_guarded(ctx, [&] { return campaign_command(*o); }); });
}

}  // namespace mesoshock::cli
