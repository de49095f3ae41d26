#pragma once
// A regime map's data, as a drawing function takes it: a porosity x velocity grid of ensembles
// (each cell its majority label and share), Nesterenko's P_c1 and P_c2 at each porosity (as
// pressures and as the piston velocities where eq (1) reaches K = 0.5 and 0.25), and the
// transition points found, with their intervals. User units, named in the fields.
#include <string>
#include <vector>

#include "mesoshock/theory.hpp"

namespace mesoshock {

struct RegimeMapCell {
  double porosity = 0, velocity_km_s = 0;
  int runs = 0;
  Regime majority = Regime::kQuasistatic;
  double majority_share = 0;   // of the packings run
  double ratio_median = 0;     // E_mkin / E_ds, the classifier's number
  double p_st_gpa_median = 0;  // eq (38)
};

struct RegimeMapCurvePoint {  // Nesterenko's criterion at one porosity
  double porosity = 0;
  double p_c1_gpa = 0, p_c2_gpa = 0;
  double u_c1_km_s = 0, u_c2_km_s = 0;
};

struct RegimeMapTransition {  // a boundary found at one porosity
  double porosity = 0;
  Regime from = Regime::kQuasistatic, to = Regime::kDynamic;
  double velocity_km_s = 0, low_km_s = 0, high_km_s = 0, p_st_gpa = 0;
};

struct RegimeMapData {
  std::string material;
  double d_min_um = 0, d_max_um = 0;
  std::string fidelity;
  std::vector<double> porosities, velocities_km_s;  // the grid's axes, increasing
  std::vector<RegimeMapCell> cells;                 // porosity-major: [i_porosity * nv + i_v]
  std::vector<RegimeMapCurvePoint> nesterenko;      // one per porosity
  // The same criterion sampled finely over the grid's porosity range, for drawing the curves
  // (empty: the map draws `nesterenko`'s points).
  std::vector<RegimeMapCurvePoint> nesterenko_curve;
  std::vector<RegimeMapTransition> transitions;  // may be empty
};

}  // namespace mesoshock
