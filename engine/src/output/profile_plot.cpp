// Energy profiles as the paper's Fig. 5(b): total kinetic (1), internal (2) and microkinetic (3)
// energy against the distance from the piston in particle diameters. The paper converts energies
// per unit volume "into kJ/kg by dividing the computed results by the density of completely
// consolidated material" (section 3.3.2); so does this plot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "output/output_internal.hpp"

namespace mesoshock {
namespace {

constexpr int kWidth = 800, kHeight = 500;
constexpr int kLeft = 90, kRight = 20, kTop = 40, kBottom = 60;  // plot box margins, px
constexpr int kFont = 2;                                         // font pixel size
constexpr std::uint32_t kWhite = 0xffffff, kBlack = 0x000000, kGrid = 0xdddddd;

struct Series {
  const char* label;
  std::uint32_t colour;
  std::vector<double> v;  // kJ/kg
};

// Axis range rounded out to a "nice" tick step of 1, 2 or 5 times a power of ten, ~6 ticks.
struct Axis {
  double lo = 0, hi = 1, step = 0.2;
  Axis(double a, double b) {
    if (!(std::isfinite(a) && std::isfinite(b))) a = 0, b = 1;
    if (b - a <= 0) {
      const double pad = a != 0 ? 0.1 * std::abs(a) : 1.0;
      a -= pad, b += pad;
    }
    const double raw = (b - a) / 6;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double norm = raw / mag;
    step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
    lo = std::floor(a / step + 1e-9) * step;
    hi = std::ceil(b / step - 1e-9) * step;
  }
  std::string label(double v) const {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    if (std::abs(v) < 1e-9 * step) v = 0;  // no "-0"
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
  }
};

}  // namespace

void write_profiles_png(const std::string& path, const ProfileFrame& frame, double rho_solid,
                        double mean_diameter) {
  if (!(rho_solid > 0) || !(mean_diameter > 0))
    throw std::runtime_error("write_profiles_png: " + path +
                             ": rho_solid and mean_diameter must be > 0");
  const size_t n = frame.y_m.size();
  std::vector<double> x(n);
  for (size_t k = 0; k < n; ++k) x[k] = frame.y_m[k] / mean_diameter;
  // J/m^3 / (kg/m^3) = J/kg; / 1000 = kJ/kg.
  auto convert = [&](const std::vector<double>& e) {
    std::vector<double> out(e.size());
    for (size_t k = 0; k < e.size(); ++k) out[k] = e[k] / rho_solid / 1000.0;
    return out;
  };
  const Series series[] = {{"TOTAL KINETIC", 0xd62728, convert(frame.e_tkin)},
                           {"INTERNAL", 0x1f77b4, convert(frame.e_int)},
                           {"MICROKINETIC", 0x2ca02c, convert(frame.e_mkin)}};

  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  double ymin = 0, ymax = -std::numeric_limits<double>::infinity();  // energy axis from 0
  for (size_t k = 0; k < n; ++k)
    if (std::isfinite(x[k])) xmin = std::min(xmin, x[k]), xmax = std::max(xmax, x[k]);
  for (const Series& s : series)
    for (size_t k = 0; k < std::min(n, s.v.size()); ++k)
      if (std::isfinite(s.v[k])) ymin = std::min(ymin, s.v[k]), ymax = std::max(ymax, s.v[k]);
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1;
  if (!std::isfinite(ymax) || ymax <= ymin) ymax = ymin + 1;
  const Axis ax(xmin, xmax), ay(ymin, ymax);

  output::Image img(kWidth, kHeight, kWhite);
  const int px0 = kLeft, px1 = kWidth - kRight, py0 = kTop, py1 = kHeight - kBottom;
  auto to_px = [&](double v) { return px0 + (v - ax.lo) / (ax.hi - ax.lo) * (px1 - px0); };
  auto to_py = [&](double v) { return py1 - (v - ay.lo) / (ay.hi - ay.lo) * (py1 - py0); };
  const int glyph_h = output::kGlyphHeight * kFont;

  // Grid and tick labels.
  for (int k = 0; ax.lo + k * ax.step <= ax.hi + 1e-9 * ax.step; ++k) {
    const double v = ax.lo + k * ax.step;
    const int p = static_cast<int>(std::lround(to_px(v)));
    img.fill_rect(p, py0, p, py1, kGrid);
    img.fill_rect(p, py1, p, py1 + 5, kBlack);
    const std::string t = ax.label(v);
    output::draw_text(img, p - output::text_width(t, kFont) / 2, py1 + 10, t, kBlack, kFont);
  }
  for (int k = 0; ay.lo + k * ay.step <= ay.hi + 1e-9 * ay.step; ++k) {
    const double v = ay.lo + k * ay.step;
    const int p = static_cast<int>(std::lround(to_py(v)));
    img.fill_rect(px0, p, px1, p, kGrid);
    img.fill_rect(px0 - 5, p, px0, p, kBlack);
    const std::string t = ay.label(v);
    output::draw_text(img, px0 - 10 - output::text_width(t, kFont), p - glyph_h / 2, t, kBlack,
                      kFont);
  }
  // Axes box and titles.
  img.fill_rect(px0, py0, px0 + 1, py1, kBlack);
  img.fill_rect(px0, py1 - 1, px1, py1, kBlack);
  img.fill_rect(px1, py0, px1, py1, kBlack);
  img.fill_rect(px0, py0, px1, py0, kBlack);
  const std::string xt = "Y/D";
  output::draw_text(img, (px0 + px1 - output::text_width(xt, kFont)) / 2, py1 + 18 + glyph_h, xt,
                    kBlack, kFont);
  output::draw_text(img, 10, 12, "E (KJ/KG)", kBlack, kFont);
  char title[64];
  std::snprintf(title, sizeof title, "T = %.4g NS", frame.time_s * 1e9);
  output::draw_text(img, px1 - output::text_width(title, kFont), 12, title, kBlack, kFont);

  // Curves, clipped to the plot box.
  for (const Series& s : series)
    for (size_t k = 0; k + 1 < std::min(n, s.v.size()); ++k)
      if (std::isfinite(x[k]) && std::isfinite(x[k + 1]) && std::isfinite(s.v[k]) &&
          std::isfinite(s.v[k + 1]))
        img.line(to_px(x[k]), to_py(s.v[k]), to_px(x[k + 1]), to_py(s.v[k + 1]), s.colour, 3,
                 px0 + 2, py0 + 1, px1 - 1, py1 - 2);

  // Legend, top right inside the box, numbered as in the paper's figures.
  const int row_h = glyph_h + 8;
  int lw = 0;
  for (const Series& s : series) lw = std::max(lw, output::text_width(s.label, kFont));
  const int lx1 = px1 - 10, lx0 = lx1 - lw - 60, ly0 = py0 + 10;
  img.fill_rect(lx0, ly0, lx1, ly0 + 3 * row_h + 8, kWhite);
  int idx = 1;
  for (const Series& s : series) {
    const int y = ly0 + 8 + (idx - 1) * row_h;
    output::draw_text(img, lx0 + 6, y, std::to_string(idx), kBlack, kFont);
    img.fill_rect(lx0 + 20, y + glyph_h / 2 - 1, lx0 + 48, y + glyph_h / 2 + 1, s.colour);
    output::draw_text(img, lx0 + 56, y, s.label, kBlack, kFont);
    ++idx;
  }
  output::write_png(path, img);
}

}  // namespace mesoshock
