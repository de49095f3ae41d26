// The generic chart: axes with "nice" ticks (1, 2 or 5 times a power of ten; decades on a log
// axis), curves, labelled points with intervals, vertical markers, and a legend placed where it
// hides no data.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "output/chart_internal.hpp"

namespace mesoshock::output {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Ticks {
  std::vector<double> at;
  double step = 1;  // linear step; 0 on a log axis
};

double nice_step(double span, int target) {
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
}

// Range of an axis from its data: exactly the data's range (round_out false), or rounded out to
// the tick step; a degenerate range is widened so it has a width.
void axis_range(double& lo, double& hi, bool log, bool round_out) {
  if (!(lo < kInf)) lo = log ? 1 : 0, hi = log ? 10 : 1;
  if (log) {
    if (hi <= lo) lo /= 2, hi *= 2;
    if (round_out) {
      if (hi / lo < 100) {  // a narrow range: a margin, not whole decades of nothing
        lo /= 1.25, hi *= 1.25;
      } else {
        lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
        hi = std::pow(10.0, std::ceil(std::log10(hi) - 1e-9));
      }
    }
    return;
  }
  if (hi <= lo) {
    const double pad = lo != 0 ? 0.1 * std::abs(lo) : 1.0;
    lo -= pad, hi += pad;
  }
  if (round_out) {
    const double step = nice_step(hi - lo, 6);
    lo = std::floor(lo / step + 1e-9) * step;
    hi = std::ceil(hi / step - 1e-9) * step;
  }
}

Ticks ticks(double lo, double hi, bool log, int target) {
  Ticks t;
  if (log) {
    t.step = 0;
    for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= std::ceil(std::log10(hi));
         ++e) {
      const double v = std::pow(10.0, e);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.at.push_back(v);
    }
    // A range of a decade or two gets the 2 and 5 multiples too.
    if (t.at.size() < 3)
      for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= std::ceil(std::log10(hi));
           ++e)
        for (double m : {2.0, 5.0}) {
          const double v = m * std::pow(10.0, e);
          if (v >= lo && v <= hi) t.at.push_back(v);
        }
    std::sort(t.at.begin(), t.at.end());
    return t;
  }
  t.step = nice_step(hi - lo, target);
  for (double v = std::ceil(lo / t.step - 1e-9) * t.step; v <= hi + 1e-9 * t.step; v += t.step)
    t.at.push_back(std::abs(v) < 1e-9 * t.step ? 0.0 : v);
  return t;
}

std::string log_label(double v) {
  char buf[32];
  if (v >= 1e-3 && v < 1e5)
    std::snprintf(buf, sizeof buf, "%g", v);
  else
    std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(std::lround(std::log10(v))));
  return buf;
}

}  // namespace

void marker(const Canvas& c, char m, double x, double y, double r, Colour col) {
  cairo_t* cr = c.cr();
  c.colour(col);
  switch (m) {
    case 's':
      cairo_rectangle(cr, x - r, y - r, 2 * r, 2 * r);
      break;
    case '^':
      cairo_move_to(cr, x, y - 1.2 * r);
      cairo_line_to(cr, x + 1.1 * r, y + 0.8 * r);
      cairo_line_to(cr, x - 1.1 * r, y + 0.8 * r);
      cairo_close_path(cr);
      break;
    case 'd':
      cairo_move_to(cr, x, y - 1.3 * r);
      cairo_line_to(cr, x + r, y);
      cairo_line_to(cr, x, y + 1.3 * r);
      cairo_line_to(cr, x - r, y);
      cairo_close_path(cr);
      break;
    default:
      cairo_arc(cr, x, y, r, 0, 2 * M_PI);
  }
  cairo_fill(cr);
}

double PlotFrame::px(double x) const {
  const double t = x_log
                       ? (std::log10(x) - std::log10(x_lo)) / (std::log10(x_hi) - std::log10(x_lo))
                       : (x - x_lo) / (x_hi - x_lo);
  return area.x0 + t * area.width();
}

double PlotFrame::py(double y) const {
  const double t = y_log
                       ? (std::log10(y) - std::log10(y_lo)) / (std::log10(y_hi) - std::log10(y_lo))
                       : (y - y_lo) / (y_hi - y_lo);
  return area.y1 - t * area.height();
}

std::string tick_label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::vector<double> nice_ticks(double lo, double hi, int target, double* step) {
  const Ticks t = ticks(lo, hi, false, target);
  if (step) *step = t.step;
  return t.at;
}

