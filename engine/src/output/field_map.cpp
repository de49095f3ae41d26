#include "output/field_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "output/chart_internal.hpp"

namespace mesoshock::output {
namespace {

int material_at(const std::vector<float>& m, std::size_t k) {
  const float v = m[k];
  return std::isfinite(v) ? static_cast<int>(std::lround(std::clamp(v, -1e6f, 1e6f))) : 0;
}

// viridis (perceptually uniform, readable in grey and by the colour-blind), at 11 stops.
Colour viridis(double t) {
  static constexpr Colour kStops[] = {0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c,
                                      0x22a884, 0x44bf70, 0x7ad151, 0xbddf26, 0xfde725};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 10;
  const int k = std::min(9, static_cast<int>(t));
  const double f = t - k;
  auto ch = [&](int shift) {
    const double a = (kStops[k] >> shift) & 0xff, b = (kStops[k + 1] >> shift) & 0xff;
    return static_cast<Colour>(std::lround(a + f * (b - a))) << shift;
  };
  return ch(16) | ch(8) | ch(0);
}

// The value the colour scale tops out at: the 99th percentile of the field over solid cells,
// so that one hot spot does not wash the rest of the map out.
double scale_top(const std::vector<float>& v, const std::vector<float>& mat, const MapRows& r,
                 int nx) {
  std::vector<float> vals;
  for (int j = r.j0; j <= r.j1; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx + i;
      if (material_at(mat, k) != 0 && std::isfinite(v[k])) vals.push_back(v[k]);
    }
  if (vals.empty()) return 1;
  const std::size_t q = std::min(vals.size() - 1, static_cast<std::size_t>(0.99 * vals.size()));
  std::nth_element(vals.begin(), vals.begin() + q, vals.end());
  return vals[q] > 0 ? vals[q] : 1;
}

}  // namespace

const std::vector<float>& field(const FieldSnapshot& s, const std::string& name) {
  const auto it = std::find(s.names.begin(), s.names.end(), name);
  if (it == s.names.end()) throw std::runtime_error("the snapshot has no " + name + " field");
  const std::vector<float>& v = s.values[static_cast<std::size_t>(it - s.names.begin())];
  if (s.nx <= 0 || s.ny <= 0 || v.size() != static_cast<std::size_t>(s.nx) * s.ny)
    throw std::runtime_error("the " + name + " field is not nx*ny values");
  if (!(s.dx > 0) || !(s.dy > 0)) throw std::runtime_error("the snapshot's dx and dy must be > 0");
  return v;
}

MapRows map_rows(const FieldSnapshot& s, const FigureContext& ctx) {
  const std::vector<float>& m = field(s, "material");
  int lo = s.ny, hi = -1, piston_top = -1;
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      const int id = material_at(m, static_cast<std::size_t>(j) * s.nx + i);
      if (id == 0) continue;
      if (id == ctx.piston_material) {
        piston_top = std::max(piston_top, j);
        continue;
      }
      lo = std::min(lo, j), hi = std::max(hi, j);
    }
  if (hi < 0) return {0, s.ny - 1};  // nothing but piston and void: show it all
  const int keep = ctx.mean_diameter > 0
                       ? std::max(2, static_cast<int>(std::lround(0.5 * ctx.mean_diameter / s.dy)))
                       : 4;
  MapRows r;
  r.j0 = std::max(0, std::min(lo, piston_top + 1) - keep);
  r.j1 = std::min(s.ny - 1, hi + 1);
  return r;
}

double map_aspect(const FieldSnapshot& s, const FigureContext& ctx) {
  const MapRows r = map_rows(s, ctx);
  return s.nx * s.dx / ((r.j1 - r.j0 + 1) * s.dy);
}

