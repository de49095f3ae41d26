// The time-left estimate of the progress reports (engine/src/run/eta_estimate.hpp): the
// recent rate, a line fitted to the latter half of the progress so far.
#include "run/eta_estimate.hpp"

#include <gtest/gtest.h>

namespace {

using mesoshock::run::EtaEstimate;

// Fractions k / 20 (exact in binary at the quarters, so the window's edge is exact too).
double f_of(int k) {
  return k / 20.0;
}

TEST(EtaEstimate, ConstantCostIsTheRate) {
  // W = 10 f: at f = 0.4 (4 s gone) 6 s are left; exact data, so round-off only.
  EtaEstimate e;
  for (int k = 1; k <= 8; ++k) e.add(f_of(k), 10 * f_of(k));
  EXPECT_NEAR(e.remaining_s(), 6.0, 1e-9);
}

TEST(EtaEstimate, AStartUpOffsetIsNotTakenForARate) {
  // 1 s before the front moves, then 10 s per unit of progress: W = 1 + 10 f. At f = 0.5 the
  // time left is 5 s; the average rate (W / f = 12 s per unit) would say 6 s, +20%.
  EtaEstimate e;
  for (int k = 1; k <= 10; ++k) e.add(f_of(k), 1 + 10 * f_of(k));
  EXPECT_NEAR(e.remaining_s(), 5.0, 1e-9);
}

TEST(EtaEstimate, AGrowingCostIsUnderestimatedByItsGrowthStillToCome) {
  // A cost per unit of progress that doubles over the run: W = 4 f + 2 f^2, 6 s in all; at
  // f = 0.5, 3.5 s are left. The line through the reports f = 0.25 ... 0.5 has the slope of W
  // at their mean, 0.375: 5.5 s per unit, so 2.75 s (-21%). Exact data: round-off only.
  EtaEstimate e;
  for (int k = 1; k <= 10; ++k) e.add(f_of(k), 4 * f_of(k) + 2 * f_of(k) * f_of(k));
  EXPECT_NEAR(e.remaining_s(), 2.75, 1e-9);
}

TEST(EtaEstimate, AFallingCostIsOverestimatedAndNeverNegative) {
  // W = 8 f - 4 f^2 (cheaper as it goes): the reports f = 0.3, 0.4, 0.5 give the slope at 0.4,
  // 4.8 s per unit, so 2.4 s where 1 s is left; the estimate stays positive.
  EtaEstimate e;
  for (int k = 1; k <= 5; ++k) {
    const double f = k / 10.0;
    e.add(f, 8 * f - 4 * f * f);
  }
  EXPECT_NEAR(e.remaining_s(), 2.4, 1e-9);
}

TEST(EtaEstimate, StartUpReportsAreLeftOutAndFewReportsUseTheAverageRate) {
  // Below 3% the reports are start-up (a slow first step here) and left out.
  EtaEstimate e;
  e.add(0.01, 5.0);
  EXPECT_EQ(e.remaining_s(), 0.0);
  // One report: the average rate, 10 s per unit.
  e.add(0.1, 1.0);
  EXPECT_NEAR(e.remaining_s(), 9.0, 1e-9);
  for (int k = 2; k <= 5; ++k) e.add(k / 10.0, k * 1.0);
  EXPECT_NEAR(e.remaining_s(), 5.0, 1e-9);
}

}  // namespace
