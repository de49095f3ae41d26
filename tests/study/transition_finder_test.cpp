// The transition finder on synthetic classifiers with known boundaries (no engine): the ratio
// E_mkin/E_ds is a given function of the velocity times a seeded log-normal packing scatter.
#include "mesoshock/transition_finder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

namespace mesoshock::study {
namespace {

// The packings' scatter: a standard normal from (velocity, seed, salt) by Box-Muller on
// std::mt19937_64 (fixed by the standard), so each synthetic run is reproducible.
double packing_noise(double u, std::uint64_t seed, std::uint64_t salt) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(std::llround(u * 1e4)) * 1000003u + seed * 7919u +
                      salt * 104729u);
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

struct Synthetic {
  std::function<double(double)> log_ratio;  // the noiseless log ratio at u (km/s)
  double sigma = 0.08;                      // the scatter of log ratio from run to run
  // A packing's own offset of log ratio, the same at every velocity (a packing high at one
  // velocity is high at all, as the engine's are): its standard deviation over packings.
  double packing_sigma = 0;
  std::uint64_t salt = 1;
  double offset(std::uint64_t seed) const {
    return packing_sigma * packing_noise(0.0, seed, salt + 1000003u);
  }
  // u* of the study's packings (seeds 1-4, the ones every velocity runs): where the noiseless
  // log ratio plus their mean offset meets ln t, by bisection (the log ratio increases in u).
  double truth(double threshold) const {
    double mean_offset = 0;
    for (std::uint64_t k = 1; k <= 4; ++k) mean_offset += offset(k) / 4;
    double lo = 0.05, hi = 5.0;
    for (int i = 0; i < 200; ++i) {
      const double mid = std::sqrt(lo * hi);
      (log_ratio(mid) + mean_offset < std::log(threshold) ? lo : hi) = mid;
    }
    return std::sqrt(lo * hi);
  }
  StudyRun run(const RunRequest& q) const {
    StudyRun r;
    r.velocity_km_s = q.velocity_km_s;
    r.seed = q.seed;
    r.ratio = std::exp(log_ratio(q.velocity_km_s) + offset(q.seed) +
                       sigma * packing_noise(q.velocity_km_s, q.seed, salt));
    r.p_st_gpa = 10.0 * q.velocity_km_s * q.velocity_km_s;  // P ~ rho00 Us up, Us ~ up
    r.regime = regime_of_ratio(r.ratio);
    return r;
  }
};

// Nesterenko's velocities of a made-up powder: u_c1 = 0.5, u_c2 = 0.7 km/s.
TransitionOptions options() {
  TransitionOptions o;
  o.u_c1_km_s = 0.5;
  o.u_c2_km_s = 0.7;
  o.p_c1_gpa = 2.5;
  o.p_c2_gpa = 4.9;
  return o;
}

TransitionPlan run_study(const TransitionOptions& o, const Synthetic& s,
                         std::vector<StudyRun>* out = nullptr) {
  std::vector<StudyRun> runs;
  TransitionPlan plan;
  for (int round = 0; round < 100; ++round) {
    plan = plan_transition(o, runs);
    if (plan.finished) break;
    EXPECT_FALSE(plan.next.empty());
    for (const auto& q : plan.next) runs.push_back(s.run(q));
  }
  EXPECT_TRUE(plan.finished);
  if (out) *out = runs;
  return plan;
}

// A power law: log r = ln 0.37 + 3 ln(u / 0.45), so u* = 0.45 km/s for 0.37 and
// 0.45 (0.72/0.37)^(1/3) = 0.56185 km/s for 0.72.
double power_law(double u) {
  return std::log(0.37) + 3.0 * std::log(u / 0.45);
}
const double kU1 = 0.45, kU2 = 0.45 * std::cbrt(0.72 / 0.37);

TEST(TransitionFinder, FindsBothBoundariesOfAPowerLawWithinTheWidthAndBudget) {
  // The engine's structure (docs/studies.md): each packing an offset of 8% at every velocity,
  // 3% from run to run. truth() is u* of the study's packings, within 0.3% of kU1, kU2.
  const TransitionOptions o = options();
  Synthetic s{power_law};
  s.packing_sigma = 0.08;
  s.sigma = 0.03;
  const TransitionPlan p = run_study(o, s);
  ASSERT_EQ(p.boundaries.size(), 2u);
  const double truth[2] = {s.truth(0.37), s.truth(0.72)};
  EXPECT_NEAR(truth[0], kU1, 0.02 * kU1);
  EXPECT_NEAR(truth[1], kU2, 0.02 * kU2);
  for (int k = 0; k < 2; ++k) {
    const TransitionBoundary& b = p.boundaries[k];
    SCOPED_TRACE(b.note);
    EXPECT_TRUE(b.converged);
    // The reported interval holds the known u* and is within the 5% target.
    EXPECT_LE(b.low_km_s, truth[k]);
    EXPECT_GE(b.high_km_s, truth[k]);
    EXPECT_LE((b.high_km_s - b.low_km_s) / b.velocity_km_s, o.rel_width);
    // P_st at u* from the runs' P = 10 u^2: within 1% (the fit is exact in log, u* is within
    // 2.5%, so P within about 5%; it is read at the fitted u*, so compare with that).
    EXPECT_NEAR(b.p_st_gpa, 10.0 * b.velocity_km_s * b.velocity_km_s, 0.01 * b.p_st_gpa);
  }
  EXPECT_EQ(p.boundaries[0].from, Regime::kQuasistatic);
  EXPECT_EQ(p.boundaries[0].to, Regime::kQuasistaticDynamicLocally);
  EXPECT_EQ(p.boundaries[1].to, Regime::kDynamic);
  EXPECT_LE(p.runs, o.max_runs);
}

TEST(TransitionFinder, IntervalsCoverTheTruthAtAboutTheirLevel) {
  // Twenty independent packing scatters (salts): the 90% intervals of both boundaries should
  // hold u* about 36 times in 40; at least 32 (a binomial(40, 0.9) falls below 32 with
  // probability 0.04) guards against intervals that are too narrow.
  int covered = 0, total = 0;
  for (std::uint64_t salt = 1; salt <= 20; ++salt) {
    Synthetic s{power_law};
    s.salt = salt;
    const TransitionPlan p = run_study(options(), s);
    const double truth[2] = {kU1, kU2};
    for (std::size_t k = 0; k < p.boundaries.size() && k < 2; ++k, ++total)
      covered += p.boundaries[k].low_km_s <= truth[k] && truth[k] <= p.boundaries[k].high_km_s;
  }
  EXPECT_EQ(total, 40);
  EXPECT_GE(covered, 32);
}

TEST(TransitionFinder, PackingOffsetsAreFittedNotCountedAsScatter) {
  // The engine's packings: each a fixed offset of 10% in the ratio (the spread measured at
  // fast, docs/studies.md) and 3% from run to run. Fitted as offsets, the packings' spread
  // leaves the interval, so both boundaries converge to 5% within the 40 runs of the cost
  // target, and the interval holds u* of the study's packings.
  Synthetic s{power_law};
  s.packing_sigma = 0.10;
  s.sigma = 0.03;
  TransitionOptions o = options();
  o.max_runs = 40;
  const TransitionPlan p = run_study(o, s);
  ASSERT_EQ(p.boundaries.size(), 2u);
  const double truth[2] = {s.truth(0.37), s.truth(0.72)};
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(p.boundaries[k].note);
    EXPECT_TRUE(p.boundaries[k].converged);
    EXPECT_LE(p.boundaries[k].low_km_s, truth[k]);
    EXPECT_GE(p.boundaries[k].high_km_s, truth[k]);
  }
  EXPECT_LE(p.runs, 40);
}

