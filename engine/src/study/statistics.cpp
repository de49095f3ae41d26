// Ensemble statistics (study_statistics.hpp): quantiles, the median's percentile bootstrap and
// the label shares.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "mesoshock/study_statistics.hpp"

namespace mesoshock::study {
namespace {

double sorted_quantile(const std::vector<double>& x, double p) {
  const double h = (static_cast<double>(x.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (h - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

void require_values(const std::vector<double>& values, const char* who) {
  if (values.empty()) throw std::invalid_argument(std::string(who) + ": no values");
  for (double v : values)
    if (!std::isfinite(v))
      throw std::invalid_argument(std::string(who) + ": values must be finite");
}

// An index uniform on [0, n) from one 64-bit draw (Lemire's multiply-shift without rejection:
// the bias is below n / 2^64).
__extension__ typedef unsigned __int128 Uint128;  // GCC and Clang on 64-bit targets
std::size_t draw_index(std::mt19937_64& rng, std::size_t n) {
  return static_cast<std::size_t>((static_cast<Uint128>(rng()) * n) >> 64);
}

}  // namespace

double quantile(std::vector<double> values, double p) {
  require_values(values, "quantile");
  if (!(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument("quantile: p must be in [0, 1] (got " + std::to_string(p) + ")");
  std::sort(values.begin(), values.end());
  return sorted_quantile(values, p);
}

double median(const std::vector<double>& values) {
  return quantile(values, 0.5);
}

QuantitySummary summarise(const std::vector<double>& values, const BootstrapOptions& b) {
  require_values(values, "summarise");
  if (b.resamples < 1) throw std::invalid_argument("summarise: resamples must be >= 1");
  if (!(b.level > 0.0 && b.level < 1.0))
    throw std::invalid_argument("summarise: level must be in (0, 1)");
  std::vector<double> x = values;
  std::sort(x.begin(), x.end());
  QuantitySummary s;
  s.n = static_cast<int>(x.size());
  s.median = sorted_quantile(x, 0.5);
  s.p25 = sorted_quantile(x, 0.25);
  s.p75 = sorted_quantile(x, 0.75);
  if (x.size() == 1) {
    s.low = s.high = x[0];
    return s;
  }
  std::mt19937_64 rng(b.seed);
  std::vector<double> medians(static_cast<std::size_t>(b.resamples));
  std::vector<double> resample(x.size());
  for (double& m : medians) {
    for (double& r : resample) r = x[draw_index(rng, x.size())];
    std::sort(resample.begin(), resample.end());
    m = sorted_quantile(resample, 0.5);
  }
  std::sort(medians.begin(), medians.end());
  s.low = sorted_quantile(medians, 0.5 * (1.0 - b.level));
  s.high = sorted_quantile(medians, 0.5 * (1.0 + b.level));
  return s;
}

LabelSummary summarise_labels(const std::vector<Regime>& labels, const std::vector<double>& ratios,
                              const RegimeThresholds& t) {
  if (labels.empty()) throw std::invalid_argument("summarise_labels: no runs");
  if (!ratios.empty() && ratios.size() != labels.size())
    throw std::invalid_argument("summarise_labels: one ratio per label, or none");
  static constexpr Regime kAll[] = {Regime::kQuasistatic, Regime::kQuasistaticDynamicLocally,
                                    Regime::kDynamic};
  std::map<Regime, int> count;
  for (Regime r : kAll) count[r] = 0;
  for (Regime r : labels) ++count[r];
  LabelSummary s;
  s.runs = static_cast<int>(labels.size());
  int best = -1;
  for (Regime r : kAll) {
    s.probabilities[r] = static_cast<double>(count[r]) / s.runs;
    if (count[r] > best) best = count[r], s.majority = r;  // ties: the less dynamic so far
  }
  int tied = 0;
  for (Regime r : kAll) tied += count[r] == best;
  if (tied > 1 && !ratios.empty()) {
    std::vector<double> finite;
    for (double v : ratios)
      if (std::isfinite(v)) finite.push_back(v);
    if (!finite.empty()) {
      const Regime central = regime_of_ratio(median(finite), t);
      if (count[central] == best) s.majority = central;
    }
  }
  s.majority_share = static_cast<double>(best) / s.runs;
  return s;
}

ThresholdDistance threshold_distance(double median_ratio, const RegimeThresholds& t) {
  if (!(median_ratio > 0.0) || !std::isfinite(median_ratio))
    throw std::invalid_argument("threshold_distance: the ratio must be > 0 and finite");
  const RegimeMargin m = regime_margin(median_ratio, t);
  ThresholdDistance d;
  d.threshold = m.threshold;
  d.median_over_threshold = std::exp(m.log_margin);
  return d;
}

}  // namespace mesoshock::study