Rect draw_field_map(const Canvas& c, const Rect& panel, const FieldSnapshot& s,
                    const FigureContext& ctx, MapKind kind, const std::string& title, double fs) {
  const std::vector<float>& mat = field(s, "material");
  const std::vector<float>* strain =
      kind == MapKind::kPlasticStrain ? &field(s, "plastic_strain") : nullptr;
  const MapRows rows = map_rows(s, ctx);
  const int nrows = rows.j1 - rows.j0 + 1;
  const double top_v = strain ? scale_top(*strain, mat, rows, s.nx) : 1;

  // One pixel per cell, y up (row j0 at the bottom), scaled up below with nearest-neighbour
  // sampling so cells stay sharp-edged blocks of one colour.
  cairo_surface_t* cells = cairo_image_surface_create(CAIRO_FORMAT_RGB24, s.nx, nrows);
  cairo_surface_flush(cells);
  unsigned char* data = cairo_image_surface_get_data(cells);
  const int stride = cairo_image_surface_get_stride(cells);
  // Particles in their slot's colour: the packing deals slots so that touching particles differ
  // (a 4-connected region of one slot after compaction can be several particles, so regions are
  // not relabelled).
  for (int j = rows.j0; j <= rows.j1; ++j) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + (rows.j1 - j) * stride);
    for (int i = 0; i < s.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * s.nx + i;
      if (strain)
        row[i] = material_at(mat, k) != 0 ? viridis((*strain)[k] / top_v) : kBlack;
      else
        row[i] = material_colour(material_at(mat, k), ctx.piston_material);
    }
  }
  cairo_surface_mark_dirty(cells);

  // Layout: title rows on top, tick labels left and below, the arrow (and bar) on the right.
  const double w_um = s.nx * s.dx * 1e6, y0_um = rows.j0 * s.dy * 1e6,
               y1_um = (rows.j1 + 1) * s.dy * 1e6;
  const double left = 4.2 * fs, bottom = 3.6 * fs, top = 2.4 * fs;
  const double right = (strain ? 8.5 : 3.2) * fs;
  const double avail_w = panel.width() - left - right, avail_h = panel.height() - top - bottom;
  const double px_per_um = std::min(avail_w / w_um, avail_h / (y1_um - y0_um));
  const double mw = w_um * px_per_um, mh = (y1_um - y0_um) * px_per_um;
  Rect m;
  m.x0 = std::round(panel.x0 + left + (avail_w - mw) / 2);
  m.y0 = std::round(panel.y0 + top + (avail_h - mh) / 2);
  m.x1 = m.x0 + std::round(mw);
  m.y1 = m.y0 + std::round(mh);

  cairo_t* cr = c.cr();
  cairo_save(cr);
  cairo_rectangle(cr, m.x0, m.y0, m.width(), m.height());
  cairo_clip(cr);
  cairo_translate(cr, m.x0, m.y0);
  cairo_scale(cr, m.width() / s.nx, m.height() / nrows);
  cairo_set_source_surface(cr, cells, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_surface_destroy(cells);

  // Axes in µm.
  double step = 1;
  for (double v : nice_ticks(0, w_um, std::max(3, static_cast<int>(mw / (6 * fs))), &step)) {
    const double p = m.x0 + v * px_per_um;
    c.line(p, m.y1, p, m.y1 + 0.4 * fs, kInk, 1.2);
    c.text(p, m.y1 + 0.55 * fs, tick_label(v, step), fs, HAlign::kCentre, VAlign::kTop);
  }
  c.text((m.x0 + m.x1) / 2, m.y1 + 2.0 * fs, "x (µm)", fs, HAlign::kCentre, VAlign::kTop);
  for (double v : nice_ticks(y0_um, y1_um, std::max(2, static_cast<int>(mh / (3 * fs))), &step)) {
    const double p = m.y1 - (v - y0_um) * px_per_um;
    c.line(m.x0 - 0.4 * fs, p, m.x0, p, kInk, 1.2);
    c.text(m.x0 - 0.6 * fs, p, tick_label(v, step), fs, HAlign::kRight, VAlign::kMiddle);
  }
  c.text(panel.x0 + 0.2 * fs, (m.y0 + m.y1) / 2, "y (µm)", fs, HAlign::kCentre, VAlign::kTop, kInk,
         false, M_PI / 2);
  c.stroke_rect({m.x0 - 0.5, m.y0 - 0.5, m.x1 + 0.5, m.y1 + 0.5}, kInk, 1);
  c.text(m.x0, panel.y0 + 0.3 * fs, title, 1.05 * fs, HAlign::kLeft, VAlign::kTop, kInk, true);

  // The piston layer, named where it shows.
  if (ctx.piston_material > 0) {
    int top_row = -1;
    for (int j = rows.j0; j <= rows.j1; ++j)
      for (int i = 0; i < s.nx; ++i)
        if (material_at(mat, static_cast<std::size_t>(j) * s.nx + i) == ctx.piston_material)
          top_row = std::max(top_row, j);
    if (top_row >= rows.j0 && (top_row - rows.j0 + 1) * s.dy * 1e6 * px_per_um > 0.9 * fs)
      c.text(m.x0 + 0.5 * fs, m.y1 - 0.15 * fs, "piston", 0.85 * fs, HAlign::kLeft, VAlign::kBottom,
             kWhite);
  }
  // Shock direction: +y, away from the piston.
  const double ax = m.x1 + 1.3 * fs;
  const double alen = std::min(mh * 0.8, 8.0 * fs);
  const double ay1 = (m.y0 + m.y1) / 2 - alen / 2, ay0 = ay1 + alen;
  c.arrow(ax, ay0, ax, ay1, kInk, 2.5);
  c.text(ax + 0.5 * fs, (ay0 + ay1) / 2, "shock", 0.85 * fs, HAlign::kCentre, VAlign::kTop, kInk,
         false, M_PI / 2);

  if (strain) {  // colour bar
    const double bx0 = m.x1 + 3.4 * fs, bx1 = bx0 + 1.1 * fs;
    const int n = 100;
    for (int k = 0; k < n; ++k) {
      const double ya = m.y1 - (k + 1) * mh / n, yb = m.y1 - k * mh / n;
      c.fill_rect({bx0, ya - 0.5, bx1, yb}, viridis((k + 0.5) / n));
    }
    c.stroke_rect({bx0, m.y0, bx1, m.y1}, kInk, 1);
    for (double v : nice_ticks(0, top_v, std::max(2, static_cast<int>(mh / (2.5 * fs))), &step)) {
      const double p = m.y1 - v / top_v * mh;
      c.line(bx1, p, bx1 + 0.3 * fs, p, kInk, 1.2);
      c.text(bx1 + 0.45 * fs, p, tick_label(v, step), 0.85 * fs, HAlign::kLeft, VAlign::kMiddle);
    }
    c.text(bx1 + 3.2 * fs, (m.y0 + m.y1) / 2, "plastic strain εp", 0.85 * fs, HAlign::kCentre,
           VAlign::kBottom, kInk, false, M_PI / 2);
  }
  return m;
}

}  // namespace mesoshock::output
