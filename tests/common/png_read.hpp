// A PNG read back for the figure tests: libpng's simplified reader decodes any valid PNG to
// 8-bit RGB, and pixels are compared as 0xRRGGBB.
#pragma once

#include <gtest/gtest.h>
#include <png.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mesoshock::test {

struct Rgb {
  int width = 0, height = 0;
  std::vector<std::uint8_t> px;
  std::uint32_t at(int x, int y) const {
    const std::uint8_t* p = &px[(static_cast<std::size_t>(y) * width + x) * 3];
    return (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  }
  int count(std::uint32_t c) const {
    int n = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) n += at(x, y) == c;
    return n;
  }
};

inline Rgb read_png(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  EXPECT_NE(png_image_begin_read_from_file(&img, path.c_str()), 0) << path;
  img.format = PNG_FORMAT_RGB;
  Rgb out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.px.resize(PNG_IMAGE_SIZE(img));
  EXPECT_NE(png_image_finish_read(&img, nullptr, out.px.data(), 0, nullptr), 0) << path;
  return out;
}

}  // namespace mesoshock::test
