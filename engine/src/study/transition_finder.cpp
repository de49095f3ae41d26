// The transition finder (transition_finder.hpp): brackets each classifier threshold by the
// per-velocity median ratio, fits log ratio against log u over the bracketing runs, and places
// the next velocity where the crossing's predicted interval is narrowest.
#include "mesoshock/transition_finder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "line_fit.hpp"
#include "mesoshock/study_statistics.hpp"

namespace mesoshock::study {
namespace {

// Widening factor of a bracket that does not yet hold a crossing.
constexpr double kWiden = 1.5;
// Nesterenko's velocities widened by this into the default starting bracket: the classifier's
// thresholds were fitted to the paper's rows, whose boundaries lie near P_c1 and P_c2 (for
// ni-alloy-1 at porosity 0.4, fast: u* 0.505 and 0.700 km/s against 0.508 and 0.719).
constexpr double kStartWiden = 1.2;
// The slope's 90% half-width, relative to the slope, up to which a boundary may be called
// converged (tests/study/transition_finder_test.cpp's coverage tests).
constexpr double kSlopeRelHalfWidth = 0.25;
// Candidate velocities tried inside a bracket for the next run.
constexpr int kCandidates = 33;

[[noreturn]] void bad(const std::string& field, const std::string& range, double v) {
  throw std::invalid_argument(field + " must be " + range + " (got " + std::to_string(v) + ")");
}

struct Velocities {
  // Runs by rounded velocity, in increasing order.
  std::map<double, std::vector<const StudyRun*>> runs;
  std::map<double, double> median_ratio;
};

Velocities group(const std::vector<StudyRun>& runs) {
  Velocities g;
  for (const auto& r : runs)
    if (std::isfinite(r.ratio) && r.ratio > 0)
      g.runs[round_velocity_km_s(r.velocity_km_s)].push_back(&r);
  for (const auto& [v, rs] : g.runs) {
    std::vector<double> ratios;
    for (const auto* r : rs) ratios.push_back(r->ratio);
    g.median_ratio[v] = median(ratios);
  }
  return g;
}

// The first `count` seeds (from 1) not yet run at velocity v.
std::vector<RunRequest> new_seeds(const std::vector<StudyRun>& runs, double v, int count) {
  std::set<std::uint64_t> have;
  for (const auto& r : runs)
    if (round_velocity_km_s(r.velocity_km_s) == v) have.insert(r.seed);
  std::vector<RunRequest> out;
  for (std::uint64_t s = 1; static_cast<int>(out.size()) < count; ++s)
    if (!have.count(s)) out.push_back({v, s});
  return out;
}

// Seeds 1..count at v that are missing.
std::vector<RunRequest> missing_seeds(const std::vector<StudyRun>& runs, double v, int count) {
  std::vector<RunRequest> out;
  for (std::uint64_t s = 1; s <= static_cast<std::uint64_t>(count); ++s) {
    bool have = false;
    for (const auto& r : runs) have |= round_velocity_km_s(r.velocity_km_s) == v && r.seed == s;
    if (!have) out.push_back({v, s});
  }
  return out;
}

struct BoundaryWork {
  TransitionBoundary boundary;
  std::vector<RunRequest> next;
  bool at_envelope = false;  // cannot be bracketed inside the velocities allowed
};

BoundaryWork find_boundary(const TransitionOptions& o, const std::vector<StudyRun>& runs,
                           const Velocities& g, double threshold, Regime from, Regime to) {
  BoundaryWork w;
  TransitionBoundary& bd = w.boundary;
  bd.from = from;
  bd.to = to;
  bd.threshold = threshold;
  if (g.runs.empty()) {
    bd.note = "no runs";
    return w;
  }
  std::vector<double> below, above;
  for (const auto& [v, m] : g.median_ratio) (m < threshold ? below : above).push_back(v);
  if (above.empty() || below.empty()) {
    const bool up = above.empty();
    const double edge = up ? g.runs.rbegin()->first : g.runs.begin()->first;
    const double next = round_velocity_km_s(up ? std::min(edge * kWiden, o.max_km_s)
                                               : std::max(edge / kWiden, o.min_km_s));
    bd.note = std::string("the median ratio is ") + (up ? "below" : "above") + " the threshold " +
              std::to_string(threshold) + " at every velocity run";
    if (next == edge) {
      w.at_envelope = true;
      bd.note += ", up to the velocities allowed";
    } else {
      w.next = missing_seeds(runs, next, o.seeds_per_velocity);
    }
    return w;
  }
  // The crossing lies between the highest velocity below and the lowest above (the other way
  // round where the packings' scatter makes the medians non-monotonic: then between them too).
  const double v_lo = below.back(), v_hi = above.front();
  const double a = std::min(v_lo, v_hi), b = std::max(v_lo, v_hi);
  // The fit's window: the bracket and the nearest velocity outside it on either side if it is
  // within twice the bracket's width of it (in log u), and at least the nearer of the two when
  // neither is: the bracket alone is two velocities, which cannot show a curvature (the
  // parabola's check needs three). The limit lets the window close on the crossing as runs
  // land near it, so that a curved log ratio biases the line less and less.
  const double span = std::log(b / a);
  double win_lo = a, win_hi = b;
  const auto below_a = g.runs.find(a), above_b = std::next(g.runs.find(b));
  const double gap_lo =
      below_a != g.runs.begin() ? std::log(a / std::prev(below_a)->first) : INFINITY;
  const double gap_hi = above_b != g.runs.end() ? std::log(above_b->first / b) : INFINITY;
  if (gap_lo <= 2 * span) win_lo = std::prev(below_a)->first;
  if (gap_hi <= 2 * span) win_hi = above_b->first;
  if (win_lo == a && win_hi == b && std::isfinite(std::min(gap_lo, gap_hi))) {
    if (gap_lo <= gap_hi)
      win_lo = std::prev(below_a)->first;
    else
      win_hi = above_b->first;
  }
  std::vector<double> x, y, xp, yp;
  std::vector<int> seed;
  for (auto it = g.runs.find(win_lo); it != g.runs.end() && it->first <= win_hi; ++it)
    for (const auto* r : it->second) {
      x.push_back(std::log(it->first));
      y.push_back(std::log(r->ratio));
      seed.push_back(static_cast<int>(r->seed));
      if (r->p_st_gpa > 0) {
        xp.push_back(std::log(it->first));
        yp.push_back(std::log(r->p_st_gpa));
      }
    }
  const OffsetLineFit f = fit_line_with_offsets(x, y, seed);
  bd.found = true;
  const double y_t = std::log(threshold);
  double x_star = 0;
  bool curvature_unknown = false;
  double model_gap = 0, stat_half = 0;  // the parabola's gap and the line's own half-width
  if (!f.ok || !(f.b > 0)) {
    // Too few runs for a line with scatter, or the scatter hides the slope: the crossing is
    // known only to lie among the velocities run (the bracket of the medians is no interval:
    // with the runs close together it is narrow whatever the scatter).
    x_star = 0.5 * (std::log(a) + std::log(b));
    bd.low_km_s = g.runs.begin()->first;
    bd.high_km_s = g.runs.rbegin()->first;
    bd.note = "the fit has no increasing slope yet: the interval is the velocities run";
  } else {
    x_star = f.x0 + (y_t - f.a) / f.b;
    // Fieller's 90% interval of the crossing, with Student's t for the residual degrees of
    // freedom; its larger side stands for the line's own half-width below.
    double x_lo = std::log(g.runs.begin()->first), x_hi = std::log(g.runs.rbegin()->first);
    if (f.crossing_interval(y_t, student_t_90(f.dof()), &x_lo, &x_hi)) {
      stat_half = std::max(x_star - x_lo, x_hi - x_star);
    } else {
      bd.note = "the slope is not distinguished from zero yet: the interval is the velocities run";
    }
    // The straight line is a model: where three or more velocities allow it, the gap between
    // its crossing and a parabola's is added to the interval (a curved ratio shows there).
    // With two velocities a curvature cannot be seen, so the study goes on until it can.
    const double xq = quadratic_crossing_with_offsets(x, y, seed, f.x0, y_t, x_star);
    if (std::isfinite(xq) && std::abs(xq - x_star) < std::log(win_hi / win_lo)) {
      model_gap = std::abs(xq - x_star);
    } else {
      curvature_unknown = true;
    }
    const double widen = bd.note.empty() ? model_gap : 0;  // not past the velocities run
    bd.low_km_s = std::exp(x_lo - widen);
    bd.high_km_s = std::exp(x_hi + widen);
    // Another packing crosses where the line shifted by its own offset c does, x* - c / b. Its
    // offset is one more draw of the packings' spread s (K - 1 degrees of freedom), taken from
    // the mean of the K the study has: 90% of them within t s sqrt(1 + 1/K) / b, added in
    // quadrature to each side of the interval above.
    const int k = static_cast<int>(f.offsets.size());
    if (bd.note.empty() && k >= 2) {
      const double spread = student_t_90(k - 1) * f.offset_sd() * std::sqrt(1.0 + 1.0 / k) / f.b;
      const double lo_side = x_star - (x_lo - widen), hi_side = (x_hi + widen) - x_star;
      bd.packing_low_km_s = std::exp(x_star - std::hypot(lo_side, spread));
      bd.packing_high_km_s = std::exp(x_star + std::hypot(hi_side, spread));
    }
  }
  bd.velocity_km_s = std::exp(x_star);
  const LineFit fp = fit_line(xp, yp);
  if (fp.n > 0) bd.p_st_gpa = std::exp(fp.sxx > 0 ? fp.at(x_star) : fp.a);
  // A study that stops the first time its interval looks narrow favours fits whose scatter
  // happens to look small; only with the slope known to a fraction (its 90% half-width under a
  // quarter of it) is a boundary called converged, so that a narrow interval of an uncertain
  // slope is not reported as done.
  const bool slope_resolved =
      f.ok && f.b > 0 && student_t_90(f.dof()) * f.slope_se() <= kSlopeRelHalfWidth * f.b;
  bd.converged = bd.note.empty() && !curvature_unknown && slope_resolved &&
                 (bd.high_km_s - bd.low_km_s) / bd.velocity_km_s <= o.rel_width;
  if (bd.converged) return w;

  // Next: a velocity not yet run in the bracket (a run of a known packing at a new velocity
  // tells the slope; a new packing at a velocity run before only tells its own offset) whose
  // runs of the study's packings would make the crossing's interval narrowest, if the line
  // and its scatter stayed as fitted. Without a usable fit: the bracket's geometric middle.
  double best_x = 0.5 * (std::log(a) + std::log(b));
  if (bd.note.empty() && !curvature_unknown) {
    double best_sd = INFINITY;
    const int k = o.seeds_per_velocity;
    for (int i = 0; i <= kCandidates; ++i) {
      const double xc = i == kCandidates ? std::clamp(x_star, std::log(a), std::log(b))
                                         : std::log(a) + span * i / (kCandidates - 1.0);
      if (g.runs.count(round_velocity_km_s(std::exp(xc)))) continue;
      Eigen::MatrixXd m = f.xtx;
      for (const auto& q : new_seeds(runs, round_velocity_km_s(std::exp(xc)), k)) {
        const int s_q = static_cast<int>(q.seed);
        if (std::find(f.seeds.begin(), f.seeds.end(), s_q) == f.seeds.end()) continue;
        const Eigen::VectorXd r = f.row(xc, s_q);
        m += r * r.transpose();
      }
      const double sd = f.crossing_var(x_star, m);
      if (sd < best_sd) best_sd = sd, best_x = xc;
    }
  }
  if (model_gap > stat_half) {
    // The curvature dominates: runs at both ends of the interval close the window from both
    // sides, where runs at the crossing alone would leave far velocities in it.
    for (double xe : {x_star - model_gap - stat_half, x_star + model_gap + stat_half}) {
      const double v = round_velocity_km_s(std::exp(std::clamp(xe, std::log(a), std::log(b))));
      if (v == a || v == b || g.runs.count(v)) continue;
      for (const auto& r : new_seeds(runs, v, o.seeds_per_velocity)) w.next.push_back(r);
    }
    if (!w.next.empty()) return w;
  }
  w.next = new_seeds(runs, round_velocity_km_s(std::exp(best_x)), o.seeds_per_velocity);
  return w;
}

}  // namespace

double round_velocity_km_s(double v) {
  return std::round(v * 1e4) / 1e4;
}

void validate_transition_options(const TransitionOptions& o) {
  if (!(o.min_km_s > 0) || !(o.max_km_s > o.min_km_s))
    bad("velocity envelope", "0 < min < max", o.max_km_s);
  const bool user = o.low_km_s != 0 || o.high_km_s != 0;
  if (user) {
    if (!(o.low_km_s >= o.min_km_s && o.low_km_s <= o.max_km_s))
      bad("low_km_s", "in [" + std::to_string(o.min_km_s) + ", " + std::to_string(o.max_km_s) + "]",
          o.low_km_s);
    if (!(o.high_km_s > o.low_km_s && o.high_km_s <= o.max_km_s))
      bad("high_km_s", "in (low_km_s, " + std::to_string(o.max_km_s) + "]", o.high_km_s);
  } else if (!(o.u_c1_km_s > 0) || !(o.u_c2_km_s >= o.u_c1_km_s)) {
    bad("u_c1_km_s", "> 0 and at most u_c2_km_s (a material with strength)", o.u_c1_km_s);
  }
  if (!(o.seeds_per_velocity >= 1 && o.seeds_per_velocity <= 64))
    bad("seeds_per_velocity", "in [1, 64]", o.seeds_per_velocity);
  if (!(o.rel_width > 0 && o.rel_width <= 1)) bad("rel_width", "in (0, 1]", o.rel_width);
  if (!(o.max_runs >= 3 * o.seeds_per_velocity && o.max_runs <= 10000))
    bad("max_runs", "in [3 x seeds_per_velocity, 10000]", o.max_runs);
  if (!(o.thresholds.quasistatic_below > 0 &&
        o.thresholds.dynamic_from > o.thresholds.quasistatic_below))
    bad("thresholds", "0 < quasistatic_below < dynamic_from", o.thresholds.dynamic_from);
}

TransitionPlan plan_transition(const TransitionOptions& o, const std::vector<StudyRun>& given) {
  validate_transition_options(o);
  // In (velocity, seed) order, so that the plan does not depend on the order the runs are
  // listed in (a resumed study reads them back from a store in its own order).
  std::vector<StudyRun> runs = given;
  std::sort(runs.begin(), runs.end(), [](const StudyRun& a, const StudyRun& b) {
    return a.velocity_km_s != b.velocity_km_s ? a.velocity_km_s < b.velocity_km_s : a.seed < b.seed;
  });
  TransitionPlan plan;
  plan.runs = static_cast<int>(runs.size());
  const bool user = o.low_km_s != 0 || o.high_km_s != 0;
  const double lo = round_velocity_km_s(
      user ? o.low_km_s : std::clamp(o.u_c1_km_s / kStartWiden, o.min_km_s, o.max_km_s));
  const double hi = round_velocity_km_s(
      user ? o.high_km_s : std::clamp(o.u_c2_km_s * kStartWiden, o.min_km_s, o.max_km_s));
  // First the bracket's ends and its geometric middle, every seed.
  std::vector<RunRequest> start;
  for (double v : {lo, round_velocity_km_s(std::sqrt(lo * hi)), hi})
    for (const auto& r : missing_seeds(runs, v, o.seeds_per_velocity)) start.push_back(r);

  const Velocities g = group(runs);
  BoundaryWork b1 = find_boundary(o, runs, g, o.thresholds.quasistatic_below, Regime::kQuasistatic,
                                  Regime::kQuasistaticDynamicLocally);
  BoundaryWork b2 = find_boundary(o, runs, g, o.thresholds.dynamic_from,
                                  Regime::kQuasistaticDynamicLocally, Regime::kDynamic);
  // Two fitted intervals that overlap; one that is only the velocities run says nothing of
  // the band between the crossings.
  const bool overlap = b1.boundary.found && b2.boundary.found && b1.boundary.note.empty() &&
                       b2.boundary.note.empty() && b1.boundary.high_km_s >= b2.boundary.low_km_s;
  if (overlap) {
    TransitionBoundary m;
    m.from = Regime::kQuasistatic;
    m.to = Regime::kDynamic;
    m.threshold = std::sqrt(b1.boundary.threshold * b2.boundary.threshold);
    m.velocity_km_s = std::sqrt(b1.boundary.velocity_km_s * b2.boundary.velocity_km_s);
    m.low_km_s = std::min(b1.boundary.low_km_s, b2.boundary.low_km_s);
    m.high_km_s = std::max(b1.boundary.high_km_s, b2.boundary.high_km_s);
    if (b1.boundary.packing_low_km_s > 0 && b2.boundary.packing_low_km_s > 0) {
      m.packing_low_km_s = std::min(b1.boundary.packing_low_km_s, b2.boundary.packing_low_km_s);
      m.packing_high_km_s = std::max(b1.boundary.packing_high_km_s, b2.boundary.packing_high_km_s);
    }
    m.p_st_gpa = std::sqrt(b1.boundary.p_st_gpa * b2.boundary.p_st_gpa);
    m.found = true;
    m.converged = b1.boundary.converged && b2.boundary.converged;
    m.note = "the two crossings' intervals overlap: no locally dynamic band resolved";
    plan.boundaries.push_back(m);
  } else {
    plan.boundaries.push_back(b1.boundary);
    plan.boundaries.push_back(b2.boundary);
  }

  std::vector<RunRequest> wanted = start;
  if (wanted.empty()) {
    wanted = b1.next;
    for (const auto& r : b2.next) {
      bool dup = false;
      for (const auto& q : wanted) dup |= q.velocity_km_s == r.velocity_km_s && q.seed == r.seed;
      if (!dup) wanted.push_back(r);
    }
  }
  // Whole velocities only, inside the run budget.
  std::vector<RunRequest> next;
  for (std::size_t i = 0; i < wanted.size();) {
    std::size_t j = i;
    while (j < wanted.size() && wanted[j].velocity_km_s == wanted[i].velocity_km_s) ++j;
    if (plan.runs + static_cast<int>(next.size() + (j - i)) > o.max_runs) break;
    next.insert(next.end(), wanted.begin() + i, wanted.begin() + j);
    i = j;
  }
  if (next.empty()) {
    plan.finished = true;
    if (!wanted.empty())
      for (auto& bd : plan.boundaries)
        if (!bd.converged)
          bd.note += std::string(bd.note.empty() ? "" : "; ") + "the run budget (" +
                     std::to_string(o.max_runs) + ") is spent";
  }
  plan.next = std::move(next);
  return plan;
}

}  // namespace mesoshock::study
