// The time-left estimate of the progress reports (engine/src/run/eta_estimate.hpp).
#include "run/eta_estimate.hpp"

#include <gtest/gtest.h>

namespace {

using mesoshock::run::EtaEstimate;

TEST(EtaEstimate, ConstantCostIsTheAverageRate) {
  // W = 10 f: at f = 0.4 (4 s gone) 6 s are left; exact data, so round-off only.
  EtaEstimate e;
  for (double f = 0.05; f <= 0.4 + 1e-9; f += 0.05) e.add(f, 10 * f);
  EXPECT_NEAR(e.remaining_s(), 6.0, 1e-9);
}

TEST(EtaEstimate, GrowingCostIsExtrapolatedNotAveraged) {
  // A cost per unit of progress that doubles over the run (rows joining as the front moves):
  // W = 4 f + 2 f^2, 6 s in all. At half-way (f = 0.5, W = 2.5 s) 3.5 s are left; the average
  // rate would say 2.5 s (-17% on the end). Exact data: round-off only.
  EtaEstimate e;
  for (double f = 0.05; f <= 0.5 + 1e-9; f += 0.05) e.add(f, 4 * f + 2 * f * f);
  EXPECT_NEAR(e.remaining_s(), 3.5, 1e-9);
}

TEST(EtaEstimate, FallingCostFallsBackToTheAverageRate) {
  // W = 8 f - 4 f^2 (cheaper as it goes): a negative curvature is not extrapolated (it would
  // promise an end before now); the straight fit W = a f through the points is used.
  EtaEstimate e;
  double s2 = 0, t1 = 0;
  for (double f = 0.1; f <= 0.5 + 1e-9; f += 0.1) {
    const double w = 8 * f - 4 * f * f;
    e.add(f, w);
    s2 += f * f;
    t1 += w * f;
  }
  EXPECT_NEAR(e.remaining_s(), t1 / s2 - (8 * 0.5 - 4 * 0.25), 1e-9);
}

TEST(EtaEstimate, StartUpReportsAreLeftOut) {
  // Below 3% the reports are start-up (a slow first step here) and left out: the rest is W = 10 f.
  EtaEstimate e;
  e.add(0.01, 5.0);
  EXPECT_EQ(e.remaining_s(), 0.0);
  for (double f = 0.1; f <= 0.5 + 1e-9; f += 0.1) e.add(f, 10 * f);
  EXPECT_NEAR(e.remaining_s(), 5.0, 1e-9);
}

}  // namespace
