// The regime map (study.hpp): a porosity x velocity grid of ensembles, and its transition
// points, from a transition study at each porosity of the grid (the finder) or from the grid's
// crossings alone.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

#include "spec.hpp"
#include "study.hpp"
#include "study_internal.hpp"

namespace mesoshock::service {
namespace {

// One porosity's transition study: its options, the runs it has read (the grid's at that
// porosity first) and its latest plan.
struct PorosityFinder {
  double porosity = 0;
  study::TransitionOptions options;
  std::vector<study::StudyRun> runs;
  int grid_runs = 0;
  std::vector<RegimeMapTransition> crossings;  // the grid's, at this porosity
  study::TransitionPlan plan;
};

// The grid velocities either side of the grid's crossings of the boundary's threshold(s) (a
// merged quasistatic -> dynamic boundary spans both); 0, 0 when the grid shows none.
std::pair<double, double> grid_bracket(const std::vector<RegimeMapTransition>& crossings,
                                       Regime from, Regime to) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& c : crossings) {
    const bool first = c.from == Regime::kQuasistatic && from == Regime::kQuasistatic;
    const bool second = c.to == Regime::kDynamic && to == Regime::kDynamic;
    if (!first && !second) continue;
    lo = std::min(lo, c.low_km_s);
    hi = std::max(hi, c.high_km_s);
  }
  return std::isfinite(lo) ? std::pair{lo, hi} : std::pair{0.0, 0.0};
}

v1::StudyBoundary map_boundary(const study::TransitionBoundary& b, const PorosityFinder& p,
                               v1::Fidelity f) {
  v1::StudyBoundary out = boundary_to_proto(b, f);
  // The finder counts the grid's runs in its budget; the map's budget is beyond them.
  const std::string spent = "the run budget (" + std::to_string(p.options.max_runs) + ") is spent";
  if (const auto at = out.note().find(spent); at != std::string::npos)
    out.mutable_note()->replace(
        at, spent.size(),
        "the run budget (" + std::to_string(p.options.max_runs - p.grid_runs) +
            " beyond the grid's " + std::to_string(p.grid_runs) + " runs) is spent");
  out.set_porosity(p.porosity);
  out.set_runs(static_cast<int>(p.runs.size()));
  const auto [lo, hi] = grid_bracket(p.crossings, b.from, b.to);
  out.set_grid_low_km_s(lo);
  out.set_grid_high_km_s(hi);
  if (!b.found) return out;
  // Where the interval is not inside the grid velocities around the grid's crossing, why.
  std::string why;
  const double width = b.high_km_s - b.low_km_s;
  if (lo == 0)
    why = "the grid shows no crossing of this threshold";
  else if ((b.low_km_s < lo || b.high_km_s > hi) &&
           std::min(b.velocity_km_s - lo, hi - b.velocity_km_s) <= width)
    why = "the interval reaches past the grid velocity " +
          format_number(b.low_km_s < lo ? lo : hi) +
          " km/s around the grid's crossing: u* is within the interval's width of it";
  else if (b.low_km_s < lo || b.high_km_s > hi)
    why = "the 90% interval is wider than the grid velocities around the grid's crossing";
  if (!why.empty()) out.set_note(out.note().empty() ? why : out.note() + "; " + why);
  return out;
}

}  // namespace

bool finder_transitions(const v1::StudySpec& spec) {
  return spec.kind() == v1::STUDY_KIND_MAP &&
         spec.map_transitions() == v1::STUDY_MAP_TRANSITIONS_FINDER;
}

bool finder_transitions(const v1::StudySpec& spec, const v1::StudyResult& r) {
  // A map stored unspecified before the field existed, resumed since: its result says.
  return finder_transitions(spec) ||
         (spec.kind() == v1::STUDY_KIND_MAP &&
          spec.map_transitions() == v1::STUDY_MAP_TRANSITIONS_UNSPECIFIED &&
          !r.map_boundaries().empty());
}