PlotFrame draw_chart(const Canvas& c, const Rect& panel, const Chart& ch, double fs) {
  PlotFrame f;
  f.x_log = ch.x_log;
  f.y_log = ch.y_log;
  // Data ranges (finite values; positive ones on a log axis).
  double xlo = kInf, xhi = -kInf, ylo = kInf, yhi = -kInf;
  auto take = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y) || (ch.x_log && x <= 0) || (ch.y_log && y <= 0))
      return;
    xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, y), yhi = std::max(yhi, y);
  };
  for (const ChartCurve& cv : ch.curves)
    for (std::size_t k = 0; k < std::min(cv.x.size(), cv.y.size()); ++k) take(cv.x[k], cv.y[k]);
  for (const ChartPoint& p : ch.points) {
    take(p.x, p.y);
    if (p.x_lo) take(*p.x_lo, p.y);
    if (p.x_hi) take(*p.x_hi, p.y);
    if (p.y_lo) take(p.x, *p.y_lo);
    if (p.y_hi) take(p.x, *p.y_hi);
  }
  if (ch.y_from_zero && !ch.y_log && ylo > 0) ylo = 0;
  // Points carry text beside them: their axes get a margin so the text stays inside.
  const bool labelled = !ch.points.empty();
  f.x_lo = xlo, f.x_hi = xhi, f.y_lo = ylo, f.y_hi = yhi;
  axis_range(f.x_lo, f.x_hi, ch.x_log, labelled);
  axis_range(f.y_lo, f.y_hi, ch.y_log, true);
  if (labelled && !ch.x_log) {
    const double pad = 0.06 * (f.x_hi - f.x_lo);
    if (f.x_lo == xlo) f.x_lo -= pad;
    if (f.x_hi == xhi) f.x_hi += pad;
  }
  if (ch.x_min) f.x_lo = *ch.x_min;
  if (ch.x_max) f.x_hi = *ch.x_max;
  if (ch.y_min) f.y_lo = *ch.y_min;
  if (ch.y_max) f.y_hi = *ch.y_max;
  if (!(f.x_hi > f.x_lo) || !(f.y_hi > f.y_lo))
    throw std::runtime_error("chart '" + ch.title + "': an axis range is empty");
  const Ticks tx = ticks(f.x_lo, f.x_hi, ch.x_log, 7), ty = ticks(f.y_lo, f.y_hi, ch.y_log, 6);
  auto xlabel = [&](double v) { return ch.x_log ? log_label(v) : tick_label(v, tx.step); };
  auto ylabel = [&](double v) { return ch.y_log ? log_label(v) : tick_label(v, ty.step); };

  // Legend entries and their box.
  std::vector<LegendEntry> legend;
  for (const ChartCurve& cv : ch.curves)
    if (!cv.label.empty()) legend.push_back({cv.label, cv.colour, cv.dashed, cv.marker, true});
  for (const ChartPoint& p : ch.points)
    if (!p.legend.empty() && std::none_of(legend.begin(), legend.end(),
                                          [&](const LegendEntry& e) { return e.text == p.legend; }))
      legend.push_back({p.legend, p.colour, false, p.marker, false});
  const double row_h = 1.45 * fs, swatch = 2.6 * fs;
  double lw = 0;
  for (const LegendEntry& e : legend) lw = std::max(lw, c.text_width(e.text, fs));
  const double box_w = lw + swatch + 1.6 * fs, box_h = legend.size() * row_h + 0.8 * fs;

  // Margins: tick labels on the left, two text rows under the axis, title on top, notes.
  double ytick_w = 0;
  for (double v : ty.at) ytick_w = std::max(ytick_w, c.text_width(ylabel(v), fs));
  // At least four digits' room, so that stacked panels line their axes up.
  ytick_w = std::max(ytick_w, c.text_width("0000", fs));
  const double left = ytick_w + 2.4 * fs + (ch.y_label.empty() ? 0 : 1.2 * fs);
  const double top = ch.title.empty() ? 0.8 * fs : 2.0 * fs;
  const double bottom = 3.4 * fs + ch.notes.size() * 1.35 * fs;
  double right = 1.0 * fs;
  Rect area{panel.x0 + left, panel.y0 + top, panel.x1 - right, panel.y1 - bottom};

  // Pixel samples of the data, to find where a legend hides none.
  auto samples = [&](const PlotFrame& pf, bool with_vline_texts = true) {
    std::vector<std::pair<double, double>> s;
    for (const ChartCurve& cv : ch.curves)
      for (std::size_t k = 0; k + 1 < std::min(cv.x.size(), cv.y.size()); ++k) {
        const double a = cv.x[k], b = cv.y[k], a2 = cv.x[k + 1], b2 = cv.y[k + 1];
        if (!std::isfinite(a + b + a2 + b2)) continue;
        const double x0 = pf.px(a), y0 = pf.py(b), x1 = pf.px(a2), y1 = pf.py(b2);
        const int n = std::clamp(static_cast<int>(std::hypot(x1 - x0, y1 - y0) / 3), 1, 1000);
        for (int m = 0; m <= n; ++m) s.push_back({x0 + (x1 - x0) * m / n, y0 + (y1 - y0) * m / n});
      }
    for (const ChartVLine& v : ch.vlines)  // the line's text, near the top
      for (int m = 0; with_vline_texts && m <= 8; ++m)
        s.push_back({pf.px(v.x) + 0.5 * fs, pf.area.y0 + (0.4 + m) * fs});
    for (const ChartPoint& p : ch.points) {
      s.push_back({pf.px(p.x), pf.py(p.y)});
      if (!p.text.empty())  // and its text, to the right of it
        for (int m = 1; m <= 4; ++m)
          s.push_back(
              {pf.px(p.x) + 0.6 * fs + m * c.text_width(p.text, 0.85 * fs) / 4, pf.py(p.y)});
    }
    return s;
  };
  Rect legend_box{};
  if (!legend.empty()) {
    f.area = area;
    const auto pts = samples(f);
    const double m = 0.6 * fs;
    const Rect corners[] = {{area.x1 - m - box_w, area.y0 + m, area.x1 - m, area.y0 + m + box_h},
                            {area.x0 + m, area.y0 + m, area.x0 + m + box_w, area.y0 + m + box_h},
                            {area.x1 - m - box_w, area.y1 - m - box_h, area.x1 - m, area.y1 - m},
                            {area.x0 + m, area.y1 - m - box_h, area.x0 + m + box_w, area.y1 - m}};
    std::size_t best = 0, best_n = std::numeric_limits<std::size_t>::max();
    for (std::size_t k = 0; k < 4; ++k) {
      const Rect& r = corners[k];
      const std::size_t n = std::count_if(pts.begin(), pts.end(), [&](const auto& q) {
        return q.first >= r.x0 - 4 && q.first <= r.x1 + 4 && q.second >= r.y0 - 4 &&
               q.second <= r.y1 + 4;
      });
      if (n < best_n) best = k, best_n = n;
    }
    if (best_n == 0 && box_w < 0.6 * area.width() && box_h < 0.6 * area.height()) {
      legend_box = corners[best];
    } else {  // beside the plot
      right = box_w + 2.0 * fs;
      area.x1 = panel.x1 - right;
      legend_box = {area.x1 + fs, area.y0, area.x1 + fs + box_w, area.y0 + box_h};
    }
  }
  f.area = area;

  // Grid, ticks, tick labels.
  for (double v : tx.at) {
    const double p = f.px(v);
    c.line(p, area.y0, p, area.y1, kGridGrey, 1);
    c.line(p, area.y1, p, area.y1 + 0.4 * fs, kInk, 1.2);
    c.text(p, area.y1 + 0.55 * fs, xlabel(v), fs, HAlign::kCentre, VAlign::kTop);
  }
  for (double v : ty.at) {
    const double p = f.py(v);
    c.line(area.x0, p, area.x1, p, kGridGrey, 1);
    c.line(area.x0 - 0.4 * fs, p, area.x0, p, kInk, 1.2);
    c.text(area.x0 - 0.6 * fs, p, ylabel(v), fs, HAlign::kRight, VAlign::kMiddle);
  }
  c.stroke_rect(area, kInk, 1.5);
  if (!ch.x_label.empty())
    c.text((area.x0 + area.x1) / 2, area.y1 + 2.0 * fs, ch.x_label, fs, HAlign::kCentre,
           VAlign::kTop);
  if (!ch.y_label.empty())
    c.text(panel.x0 + 0.3 * fs, (area.y0 + area.y1) / 2, ch.y_label, fs, HAlign::kCentre,
           VAlign::kTop, kInk, false, M_PI / 2);
  if (!ch.title.empty())
    c.text(area.x0, panel.y0 + 0.4 * fs, ch.title, 1.05 * fs, HAlign::kLeft, VAlign::kTop, kInk,
           true);
  for (std::size_t k = 0; k < ch.notes.size(); ++k)
    c.text(area.x0, area.y1 + 3.4 * fs + k * 1.35 * fs, ch.notes[k], 0.9 * fs, HAlign::kLeft,
           VAlign::kTop);

  // Data, clipped to the plot area.
  cairo_t* cr = c.cr();
  cairo_save(cr);
  cairo_rectangle(cr, area.x0, area.y0, area.width(), area.height());
  cairo_clip(cr);
  for (const ChartVLine& v : ch.vlines) {
    const double p = f.px(v.x);
    c.line(p, area.y0, p, area.y1, v.colour, 1.5, v.dashed);
  }
  for (const ChartCurve& cv : ch.curves) {
    c.colour(cv.colour);
    cairo_set_line_width(cr, cv.width);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    if (cv.dashed) {
      const double d[] = {4 * cv.width, 2.5 * cv.width};
      cairo_set_dash(cr, d, 2, 0);
    }
    bool pen = false;
    for (std::size_t k = 0; k < std::min(cv.x.size(), cv.y.size()); ++k) {
      const bool ok = std::isfinite(cv.x[k]) && std::isfinite(cv.y[k]) &&
                      !(ch.x_log && cv.x[k] <= 0) && !(ch.y_log && cv.y[k] <= 0);
      if (!ok) {
        pen = false;
        continue;
      }
      if (pen)
        cairo_line_to(cr, f.px(cv.x[k]), f.py(cv.y[k]));
      else
        cairo_move_to(cr, f.px(cv.x[k]), f.py(cv.y[k]));
      pen = true;
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    if (cv.marker)
      for (std::size_t k = 0; k < std::min(cv.x.size(), cv.y.size()); ++k)
        if (std::isfinite(cv.x[k]) && std::isfinite(cv.y[k]))
          marker(c, cv.marker, f.px(cv.x[k]), f.py(cv.y[k]), 0.3 * fs, cv.colour);
  }
  for (const ChartPoint& p : ch.points) {
    const double x = f.px(p.x), y = f.py(p.y), cap = 0.3 * fs;
    if (p.x_lo || p.x_hi) {
      const double a = f.px(p.x_lo.value_or(p.x)), b = f.px(p.x_hi.value_or(p.x));
      c.line(a, y, b, y, p.colour, 1.5);
      c.line(a, y - cap, a, y + cap, p.colour, 1.5);
      c.line(b, y - cap, b, y + cap, p.colour, 1.5);
    }
    if (p.y_lo || p.y_hi) {
      const double a = f.py(p.y_lo.value_or(p.y)), b = f.py(p.y_hi.value_or(p.y));
      c.line(x, a, x, b, p.colour, 1.5);
      c.line(x - cap, a, x + cap, a, p.colour, 1.5);
      c.line(x - cap, b, x + cap, b, p.colour, 1.5);
    }
    marker(c, p.marker, x, y, 0.35 * fs, p.colour);
  }
  cairo_restore(cr);
  // Point texts and vertical-line texts may run past the plot's edge a little: not clipped.
  for (const ChartPoint& p : ch.points) {
    if (p.text.empty()) continue;
    const double x = f.px(p.x), y = f.py(p.y), w = c.text_width(p.text, 0.85 * fs);
    const bool left_side = x + 0.6 * fs + w > area.x1;
    c.text(left_side ? x - 0.6 * fs : x + 0.6 * fs, y, p.text, 0.85 * fs,
           left_side ? HAlign::kRight : HAlign::kLeft, VAlign::kMiddle, 0x202020);
  }
  // Several marked lines: their texts read upwards along them, so neighbours do not collide.
  const bool upright = ch.vlines.size() > 1;
  for (const ChartVLine& v : ch.vlines)
    if (!v.text.empty() && upright) {
      const double w = c.text_width(v.text, 0.85 * fs);
      c.text(f.px(v.x) + 2, area.y0 + 0.4 * fs + w, v.text, 0.85 * fs, HAlign::kLeft, VAlign::kTop,
             v.colour == 0xc8c8c8 ? 0x909090 : v.colour, false, M_PI / 2);
    } else if (!v.text.empty()) {
      // Beside the line, at the top or the bottom of the plot, on the side that covers the
      // fewest data (a peak at the line stays in view), on a white ground.
      const double w = c.text_width(v.text, 0.85 * fs), p = f.px(v.x);
      const auto pts = samples(f, false);
      Rect best{};
      std::size_t best_n = std::numeric_limits<std::size_t>::max();
      for (int side = 0; side < 4; ++side) {
        const double x0 = side % 2 == 0 ? p + 0.3 * fs : p - 0.3 * fs - w;
        const double y0 = side < 2 ? area.y0 + 0.2 * fs : area.y1 - 1.4 * fs;
        const Rect r{x0 - 2, y0, x0 + w + 2, y0 + 1.2 * fs};
        if (r.x0 < area.x0 || r.x1 > area.x1) continue;
        const std::size_t n = std::count_if(pts.begin(), pts.end(), [&](const auto& q) {
          return q.first >= r.x0 - 3 && q.first <= r.x1 + 3 && q.second >= r.y0 - 3 &&
                 q.second <= r.y1 + 3;
        });
        if (n < best_n) best = r, best_n = n;
      }
      if (best_n == std::numeric_limits<std::size_t>::max()) continue;
      c.fill_rect(best, kWhite);
      c.text(best.x0 + 2, best.y0 + 0.1 * fs, v.text, 0.85 * fs, HAlign::kLeft, VAlign::kTop,
             v.colour);
    }

  // Legend.
  if (!legend.empty()) {
    c.fill_rect(legend_box, kWhite);
    c.stroke_rect(legend_box, 0xb0b0b0, 1);
    for (std::size_t k = 0; k < legend.size(); ++k) {
      const LegendEntry& e = legend[k];
      const double y = legend_box.y0 + 0.4 * fs + (k + 0.5) * row_h;
      const double sx = legend_box.x0 + 0.6 * fs;
      if (e.line) c.line(sx, y, sx + swatch - 0.6 * fs, y, e.colour, 2.5, e.dashed);
      if (e.marker) marker(c, e.marker, sx + (swatch - 0.6 * fs) / 2, y, 0.32 * fs, e.colour);
      c.text(sx + swatch, y, e.text, fs, HAlign::kLeft, VAlign::kMiddle);
    }
  }
  return f;
}

}  // namespace mesoshock::output

