// Studies: checking a StudySpec, its child runs, and the loop that runs an ensemble, a
// transition or a map through a StudyExecutor (study.hpp).
#include "study.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

#include "mesoshock/study_statistics.hpp"
#include "mesoshock/theory.hpp"
#include "mesoshock/units.hpp"
#include "spec.hpp"
#include "study_internal.hpp"

namespace mesoshock::service {
namespace {

namespace env = envelope;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw SpecError(SpecError::Kind::kInvalid, field, field + " " + what);
}

v1::Fidelity effective_fidelity(v1::Fidelity f) {
  return f == v1::FIDELITY_UNSPECIFIED ? v1::FIDELITY_STANDARD : f;
}

// A result quantity of a run that an ensemble summarises: its name (the JobResult field) and
// how to read it.
struct Quantity {
  const char* name;
  double (*get)(const v1::JobResult&);
};
constexpr Quantity kQuantities[] = {
    {"e_mkin_kj_kg", [](const v1::JobResult& r) { return r.e_mkin_kj_kg(); }},
    {"e_mkin_over_e_ds", [](const v1::JobResult& r) { return r.e_mkin_over_e_ds(); }},
    {"p_st_gpa", [](const v1::JobResult& r) { return r.p_st_gpa(); }},
    {"p_cal_gpa", [](const v1::JobResult& r) { return r.p_cal_gpa(); }},
    {"rho_final_g_cc", [](const v1::JobResult& r) { return r.rho_final_g_cc(); }},
    {"e_int_kj_kg", [](const v1::JobResult& r) { return r.e_int_kj_kg(); }},
    {"e_d_kj_kg", [](const v1::JobResult& r) { return r.e_d_kj_kg(); }},
    {"shock_width_over_d", [](const v1::JobResult& r) { return r.shock_width_over_d(); }},
    {"achieved_porosity", [](const v1::JobResult& r) { return r.achieved_porosity(); }},
    {"us_km_s", [](const v1::JobResult& r) { return r.us_km_s(); }},
};

std::vector<v1::Fidelity> fidelities_of(const v1::StudySpec& s) {
  std::vector<v1::Fidelity> f;
  for (int v : s.fidelities()) f.push_back(static_cast<v1::Fidelity>(v));
  return f;
}

}  // namespace

Regime engine_regime(v1::Regime r) {
  switch (r) {
    case v1::REGIME_QUASISTATIC:
      return Regime::kQuasistatic;
    case v1::REGIME_QUASISTATIC_DYNAMIC_LOCALLY:
      return Regime::kQuasistaticDynamicLocally;
    default:
      return Regime::kDynamic;
  }
}

void require_succeeded(const std::vector<v1::Job>& jobs) {
  for (const auto& j : jobs)
    if (j.state() != v1::JOB_STATE_SUCCEEDED)
      throw std::runtime_error("run " + j.id() + " (velocity " +
                               format_number(j.spec().powder().velocity_km_s()) + " km/s, seed " +
                               std::to_string(j.spec().powder().seed()) + ") " +
                               (j.state() == v1::JOB_STATE_CANCELLED ? "was cancelled" : "failed") +
                               (j.error().empty() ? "" : ": " + j.error()));
}

v1::StudyBoundary boundary_to_proto(const study::TransitionBoundary& b, v1::Fidelity f) {
  v1::StudyBoundary out;
  out.set_from(regime_to_proto(b.from));
  out.set_to(regime_to_proto(b.to));
  out.set_velocity_km_s(b.velocity_km_s);
  out.set_low_km_s(b.low_km_s);
  out.set_high_km_s(b.high_km_s);
  out.set_packing_low_km_s(b.packing_low_km_s);
  out.set_packing_high_km_s(b.packing_high_km_s);
  out.set_p_st_gpa(b.p_st_gpa);
  out.set_found(b.found);
  out.set_converged(b.converged);
  out.set_note(b.note);
  out.set_fidelity(f);
  return out;
}

study::StudyRun study_run_of(const v1::Job& j) {
  study::StudyRun r;
  r.velocity_km_s = j.spec().powder().velocity_km_s();
  r.seed = j.spec().powder().seed();
  r.ratio = j.result().e_mkin_over_e_ds();
  r.p_st_gpa = j.result().p_st_gpa();
  r.regime = engine_regime(j.result().regime());
  return r;
}

