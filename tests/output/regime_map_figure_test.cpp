// The regime map's PNG (mesoshock map --png): drawn from a map's data, read back with libpng,
// and each grid point's pixel checked against its majority label's colour where the chart's own
// axes put it (the chart is drawn a second time on a scratch canvas to get those axes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "../common/png_read.hpp"
#include "mesoshock/figures.hpp"
#include "mesoshock/regime_map.hpp"
#include "output/canvas.hpp"
#include "output/chart_internal.hpp"

namespace {

namespace fs = std::filesystem;
using mesoshock::Regime;

using mesoshock::test::read_png;
using mesoshock::test::Rgb;

// Two porosities by three velocities of ni-alloy-1 as `mesoshock map` measured them at fast
// (docs/studies.md), Nesterenko's velocities at each porosity and one transition with a
// finder's interval (narrower than the grid's spacing, clear of the grid's points).
mesoshock::RegimeMapData example_map() {
  mesoshock::RegimeMapData d;
  d.material = "ni-alloy-1";
  d.d_min_um = 0.74;
  d.d_max_um = 0.88;
  d.fidelity = "fast";
  d.porosities = {0.19, 0.4};
  d.velocities_km_s = {0.3, 0.5, 0.75};
  const Regime qs = Regime::kQuasistatic, qdl = Regime::kQuasistaticDynamicLocally,
               dyn = Regime::kDynamic;
  const Regime label[2][3] = {{qs, dyn, dyn}, {qs, qdl, dyn}};
  const double share[2][3] = {{1, 1, 1}, {1, 0.5, 1}};
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k)
      d.cells.push_back({d.porosities[i], d.velocities_km_s[k], 2, label[i][k], share[i][k], 0, 0});
  d.nesterenko = {{0.19, 4.52, 8.54, 0.46, 0.65}, {0.4, 3.17, 6.29, 0.5083, 0.7189}};
  d.transitions.push_back({0.4, qdl, dyn, 0.668, 0.64, 0.70, 5.82});
  return d;
}

TEST(RegimeMapFigure, EachPointIsDrawnInItsMajorityColourWhereTheAxesPutIt) {
  const mesoshock::RegimeMapData d = example_map();
  const fs::path dir = fs::path(MESOSHOCK_BINARY_DIR) / "test_output" / "figures";
  fs::create_directories(dir);
  const std::string path = (dir / "regime_map_study.png").string();
  mesoshock::write_regime_map_png(path, d, 1000, 700);
  const Rgb img = read_png(path);
  ASSERT_EQ(img.width, 1000);
  ASSERT_EQ(img.height, 700);

  // The same chart on a scratch canvas of the same size and font (write_chart_png's height/38)
  // gives the data-to-pixel map the PNG was drawn with.
  mesoshock::output::Canvas scratch(1000, 700);
  const mesoshock::output::PlotFrame f = mesoshock::output::draw_chart(
      scratch, {0, 0, 1000.0, 700.0}, mesoshock::regime_map_chart(d), 700 / 38.0);
  // A marker's radius is 0.35 x 18.4 px = 6.4 px: its centre pixel is its exact fill colour
  // (anti-aliasing touches only the rim), so the colour is asserted exactly.
  for (const auto& c : d.cells) {
    SCOPED_TRACE("porosity " + std::to_string(c.porosity) + ", " + std::to_string(c.velocity_km_s) +
                 " km/s");
    const int x = static_cast<int>(std::lround(f.px(c.porosity)));
    const int y = static_cast<int>(std::lround(f.py(c.velocity_km_s)));
    ASSERT_TRUE(x > 0 && x < img.width && y > 0 && y < img.height);
    EXPECT_EQ(img.at(x, y), mesoshock::regime_style(c.majority).colour);
  }
  // The transition's bar: its interval 0.64-0.70 km/s at porosity 0.4, a 1.5 px line, so the
  // column at the porosity holds its green at 0.69 km/s (about 25 px above u*, past the
  // diamond's 8.4 px half-height, and below the D point at 0.75: nothing else is drawn there;
  // the column is searched +-1 px for the line). A 1.5 px line whose centre falls between
  // pixels covers none fully, so a pixel counts as the bar's if it is the bar's green blended
  // with the white plot: green above red and blue by at least half of the bar's own margin
  // (0xa0 against 0x2c).
  const double y_mid = f.py(0.69);
  bool green = false;
  for (int dx = -1; dx <= 1; ++dx) {
    const std::uint32_t c =
        img.at(static_cast<int>(std::lround(f.px(0.4))) + dx, static_cast<int>(std::lround(y_mid)));
    const int r = (c >> 16) & 0xff, g = (c >> 8) & 0xff, b = c & 0xff;
    green |= g - r >= 0x3a && g - b >= 0x3a;
  }
  EXPECT_TRUE(green);
  // The velocity axis holds Nesterenko's u_c1 and u_c2 (the curves are in the axes, not clipped
  // away): both lie inside the plotted range.
  EXPECT_LE(f.y_lo, 0.46);
  EXPECT_GE(f.y_hi, 0.7189);
}

