// The row shares of the solver's threads (solver/row_balance.hpp): every range is covered once
// whatever the shares, and the shares follow the threads' measured speeds within their limits.
// The times are given to record() directly, so nothing here depends on the machine's speed.
#include "solver/row_balance.hpp"

#include <gtest/gtest.h>
#include <omp.h>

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
  balance.record(0, 1.0);
  balance.record(1, 2.0);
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
    balance.record(0, 1.0);
    balance.record(1, 1000.0);
    balance.rebalance();
  }
  EXPECT_NEAR(balance.weights()[0], 0.75, 1e-15);
  EXPECT_NEAR(balance.weights()[1], 0.25, 1e-15);
  expect_contiguous_cover(shares_of(balance, 2, 0, 9), 0, 9);
}

TEST(RowBalance, AThreadWithoutTimeLeavesTheShares) {
  RowBalance balance;
  balance.reset(2);
  balance.record(0, 1.0);  // thread 1 had no rows, so no measure of its speed
  balance.rebalance();
  EXPECT_EQ(balance.weights()[0], 0.5);
  EXPECT_EQ(balance.weights()[1], 0.5);
}

TEST(RowBalance, AnotherThreadCountFallsBackToEqualShares) {
  RowBalance balance;
  balance.reset(2);
  balance.record(0, 1.0);
  balance.record(1, 3.0);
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