void run_map_study(const v1::StudySpec& s, StudyExecutor& exec, v1::StudyResult& result,
                   const std::function<void()>& check_cancel, const std::function<void()>& report) {
  const v1::Fidelity f = static_cast<v1::Fidelity>(s.fidelities(0));
  for (double phi : s.porosities())
    *result.add_nesterenko_by_porosity() = nesterenko_criterion(s, phi);
  std::vector<v1::JobSpec> specs;
  for (double phi : s.porosities())
    for (double v : s.velocities_km_s())
      for (int seed = 1; seed <= s.seeds(); ++seed)
        specs.push_back(study_child_spec(s, phi, v, static_cast<std::uint64_t>(seed), f));
  check_cancel();
  const auto grid = exec.run(specs);
  const std::size_t k = static_cast<std::size_t>(s.seeds());
  for (std::size_t c = 0; c * k < grid.size(); ++c)
    *result.add_ensembles() =
        summarise_ensemble(std::vector<v1::Job>(grid.begin() + c * k, grid.begin() + (c + 1) * k));
  const int grid_runs = static_cast<int>(grid.size());
  result.set_runs(grid_runs);
  report();
  if (!finder_transitions(s)) return;

  // A transition study at each porosity, all in one batch a round (each plan reads only its
  // own porosity's runs, so the batches do not change the answer). Each starts from the grid's
  // runs at its porosity, which it never asks again, and is bracketed by the grid velocities
  // around the grid's crossings there: a user reads the map's transition as the refinement of
  // the label change the grid shows, and the bracket's ends are grid runs already, so only
  // their middle is new. Nesterenko's bracket (the finder's default) serves where the grid
  // shows no crossing at a porosity.
  const std::vector<RegimeMapTransition> crossings = map_transitions(regime_map_data(s, result));
  const std::size_t per_porosity = s.velocities_km_s().size() * k;
  std::vector<PorosityFinder> ps(static_cast<std::size_t>(s.porosities_size()));
  for (std::size_t i = 0; i < ps.size(); ++i) {
    PorosityFinder& p = ps[i];
    p.porosity = s.porosities(static_cast<int>(i));
    for (std::size_t j = i * per_porosity; j < (i + 1) * per_porosity; ++j)
      p.runs.push_back(study_run_of(grid[j]));
    p.grid_runs = static_cast<int>(p.runs.size());
    double lo = 0, hi = 0;
    for (const auto& c : crossings)
      if (c.porosity == p.porosity) {
        p.crossings.push_back(c);
        lo = lo == 0 ? c.low_km_s : std::min(lo, c.low_km_s);
        hi = std::max(hi, c.high_km_s);
      }
    p.options = transition_options(s, result.nesterenko_by_porosity(static_cast<int>(i)), lo, hi);
    p.options.max_runs = s.max_runs() + p.grid_runs;  // the budget is beyond the grid's runs
  }
  while (true) {
    check_cancel();
    specs.clear();
    std::vector<std::size_t> owner;
    result.clear_map_boundaries();
    int extra = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      PorosityFinder& p = ps[i];
      if (!p.plan.finished) {
        p.plan = study::plan_transition(p.options, p.runs);
        for (const auto& q : p.plan.next) {
          specs.push_back(study_child_spec(s, p.porosity, q.velocity_km_s, q.seed, f));
          owner.push_back(i);
        }
      }
      for (const auto& b : p.plan.boundaries) *result.add_map_boundaries() = map_boundary(b, p, f);
      extra += static_cast<int>(p.runs.size()) - p.grid_runs;
    }
    result.set_runs(grid_runs + extra);
    report();
    if (specs.empty()) return;
    const auto jobs = exec.run(specs);
    require_succeeded(jobs);
    for (std::size_t j = 0; j < jobs.size(); ++j)
      ps[owner[j]].runs.push_back(study_run_of(jobs[j]));
  }
}