TEST(RegimeMapFigure, PointsSayTheirLabelAndShare) {
  const mesoshock::Chart ch = mesoshock::regime_map_chart(example_map());
  // Six cells and one transition (drawn last, over the grid's markers); the cell at porosity
  // 0.4, 0.5 km/s is QDL in half of its packings; the transition's text names its boundary
  // and u*.
  ASSERT_EQ(ch.points.size(), 7u);
  EXPECT_EQ(ch.points[4].text, "QDL 50%");
  EXPECT_EQ(ch.points[6].text, "QDL→D 0.668");
  EXPECT_FALSE(ch.y_log);
  ASSERT_EQ(ch.curves.size(), 2u);
  EXPECT_DOUBLE_EQ(ch.curves[0].y[1], 0.5083);  // u_c1 at porosity 0.4
}

// Dark pixels (text, the frame and the curves are dark; grid lines and the markers' colours
// are not) in the rectangle [x0, x1] x [y0, y1] of the image.
int dark_pixels(const Rgb& img, int x0, int x1, int y0, int y1) {
  int n = 0;
  for (int y = std::max(y0, 0); y <= std::min(y1, img.height - 1); ++y)
    for (int x = std::max(x0, 0); x <= std::min(x1, img.width - 1); ++x) {
      const std::uint32_t c = img.at(x, y);
      n += ((c >> 16) & 0xff) < 0x80 && ((c >> 8) & 0xff) < 0x80 && (c & 0xff) < 0x80;
    }
  return n;
}

TEST(RegimeMapFigure, ALabelOnTopOfAnEarlierOneIsLeftOut) {
  // A transition at 0.509 km/s beside the grid point at 0.5 (porosity 0.4, the right column,
  // whose texts are written to the left of the markers): about 10 px apart on a 700 px image,
  // their texts (16 px tall) would overlap. The grid point's text gives way though the
  // transition comes after it among the points; its marker stays.
  mesoshock::RegimeMapData d = example_map();
  d.transitions = {
      {0.4, Regime::kQuasistatic, Regime::kQuasistaticDynamicLocally, 0.509, 0.505, 0.513, 3.7}};
  // Nesterenko's velocities flat and away from 0.5 km/s, so no curve crosses the texts.
  d.nesterenko = {{0.19, 4.0, 7.0, 0.35, 0.72}, {0.4, 4.0, 7.0, 0.35, 0.72}};
  const fs::path dir = fs::path(MESOSHOCK_BINARY_DIR) / "test_output" / "figures";
  fs::create_directories(dir);
  const std::string fixed = (dir / "regime_map_labels.png").string();
  const std::string raw = (dir / "regime_map_labels_overlapping.png").string();
  mesoshock::write_regime_map_png(fixed, d, 1000, 700);
  mesoshock::write_chart_png(raw, mesoshock::regime_map_chart(d), 1000, 700);

  mesoshock::output::Canvas scratch(1000, 700);
  const mesoshock::output::PlotFrame f = mesoshock::output::draw_chart(
      scratch, {0, 0, 1000.0, 700.0}, mesoshock::regime_map_chart(d), 700 / 38.0);
  // The grid point's text ends 0.6 font (11 px) left of its marker and is about 4 font sizes
  // wide; the rows 3-6 px below its centre are below the transition's text (centred 10 px
  // higher, its glyphs at most 6 px below its centre), so only the grid point's text inks
  // them. The transition's diamond (8.4 px half-height) and its bar (down to 0.505 km/s) end
  // above the grid point's centre pixel.
  const int x = static_cast<int>(std::lround(f.px(0.4)));
  const int y = static_cast<int>(std::lround(f.py(0.5)));
  ASSERT_GT(y - static_cast<int>(std::lround(f.py(0.509))), 9);
  ASSERT_GT(y - static_cast<int>(std::lround(f.py(0.505))), 2);
  const int x0 = x - 11 - 60, x1 = x - 12;
  EXPECT_GT(dark_pixels(read_png(raw), x0, x1, y + 3, y + 6), 10);   // the text is there
  EXPECT_EQ(dark_pixels(read_png(fixed), x0, x1, y + 3, y + 6), 0);  // and left out
  // The marker still says the grid point's label.
  EXPECT_EQ(read_png(fixed).at(x, y),
            mesoshock::regime_style(Regime::kQuasistaticDynamicLocally).colour);
}

TEST(RegimeMapFigure, AMapWithoutCellsIsRefused) {
  EXPECT_THROW(mesoshock::regime_map_chart({}), std::invalid_argument);
}

}  // namespace
