// The regime map as a chart (figures.hpp): porosity across, piston velocity up (linear, the
// grid's velocities in km/s), each grid point a marker of its majority label with the
// label and share beside it, Nesterenko's boundaries as curves of velocity against porosity,
// and the transitions found as points with their intervals as bars.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "mesoshock/figures.hpp"
#include "output/canvas.hpp"
#include "output/chart_internal.hpp"

namespace mesoshock {

RegimeStyle regime_style(Regime r) {
  switch (r) {
    case Regime::kQuasistatic:
      return {0x1f77b4, 'o', "QS", "quasistatic (majority)"};
    case Regime::kQuasistaticDynamicLocally:
      return {0xff7f0e, 's', "QDL", "locally dynamic (majority)"};
    case Regime::kDynamic:
    default:
      return {0xd62728, '^', "D", "dynamic (majority)"};
  }
}

namespace {

std::string percent(double share) {
  char b[16];
  std::snprintf(b, sizeof b, "%.0f%%", 100 * share);
  return b;
}

constexpr const char* kTransitionLegend = "transition u*, 90% interval";

std::string fixed(double v, int decimals) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

}  // namespace

Chart regime_map_chart(const RegimeMapData& d) {
  if (d.cells.empty()) throw std::invalid_argument("regime map: no cells to draw");
  Chart ch;
  ch.title = "regime map, " + d.material + ", d = " + fixed(d.d_min_um, 2) + "–" +
             fixed(d.d_max_um, 2) + " µm, " + d.fidelity;
  ch.x_label = "initial porosity φ0";
  ch.y_label = "piston velocity u (km/s)";
  // Room either side of the grid's porosities for the points' texts.
  double lo = d.cells.front().porosity, hi = lo;
  for (const auto& c : d.cells) lo = std::min(lo, c.porosity), hi = std::max(hi, c.porosity);
  const double pad = std::max(0.15 * (hi - lo), 0.03);
  ch.x_min = std::max(0.0, lo - pad);
  ch.x_max = hi + pad;
  // Nesterenko's P_c1 (K = 0.5) and P_c2 (K = 0.25) of eq (1) as velocities: E = u^2 / 2 on
  // the porous Hugoniot (eq 12) reaches E_ds / K at u_c = sqrt(2 E_ds / K).
  const auto& curve = d.nesterenko_curve.size() >= 2 ? d.nesterenko_curve : d.nesterenko;
  if (!curve.empty()) {
    ChartCurve c1{"P_c1: eq (1), K = 0.5", 0x555555, {}, {}, true};
    ChartCurve c2{"P_c2: eq (1), K = 0.25", 0x111111, {}, {}, false};
    for (const auto& n : curve) {
      if (!(n.u_c1_km_s > 0) || !(n.u_c2_km_s > 0)) continue;
      c1.x.push_back(n.porosity);
      c1.y.push_back(n.u_c1_km_s);
      c2.x.push_back(n.porosity);
      c2.y.push_back(n.u_c2_km_s);
    }
    if (curve.size() == 1) c1.marker = c2.marker = 'o';  // one porosity: a point, not a line
    ch.curves.push_back(c1);
    ch.curves.push_back(c2);
  }
  for (const RegimeMapCell& c : d.cells) {
    const RegimeStyle s = regime_style(c.majority);
    ChartPoint p;
    p.x = c.porosity;
    p.y = c.velocity_km_s;
    p.colour = s.colour;
    p.marker = s.marker;
    p.text = std::string(s.abbreviation) + " " + percent(c.majority_share);
    p.legend = s.legend;
    ch.points.push_back(p);
  }
  // The transitions over the grid's markers: a u* near a grid velocity (the finder's interval
  // is often narrower than a marker) would otherwise hide under it.
  for (const RegimeMapTransition& t : d.transitions) {
    ChartPoint p;
    p.x = t.porosity;
    p.y = t.velocity_km_s;
    p.y_lo = t.low_km_s;
    p.y_hi = t.high_km_s;
    p.colour = 0x2ca02c;
    p.marker = 'd';
    p.text = std::string(regime_style(t.from).abbreviation) + "→" +
             regime_style(t.to).abbreviation + " " + fixed(t.velocity_km_s, 3);
    p.legend = kTransitionLegend;
    ch.points.push_back(p);
  }
  int runs = 0;
  for (const auto& c : d.cells) runs = std::max(runs, c.runs);
  ch.notes.push_back("each point: the most frequent label of " + std::to_string(runs) +
                     " packings and its share; P_c1, P_c2 at u_c = √(2 E_ds / K)");
  // Room above and below the velocities drawn, so that no marker sits on the frame.
  double v_lo = INFINITY, v_hi = -INFINITY;
  for (const auto& p : ch.points) {
    v_lo = std::min({v_lo, p.y, p.y_lo.value_or(p.y)});
    v_hi = std::max({v_hi, p.y, p.y_hi.value_or(p.y)});
  }
  for (const auto& c : ch.curves)
    for (double y : c.y) v_lo = std::min(v_lo, y), v_hi = std::max(v_hi, y);
  const double v_pad = 0.08 * std::max(v_hi - v_lo, 0.05);
  ch.y_min = std::max(0.0, v_lo - v_pad);
  ch.y_max = v_hi + v_pad;
  return ch;
}

namespace {

// The box of a point's text as draw_chart writes it (chart.cpp): 0.85 of the font beside the
// marker, 0.6 of the font from it, to the right unless that runs past the plot, vertically
// centred on the point; a little taller than the font, so that texts do not touch.
output::Rect point_text_box(const output::Canvas& c, const output::PlotFrame& f,
                            const ChartPoint& p, double font_px) {
  const double size = 0.85 * font_px, gap = 0.6 * font_px;
  const double x = f.px(p.x), y = f.py(p.y), w = c.text_width(p.text, size);
  const bool left_side = x + gap + w > f.area.x1;
  const double x0 = left_side ? x - gap - w : x + gap;
  return {x0, y - 0.65 * size, x0 + w, y + 0.65 * size};
}

bool overlap(const output::Rect& a, const output::Rect& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

// Clears the text of each point whose box overlaps that of an earlier point's text, the
// transitions' texts taken first (so a grid point's label gives way to a transition's u*; its
// marker still shows its label). Dropping a text can move the legend and so the frame: the
// chart is laid out again until no two texts overlap.
void drop_overlapping_texts(Chart& ch, int width, int height) {
  const double font_px = height / 38.0;  // as write_chart_png
  for (std::size_t pass = 0; pass <= ch.points.size(); ++pass) {
    output::Canvas scratch(width, height);
    const output::PlotFrame f =
        output::draw_chart(scratch, {0, 0, double(width), double(height)}, ch, font_px);
    std::vector<ChartPoint*> order;
    for (ChartPoint& p : ch.points)
      if (p.legend == kTransitionLegend) order.push_back(&p);
    for (ChartPoint& p : ch.points)
      if (p.legend != kTransitionLegend) order.push_back(&p);
    std::vector<output::Rect> kept;
    bool dropped = false;
    for (ChartPoint* pp : order) {
      ChartPoint& p = *pp;
      if (p.text.empty()) continue;
      const output::Rect box = point_text_box(scratch, f, p, font_px);
      if (std::any_of(kept.begin(), kept.end(),
                      [&](const output::Rect& k) { return overlap(k, box); })) {
        p.text.clear();
        dropped = true;
      } else {
        kept.push_back(box);
      }
    }
    if (!dropped) return;
  }
}

}  // namespace

void write_regime_map_png(const std::string& path, const RegimeMapData& d, int width, int height) {
  Chart ch = regime_map_chart(d);
  drop_overlapping_texts(ch, width, height);
  write_chart_png(path, ch, width, height);
}

}  // namespace mesoshock
