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
      if (thread_ >= 0) balance_.record(thread_, end - begin, omp_get_wtime() - start_);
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
  // within [1/2, 3/2] of an equal share so that one noisy step cannot starve a thread. A
  // thread's speed is the rows it computed per second; a thread that computed no rows (a
  // mesh with fewer active rows than threads) has no measure and keeps its share.
  void rebalance() {
    const std::size_t n = weight_.size();
    if (n < 2) return;
    std::vector<double> speed(n, 0.0);
    double measured_weight = 0, measured_speed = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!(busy_[k].rows > 0 && busy_[k].seconds > 0)) continue;
      speed[k] = busy_[k].rows / busy_[k].seconds;
      measured_weight += weight_[k];
      measured_speed += speed[k];
    }
    reset_times();
    if (!(measured_speed > 0)) return;
    for (std::size_t k = 0; k < n; ++k)
      if (speed[k] > 0) {
        const double target = measured_weight * speed[k] / measured_speed;
        weight_[k] = 0.5 * (weight_[k] + target);
      }
    keep_within_bounds();
    update_cumulative();
  }

  // Rows and time of thread k (Share records them; each thread writes only its own).
  void record(int thread, int rows, double seconds) {
    auto& b = busy_[static_cast<std::size_t>(thread)];
    b.rows += rows;
    b.seconds += seconds;
  }

  // Thread k's share of every range.
  const std::vector<double>& weights() const { return weight_; }

 private:
  // One cache line per thread: the threads write their own times in the same loops.
  struct alignas(64) Busy {
    double rows = 0, seconds = 0;
  };

  void reset_times() {
    for (auto& b : busy_) b = Busy{};
  }
  // The weights brought to a sum of 1 within [1/2, 3/2] of an equal share: the nearest such
  // weights, the weights shifted by the one constant that makes their clamped sum 1 (found by
  // bisection: the clamped sum grows with the shift). Dividing by the sum after clamping would
  // push a clamped weight back out of bounds with three or more threads. What round-off leaves
  // of the sum goes to the weights inside the bounds; weights that already sum to 1 within
  // the bounds are left exactly as they are.
  void keep_within_bounds() {
    const std::size_t n = weight_.size();
    const double even = 1.0 / static_cast<double>(n);
    const double lo = 0.5 * even, hi = 1.5 * even;
    auto inside = [&](double w) { return w >= lo && w <= hi; };
    if (!std::all_of(weight_.begin(), weight_.end(), inside)) {
      auto clamped_sum = [&](double shift) {
        double sum = 0;
        for (double w : weight_) sum += std::clamp(w + shift, lo, hi);
        return sum;
      };
      double below = -1, above = 1;  // clamped sums n lo <= 1 and n hi >= 1
      for (int it = 0; it < 64; ++it) {
        const double mid = 0.5 * (below + above);
        (clamped_sum(mid) < 1 ? below : above) = mid;
      }
      for (auto& w : weight_) w = std::clamp(w + above, lo, hi);
    }
    double sum = 0;
    std::size_t free_count = 0;
    for (double w : weight_) {
      sum += w;
      free_count += (w > lo && w < hi) ? 1 : 0;
    }
    if (sum == 1 || free_count == 0) return;
    const double share = (1 - sum) / static_cast<double>(free_count);
    for (auto& w : weight_)
      if (w > lo && w < hi) w = std::clamp(w + share, lo, hi);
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
