#pragma once
// Figures of a run as PNG (drawn with cairo, text in DejaVu Sans): the seed paper's Fig. 5 pair
// (particle map beside the energy profiles), Fig. 4 (density and pressure profiles), Fig. 14
// (plastic-strain map), Fig. 15 (spin profile), and a generic chart of curves and labelled
// points (the regime map, error against cost). Every writer throws std::runtime_error naming
// the path and what is wrong; a file is written under a temporary name and renamed when whole.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mesoshock/field_snapshot.hpp"
#include "mesoshock/regime_map.hpp"
#include "mesoshock/run.hpp"

namespace mesoshock {

// What a figure says about its run beside the data.
struct FigureContext {
  std::string conditions;    // one line, e.g. "ni-alloy-1, φ0 = 0.40, u = 0.75 km/s"
  double rho_solid = 0;      // kg/m^3: energies are plotted per kg of dense material (3.3.2)
  double mean_diameter = 0;  // m: profiles are plotted against y/d
  double porosity0 = 0;      // initial porosity; > 0 marks complete densification
  int piston_material = 1;   // "material" value of the piston layer (0: none, general scenes)
};

// The colour (0xRRGGBB) the maps give a "material" value: 0 (void) black, the piston grey,
// particle slots from a palette of 10 distinct colours, repeating.
std::uint32_t material_colour(int material, int piston_material = 1);

// Fig. 5 (a, b) as one figure: the particle map (axes in µm, void black, the piston layer cropped
// to half a diameter and marked, the shock direction, the time) beside, or for a wide bed above,
// the energy profiles of `frame` (total kinetic (1), internal (2), microkinetic (3), kJ/kg
// against y/d over the data's range, the complete-densification position marked).
void write_compaction_figure(const std::string& path, const FieldSnapshot& fields,
                             const ProfileFrame& frame, const FigureContext& ctx);
// Fig. 5(b) alone (a job whose map is not to be had).
void write_energy_profiles(const std::string& path, const ProfileFrame& frame,
                           const FigureContext& ctx);
// The particle map alone (what a job without profile frames can still show).
void write_particle_map(const std::string& path, const FieldSnapshot& fields,
                        const FigureContext& ctx);
// Fig. 4 (a, b): density (g/cm³) and pressure (GPa) profiles, one above the other.
void write_density_pressure_figure(const std::string& path, const ProfileFrame& frame,
                                   const FigureContext& ctx);
// Fig. 14: the equivalent plastic strain map (field "plastic_strain", a colour bar), void black.
void write_plastic_strain_map(const std::string& path, const FieldSnapshot& fields,
                              const FigureContext& ctx);
// Fig. 15: the spin profile (eq 37, mean |ω| in 1/µs) with the microkinetic energy beside it.
void write_spin_figure(const std::string& path, const ProfileFrame& frame,
                       const FigureContext& ctx);

// The figures above that `fields` and `frames` allow, in this order: PREFIX_compaction.png
// (map and frames; else PREFIX_particles.png with the map only, PREFIX_profiles.png with the
// frames only), PREFIX_density_pressure.png and PREFIX_spin.png (frames holding those
// quantities), PREFIX_plastic_strain.png (a plastic_strain field with a non-zero value). The
// last frame is drawn. Returns the paths written.
std::vector<std::string> write_run_figures(const std::string& prefix, const FieldSnapshot* fields,
                                           const std::vector<ProfileFrame>& frames,
                                           const FigureContext& ctx);

// A generic chart: curves and labelled points on linear or log axes.
struct ChartCurve {
  std::string label;  // in the legend; "" for none
  std::uint32_t colour = 0x1f77b4;
  std::vector<double> x, y;
  bool dashed = false;
  double width = 2.5;  // px
  char marker = 0;     // 0 none, 'o' circle, 's' square, '^' triangle, 'd' diamond at each point
};
struct ChartPoint {
  double x = 0, y = 0;
  std::string text;  // written beside the point (e.g. "D 67%")
  std::uint32_t colour = 0x000000;
  char marker = 'o';
  // Intervals drawn as error bars (e.g. a transition bracketed by two runs); unset: none.
  std::optional<double> x_lo, x_hi, y_lo, y_hi;
  std::string legend;  // when not empty, a legend entry (the first point of each legend text)
};
struct ChartVLine {
  double x = 0;
  std::string text;  // at the top of the line
  std::uint32_t colour = 0x808080;
  bool dashed = true;
};
struct Chart {
  std::string title, x_label, y_label;
  bool x_log = false, y_log = false;
  // Axis ranges; unset: the data's range (linear axes rounded out to a tick, from 0 when
  // y_from_zero and the data are positive).
  std::optional<double> x_min, x_max, y_min, y_max;
  bool y_from_zero = false;
  std::vector<ChartCurve> curves;
  std::vector<ChartPoint> points;
  std::vector<ChartVLine> vlines;
  std::vector<std::string> notes;  // lines under the plot
};
// Writes `chart` as a width x height PNG. The legend goes in the plot's corner that covers the
// fewest data, or beside the plot when every corner would cover some.
void write_chart_png(const std::string& path, const Chart& chart, int width = 1000,
                     int height = 700);

// Charts side by side in one width x height PNG, each its own axes (one panel per velocity,
// say); the notes of the first chart run under all of them.
void write_charts_png(const std::string& path, const std::vector<Chart>& panels, int width,
                      int height);

// The regime map (regime_map.hpp's data) as a chart: x the initial porosity, y the piston
// velocity (linear); each grid point a marker in its majority label's style with "D 75%"
// (label, share of packings) beside it; Nesterenko's P_c1 and P_c2 as the curves u_c1, u_c2 of
// porosity (dashed, solid); each transition a green diamond at u* with its interval as a bar.
// Throws std::invalid_argument for a map without cells.
Chart regime_map_chart(const RegimeMapData& d);
void write_regime_map_png(const std::string& path, const RegimeMapData& d, int width = 1000,
                          int height = 700);
// How the map draws a label: its colour, marker, abbreviation and legend text.
struct RegimeStyle {
  std::uint32_t colour = 0;
  char marker = 'o';
  const char* abbreviation = "";
  const char* legend = "";
};
RegimeStyle regime_style(Regime r);

// A chart from JSON, for scripts (`mesoshock plot --chart FILE`): keys as the struct's fields,
// colours as "#rrggbb", markers as one-letter strings:
//   {"title": "...", "x_label": "...", "y_label": "...", "x_log": false, "y_log": true,
//    "x_min": 0, "x_max": 1, "y_min": 0, "y_max": 1, "y_from_zero": false,
//    "curves": [{"label": "P_c1", "colour": "#555555", "x": [...], "y": [...],
//                "dashed": true, "width": 2.5, "marker": "o"}],
//    "points": [{"x": 0.4, "y": 0.75, "text": "D 67%", "colour": "#d62728", "marker": "o",
//                "x_lo": 0.3, "x_hi": 0.5, "y_lo": 0.5, "y_hi": 1.1, "legend": "dynamic"}],
//    "vlines": [{"x": 3.0, "text": "...", "colour": "#808080", "dashed": true}],
//    "notes": ["..."]}
// Every key is optional. Throws std::invalid_argument naming the key and what it must be.
Chart chart_from_json(const nlohmann::json& j);

}  // namespace mesoshock
