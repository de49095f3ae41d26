// Ensemble statistics against hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "mesoshock/study_statistics.hpp"

namespace mesoshock::study {
namespace {

TEST(StudyStatistics, QuartilesInterpolateBetweenOrderStatistics) {
  // Sorted 1 2 3 4: h = 3p, so p25 at h = 0.75 -> 1.75, median h = 1.5 -> 2.5, p75 h = 2.25 ->
  // 3.25 (type 7). Exact arithmetic on small integers: equality to 1e-12.
  const QuantitySummary s = summarise({3, 1, 4, 2});
  EXPECT_EQ(s.n, 4);
  EXPECT_NEAR(s.p25, 1.75, 1e-12);
  EXPECT_NEAR(s.median, 2.5, 1e-12);
  EXPECT_NEAR(s.p75, 3.25, 1e-12);
  EXPECT_NEAR(quantile({5, 1, 3}, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(quantile({5, 1, 3}, 1.0), 5.0, 1e-12);
  EXPECT_NEAR(median({7}), 7.0, 1e-12);
}

TEST(StudyStatistics, OneValueHasAnIntervalOfZeroWidth) {
  const QuantitySummary s = summarise({42.5});
  EXPECT_EQ(s.low, 42.5);
  EXPECT_EQ(s.high, 42.5);
  EXPECT_EQ(s.p25, 42.5);
}

TEST(StudyStatistics, BootstrapOfTwoAndThreeValuesSpansThem) {
  // Two values {1, 3}: a resample's median is 1, 2 or 3 with probabilities 1/4, 1/2, 1/4, so the
  // 5% and 95% quantiles of 2000 resampled medians are 1 and 3 (a count of ones below 100 of
  // 2000 when 500 are expected is beyond 20 standard deviations).
  const QuantitySummary two = summarise({3, 1});
  EXPECT_EQ(two.low, 1.0);
  EXPECT_EQ(two.high, 3.0);
  // Three values {1, 2, 3}: P(median = 1) = P(at least two ones) = 7/27 = 0.26 > 0.05, so
  // again the ends.
  const QuantitySummary three = summarise({2, 3, 1});
  EXPECT_EQ(three.low, 1.0);
  EXPECT_EQ(three.high, 3.0);
  EXPECT_EQ(three.median, 2.0);
}

TEST(StudyStatistics, BootstrapIntervalOfAMedianMatchesTheBinomialLaw) {
  // Values 1..101: a resample's median is at most k when at least 51 of 101 draws are <= k,
  // P = P(Bin(101, k/101) >= 51): 0.0438 at k = 42, 0.0662 at 43, 0.9338 at 58, 0.9562 at 59.
  // So the exact 5% and 95% quantiles are 43 and 59; 2000 resamples put the empirical ones
  // within one value of them (the count at or below 42 is 88 +- 9, the 5% index is 100).
  std::vector<double> v;
  for (int i = 1; i <= 101; ++i) v.push_back(i);
  const QuantitySummary s = summarise(v);
  EXPECT_EQ(s.median, 51.0);
  EXPECT_GE(s.low, 42.0);
  EXPECT_LE(s.low, 44.0);
  EXPECT_GE(s.high, 58.0);
  EXPECT_LE(s.high, 60.0);
}

TEST(StudyStatistics, BootstrapIsReproducibleFromItsSeed) {
  const std::vector<double> v{0.61, 0.74, 0.69, 0.81, 0.58, 0.77, 0.72};
  const QuantitySummary a = summarise(v), b = summarise(v);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  // The interval holds the median and lies within the values.
  EXPECT_LE(a.low, a.median);
  EXPECT_GE(a.high, a.median);
  EXPECT_GE(a.low, 0.58);
  EXPECT_LE(a.high, 0.81);
}

TEST(StudyStatistics, BadInputIsRefused) {
  EXPECT_THROW(summarise({}), std::invalid_argument);
  EXPECT_THROW(summarise({1.0, std::numeric_limits<double>::quiet_NaN()}), std::invalid_argument);
  EXPECT_THROW(quantile({1.0}, 1.5), std::invalid_argument);
  EXPECT_THROW(summarise_labels({}), std::invalid_argument);
}

TEST(StudyStatistics, LabelSharesAndMajority) {
  using R = Regime;
  const LabelSummary s = summarise_labels(
      {R::kQuasistatic, R::kDynamic, R::kQuasistatic, R::kQuasistaticDynamicLocally});
  EXPECT_EQ(s.runs, 4);
  EXPECT_DOUBLE_EQ(s.probabilities.at(R::kQuasistatic), 0.5);
  EXPECT_DOUBLE_EQ(s.probabilities.at(R::kQuasistaticDynamicLocally), 0.25);
  EXPECT_DOUBLE_EQ(s.probabilities.at(R::kDynamic), 0.25);
  EXPECT_EQ(s.majority, R::kQuasistatic);
  EXPECT_DOUBLE_EQ(s.majority_share, 0.5);
  // Never-seen labels are listed at 0.
  const LabelSummary d = summarise_labels({R::kDynamic, R::kDynamic, R::kDynamic});
  EXPECT_DOUBLE_EQ(d.probabilities.at(R::kQuasistatic), 0.0);
  EXPECT_EQ(d.majority, R::kDynamic);
  EXPECT_DOUBLE_EQ(d.majority_share, 1.0);
}

TEST(StudyStatistics, TieGoesToTheLabelOfTheMedianRatio) {
  using R = Regime;
  // One each of QS (ratio 0.30) and QDL (0.50): the median ratio 0.40 lies in [0.37, 0.72),
  // locally dynamic, which is one of the tied labels.
  const LabelSummary s =
      summarise_labels({R::kQuasistatic, R::kQuasistaticDynamicLocally}, {0.30, 0.50});
  EXPECT_EQ(s.majority, R::kQuasistaticDynamicLocally);
  EXPECT_DOUBLE_EQ(s.majority_share, 0.5);
  // QS, QS, D, D with ratios 0.2, 0.3, 0.9, 1.0: the median 0.6 is locally dynamic, not a tied
  // label, so the less dynamic of the tied ones.
  const LabelSummary t = summarise_labels(
      {R::kQuasistatic, R::kQuasistatic, R::kDynamic, R::kDynamic}, {0.2, 0.3, 0.9, 1.0});
  EXPECT_EQ(t.majority, R::kQuasistatic);
}

TEST(StudyStatistics, ThresholdDistanceIsTheNearestOnALogScale) {
  // 0.5: |ln(0.5/0.37)| = 0.301 < |ln(0.72/0.5)| = 0.365, so 0.37, and 0.5/0.37 = 1.35135.
  const ThresholdDistance d = threshold_distance(0.5);
  EXPECT_DOUBLE_EQ(d.threshold, 0.37);
  EXPECT_NEAR(d.median_over_threshold, 0.5 / 0.37, 1e-12);
  const ThresholdDistance e = threshold_distance(0.6);  // ln(0.72/0.6) = 0.18 < ln(0.6/0.37)
  EXPECT_DOUBLE_EQ(e.threshold, 0.72);
}

TEST(StudyStatistics, OneRunsMarginIsItsLogDistanceFromTheNearestThreshold) {
  // The ensemble's example (docs/studies.md): 0.342 is ln(0.342/0.37) = -0.078692 from 0.37,
  // inside the packings' spread 0.16, so near the threshold.
  const RegimeMargin a = regime_margin(0.342);
  EXPECT_DOUBLE_EQ(a.threshold, 0.37);
  EXPECT_NEAR(a.log_margin, -0.078692, 1e-6);
  EXPECT_TRUE(a.near_threshold);
  EXPECT_STREQ(regime_certainty(a), "near the threshold");
  // Table 12 at 0.48 km/s in the default bed, packing 1: ratio about 1.0, ln(1/0.72) = +0.3285
  // above the dynamic threshold: clear of it (and still not the paper's label).
  const RegimeMargin b = regime_margin(1.0);
  EXPECT_DOUBLE_EQ(b.threshold, 0.72);
  EXPECT_NEAR(b.log_margin, 0.328504, 1e-6);
  EXPECT_FALSE(b.near_threshold);
  EXPECT_STREQ(regime_certainty(b), "clear of the threshold");
  // The band's edge: 0.72 e^0.16 = 0.8449 is just outside, 0.8448 just inside.
  EXPECT_FALSE(regime_margin(0.72 * std::exp(0.16) * 1.0001).near_threshold);
  EXPECT_TRUE(regime_margin(0.72 * std::exp(0.16) * 0.9999).near_threshold);
  // The ensemble's distance is the same margin: exp(margin) = median / threshold.
  EXPECT_NEAR(threshold_distance(0.342).median_over_threshold, std::exp(a.log_margin), 1e-12);
  EXPECT_THROW(regime_margin(0.0), std::invalid_argument);
  EXPECT_THROW(regime_margin(std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace mesoshock::study