TEST(TransitionFinder, IntervalsCoverTheTruthWithPackingOffsets) {
  // As IntervalsCoverTheTruthAtAboutTheirLevel, with the packings' offsets of the test above:
  // at least 32 of 40 intervals hold the study's packings' u* (binomial(40, 0.9) < 32 with
  // probability 0.04).
  int covered = 0, total = 0;
  for (std::uint64_t salt = 1; salt <= 20; ++salt) {
    Synthetic s{power_law};
    s.packing_sigma = 0.10;
    s.sigma = 0.03;
    s.salt = salt;
    const TransitionPlan p = run_study(options(), s);
    const double truth[2] = {s.truth(0.37), s.truth(0.72)};
    for (std::size_t k = 0; k < p.boundaries.size() && k < 2; ++k, ++total)
      covered += p.boundaries[k].low_km_s <= truth[k] && truth[k] <= p.boundaries[k].high_km_s;
  }
  EXPECT_EQ(total, 40);
  EXPECT_GE(covered, 32);
}

// The crossing of a packing not in the study (seeds 5-8 of the same spread) falls inside the
// boundary's packing interval about 90% of the time; the study's own interval, which is for
// its 4 packings' mean, holds far fewer of them. 200 studies x 2 boundaries x 4 new packings.
// The packing interval is a prediction from 4 packings' spread (Student's t for 3 degrees of
// freedom), so its coverage varies with the study's draw; over 1600 cases 85-97% allows for the
// line's and the parabola's own widening (binomial sd at 90% is 0.75%).
TEST(TransitionFinder, APackingNotInTheStudyCrossesInsideThePackingInterval) {
  int inside = 0, inside_own = 0, total = 0;
  for (std::uint64_t salt = 1; salt <= 200; ++salt) {
    Synthetic s{power_law};
    s.packing_sigma = 0.10;
    s.sigma = 0.03;
    s.salt = salt;
    const TransitionPlan p = run_study(options(), s);
    const double thresholds[2] = {0.37, 0.72};
    for (std::size_t k = 0; k < p.boundaries.size() && k < 2; ++k) {
      const TransitionBoundary& b = p.boundaries[k];
      ASSERT_GT(b.packing_low_km_s, 0) << salt;
      EXPECT_LE(b.packing_low_km_s, b.low_km_s);
      EXPECT_GE(b.packing_high_km_s, b.high_km_s);
      for (std::uint64_t seed = 5; seed <= 8; ++seed, ++total) {
        // power_law(u) + offset = ln t at u = 0.45 exp((ln t - ln 0.37 - offset) / 3).
        const double u =
            0.45 * std::exp((std::log(thresholds[k]) - std::log(0.37) - s.offset(seed)) / 3.0);
        inside += b.packing_low_km_s <= u && u <= b.packing_high_km_s;
        inside_own += b.low_km_s <= u && u <= b.high_km_s;
      }
    }
  }
  ASSERT_EQ(total, 1600);
  EXPECT_GE(inside, 1360) << inside_own;
  EXPECT_LE(inside, 1552) << inside_own;
  EXPECT_LT(inside_own, inside);
  std::printf("new packings inside the packing interval %d / %d, inside the study's %d\n", inside,
              total, inside_own);
}

