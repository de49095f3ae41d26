// The raster the PNG figures are drawn on: pixels, filled rectangles, thick clipped lines.
#include <algorithm>
#include <cmath>

#include "output/output_internal.hpp"

namespace mesoshock::output {

Image::Image(int w, int h, std::uint32_t fill)
    : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3) {
  fill_rect(0, 0, w - 1, h - 1, fill);
}

void Image::set(int x, int y, std::uint32_t c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
  p[0] = static_cast<std::uint8_t>(c >> 16);
  p[1] = static_cast<std::uint8_t>(c >> 8);
  p[2] = static_cast<std::uint8_t>(c);
}

std::uint32_t Image::get(int x, int y) const {
  const std::uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
  return (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
}

void Image::fill_rect(int x0, int y0, int x1, int y1, std::uint32_t c) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, width - 1), y1 = std::min(y1, height - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) set(x, y, c);
}

// Steps along the longer axis at one-pixel spacing and stamps a thickness x thickness square;
// plenty for plot lines (no anti-aliasing, so colours stay exact for tests and legends).
void Image::line(double x0, double y0, double x1, double y1, std::uint32_t c, int thickness,
                 int cx0, int cy0, int cx1, int cy1) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  // Far-off points only need the right direction inside the clip box; keep lround in range.
  for (double* v : {&x0, &y0, &x1, &y1}) *v = std::clamp(*v, -1e6, 1e6);
  const double len = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  const int steps = std::min(100000, static_cast<int>(std::ceil(len)) + 1);
  const int lo = -(thickness - 1) / 2, hi = thickness / 2;
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const int px = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int py = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    for (int dy = lo; dy <= hi; ++dy)
      for (int dx = lo; dx <= hi; ++dx) {
        const int x = px + dx, y = py + dy;
        if (x >= cx0 && x <= cx1 && y >= cy0 && y <= cy1) set(x, y, c);
      }
  }
}

}  // namespace mesoshock::output
