#include "output/canvas.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "output/output_internal.hpp"

namespace mesoshock::output {

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 20000 || height > 20000)
    throw std::runtime_error("figure size must be in [1, 20000] px (got " + std::to_string(width) +
                             " x " + std::to_string(height) + ")");
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cr_ = cairo_create(surface_);
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_status(cr_));
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    throw std::runtime_error("cannot create a " + std::to_string(width) + " x " +
                             std::to_string(height) + " figure: " + why);
  }
  fill_rect({0, 0, double(width), double(height)}, kWhite);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Canvas::colour(Colour c, double alpha) const {
  cairo_set_source_rgba(cr_, ((c >> 16) & 0xff) / 255.0, ((c >> 8) & 0xff) / 255.0,
                        (c & 0xff) / 255.0, alpha);
}

void Canvas::fill_rect(const Rect& r, Colour c) const {
  colour(c);
  cairo_rectangle(cr_, r.x0, r.y0, r.width(), r.height());
  cairo_fill(cr_);
}

void Canvas::stroke_rect(const Rect& r, Colour c, double line_width) const {
  colour(c);
  cairo_set_line_width(cr_, line_width);
  cairo_rectangle(cr_, r.x0, r.y0, r.width(), r.height());
  cairo_stroke(cr_);
}

void Canvas::line(double x0, double y0, double x1, double y1, Colour c, double width,
                  bool dashed) const {
  colour(c);
  cairo_set_line_width(cr_, width);
  if (dashed) {
    const double d[] = {3 * width + 2, 2 * width + 2};
    cairo_set_dash(cr_, d, 2, 0);
  }
  cairo_move_to(cr_, x0, y0);
  cairo_line_to(cr_, x1, y1);
  cairo_stroke(cr_);
  cairo_set_dash(cr_, nullptr, 0, 0);
}

void Canvas::arrow(double x0, double y0, double x1, double y1, Colour c, double width) const {
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (len <= 0) return;
  const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  const double head = 4 * width + 4;
  line(x0, y0, x1 - ux * head * 0.8, y1 - uy * head * 0.8, c, width);
  colour(c);
  cairo_move_to(cr_, x1, y1);
  cairo_line_to(cr_, x1 - ux * head - uy * head * 0.45, y1 - uy * head + ux * head * 0.45);
  cairo_line_to(cr_, x1 - ux * head + uy * head * 0.45, y1 - uy * head - ux * head * 0.45);
  cairo_close_path(cr_);
  cairo_fill(cr_);
}

void Canvas::font(double size, bool bold) const {
  cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
}

double Canvas::text_width(const std::string& s, double size, bool bold) const {
  font(size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, s.c_str(), &e);
  return e.x_advance;
}

void Canvas::text(double x, double y, const std::string& s, double size, HAlign h, VAlign v,
                  Colour c, bool bold, double angle) const {
  font(size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, s.c_str(), &e);
  cairo_font_extents_t fe;
  cairo_font_extents(cr_, &fe);
  double dx = 0, dy = 0;
  if (h == HAlign::kCentre) dx = -e.x_advance / 2;
  if (h == HAlign::kRight) dx = -e.x_advance;
  // Vertical placement by the font's ascent and descent, not the string's ink, so labels of one
  // row share a baseline whatever their letters.
  if (v == VAlign::kTop) dy = fe.ascent;
  if (v == VAlign::kMiddle) dy = (fe.ascent - fe.descent) / 2;
  if (v == VAlign::kBottom) dy = -fe.descent;
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, -angle);
  colour(c);
  cairo_move_to(cr_, dx, dy);
  cairo_show_text(cr_, s.c_str());
  cairo_restore(cr_);
}

void Canvas::write_png(const std::string& path) const {
  cairo_surface_flush(surface_);
  const std::string tmp = temporary_path(path);
  const cairo_status_t st = cairo_surface_write_to_png(surface_, tmp.c_str());
  if (st != CAIRO_STATUS_SUCCESS) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + cairo_status_to_string(st));
  }
  publish(tmp, path);
}

}  // namespace mesoshock::output
