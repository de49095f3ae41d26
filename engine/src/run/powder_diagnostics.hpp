#pragma once
// Per-run measures of a powder scene from its profile frames (section 3.3 and Tables 2-18):
// final density, P_cal = (P_max + P_min)/2 behind the front, internal energy at complete pore
// collapse, peak microkinetic energy (both per unit mass of dense material, as the tables),
// the 0.1-0.9 front thickness over the mean diameter, and the compaction-front speed.
#include <cstddef>
#include <optional>
#include <vector>

#include "mesoshock/run.hpp"

namespace mesoshock::run {

// Position (m) of the compaction front: the first row above the piston whose porosity is back
// above half the initial porosity. For a solid bed (porosity ~ 0) the pressure front instead.
double compaction_front(const ProfileFrame& f, double porosity0);

// Porosity at or below which a row's pores count as closed: 2% of the initial porosity, or 0.01.
double closed_porosity(double porosity0);

// The row of complete pore collapse (the paper's "point of complete densification", Fig. 5):
// the row nearest the compaction front y_front, behind it and above y_floor, whose porosity is
// closed (closed_porosity). None when no row qualifies.
std::optional<std::size_t> complete_densification_row(const ProfileFrame& f, double porosity0,
                                                      double y_front, double y_floor);

struct PowderMeasures {
  double rho_final = 0;  // kg/m^3
  double p_cal = 0;      // Pa
  // At complete pore collapse: the row's internal energy per unit volume over the initial solid
  // density (J per kg of dense material at rho_s, the paper's measure in its tables) and over
  // the row's own density (J/kg of the material there, the specific internal energy). They
  // differ by rho / rho_s, the compression behind the front: 1.7 for a solid at 5 km/s.
  double e_int = 0;
  double e_int_per_mass = 0;
  double e_mkin_peak = 0;      // J/kg of dense material
  double e_int_behind = 0;     // J/kg of the material itself, mean over the compacted layer
  double e_mkin_collapse = 0;  // J/kg of dense material, at the row of complete pore collapse
  // The peak of each frame that counts, in frame order (J/kg of dense material): e_mkin_peak
  // is their mean. The paper read one moment per run, so its value is one draw from these.
  std::vector<double> e_mkin_frame_peaks;
  double width_over_d = 0;
  double front_speed = 0;  // m/s
  int frames_used = 0;
};

PowderMeasures measure_powder(const std::vector<ProfileFrame>& frames, double porosity0,
                              double rho_solid, double velocity, double bed_bottom,
                              double mean_diameter, double ramp_time);

}  // namespace mesoshock::run