std::vector<RegimeMapTransition> map_transitions(const RegimeMapData& d) {
  // Between neighbouring velocities of one porosity whose median ratios lie on either side of
  // a threshold: u* where log ratio, interpolated linearly in log u, meets it; the interval is
  // the two velocities (the grid resolves no more); P_st interpolated alike.
  std::vector<RegimeMapTransition> out;
  const RegimeThresholds t;
  const std::size_t nv = d.velocities_km_s.size();
  for (std::size_t i = 0; i < d.porosities.size(); ++i)
    for (std::size_t k = 0; k + 1 < nv; ++k) {
      const std::size_t a = i * nv + k, b = a + 1;
      if (b >= d.cells.size()) break;
      const RegimeMapCell &lo = d.cells[a], &hi = d.cells[b];
      if (!(lo.ratio_median > 0) || !(hi.ratio_median > 0)) continue;
      for (auto [th, from, to] :
           {std::tuple{t.quasistatic_below, Regime::kQuasistatic,
                       Regime::kQuasistaticDynamicLocally},
            std::tuple{t.dynamic_from, Regime::kQuasistaticDynamicLocally, Regime::kDynamic}}) {
        if (!(lo.ratio_median < th && hi.ratio_median >= th)) continue;
        const double f =
            std::log(th / lo.ratio_median) / std::log(hi.ratio_median / lo.ratio_median);
        const double xu =
            std::log(lo.velocity_km_s) + f * std::log(hi.velocity_km_s / lo.velocity_km_s);
        RegimeMapTransition tr;
        tr.porosity = d.porosities[i];
        tr.from = from;
        tr.to = to;
        tr.velocity_km_s = std::exp(xu);
        tr.low_km_s = lo.velocity_km_s;
        tr.high_km_s = hi.velocity_km_s;
        if (lo.p_st_gpa_median > 0 && hi.p_st_gpa_median > 0)
          tr.p_st_gpa = std::exp(std::log(lo.p_st_gpa_median) +
                                 f * std::log(hi.p_st_gpa_median / lo.p_st_gpa_median));
        out.push_back(tr);
      }
    }
  return out;
}

RegimeMapData regime_map_data(const v1::StudySpec& spec, const v1::StudyResult& r) {
  RegimeMapData d;
  // A study from a server comes with its base in the flat form.
  const v1::JobSpec upgraded = upgraded_spec(spec.base());
  const v1::PowderJob& base = upgraded.powder();
  const auto& m = base.material();
  d.material = m.has_params() ? m.params().name() : m.name();
  if (!base.sizes().empty()) {
    d.d_min_um = base.sizes(0).d_min_um();
    d.d_max_um = base.sizes(0).d_max_um();
  }
  d.fidelity = fidelity_key(
      spec.fidelities().empty() ? base.fidelity() : static_cast<v1::Fidelity>(spec.fidelities(0)));
  d.porosities.assign(spec.porosities().begin(), spec.porosities().end());
  d.velocities_km_s.assign(spec.velocities_km_s().begin(), spec.velocities_km_s().end());
  for (const auto& e : r.ensembles()) {
    RegimeMapCell c;
    c.porosity = e.porosity();
    c.velocity_km_s = e.velocity_km_s();
    c.runs = e.runs();
    c.majority = engine_regime(e.majority());
    c.majority_share = e.majority_share();
    if (auto it = e.quantities().find("e_mkin_over_e_ds"); it != e.quantities().end())
      c.ratio_median = it->second.median();
    if (auto it = e.quantities().find("p_st_gpa"); it != e.quantities().end())
      c.p_st_gpa_median = it->second.median();
    d.cells.push_back(c);
  }
  for (std::size_t i = 0;
       i < d.porosities.size() && i < static_cast<std::size_t>(r.nesterenko_by_porosity_size());
       ++i) {
    const auto& n = r.nesterenko_by_porosity(static_cast<int>(i));
    d.nesterenko.push_back(
        {d.porosities[i], n.p_c1_gpa(), n.p_c2_gpa(), n.u_c1_km_s(), n.u_c2_km_s()});
  }
  // Nesterenko's curves over the grid's porosity range, finely enough to draw (24 intervals).
  if (d.porosities.size() >= 2) {
    const double lo = *std::min_element(d.porosities.begin(), d.porosities.end());
    const double hi = *std::max_element(d.porosities.begin(), d.porosities.end());
    for (int k = 0; k <= 24; ++k) {
      const double phi = lo + (hi - lo) * k / 24.0;
      const v1::NesterenkoCriterion n = nesterenko_criterion(spec, phi);
      d.nesterenko_curve.push_back({phi, n.p_c1_gpa(), n.p_c2_gpa(), n.u_c1_km_s(), n.u_c2_km_s()});
    }
  }
  if (finder_transitions(spec, r)) {
    for (const auto& b : r.map_boundaries())
      if (b.found())
        d.transitions.push_back({b.porosity(), engine_regime(b.from()), engine_regime(b.to()),
                                 b.velocity_km_s(), b.low_km_s(), b.high_km_s(), b.p_st_gpa()});
  } else {
    d.transitions = map_transitions(d);
  }
  return d;
}

}  // namespace mesoshock::service