// One row of docs/studies.md's coverage table: 200 packing scatters (salts 1..200) of the
// model ln 0.37 + 3x + c x^2, x = ln(u / 0.45), 4 seeds, budget 48.
struct CoverageRow {
  int covered = 0, total = 0, converged = 0, converged_covered = 0, both_within_40 = 0;
  double mean_runs = 0;
};
CoverageRow coverage_row(double packing_sigma, double sigma, double c, int studies = 200) {
  CoverageRow row;
  for (std::uint64_t salt = 1; salt <= static_cast<std::uint64_t>(studies); ++salt) {
    Synthetic s{[c](double u) {
      const double x = std::log(u / 0.45);
      return std::log(0.37) + 3.0 * x + c * x * x;
    }};
    s.packing_sigma = packing_sigma;
    s.sigma = sigma;
    s.salt = salt;
    const TransitionPlan p = run_study(options(), s);
    const double truth[2] = {s.truth(0.37), s.truth(0.72)};
    bool all = true;
    for (std::size_t k = 0; k < p.boundaries.size() && k < 2; ++k, ++row.total) {
      const TransitionBoundary& b = p.boundaries[k];
      row.covered += b.low_km_s <= truth[k] && truth[k] <= b.high_km_s;
      row.converged += b.converged;
      row.converged_covered += b.converged && b.low_km_s <= truth[k] && truth[k] <= b.high_km_s;
      all &= b.converged;
    }
    row.both_within_40 += all && p.runs <= 40;
    row.mean_runs += static_cast<double>(p.runs) / studies;
  }
  return row;
}

TEST(TransitionFinder, IntervalsCoverTheTruthUnderLargeRunToRunScatter) {
  // sigma = 0.15 in the log ratio from run to run, no packing offsets: the scatter leaves the
  // slope uncertain near the crossing, where a linearised (delta-method) interval held u* in
  // 308 of 400 cases. Over 200 studies (400 intervals) a 90% interval holds it 360 times on
  // average, with a binomial standard deviation of sqrt(400 0.9 0.1) = 6: within 3 of them,
  // [342, 378]. The upper bound guards against intervals made wide to pass.
  const CoverageRow c = coverage_row(0, 0.15, 0);
  EXPECT_EQ(c.total, 400);
  EXPECT_GE(c.covered, 342);
  EXPECT_LE(c.covered, 378);
}

// The table of docs/studies.md (under a second), run by
//   build/tests/study/study_transition_finder_test --gtest_also_run_disabled_tests
//     --gtest_filter='*CoverageTable*'
TEST(TransitionFinder, DISABLED_CoverageTable) {
  const double rows[][3] = {{0.10, 0.03, 0}, {0.08, 0.03, 1.5}, {0.08, 0.03, -1.5},
                            {0, 0.03, 0},    {0, 0.08, 0},      {0, 0.08, 1.5},
                            {0, 0.08, -1.5}, {0, 0.15, 0},      {0, 0.30, 0}};
  for (const auto& r : rows) {
    const CoverageRow c = coverage_row(r[0], r[1], r[2]);
    std::printf("| %.2f | %.2f | %+.1f | %d / %d | %d / %d | %.1f | %d / 200 |\n", r[0], r[1], r[2],
                c.covered, c.total, c.converged_covered, c.converged, c.mean_runs,
                c.both_within_40);
  }
}