study::TransitionOptions transition_options(const v1::StudySpec& s,
                                            const v1::NesterenkoCriterion& n, double low_km_s,
                                            double high_km_s) {
  study::TransitionOptions o;
  o.p_c1_gpa = n.p_c1_gpa();
  o.p_c2_gpa = n.p_c2_gpa();
  o.u_c1_km_s = n.u_c1_km_s();
  o.u_c2_km_s = n.u_c2_km_s();
  o.low_km_s = low_km_s;
  o.high_km_s = high_km_s;
  o.min_km_s = env::kVelocityMin;
  o.max_km_s = env::kVelocityMax;
  o.seeds_per_velocity = s.seeds();
  o.rel_width = s.rel_width();
  o.max_runs = s.max_runs();
  return o;
}

std::string regime_key(v1::Regime r) {
  return regime_label(r);  // one spelling with tables, JSON and SQL ("dynamic")
}

v1::StudySpec normalise_study(const v1::StudySpec& in) {
  v1::StudySpec s = in;
  if (s.kind() == v1::STUDY_KIND_UNSPECIFIED || !v1::StudyKind_IsValid(s.kind()))
    fail("kind", "must be STUDY_KIND_ENSEMBLE, STUDY_KIND_TRANSITION or STUDY_KIND_MAP (got " +
                     std::to_string(s.kind()) + ")");
  *s.mutable_base() = upgraded_spec(s.base());
  if (job_kind(s.base()) != JobKind::kPowder)
    fail("base", "must be a powder bed (no scene, no slab)");
  if (s.seeds() == 0) s.set_seeds(kStudyDefaultSeeds);
  if (s.seeds() < 1 || s.seeds() > kStudySeedsMax)
    fail("seeds", "must be in [1, " + std::to_string(kStudySeedsMax) + "] (got " +
                      std::to_string(s.seeds()) + ")");
  if (s.fidelities().empty()) s.add_fidelities(effective_fidelity(s.base().powder().fidelity()));
  for (int f : s.fidelities())
    if (!v1::Fidelity_IsValid(f) || f == v1::FIDELITY_UNSPECIFIED)
      fail("fidelities", "must be FIDELITY_FAST, FIDELITY_STANDARD or FIDELITY_FINE");
  if (s.kind() == v1::STUDY_KIND_MAP) {
    if (s.porosities().empty() || s.porosities_size() > kStudyGridMax)
      fail("porosities", "must list 1 to " + std::to_string(kStudyGridMax) + " porosities");
    if (s.velocities_km_s().empty() || s.velocities_km_s_size() > kStudyGridMax)
      fail("velocities_km_s", "must list 1 to " + std::to_string(kStudyGridMax) + " velocities");
    for (double p : s.porosities()) check_range(p, 0.01, env::kPorosityMax, "porosities");
    for (double v : s.velocities_km_s())
      check_range(v, env::kVelocityMin, env::kVelocityMax, "velocities_km_s");
    std::sort(s.mutable_porosities()->begin(), s.mutable_porosities()->end());
    std::sort(s.mutable_velocities_km_s()->begin(), s.mutable_velocities_km_s()->end());
    // A repeated point would repeat its runs' specs (velocities are run rounded to 0.1 m/s).
    for (int i = 1; i < s.porosities_size(); ++i)
      if (s.porosities(i) == s.porosities(i - 1))
        fail("porosities",
             "must not repeat a porosity (" + format_number(s.porosities(i)) + " is listed twice)");
    for (int i = 1; i < s.velocities_km_s_size(); ++i)
      if (study::round_velocity_km_s(s.velocities_km_s(i)) ==
          study::round_velocity_km_s(s.velocities_km_s(i - 1)))
        fail("velocities_km_s", "must not repeat a velocity to 0.1 m/s (" +
                                    format_number(s.velocities_km_s(i)) + " km/s is listed twice)");
    if (s.fidelities_size() > 1) fail("fidelities", "a map runs at one fidelity");
    if (!v1::StudyMapTransitions_IsValid(s.map_transitions()))
      fail("map_transitions", "must be STUDY_MAP_TRANSITIONS_FINDER or STUDY_MAP_TRANSITIONS_GRID");
    if (s.map_transitions() == v1::STUDY_MAP_TRANSITIONS_UNSPECIFIED)
      s.set_map_transitions(v1::STUDY_MAP_TRANSITIONS_FINDER);
    // Not part of what a map asks: the finder's bracket comes from the grid, and a grid map
    // has no finder.
    s.clear_low_km_s();
    s.clear_high_km_s();
    if (s.map_transitions() == v1::STUDY_MAP_TRANSITIONS_GRID) {
      s.clear_rel_width();
      s.clear_max_runs();
    }
  } else {
    check_range(s.base().powder().porosity(), 0.01, env::kPorosityMax, "porosity");
  }
  if (s.kind() == v1::STUDY_KIND_ENSEMBLE)
    check_range(s.base().powder().velocity_km_s(), env::kVelocityMin, env::kVelocityMax,
                "velocity_km_s");
  const bool finder =
      s.kind() == v1::STUDY_KIND_TRANSITION ||
      (s.kind() == v1::STUDY_KIND_MAP && s.map_transitions() == v1::STUDY_MAP_TRANSITIONS_FINDER);
  if (s.kind() != v1::STUDY_KIND_MAP) s.clear_map_transitions();
  if (finder) {
    if (s.rel_width() == 0) s.set_rel_width(0.05);
    if (s.max_runs() == 0) s.set_max_runs(48);
    check_range(s.rel_width(), 0.001, 1.0, "rel_width");
    if (s.max_runs() < 3 * s.seeds() || s.max_runs() > kStudyMaxRunsLimit)
      fail("max_runs", "must be in [3 x seeds = " + std::to_string(3 * s.seeds()) + ", " +
                           std::to_string(kStudyMaxRunsLimit) + "] (got " +
                           std::to_string(s.max_runs()) + ")");
    if (s.kind() == v1::STUDY_KIND_TRANSITION && (s.low_km_s() != 0 || s.high_km_s() != 0)) {
      check_range(s.low_km_s(), env::kVelocityMin, env::kVelocityMax, "low_km_s");
      check_range(s.high_km_s(), env::kVelocityMin, env::kVelocityMax, "high_km_s");
      if (!(s.high_km_s() > s.low_km_s())) fail("high_km_s", "must be above low_km_s");
    }
    const MaterialParams m = material_from_ref(s.base().powder().material(), "material");
    if (!m.has_strength())
      fail("material",
           std::string("must have strength (Y0 > 0): without it every run is dynamic") +
               (s.kind() == v1::STUDY_KIND_MAP
                    ? " (a map without the finder: map_transitions STUDY_MAP_TRANSITIONS_GRID, "
                      "mesoshock map --transitions grid)"
                    : ""));
  }
  // Every run's spec is checked before anything runs.
  const double phi =
      s.kind() == v1::STUDY_KIND_MAP ? s.porosities(0) : s.base().powder().porosity();
  const double v = s.kind() == v1::STUDY_KIND_MAP        ? s.velocities_km_s(0)
                   : s.kind() == v1::STUDY_KIND_ENSEMBLE ? s.base().powder().velocity_km_s()
                                                         : env::kVelocityMin * 10;
  for (v1::Fidelity f : fidelities_of(s)) validate_spec(study_child_spec(s, phi, v, 1, f));
  return s;
}

