// PNG encoding (libpng) and the particle material map, the analogue of the paper's Fig. 5(a):
// each material slot in its own colour, void black, the piston face at the bottom.
#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <stdexcept>

#include "output/output_internal.hpp"

namespace mesoshock {
namespace output {

namespace {

// libpng reports errors by longjmp back to the setjmp below; nothing with a destructor lives in
// this frame, and nothing set before setjmp is modified after it.
bool encode(std::FILE* fp, const Image& img) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height),
               8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < img.height; ++y)
    png_write_row(png, &img.rgb[static_cast<size_t>(y) * img.width * 3]);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_png(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0)
    throw std::runtime_error("write_png: " + path + ": empty image");
  const std::string tmp = temporary_path(path);
  std::FILE* fp = std::fopen(tmp.c_str(), "wb");
  if (!fp) throw std::runtime_error("write_png: cannot create " + tmp);
  bool ok = encode(fp, img);
  if (std::fclose(fp) != 0) ok = false;
  if (!ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("write_png: cannot write " + path);
  }
  publish(tmp, path);
}

}  // namespace output

std::uint32_t material_colour(int material) {
  // Tableau 10: distinct for neighbours, readable on black.
  static constexpr std::uint32_t kPalette[] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                               0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  if (material <= 0) return 0x000000;
  return kPalette[(material - 1) % 10];
}

void write_material_png(const std::string& path, const FieldSnapshot& s) {
  const auto it = std::find(s.names.begin(), s.names.end(), "material");
  if (it == s.names.end())
    throw std::runtime_error("write_material_png: " + path + ": snapshot has no material field");
  const std::vector<float>& m = s.values[static_cast<size_t>(it - s.names.begin())];
  if (s.nx <= 0 || s.ny <= 0 || m.size() != static_cast<size_t>(s.nx) * s.ny)
    throw std::runtime_error("write_material_png: " + path + ": material field is not nx*ny");
  // Whole-number magnification so that cells stay square blocks of one colour.
  const int scale = std::max(1, static_cast<int>(std::ceil(400.0 / std::max(s.nx, s.ny))));
  output::Image img(s.nx * scale, s.ny * scale, 0x000000);
  for (int j = 0; j < s.ny; ++j) {
    const int row = (s.ny - 1 - j) * scale;  // y up: j = 0 at the bottom
    for (int i = 0; i < s.nx; ++i) {
      const float v = m[static_cast<size_t>(j) * s.nx + i];
      const int id =
          std::isfinite(v) ? static_cast<int>(std::lround(std::clamp(v, -1e6f, 1e6f))) : 0;
      img.fill_rect(i * scale, row, (i + 1) * scale - 1, row + scale - 1, material_colour(id));
    }
  }
  output::write_png(path, img);
}

}  // namespace mesoshock
