// PNG figures read back with libpng: sizes, the material map's colours and orientation, the
// profile plot's curves; an example of each from a real packing is left in the build tree.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesoshock/output.hpp"
#include "mesoshock/scene.hpp"

namespace {

namespace fs = std::filesystem;
using mesoshock::FieldSnapshot;
using mesoshock::ProfileFrame;

struct Rgb {
  int width = 0, height = 0;
  std::vector<std::uint8_t> px;
  std::uint32_t at(int x, int y) const {
    const std::uint8_t* p = &px[(static_cast<size_t>(y) * width + x) * 3];
    return (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  }
};

// libpng's simplified reader: any valid PNG decodes to 8-bit RGB.
Rgb read_png(const std::string& path) {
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

fs::path out_dir() {
  const fs::path d = fs::path(MESOSHOCK_BINARY_DIR) / "test_output" / "png";
  fs::create_directories(d);
  return d;
}

FieldSnapshot material_snapshot(int nx, int ny) {
  FieldSnapshot s;
  s.nx = nx;
  s.ny = ny;
  s.dx = s.dy = 1e-8;
  s.names = {"density", "material"};
  s.values.assign(2, std::vector<float>(static_cast<size_t>(nx) * ny, 0.0f));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      s.values[1][static_cast<size_t>(j) * nx + i] = static_cast<float>((i + 2 * j) % 5);
  return s;
}

TEST(MaterialPng, ColoursOrientationAndSize) {
  const std::string path = (out_dir() / "material_small.png").string();
  const FieldSnapshot s = material_snapshot(20, 10);
  mesoshock::write_material_png(path, s);
  const Rgb img = read_png(path);
  // 20 x 10 cells magnified by ceil(400 / 20) = 20 to reach 400 px across.
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 200);
  // The fixed palette: void black, slot 1 (material 1) Tableau blue.
  EXPECT_EQ(mesoshock::material_colour(0), 0x000000u);
  EXPECT_EQ(mesoshock::material_colour(1), 0x1f77b4u);
  EXPECT_EQ(mesoshock::material_colour(11), mesoshock::material_colour(1));  // 10 colours repeat
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      // y up: cell row j = 0 is the bottom block of the image. Check each block's centre.
      const int value = (i + 2 * j) % 5;
      const int x = i * 20 + 10, y = (s.ny - 1 - j) * 20 + 10;
      ASSERT_EQ(img.at(x, y), mesoshock::material_colour(value)) << i << " " << j;
    }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(MaterialPng, LargeMeshIsNotMagnified) {
  const std::string path = (out_dir() / "material_large.png").string();
  mesoshock::write_material_png(path, material_snapshot(500, 300));
  const Rgb img = read_png(path);
  EXPECT_EQ(img.width, 500);  // already >= 400 px: one pixel per cell
  EXPECT_EQ(img.height, 300);
}

TEST(MaterialPng, RefusesSnapshotWithoutMaterial) {
  FieldSnapshot s = material_snapshot(4, 4);
  s.names[1] = "pressure";
  EXPECT_THROW(mesoshock::write_material_png((out_dir() / "none.png").string(), s),
               std::runtime_error);
}

// A shock-like frame: energies rising across a front at y = 4 d, internal energy staying behind
// it, kinetic energy with a microkinetic bump at the front (the shape of the paper's Fig. 5b).
ProfileFrame shock_frame(double d, double rho) {
  ProfileFrame f;
  f.time_s = 2.5e-10;
  for (int k = 0; k <= 100; ++k) {
    const double y = k * 0.08 * d, s = 0.5 * (1 - std::tanh((y / d - 4) / 0.6));
    const double bump = std::exp(-std::pow((y / d - 4) / 0.7, 2));
    f.y_m.push_back(y);
    f.e_int.push_back(rho * 24e3 * s);  // 24 kJ/kg behind the shock
    f.e_tkin.push_back(rho * (24e3 * s + 15e3 * bump));
    f.e_mkin.push_back(rho * 15e3 * bump);
  }
  return f;
}

TEST(ProfilesPng, AxesCurvesAndLegend) {
  const std::string path = (out_dir() / "profiles.png").string();
  const double d = 0.81e-6, rho = 8260;
  mesoshock::write_profiles_png(path, shock_frame(d, rho), rho, d);
  const Rgb img = read_png(path);
  ASSERT_EQ(img.width, 800);
  ASSERT_EQ(img.height, 500);
  int red = 0, blue = 0, green = 0, black = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint32_t c = img.at(x, y);
      red += c == 0xd62728, blue += c == 0x1f77b4, green += c == 0x2ca02c, black += c == 0;
    }
  // Each curve spans ~700 px of plot width at 3 px thickness, plus its legend swatch: far more
  // than 500 pixels each; text and axes give thousands of black pixels. A blank or curve-less
  // image fails.
  EXPECT_GT(red, 500);
  EXPECT_GT(blue, 500);
  EXPECT_GT(green, 500);
  EXPECT_GT(black, 2000);
  // The internal energy plateau, 24 kJ/kg, lies on a ~0-40 axis at the left of the plot: some
  // blue within the left tenth of the plot box, in its upper half.
  int blue_left_top = 0;
  for (int y = 40; y < 240; ++y)
    for (int x = 95; x < 160; ++x) blue_left_top += img.at(x, y) == 0x1f77b4;
  EXPECT_GT(blue_left_top, 20);
}

TEST(ProfilesPng, RefusesNonPositiveScales) {
  EXPECT_THROW(
      mesoshock::write_profiles_png((out_dir() / "x.png").string(), shock_frame(1, 1), 0, 1),
      std::runtime_error);
  EXPECT_THROW(
      mesoshock::write_profiles_png((out_dir() / "x.png").string(), shock_frame(1, 1), 1, 0),
      std::runtime_error);
}

TEST(MaterialPng, PackingExample) {
  // The paper's porosity-0.4 bed of 0.74-0.88 um particles, 20 cells per diameter: a picture to
  // look at, and a check that the magnified material map is at least 400 px wide.
  mesoshock::PackingRequest r;
  r.sizes = {{0.74e-6, 0.88e-6, 1.0}};
  r.porosity = 0.4;
  const mesoshock::Packing p = mesoshock::generate_packing(r);
  const double dx = p.mean_diameter / 20;
  const int nx = static_cast<int>(std::ceil(p.width / dx)),
            ny = static_cast<int>(std::ceil(p.height / dx));
  const mesoshock::SlotFractions f = mesoshock::rasterise(p, nx, ny, 0, 0, dx, dx, 8);
  FieldSnapshot s;
  s.nx = nx;
  s.ny = ny;
  s.dx = s.dy = dx;
  s.names = {"material"};
  s.values.assign(1, std::vector<float>(static_cast<size_t>(nx) * ny, 0.0f));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      float best = 0, solid = 0;
      int slot = -1;
      for (int k = 0; k < f.n_slots; ++k) {
        solid += f.at(k, i, j);
        if (f.at(k, i, j) > best) best = f.at(k, i, j), slot = k;
      }
      // Dominant phase: the largest slot unless void (1 - solid) is larger.
      if (slot >= 0 && best >= 1 - solid)
        s.values[0][static_cast<size_t>(j) * nx + i] = slot + 1.0f;
    }
  const std::string path = (out_dir() / "material_packing.png").string();
  mesoshock::write_material_png(path, s);
  const Rgb img = read_png(path);
  EXPECT_GE(img.width, 400);
  // Bottom-left pixel block is the floor corner: void or a particle, never an unknown colour.
  const std::uint32_t c = img.at(0, img.height - 1);
  bool known = false;
  for (int m = 0; m <= p.n_slots; ++m) known = known || c == mesoshock::material_colour(m);
  EXPECT_TRUE(known);
}

}  // namespace
