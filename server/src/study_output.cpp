// A study's result as the CLI prints it: JSON with the keys docs/studies.md lists, and tables.
#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "spec.hpp"
#include "study.hpp"

namespace mesoshock::service {
namespace {

using Json = nlohmann::ordered_json;

Json ensemble_json(const v1::EnsembleSummary& e) {
  Json j;
  j["runs"] = e.runs();
  j["majority"] = regime_key(e.majority());
  j["majority_share"] = e.majority_share();
  j["label_probabilities"] = Json::object();
  for (v1::Regime r :
       {v1::REGIME_QUASISTATIC, v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY, v1::REGIME_DYNAMIC}) {
    auto it = e.label_probabilities().find(regime_key(r));
    j["label_probabilities"][regime_key(r)] =
        it == e.label_probabilities().end() ? 0.0 : it->second;
  }
  j["quantities"] = Json::object();
  // In a fixed order (the protobuf map has none).
  for (const char* name :
       {"e_mkin_kj_kg", "e_mkin_over_e_ds", "p_st_gpa", "p_cal_gpa", "rho_final_g_cc",
        "e_int_kj_kg", "e_d_kj_kg", "shock_width_over_d", "achieved_porosity", "us_km_s"}) {
    auto it = e.quantities().find(name);
    if (it == e.quantities().end()) continue;
    const auto& q = it->second;
    j["quantities"][name] = {{"median", q.median()},
                             {"p25", q.p25()},
                             {"p75", q.p75()},
                             {"low", q.low()},
                             {"high", q.high()}};
  }
  j["fidelity"] = fidelity_key(e.fidelity());
  j["porosity"] = e.porosity();
  j["velocity_km_s"] = e.velocity_km_s();
  j["nearest_threshold"] = e.nearest_threshold();
  j["median_over_threshold"] = e.median_over_threshold();
  return j;
}

Json nesterenko_json(const v1::NesterenkoCriterion& n) {
  return {{"p_c1_gpa", n.p_c1_gpa()},
          {"p_c2_gpa", n.p_c2_gpa()},
          {"u_c1_km_s", n.u_c1_km_s()},
          {"u_c2_km_s", n.u_c2_km_s()}};
}

std::string num(double v, int digits = 4) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

void ensemble_table(std::ostream& out, const v1::EnsembleSummary& e) {
  out << "fidelity " << fidelity_key(e.fidelity()) << ", porosity " << num(e.porosity()) << ", "
      << num(e.velocity_km_s()) << " km/s: " << e.runs() << " runs, majority "
      << regime_key(e.majority()) << " (" << num(100 * e.majority_share(), 3) << "% of packings)";
  if (e.nearest_threshold() > 0)
    out << ", median E_mkin/E_ds " << num(e.median_over_threshold(), 3) << " x the threshold "
        << num(e.nearest_threshold(), 2);
  out << "\n  labels:";
  for (v1::Regime r :
       {v1::REGIME_QUASISTATIC, v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY, v1::REGIME_DYNAMIC}) {
    auto it = e.label_probabilities().find(regime_key(r));
    out << " " << short_regime(r) << " "
        << num(it == e.label_probabilities().end() ? 0 : it->second, 3);
  }
  out << "\n";
  char line[160];
  std::snprintf(line, sizeof line, "  %-20s %10s %10s %10s %10s %10s\n", "quantity", "median",
                "p25", "p75", "90% low", "90% high");
  out << line;
  for (const auto& [name, q] :
       std::map<std::string, v1::StudyQuantity>(e.quantities().begin(), e.quantities().end())) {
    std::snprintf(line, sizeof line, "  %-20s %10s %10s %10s %10s %10s\n", name.c_str(),
                  num(q.median()).c_str(), num(q.p25()).c_str(), num(q.p75()).c_str(),
                  num(q.low()).c_str(), num(q.high()).c_str());
    out << line;
  }
}

// The mesh axis: for each boundary found at more than one fidelity, u* at each and how far it
// moves, (max - min) / min.
Json mesh_shift_json(const v1::StudyResult& r) {
  std::map<std::string, std::vector<const v1::StudyBoundary*>> by;
  for (const auto& b : r.boundaries())
    if (b.found()) by[regime_key(b.from()) + "->" + regime_key(b.to())].push_back(&b);
  Json out = Json::array();
  for (const auto& [name, bs] : by) {
    if (bs.size() < 2) continue;
    double lo = bs[0]->velocity_km_s(), hi = lo;
    Json per = Json::object();
    for (const auto* b : bs) {
      lo = std::min(lo, b->velocity_km_s());
      hi = std::max(hi, b->velocity_km_s());
      per[fidelity_key(b->fidelity())] = b->velocity_km_s();
    }
    out.push_back({{"boundary", name}, {"velocity_km_s", per}, {"relative_shift", (hi - lo) / lo}});
  }
  return out;
}

// A map's transition points as boundaries: the finder's (all, found or not, with the grid
// velocities around each crossing) or the grid's crossings (found, the interval the two grid
// velocities).
// The keys of a boundary that a transition study and a map print alike; the packing interval
// is null where it is not known.
Json boundary_json(const v1::StudyBoundary& b) {
  const bool packing = b.packing_low_km_s() > 0;
  return {{"from", regime_key(b.from())},
          {"to", regime_key(b.to())},
          {"velocity_km_s", b.velocity_km_s()},
          {"low_km_s", b.low_km_s()},
          {"high_km_s", b.high_km_s()},
          {"packing_low_km_s", packing ? Json(b.packing_low_km_s()) : Json(nullptr)},
          {"packing_high_km_s", packing ? Json(b.packing_high_km_s()) : Json(nullptr)},
          {"p_st_gpa", b.p_st_gpa()},
          {"found", b.found()},
          {"converged", b.converged()}};
}

// "another packing LOW to HIGH" (km/s) where the packing interval is known, else empty.
std::string packing_text(const v1::StudyBoundary& b) {
  if (!(b.packing_low_km_s() > 0)) return "";
  return "another packing " + num(b.packing_low_km_s()) + " to " + num(b.packing_high_km_s());
}

std::vector<v1::StudyBoundary> map_points(const v1::StudySpec& spec, const v1::StudyResult& r) {
  if (finder_transitions(spec, r)) return {r.map_boundaries().begin(), r.map_boundaries().end()};
  std::vector<v1::StudyBoundary> out;
  for (const auto& t : regime_map_data(spec, r).transitions) {
    v1::StudyBoundary b;
    b.set_porosity(t.porosity);
    b.set_from(regime_to_proto(t.from));
    b.set_to(regime_to_proto(t.to));
    b.set_velocity_km_s(t.velocity_km_s);
    b.set_low_km_s(t.low_km_s);
    b.set_high_km_s(t.high_km_s);
    b.set_p_st_gpa(t.p_st_gpa);
    b.set_grid_low_km_s(t.low_km_s);
    b.set_grid_high_km_s(t.high_km_s);
    b.set_found(true);
    b.set_runs(2 * spec.seeds());
    b.set_note("the grid's crossing: the interval is the two grid velocities");
    out.push_back(b);
  }
  return out;
}

}  // namespace

nlohmann::ordered_json study_result_json(const v1::StudySpec& spec, const v1::StudyResult& r) {
  Json j;
  if (spec.kind() == v1::STUDY_KIND_ENSEMBLE) {
    if (!r.ensembles().empty()) j = ensemble_json(r.ensembles(0));
    j["runs"] = r.runs();
    if (r.ensembles_size() > 1) {
      j["by_fidelity"] = Json::array();
      for (const auto& e : r.ensembles()) j["by_fidelity"].push_back(ensemble_json(e));
    }
    j["nesterenko"] = nesterenko_json(r.nesterenko());
    return j;
  }
  if (spec.kind() == v1::STUDY_KIND_TRANSITION) {
    j["boundaries"] = Json::array();
    for (const auto& b : r.boundaries()) {
      Json t = boundary_json(b);
      t["fidelity"] = fidelity_key(b.fidelity());
      t["note"] = b.note();
      j["boundaries"].push_back(std::move(t));
    }
    j["runs"] = r.runs();
    j["nesterenko"] = nesterenko_json(r.nesterenko());
    if (const Json m = mesh_shift_json(r); !m.empty()) j["mesh"] = m;
    return j;
  }
  j["cells"] = Json::array();
  for (const auto& e : r.ensembles()) j["cells"].push_back(ensemble_json(e));
  j["runs"] = r.runs();
  j["nesterenko"] = Json::array();
  for (int i = 0; i < r.nesterenko_by_porosity_size() && i < spec.porosities_size(); ++i) {
    Json n = nesterenko_json(r.nesterenko_by_porosity(i));
    n["porosity"] = spec.porosities(i);
    j["nesterenko"].push_back(n);
  }
  j["transitions"] = Json::array();
  for (const auto& b : map_points(spec, r)) {
    Json t = {{"porosity", b.porosity()}};
    t.update(boundary_json(b));
    t["grid_low_km_s"] = b.grid_low_km_s();
    t["grid_high_km_s"] = b.grid_high_km_s();
    t["runs"] = b.runs();
    t["note"] = b.note();
    j["transitions"].push_back(std::move(t));
  }
  j["transitions_from"] = finder_transitions(spec, r) ? "finder" : "grid";
  return j;
}

std::string study_result_table(const v1::StudySpec& spec, const v1::StudyResult& r) {
  std::ostringstream out;
  const auto& n = r.nesterenko();
  if (spec.kind() == v1::STUDY_KIND_ENSEMBLE) {
    for (const auto& e : r.ensembles()) ensemble_table(out, e);
    out << "Nesterenko: P_c1 " << num(n.p_c1_gpa()) << " GPa (" << num(n.u_c1_km_s())
        << " km/s), P_c2 " << num(n.p_c2_gpa()) << " GPa (" << num(n.u_c2_km_s()) << " km/s)\n";
    return out.str();
  }
  if (spec.kind() == v1::STUDY_KIND_TRANSITION) {
    char line[200];
    std::snprintf(line, sizeof line, "%-9s %-36s %9s %9s %9s %19s %8s  %s\n", "fidelity",
                  "boundary", "u* km/s", "low", "high", "another packing", "P_st GPa", "");
    out << line;
    for (const auto& b : r.boundaries()) {
      const std::string name = short_regime(b.from()) + " -> " + short_regime(b.to());
      const std::string packing =
          b.found() && b.packing_low_km_s() > 0
              ? num(b.packing_low_km_s()) + " - " + num(b.packing_high_km_s())
              : "-";
      std::snprintf(line, sizeof line, "%-9s %-36s %9s %9s %9s %19s %8s  %s\n",
                    fidelity_key(b.fidelity()).c_str(), name.c_str(),
                    b.found() ? num(b.velocity_km_s()).c_str() : "-",
                    b.found() ? num(b.low_km_s()).c_str() : "-",
                    b.found() ? num(b.high_km_s()).c_str() : "-", packing.c_str(),
                    b.found() ? num(b.p_st_gpa(), 3).c_str() : "-",
                    b.converged() ? "converged" : b.note().c_str());
      out << line;
    }
    out << "low, high: the 90% interval of u* for the study's packings; another packing: where "
           "a packing not in the study crosses (90%)\n";
    for (const auto& m : mesh_shift_json(r))
      out << "mesh: " << m["boundary"].get<std::string>() << " u* moves by "
          << num(100 * m["relative_shift"].get<double>(), 3) << "% over the fidelities\n";
    out << r.runs() << " runs. Nesterenko: P_c1 " << num(n.p_c1_gpa()) << " GPa at "
        << num(n.u_c1_km_s()) << " km/s, P_c2 " << num(n.p_c2_gpa()) << " GPa at "
        << num(n.u_c2_km_s()) << " km/s\n";
    return out.str();
  }
  // Map: a porosity x velocity grid, each cell its majority and share.
  out << "majority label (share of " << spec.seeds()
      << " packings) per porosity x velocity; P_c1, P_c2 in GPa\n";
  out << "porosity    P_c1    P_c2";
  for (double v : spec.velocities_km_s()) {
    char b[32];
    std::snprintf(b, sizeof b, " %12s", (num(v) + " km/s").c_str());
    out << b;
  }
  out << "\n";
  for (int i = 0; i < spec.porosities_size(); ++i) {
    char b[64];
    const auto& nn = i < r.nesterenko_by_porosity_size() ? r.nesterenko_by_porosity(i) : n;
    std::snprintf(b, sizeof b, "%-8s %7s %7s", num(spec.porosities(i)).c_str(),
                  num(nn.p_c1_gpa(), 3).c_str(), num(nn.p_c2_gpa(), 3).c_str());
    out << b;
    for (int k = 0; k < spec.velocities_km_s_size(); ++k) {
      const int c = i * spec.velocities_km_s_size() + k;
      if (c >= r.ensembles_size()) break;
      const auto& e = r.ensembles(c);
      std::snprintf(b, sizeof b, " %12s",
                    (short_regime(e.majority()) + " " + num(e.majority_share(), 2)).c_str());
      out << b;
    }
    out << "\n";
  }
  const bool finder = finder_transitions(spec, r);
  for (const auto& b : map_points(spec, r)) {
    out << "porosity " << num(b.porosity()) << ": " << short_regime(b.from()) << " -> "
        << short_regime(b.to());
    if (!finder) {
      out << " near " << num(b.velocity_km_s()) << " km/s (between " << num(b.low_km_s()) << " and "
          << num(b.high_km_s()) << "), P_st " << num(b.p_st_gpa(), 3) << " GPa\n";
      continue;
    }
    if (b.found()) {
      out << " at " << num(b.velocity_km_s()) << " km/s (90%: " << num(b.low_km_s()) << " to "
          << num(b.high_km_s());
      if (b.grid_low_km_s() > 0)
        out << "; grid " << num(b.grid_low_km_s()) << " to " << num(b.grid_high_km_s());
      if (const std::string p = packing_text(b); !p.empty()) out << "; " << p;
      out << "), P_st " << num(b.p_st_gpa(), 3) << " GPa, " << b.runs() << " runs"
          << (b.converged() ? ", converged" : "");
      if (!b.note().empty()) out << (b.converged() ? "; " : ": ") << b.note();
    } else {
      out << " not found, " << b.runs() << " runs" << (b.note().empty() ? "" : ": " + b.note());
    }
    out << "\n";
  }
  out << r.runs() << " runs" << (finder ? " (the grid's and the finder's at each porosity)" : "")
      << "\n";
  return out.str();
}

}  // namespace mesoshock::service
