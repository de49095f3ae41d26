#pragma once
// The transition finder: the piston velocity u* of each regime boundary of one condition
// (material, porosity, sizes, bed, fidelity), with an interval, from runs over packing seeds.
//
// The finder does not run anything. plan_transition() reads every run done so far and says
// which (velocity, seed) runs to do next, or that it has finished; the caller runs them (in
// process, or as jobs on a server) and asks again. The plan depends on the runs only, so a
// study interrupted at any point resumes from its stored runs and asks for the same next runs.
//
// The model: the classifier's ratio r = E_mkin / E_ds (theory.hpp) against log u. Near a
// boundary of threshold t (0.37 or 0.72), log r is fitted as a straight line in log u over the
// runs whose velocities bracket the crossing, with one offset per packing seed (least squares
// with Eigen): log r = a + b log u + c_seed. The same packings recur at every velocity and one
// that is high at one velocity is high at all, so the offsets are parameters and the scatter
// left is the run-to-run one. u* is where the line of the packings' mean (offsets summing to
// zero) meets log t; the interval is the 90% interval of that crossing (Fieller's, for the
// inverse regression, with Student's t for the residual degrees of freedom; the velocities run
// while the slope is not resolved). It is the u* of the study's packings (seeds 1..N): a
// single other packing crosses at u* shifted by its own offset over the slope.
#include <cstdint>
#include <string>
#include <vector>

#include "mesoshock/theory.hpp"

namespace mesoshock::study {

// One run of the study (user units).
struct StudyRun {
  double velocity_km_s = 0;
  std::uint64_t seed = 1;
  double ratio = 0;     // E_mkin / E_ds, the classifier's number
  double p_st_gpa = 0;  // eq (38) of the run; <= 0 if the run measured none
  Regime regime = Regime::kQuasistatic;
};

struct RunRequest {
  double velocity_km_s = 0;
  std::uint64_t seed = 1;
};

struct TransitionOptions {
  // Nesterenko's criterion for this condition (predict() of theory.hpp): the pressures P_c1
  // (K = 0.5), P_c2 (K = 0.25) and the piston velocities where E = u^2/2 = E_ds/K.
  double p_c1_gpa = 0, p_c2_gpa = 0;
  double u_c1_km_s = 0, u_c2_km_s = 0;
  // The velocities to start from (the ends and their geometric middle); 0, 0: [u_c1 / 1.2,
  // 1.2 u_c2] (the classifier's boundaries lie near Nesterenko's: the paper's locally dynamic
  // rows sit between P_c1 and P_c2). A bracket without a crossing is widened by 1.5 a step.
  double low_km_s = 0, high_km_s = 0;
  // The velocities a run may have (the spec's envelope): a bracket is widened only inside it.
  double min_km_s = 0.02, max_km_s = 5.0;
  int seeds_per_velocity = 4;
  double rel_width = 0.05;  // stop when (high - low) / u* is at most this for every boundary
  int max_runs = 48;        // or when the next velocity would take the runs past this
  RegimeThresholds thresholds;
};
// Checks the options; throws std::invalid_argument naming the field and its range.
void validate_transition_options(const TransitionOptions& o);

struct TransitionBoundary {
  Regime from = Regime::kQuasistatic, to = Regime::kDynamic;
  double threshold = 0;  // the classifier ratio at the boundary
  double velocity_km_s = 0, low_km_s = 0, high_km_s = 0;
  // Where another packing's own crossing lies (90%): [low, high] widened by the spread of the
  // study's packings' offsets over the slope, a prediction for a packing not in the study.
  // 0, 0 when it is not known (one packing, or no fitted line).
  double packing_low_km_s = 0, packing_high_km_s = 0;
  double p_st_gpa = 0;     // the runs' P_st (eq 38) fitted in log u, at u*
  bool found = false;      // a crossing was bracketed by runs and fitted
  bool converged = false;  // found, and (high - low) / u* <= rel_width
  std::string note;        // why not found or not converged, else empty
};

struct TransitionPlan {
  bool finished = false;
  std::vector<RunRequest> next;  // empty when finished
  // Quasistatic -> locally dynamic and locally dynamic -> dynamic, or one quasistatic ->
  // dynamic where the two crossings' intervals overlap (no locally dynamic band resolved).
  std::vector<TransitionBoundary> boundaries;
  int runs = 0;  // runs read
};

TransitionPlan plan_transition(const TransitionOptions& o, const std::vector<StudyRun>& runs);

// Velocities are rounded to 0.1 m/s so that a study's specs (and the result cache) repeat.
double round_velocity_km_s(double v);

}  // namespace mesoshock::study
