#pragma once
// The chart drawer the figures compose their panels from (figures.hpp has the public Chart).
#include <string>
#include <vector>

#include "mesoshock/figures.hpp"
#include "output/canvas.hpp"

namespace mesoshock::output {

// Where a chart's data landed: the plot area and the data-to-pixel map.
struct PlotFrame {
  Rect area;
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  bool x_log = false, y_log = false;
  double px(double x) const;
  double py(double y) const;
};

// Draws `chart` inside `panel` (title, axes, ticks, labels, curves, points, legend, notes) with
// text of font_px; returns the frame so the caller can mark positions on it.
PlotFrame draw_chart(const Canvas& c, const Rect& panel, const Chart& chart, double font_px);

// Ticks of a linear axis over [lo, hi], about `target` of them, at 1, 2 or 5 times a power of
// ten; *step gets the spacing.
std::vector<double> nice_ticks(double lo, double hi, int target, double* step);

// A legend entry: a line swatch (line) and/or a marker ('o', 's', '^', 'd'; 0 none).
struct LegendEntry {
  std::string text;
  Colour colour;
  bool dashed;
  char marker;
  bool line;
};
// A filled marker of radius r centred at (x, y).
void marker(const Canvas& c, char m, double x, double y, double r, Colour col);

// "1", "0.25", "1500": a tick value with the decimals its step needs.
std::string tick_label(double v, double step);

}  // namespace mesoshock::output