v1::JobSpec study_child_spec(const v1::StudySpec& spec, double porosity, double velocity_km_s,
                             std::uint64_t seed, v1::Fidelity fidelity) {
  v1::JobSpec c = upgraded_spec(spec.base());
  v1::PowderJob& p = *c.mutable_powder();
  p.set_porosity(porosity);
  p.set_velocity_km_s(study::round_velocity_km_s(velocity_km_s));
  p.set_seed(seed);
  p.set_fidelity(fidelity);
  if (!spec.name().empty()) (*c.mutable_labels())["study_name"] = spec.name();
  return c;
}

v1::NesterenkoCriterion nesterenko_criterion(const v1::StudySpec& spec, double porosity) {
  const MaterialParams m = material_from_ref(spec.base().powder().material(), "material");
  const Prediction p = predict(m, porosity, std::nan(""));
  v1::NesterenkoCriterion n;
  n.set_p_c1_gpa(units::pa_to_gpa(p.p_c1));
  n.set_p_c2_gpa(units::pa_to_gpa(p.p_c2));
  n.set_u_c1_km_s(units::m_s_to_km_s(transition_velocity(p.e_ds, 0.5)));
  n.set_u_c2_km_s(units::m_s_to_km_s(transition_velocity(p.e_ds, 0.25)));
  return n;
}