TEST(TransitionFinder, CurvedRatioStillFoundWithinItsInterval) {
  // log r = ln 0.37 + 3x + 1.5x^2, x = ln(u/0.45): u1 = 0.45; for 0.72, 1.5x^2 + 3x =
  // ln(0.72/0.37) = 0.66577 gives x = 0.20159, u2 = 0.45 e^x = 0.55050 km/s. The local window
  // keeps the straight line's bias below the interval.
  Synthetic s{[](double u) {
    const double x = std::log(u / 0.45);
    return std::log(0.37) + 3.0 * x + 1.5 * x * x;
  }};
  const double x2 = (-3.0 + std::sqrt(9.0 + 6.0 * std::log(0.72 / 0.37))) / 3.0;
  const double truth[2] = {0.45, 0.45 * std::exp(x2)};
  // A curved ratio needs the window to close before the parabola and the line agree: about 36
  // runs on average at this scatter (docs/studies.md), so a budget of 64 here.
  TransitionOptions o = options();
  o.max_runs = 64;
  const TransitionPlan p = run_study(o, s);
  ASSERT_EQ(p.boundaries.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(p.boundaries[k].note);
    EXPECT_TRUE(p.boundaries[k].converged);
    EXPECT_LE(p.boundaries[k].low_km_s, truth[k]);
    EXPECT_GE(p.boundaries[k].high_km_s, truth[k]);
  }
}

TEST(TransitionFinder, WidensTheBracketWhenTheBoundaryLiesOutside) {
  // u* = 0.2 and 0.25 km/s, below Nesterenko's starting bracket [0.333, 1.05]: the finder steps
  // down by 1.5 until the lower crossing is bracketed.
  Synthetic s{[](double u) { return std::log(0.37) + 3.0 * std::log(u / 0.2); }};
  TransitionOptions o = options();
  o.max_runs = 80;
  const TransitionPlan p = run_study(o, s);
  ASSERT_EQ(p.boundaries.size(), 2u);
  EXPECT_TRUE(p.boundaries[0].converged) << p.boundaries[0].note;
  EXPECT_LE(p.boundaries[0].low_km_s, 0.2);
  EXPECT_GE(p.boundaries[0].high_km_s, 0.2);
}

TEST(TransitionFinder, NoCrossingInsideTheEnvelopeIsReportedNotInvented) {
  // The ratio never reaches 0.37 below 5 km/s: no boundary found, the study stops and says why.
  Synthetic s{[](double u) { return std::log(0.01) + std::log(u); }};
  TransitionOptions o = options();
  o.max_runs = 200;
  const TransitionPlan p = run_study(o, s);
  ASSERT_EQ(p.boundaries.size(), 2u);
  for (const auto& b : p.boundaries) {
    EXPECT_FALSE(b.found);
    EXPECT_NE(b.note.find("below the threshold"), std::string::npos) << b.note;
  }
}

TEST(TransitionFinder, BudgetStopsTheStudyAndSaysSo) {
  TransitionOptions o = options();
  o.max_runs = 16;  // the three starting velocities (12 runs) and one more
  o.rel_width = 0.001;
  const TransitionPlan p = run_study(o, Synthetic{power_law});
  EXPECT_LE(p.runs, 16);
  bool said = false;
  for (const auto& b : p.boundaries) said |= b.note.find("run budget") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(TransitionFinder, PlanDoesNotDependOnTheOrderOfTheRuns) {
  // A resumed study reads its runs back in the store's order.
  std::vector<StudyRun> runs;
  run_study(options(), Synthetic{power_law}, &runs);
  runs.resize(runs.size() - 4);  // mid-study
  const TransitionPlan a = plan_transition(options(), runs);
  std::reverse(runs.begin(), runs.end());
  const TransitionPlan b = plan_transition(options(), runs);
  ASSERT_EQ(a.next.size(), b.next.size());
  for (std::size_t i = 0; i < a.next.size(); ++i) {
    EXPECT_EQ(a.next[i].velocity_km_s, b.next[i].velocity_km_s);
    EXPECT_EQ(a.next[i].seed, b.next[i].seed);
  }
}

TEST(TransitionFinder, BadOptionsNameTheField) {
  TransitionOptions o = options();
  o.rel_width = 0;
  try {
    plan_transition(o, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rel_width"), std::string::npos);
  }
  o = options();
  o.low_km_s = 0.8;
  o.high_km_s = 0.5;
  EXPECT_THROW(plan_transition(o, {}), std::invalid_argument);
}

}  // namespace
}  // namespace mesoshock::study
