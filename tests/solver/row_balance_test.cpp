// The row shares of the solver's threads (solver/row_balance.hpp): every range is covered once
// whatever the shares, and the shares follow the threads' measured speeds within their limits.
// The times are given to record() directly, so nothing here depends on the machine's speed.
#include "solver/row_balance.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

namespace mesoshock::solver {
namespace {

// Each thread's [begin, end) of the range, from a parallel region of n threads.
std::vector<std::pair<int, int>> shares_of(RowBalance& balance, int threads, int begin, int end) {
  std::vector<std::pair<int, int>> out(static_cast<std::size_t>(threads));
  int seen = 0;
#pragma omp parallel num_threads(threads) reduction(max : seen)
  {
    const RowBalance::Share share(balance, begin, end);
    out[static_cast<std::size_t>(omp_get_thread_num())] = {share.begin, share.end};
    seen = omp_get_num_threads();
  }
  // The runtime may give fewer threads than asked; the test needs them all.
  EXPECT_EQ(seen, threads);
  return out;
}

void expect_contiguous_cover(const std::vector<std::pair<int, int>>& shares, int begin, int end) {
  ASSERT_FALSE(shares.empty());
  EXPECT_EQ(shares.front().first, begin);
  EXPECT_EQ(shares.back().second, end);
  for (std::size_t k = 0; k + 1 < shares.size(); ++k) {
    EXPECT_LE(shares[k].first, shares[k].second);
    EXPECT_EQ(shares[k].second, shares[k + 1].first);
  }
}

// Every weight within [1/2, 3/2] of an equal share (to round-off) and the weights summing to
// one within sum_tolerance.
::testing::AssertionResult within_bounds_summing_to_one(const std::vector<double>& weights,
                                                        double sum_tolerance) {
  const double even = 1.0 / static_cast<double>(weights.size());
  double sum = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (weights[k] < 0.5 * even - 1e-15 || weights[k] > 1.5 * even + 1e-15)
      return ::testing::AssertionFailure() << "weight " << k << " = " << weights[k] << " outside ["
                                           << 0.5 * even << ", " << 1.5 * even << "]";
    sum += weights[k];
  }
  if (std::abs(sum - 1) > sum_tolerance)
    return ::testing::AssertionFailure() << "weights sum to " << sum;
  return ::testing::AssertionSuccess();
}

TEST(RowBalance, EqualSharesCoverTheRangeOnce) {
  RowBalance balance;
  balance.reset(3);
  const auto shares = shares_of(balance, 3, -2, 11);  // 13 rows, ghost rows included
  expect_contiguous_cover(shares, -2, 11);
  // 13 rows in thirds: 4, 5 and 4 rows (each boundary rounded to the nearest row).
  EXPECT_EQ(shares[0].second - shares[0].first, 4);
  EXPECT_EQ(shares[1].second - shares[1].first, 5);
  EXPECT_EQ(shares[2].second - shares[2].first, 4);
}

TEST(RowBalance, SharesMoveHalfwayTowardsEqualTimes) {
  RowBalance balance;
  balance.reset(2);
  // Thread 1 took twice as long for the same rows: at equal times it would take 1/3.
  balance.record(0, 60, 1.0);
  balance.record(1, 60, 2.0);
  balance.rebalance();
  ASSERT_EQ(balance.weights().size(), 2u);
  // Halfway from 1/2 to 2/3 and to 1/3 (exact to round-off of a few operations).
  EXPECT_NEAR(balance.weights()[0], 7.0 / 12.0, 1e-15);
  EXPECT_NEAR(balance.weights()[1], 5.0 / 12.0, 1e-15);
  const auto shares = shares_of(balance, 2, 0, 120);
  expect_contiguous_cover(shares, 0, 120);
  EXPECT_EQ(shares[0].second, 70);  // 120 x 7/12
}

TEST(RowBalance, NoThreadIsStarved) {
  RowBalance balance;
  balance.reset(2);
  // A thread that was 1000 times slower (descheduled, say) for several steps keeps half an
  // equal share: 1/4 of the rows with two threads.
  for (int step = 0; step < 10; ++step) {
    balance.record(0, 50, 1.0);
    balance.record(1, 50, 1000.0);
    balance.rebalance();
  }
  EXPECT_NEAR(balance.weights()[0], 0.75, 1e-15);
  EXPECT_NEAR(balance.weights()[1], 0.25, 1e-15);
  expect_contiguous_cover(shares_of(balance, 2, 0, 9), 0, 9);
}

TEST(RowBalance, AThreadWithoutTimeLeavesTheShares) {
  RowBalance balance;
  balance.reset(2);
  balance.record(0, 10, 1.0);  // thread 1 recorded nothing: no measure of its speed
  balance.rebalance();
  EXPECT_EQ(balance.weights()[0], 0.5);
  EXPECT_EQ(balance.weights()[1], 0.5);
  // A thread that took time over no rows (every range it was given was empty) has no
  // measure either: it is not taken for infinitely fast.
  balance.record(0, 10, 1.0);
  balance.record(1, 0, 1e-6);
  balance.rebalance();
  EXPECT_EQ(balance.weights()[0], 0.5);
  EXPECT_EQ(balance.weights()[1], 0.5);
}

TEST(RowBalance, BoundsHoldForMoreThreads) {
  // Three and four threads, one of them much faster: it keeps at most 3/2 of an equal share,
  // the slow ones at least 1/2, and the shares still sum to one.
  for (const int threads : {3, 4}) {
    RowBalance balance;
    balance.reset(threads);
    for (int step = 0; step < 20; ++step) {
      balance.record(0, 10, 1.0);
      for (int k = 1; k < threads; ++k) balance.record(k, 10, 1000.0);
      balance.rebalance();
    }
    EXPECT_TRUE(within_bounds_summing_to_one(balance.weights(), 1e-14));
    const double even = 1.0 / threads;
    // The fast thread at its bound; the others share the rest equally.
    EXPECT_NEAR(balance.weights()[0], 1.5 * even, 1e-14);
    for (int k = 1; k < threads; ++k)
      EXPECT_NEAR(balance.weights()[k], (1 - 1.5 * even) / (threads - 1), 1e-14);
    expect_contiguous_cover(shares_of(balance, threads, 0, 100), 0, 100);
  }
}

TEST(RowBalance, BoundsAndSumHoldForAnyTimes) {
  // Random rows and times (fixed seed), including threads without rows, for 2 to 8 threads:
  // after every step each share is within [1/2, 3/2] of an equal one and they sum to 1 (to
  // round-off of a few additions), and the blocks cover a range once.
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> seconds(1e-6, 1.0);
  std::uniform_int_distribution<int> rows(0, 40);
  for (int threads = 2; threads <= 8; ++threads) {
    RowBalance balance;
    balance.reset(threads);
    for (int step = 0; step < 200; ++step) {
      for (int k = 0; k < threads; ++k) balance.record(k, rows(random), seconds(random));
      balance.rebalance();
      ASSERT_TRUE(within_bounds_summing_to_one(balance.weights(), 1e-13))
          << threads << " threads, step " << step;
    }
    expect_contiguous_cover(shares_of(balance, threads, -2, 37), -2, 37);
  }
}

TEST(RowBalance, AnotherThreadCountFallsBackToEqualShares) {
  RowBalance balance;
  balance.reset(2);
  balance.record(0, 10, 1.0);
  balance.record(1, 10, 3.0);
  balance.rebalance();
  // Shares sized for two threads do not apply to a region of three.
  const auto shares = shares_of(balance, 3, 0, 30);
  expect_contiguous_cover(shares, 0, 30);
  EXPECT_EQ(shares[0].second, 10);
  EXPECT_EQ(shares[1].second, 20);
}

TEST(RowBalance, EmptyAndTinyRanges) {
  RowBalance balance;
  balance.reset(2);
  expect_contiguous_cover(shares_of(balance, 2, 5, 5), 5, 5);
  expect_contiguous_cover(shares_of(balance, 2, 0, 1), 0, 1);
}

}  // namespace
}  // namespace mesoshock::solver