v1::EnsembleSummary summarise_ensemble(const std::vector<v1::Job>& jobs) {
  require_succeeded(jobs);
  if (jobs.empty()) throw std::runtime_error("an ensemble of no runs");
  v1::EnsembleSummary e;
  e.set_runs(static_cast<int>(jobs.size()));
  e.set_fidelity(effective_fidelity(jobs[0].spec().powder().fidelity()));
  e.set_porosity(jobs[0].spec().powder().porosity());
  e.set_velocity_km_s(jobs[0].spec().powder().velocity_km_s());
  std::vector<Regime> labels;
  std::vector<double> ratios;
  for (const auto& j : jobs) {
    labels.push_back(engine_regime(j.result().regime()));
    ratios.push_back(j.result().e_mkin_over_e_ds());
  }
  const study::LabelSummary ls = study::summarise_labels(labels, ratios);
  e.set_majority(regime_to_proto(ls.majority));
  e.set_majority_share(ls.majority_share);
  for (const auto& [r, p] : ls.probabilities)
    (*e.mutable_label_probabilities())[regime_key(regime_to_proto(r))] = p;
  for (const Quantity& q : kQuantities) {
    std::vector<double> v;
    for (const auto& j : jobs)
      if (std::isfinite(q.get(j.result()))) v.push_back(q.get(j.result()));
    if (v.empty()) continue;
    const study::QuantitySummary s = study::summarise(v);
    v1::StudyQuantity& out = (*e.mutable_quantities())[q.name];
    out.set_median(s.median);
    out.set_p25(s.p25);
    out.set_p75(s.p75);
    out.set_low(s.low);
    out.set_high(s.high);
  }
  if (auto it = e.quantities().find("e_mkin_over_e_ds");
      it != e.quantities().end() && it->second.median() > 0) {
    const study::ThresholdDistance d = study::threshold_distance(it->second.median());
    e.set_nearest_threshold(d.threshold);
    e.set_median_over_threshold(d.median_over_threshold);
  }
  return e;
}

v1::StudyResult run_study(const v1::StudySpec& in, StudyExecutor& exec,
                          const StudyProgress& progress) {
  const v1::StudySpec s = normalise_study(in);
  v1::StudyResult result;
  *result.mutable_nesterenko() = nesterenko_criterion(
      s, s.kind() == v1::STUDY_KIND_MAP ? s.porosities(0) : s.base().powder().porosity());
  auto check_cancel = [&] {
    if (exec.cancelled()) throw StudyCancelled("the study was cancelled");
  };
  auto report = [&] {
    if (progress) progress(result);
  };

  if (s.kind() == v1::STUDY_KIND_ENSEMBLE) {
    for (v1::Fidelity f : fidelities_of(s)) {
      check_cancel();
      std::vector<v1::JobSpec> specs;
      for (int seed = 1; seed <= s.seeds(); ++seed)
        specs.push_back(study_child_spec(s, s.base().powder().porosity(),
                                         s.base().powder().velocity_km_s(),
                                         static_cast<std::uint64_t>(seed), f));
      const auto jobs = exec.run(specs);
      *result.add_ensembles() = summarise_ensemble(jobs);
      result.set_runs(result.runs() + static_cast<int>(jobs.size()));
      report();
    }
    return result;
  }

  if (s.kind() == v1::STUDY_KIND_MAP) {
    run_map_study(s, exec, result, check_cancel, report);
    return result;
  }

  // Transition: the finder asks, the executor runs, at each fidelity in turn.
  const study::TransitionOptions o =
      transition_options(s, result.nesterenko(), s.low_km_s(), s.high_km_s());
  int runs_before = 0;
  for (v1::Fidelity f : fidelities_of(s)) {
    std::vector<study::StudyRun> runs;
    while (true) {
      check_cancel();
      const study::TransitionPlan plan = study::plan_transition(o, runs);
      // The current estimate replaces this fidelity's boundaries.
      auto* bs = result.mutable_boundaries();
      bs->erase(std::remove_if(bs->begin(), bs->end(),
                               [&](const v1::StudyBoundary& b) { return b.fidelity() == f; }),
                bs->end());
      for (const auto& b : plan.boundaries) *result.add_boundaries() = boundary_to_proto(b, f);
      result.set_runs(runs_before + static_cast<int>(runs.size()));
      report();
      if (plan.finished) break;
      std::vector<v1::JobSpec> specs;
      for (const auto& q : plan.next)
        specs.push_back(
            study_child_spec(s, s.base().powder().porosity(), q.velocity_km_s, q.seed, f));
      const auto jobs = exec.run(specs);
      require_succeeded(jobs);
      for (const auto& j : jobs) runs.push_back(study_run_of(j));
    }
    runs_before += static_cast<int>(runs.size());
  }
  return result;
}

}  // namespace mesoshock::service
