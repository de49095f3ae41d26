#pragma once
// The time left of a run, from how its wall time has grown with its progress fraction.
//
// The estimate is the recent rate: a straight line W = w0 + a f fitted by least squares to the
// reports of the latter half of the progress so far (fraction from f/2 to f, at least three),
// and the time left a (1 - f). Two things make the whole history a poor guide, and both are in
// the start of a run: the wall time before the compaction front moves (the piston's ramp, the
// shock crossing the piston layer), an offset that a fit through the origin turns into a
// rate; and the front's uneven first steps. A fit of W = a f + b f^2 through the origin to every
// report (the cost per step growing as rows join behind the front) read those as curvature and
// promised the end 36-69% too late at half-way on the measured beds (docs/service.md,
// "Progress and its ETA"). What the recent line cannot see is a cost that keeps growing over
// the time left: for a cost per unit of progress that doubles over the run it is 21% short at
// half-way.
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
