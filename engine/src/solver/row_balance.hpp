#pragma once
// Shares of the mesh rows among the OpenMP threads of the solver's parallel loops, sized to the
// threads' measured speeds. The two cores of a shared or virtual machine do not run alike from
// moment to moment; with equal shares the slower thread sets the pace at every barrier of the
// step (docs/performance.md, "What limits two threads"). Each thread times its work in the
// balanced loops, and after each step the shares move halfway towards the ones that would have
// given the threads equal times.
//
// The shares decide only which thread computes a row. Every row is computed with the same
// arithmetic whoever computes it (the loops write per row, and the one reduction is an exact
// maximum), so results are the same bits for any shares and any thread count.
#include <omp.h>

#include <algorithm>
#include <vector>

namespace mesoshock::solver {

class RowBalance {
 public:
  // This thread's rows of [begin, end), timed for as long as the object lives: create it
  // first in a parallel region and let it end with the region's work, before its barrier.
  class Share {
   public:
    Share(RowBalance& balance, int begin, int end) : balance_(balance) {
      const int n = omp_get_num_threads(), k = omp_get_thread_num();
      const bool sized = n == static_cast<int>(balance.weight_.size());
      const double lo = sized ? balance.cumulative_[k] : static_cast<double>(k) / n;
      const double hi = sized ? balance.cumulative_[k + 1] : static_cast<double>(k + 1) / n;
      const double rows = end - begin;
      this->begin = begin + static_cast<int>(rows * lo + 0.5);
      this->end = k + 1 == n ? end : begin + static_cast<int>(rows * hi + 0.5);
      thread_ = sized && n > 1 ? k : -1;
      if (thread_ >= 0) start_ = omp_get_wtime();
    }
    ~Share() {
      if (thread_ >= 0) balance_.record(thread_, omp_get_wtime() - start_);
    }
    Share(const Share&) = delete;
    Share& operator=(const Share&) = delete;

    int begin = 0, end = 0;

   private:
    RowBalance& balance_;
    int thread_ = -1;
    double start_ = 0;
  };

  // Equal shares for n threads.
  void reset(int threads) {
    const std::size_t n = static_cast<std::size_t>(std::max(threads, 1));
    weight_.assign(n, 1.0 / static_cast<double>(n));
    busy_.assign(n, Busy{});
    update_cumulative();
  }

  // After a step: shares halfway towards those that equalise the threads' times, each kept
  // within [1/2, 3/2] of an equal share so that one noisy step cannot starve a thread.
  void rebalance() {
    const std::size_t n = weight_.size();
    if (n < 2) return;
    std::vector<double> speed(n);
    double total = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!(busy_[k].seconds > 0)) return reset_times();
      speed[k] = weight_[k] / busy_[k].seconds;
      total += speed[k];
    }
    const double even = 1.0 / static_cast<double>(n);
    double sum = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double target = speed[k] / total;
      weight_[k] = std::clamp(0.5 * (weight_[k] + target), 0.5 * even, 1.5 * even);
      sum += weight_[k];
    }
    for (auto& w : weight_) w /= sum;
    update_cumulative();
    reset_times();
  }

  // Time thread k spent on its rows (Share records it; each thread writes only its own).
  void record(int thread, double seconds) {
    busy_[static_cast<std::size_t>(thread)].seconds += seconds;
  }

  // Thread k's share of every range.
  const std::vector<double>& weights() const { return weight_; }

 private:
  // One cache line per thread: the threads write their own times in the same loops.
  struct alignas(64) Busy {
    double seconds = 0;
  };

  void reset_times() {
    for (auto& b : busy_) b.seconds = 0;
  }
  void update_cumulative() {
    cumulative_.assign(weight_.size() + 1, 0.0);
    for (std::size_t k = 0; k < weight_.size(); ++k)
      cumulative_[k + 1] = cumulative_[k] + weight_[k];
  }

  std::vector<double> weight_{1.0}, cumulative_{0.0, 1.0};
  std::vector<Busy> busy_{Busy{}};
};

}  // namespace mesoshock::solver
