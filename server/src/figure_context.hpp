#pragma once
// What a job's figures say about it (mesoshock/figures.hpp's FigureContext), from its spec.
#include "mesoshock/figures.hpp"
#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::service {

// Conditions line, solid density (the first material's; 1000 kg/m^3 when the spec names none,
// so energies then read per g/cm³ of 1), mean diameter (the spec's size intervals' midpoints,
// weighted; mean_diameter_m when > 0, 1 µm when neither gives one) and initial porosity; the
// piston is slot 1 of a powder bed and absent from general scenes and slabs.
FigureContext figure_context(const v1::JobSpec& spec, double mean_diameter_m = 0);

}  // namespace mesoshock::service
