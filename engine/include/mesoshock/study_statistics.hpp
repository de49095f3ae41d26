#pragma once
// Statistics of an ensemble: one condition run over several packing seeds (or meshes). The
// quartiles, the median's bootstrap interval, the label probabilities and the majority label.
// Plain numbers in, plain numbers out: no units here, the caller names them.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mesoshock/theory.hpp"

namespace mesoshock::study {

// The p-quantile, 0 <= p <= 1, of the values by linear interpolation between order statistics
// (Hyndman and Fan's type 7, numpy's default): h = (n - 1) p, x[floor h] + frac(h) (x[floor h +
// 1] - x[floor h]). Throws std::invalid_argument for no values or p outside [0, 1].
double quantile(std::vector<double> values, double p);
double median(const std::vector<double>& values);

// The bootstrap's resamples and its random stream. The stream is std::mt19937_64 (its output
// is fixed by the C++ standard) from this seed, and an index is drawn as (draw * n) >> 64 (not a
// std::uniform_int_distribution, whose mapping differs between libraries), so every machine
// gets the same interval for the same values.
struct BootstrapOptions {
  int resamples = 2000;
  std::uint64_t seed = 0x5eed2024;
  double level = 0.90;  // central interval: quantiles (1 - level)/2 and (1 + level)/2
};

struct QuantitySummary {
  int n = 0;
  double median = 0, p25 = 0, p75 = 0;
  // The percentile bootstrap interval of the median at BootstrapOptions::level (90%): the
  // quantiles of the medians of resamples drawn with replacement. One value: low = high = it.
  double low = 0, high = 0;
};
// Throws std::invalid_argument for no values or a non-finite value.
QuantitySummary summarise(const std::vector<double>& values, const BootstrapOptions& b = {});

// Label counts over the runs of an ensemble.
struct LabelSummary {
  int runs = 0;
  // The share of runs with each label; every label present, those never seen at 0.
  std::map<Regime, double> probabilities;
  // The most frequent label. A tie goes to the label of the median classifier ratio (the
  // ensemble's central run decides), or, without ratios, to the less dynamic label.
  Regime majority = Regime::kQuasistatic;
  double majority_share = 0;
};
// ratios may be empty (no classifier ratio known) or one per label.
LabelSummary summarise_labels(const std::vector<Regime>& labels,
                              const std::vector<double>& ratios = {},
                              const RegimeThresholds& t = {});

// How far the ensemble's median ratio lies from the nearest classifier threshold, as the factor
// median / threshold (> 1 above it). A label is fragile when this is near 1 and its share low.
struct ThresholdDistance {
  double threshold = 0;  // the nearest of RegimeThresholds' two
  double median_over_threshold = 0;
};
ThresholdDistance threshold_distance(double median_ratio, const RegimeThresholds& t = {});

}  // namespace mesoshock::study
