#pragma once
// The time left of a run, from how its wall time has grown with its progress fraction.
//
// The cost of a step is not constant: rows the shock has not reached are skipped, so a step
// costs more the further the front has gone, and wall time grows faster than the fraction.
// Extrapolating the average rate (wall * (1 - f) / f) then promises the end too early (by
// about a quarter at half-way in a powder bed). The estimate fits W(f) = a f + b f^2 (b >= 0:
// the cost per unit of progress growing linearly with it) to the reports so far by least
// squares and takes W(1) - W(f). With a constant cost b fits to ~0 and the estimate is the
// average rate's.
#include <vector>

namespace mesoshock::run {

class EtaEstimate {
 public:
  // One report: the fraction done (0..1) and the wall seconds since the loop began.
  void add(double fraction, double wall_s);
  // Seconds left after the latest report; 0 before any report past the first few percent.
  double remaining_s() const;

 private:
  struct Sample {
    double f, wall;
  };
  std::vector<Sample> samples_;
};

}  // namespace mesoshock::run
