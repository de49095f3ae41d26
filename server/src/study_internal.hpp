#pragma once
// What the study kinds share inside the service (study.cpp, study_map.cpp): reading a run for
// the finder, the finder's options of a condition and its boundaries as protobuf.
#include <functional>
#include <vector>

#include "mesoshock/transition_finder.hpp"
#include "mesoshock/v1/mesoshock.pb.h"
#include "study.hpp"

namespace mesoshock::service {

Regime engine_regime(v1::Regime r);

// Throws std::runtime_error naming the first run that did not succeed.
void require_succeeded(const std::vector<v1::Job>& jobs);

// A finished run as the finder reads it (velocity, seed, ratio, P_st, label).
study::StudyRun study_run_of(const v1::Job& job);

// The finder's options of a study at one condition: Nesterenko's criterion there, the
// study's seeds, rel_width and max_runs, the spec's velocity envelope; the bracket low, high
// (0, 0: the finder's default from Nesterenko's velocities).
study::TransitionOptions transition_options(const v1::StudySpec& spec,
                                            const v1::NesterenkoCriterion& n, double low_km_s,
                                            double high_km_s);

v1::StudyBoundary boundary_to_proto(const study::TransitionBoundary& b, v1::Fidelity f);

// The map's grid and, with the finder, a transition study at each porosity (study_map.cpp).
// result holds the Nesterenko criteria already; report is called after each batch.
void run_map_study(const v1::StudySpec& s, StudyExecutor& exec, v1::StudyResult& result,
                   const std::function<void()>& check_cancel, const std::function<void()>& report);

}  // namespace mesoshock::service
