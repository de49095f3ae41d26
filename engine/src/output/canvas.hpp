#pragma once
// The one drawing layer of every figure: a cairo image surface and its context, text in DejaVu
// Sans, PNG out through write-then-rename.
//
// Why cairo: it is the 2D library GTK, Firefox and R's graphics devices draw with, packaged in
// Debian (libcairo2, ~1 MB) and already on any machine with a desktop; it anti-aliases lines and
// text, writes PNG itself, and needs no interpreter, so the server and the CLI draw figures
// without Python. Text uses cairo's "toy" font API with fontconfig's DejaVu Sans
// (fonts-dejavu-core), which has the glyphs units need (µ, ³, φ, ω, –). matplotlib would give
// the same look only by shipping Python and NumPy with the CLI.
#include <cairo.h>

#include <cstdint>
#include <string>

namespace mesoshock::output {

// 0xRRGGBB
using Colour = std::uint32_t;
// Text and axes are drawn in kInk, a near-black, so that pure black in a figure is void in a map
// and nothing else (tests count it).
constexpr Colour kInk = 0x262626;
constexpr Colour kBlack = 0x000000, kWhite = 0xffffff, kGrey = 0x808080, kGridGrey = 0xe0e0e0;

struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // pixels, y down
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

enum class HAlign { kLeft, kCentre, kRight };
enum class VAlign { kTop, kMiddle, kBaseline, kBottom };

class Canvas {
 public:
  Canvas(int width, int height);  // white
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  cairo_t* cr() const { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }

  void colour(Colour c, double alpha = 1.0) const;
  void fill_rect(const Rect& r, Colour c) const;
  void stroke_rect(const Rect& r, Colour c, double line_width) const;
  void line(double x0, double y0, double x1, double y1, Colour c, double width,
            bool dashed = false) const;
  // An arrow from (x0, y0) to (x1, y1), the head at the end.
  void arrow(double x0, double y0, double x1, double y1, Colour c, double width) const;

  // UTF-8 text of the given size (px) at (x, y), aligned as asked, rotated by angle (radians,
  // counter-clockwise on screen) about (x, y).
  void text(double x, double y, const std::string& s, double size, HAlign h = HAlign::kLeft,
            VAlign v = VAlign::kBaseline, Colour c = kInk, bool bold = false,
            double angle = 0) const;
  double text_width(const std::string& s, double size, bool bold = false) const;

  // PNG (8-bit RGB) under a temporary name, renamed when whole; throws std::runtime_error
  // naming path.
  void write_png(const std::string& path) const;

 private:
  void font(double size, bool bold) const;
  int width_, height_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

}  // namespace mesoshock::output