namespace mesoshock {

void write_chart_png(const std::string& path, const Chart& chart, int width, int height) {
  try {
    output::Canvas c(width, height);
    output::draw_chart(c, {0, 0, double(width), double(height)}, chart, height / 38.0);
    c.write_png(path);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("write_chart_png: " + path + ": " + e.what());
  }
}

void write_charts_png(const std::string& path, const std::vector<Chart>& panels, int width,
                      int height) {
  try {
    if (panels.empty()) throw std::runtime_error("no chart to draw");
    output::Canvas c(width, height);
    const double fs = std::min(height / 38.0, width / (panels.size() * 28.0));
    // The legend (the first chart's entries) runs in one row under all the panels, and the first
    // chart's notes under it: a legend inside narrow panels would hide data or squeeze them.
    std::vector<output::LegendEntry> legend;
    for (const ChartCurve& cv : panels[0].curves)
      if (!cv.label.empty()) legend.push_back({cv.label, cv.colour, cv.dashed, cv.marker, true});
    const double legend_h = legend.empty() ? 0 : 2.0 * fs;
    const double notes_h = panels[0].notes.size() * 1.35 * fs + (panels[0].notes.empty() ? 0 : fs);
    const double bottom = height - notes_h - legend_h;
    const double pw = static_cast<double>(width) / panels.size();
    for (std::size_t k = 0; k < panels.size(); ++k) {
      Chart ch = panels[k];
      ch.notes.clear();
      for (ChartCurve& cv : ch.curves) cv.label.clear();
      for (ChartPoint& p : ch.points) p.legend.clear();
      output::draw_chart(c, {k * pw, 0, (k + 1) * pw - 0.5 * fs, bottom}, ch, fs);
    }
    double x = fs;
    for (const output::LegendEntry& e : legend) {
      const double y = bottom + legend_h / 2, sw = 2.0 * fs;
      c.line(x, y, x + sw, y, e.colour, 2.5, e.dashed);
      if (e.marker) output::marker(c, e.marker, x + sw / 2, y, 0.32 * fs, e.colour);
      c.text(x + sw + 0.4 * fs, y, e.text, fs, output::HAlign::kLeft, output::VAlign::kMiddle);
      x += sw + 1.8 * fs + c.text_width(e.text, fs);
    }
    for (std::size_t k = 0; k < panels[0].notes.size(); ++k)
      c.text(fs, bottom + legend_h + 0.3 * fs + k * 1.35 * fs, panels[0].notes[k], 0.9 * fs,
             output::HAlign::kLeft, output::VAlign::kTop);
    c.write_png(path);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("write_charts_png: " + path + ": " + e.what());
  }
}

}  // namespace mesoshock
