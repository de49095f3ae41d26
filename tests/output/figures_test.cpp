// The figures (cairo) read back with libpng: each writer on a real run of the paper's bed and on
// synthetic fields whose answer is known; sizes, the colours that must be there, and the map's
// black pixels against the field's void fraction. Every figure is left in the build tree
// (test_output/figures) to be looked at.
#include "mesoshock/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/png_read.hpp"
#include "mesoshock/material.hpp"
#include "mesoshock/run.hpp"
#include "output/canvas.hpp"
#include "output/field_map.hpp"

namespace {

namespace fs = std::filesystem;
using mesoshock::FieldSnapshot;
using mesoshock::FigureContext;
using mesoshock::ProfileFrame;

using mesoshock::test::read_png;
using mesoshock::test::Rgb;

fs::path out_dir() {
  const fs::path d = fs::path(MESOSHOCK_BINARY_DIR) / "test_output" / "figures";
  fs::create_directories(d);
  return d;
}

// One small run of the paper's Ni alloy 1 bed (porosity 0.4, 0.74-0.88 µm, 0.75 km/s), shared
// by the tests: about a second at the fast preset.
const mesoshock::PowderRunResult& paper_run() {
  static const mesoshock::PowderRunResult r = [] {
    mesoshock::PowderRunConfig c;
    c.material = *mesoshock::find_material("ni-alloy-1");
    c.porosity = 0.4;
    c.sizes = {{0.74e-6, 0.88e-6, 1.0}};
    c.piston_velocity = 750;
    c.particles_across = 6;
    c.particles_along = 4;
    c.fidelity = mesoshock::Fidelity::kFast;
    return mesoshock::run_powder(c, nullptr, nullptr);
  }();
  return r;
}

FigureContext paper_context() {
  FigureContext ctx;
  ctx.conditions = "ni-alloy-1, φ0 = 0.40, u = 0.75 km/s, d = 0.74–0.88 µm";
  ctx.rho_solid = paper_run().rho_solid;
  ctx.mean_diameter = paper_run().mean_diameter;
  ctx.porosity0 = 0.4;
  return ctx;
}

// Share of void (material 0) among the cells a map shows.
double void_fraction(const FieldSnapshot& s, const mesoshock::output::MapRows& r) {
  const auto& m = mesoshock::output::field(s, "material");
  double v = 0;
  for (int j = r.j0; j <= r.j1; ++j)
    for (int i = 0; i < s.nx; ++i) v += m[static_cast<size_t>(j) * s.nx + i] == 0.0f;
  return v / (static_cast<double>(r.j1 - r.j0 + 1) * s.nx);
}

// Share of pure-black pixels inside the rectangle the map's cells were drawn in. Text and axes
// are drawn in a near-black (kInk), so pure black is void and nothing else.
double black_fraction(const Rgb& img, const mesoshock::output::Rect& m) {
  double black = 0, all = 0;
  for (int y = static_cast<int>(m.y0); y < static_cast<int>(m.y1); ++y)
    for (int x = static_cast<int>(m.x0); x < static_cast<int>(m.x1); ++x) {
      black += img.at(x, y) == 0x000000;
      ++all;
    }
  return black / all;
}

// The map drawn alone on a canvas, so the test knows where its cells landed.
void check_map_void(const FieldSnapshot& s, const FigureContext& ctx,
                    mesoshock::output::MapKind kind, const std::string& name) {
  mesoshock::output::Canvas c(1200, 700);
  const mesoshock::output::Rect m =
      mesoshock::output::draw_field_map(c, {0, 0, 1200, 700}, s, ctx, kind, name, 17);
  const std::string path = (out_dir() / (name + ".png")).string();
  c.write_png(path);
  const Rgb img = read_png(path);
  const mesoshock::output::MapRows rows = mesoshock::output::map_rows(s, ctx);
  // Cells are scaled by nearest-neighbour sampling at a non-whole factor: a cell covers its area
  // to within one pixel row and column, and the map's outer edge is blended with white. On maps
  // of several hundred pixels a side that moves the share by well under 0.01.
  EXPECT_NEAR(black_fraction(img, m), void_fraction(s, rows), 0.01) << name;
  EXPECT_GT(m.width(), 300) << name;
}

// Synthetic bed: 60 x 40 cells, piston (material 1) in rows 0-5, discs of slots 2-4 above it,
// void between them, nothing above row 33.
FieldSnapshot disc_bed() {
  FieldSnapshot s;
  s.nx = 60;
  s.ny = 40;
  s.dx = s.dy = 0.05e-6;
  s.time_s = 1e-9;
  s.names = {"material", "plastic_strain"};
  s.values.assign(2, std::vector<float>(static_cast<size_t>(s.nx) * s.ny, 0.0f));
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      const size_t k = static_cast<size_t>(j) * s.nx + i;
      float m = 0;
      if (j < 6) m = 1;
      const int ci = i / 10, cj = (j - 6) / 10;
      const double dx = i - (ci * 10 + 4.5), dy = j - 6 - (cj * 10 + 4.5);
      if (j >= 6 && j < 36 && dx * dx + dy * dy < 20.0) m = static_cast<float>(2 + (ci + cj) % 3);
      s.values[0][k] = m;
      s.values[1][k] = m > 0 ? static_cast<float>(0.1 * (i % 7)) : 0.0f;
    }
  return s;
}

TEST(Figures, MapsBlackIsTheVoidFraction) {
  FigureContext ctx;
  ctx.mean_diameter = 0.5e-6;  // 10 cells: half a diameter of piston (5 rows) stays in view
  const FieldSnapshot s = disc_bed();
  const auto rows = mesoshock::output::map_rows(s, ctx);
  // Piston rows 0-5: half a diameter (5 rows) of it below its top stays, rows 1-5; the top
  // disc row is 34, and one row above it is shown.
  EXPECT_EQ(rows.j0, 1);
  EXPECT_EQ(rows.j1, 35);
  check_map_void(s, ctx, mesoshock::output::MapKind::kMaterial, "disc_bed_material");
  check_map_void(s, ctx, mesoshock::output::MapKind::kPlasticStrain, "disc_bed_strain");

  const auto& r = paper_run();
  check_map_void(r.final_fields, paper_context(), mesoshock::output::MapKind::kMaterial,
                 "paper_material");
  check_map_void(r.final_fields, paper_context(), mesoshock::output::MapKind::kPlasticStrain,
                 "paper_strain");
}

TEST(Figures, PistonIsCroppedToHalfADiameter) {
  // The paper run's final map: the piston has pushed up from the mesh bottom, so its layer is
  // many diameters thick; the map keeps half a diameter of it below the lowest particle.
  const auto& r = paper_run();
  const auto rows = mesoshock::output::map_rows(r.final_fields, paper_context());
  const auto& m = mesoshock::output::field(r.final_fields, "material");
  int lowest_particle = r.final_fields.ny;
  for (int j = 0; j < r.final_fields.ny; ++j)
    for (int i = 0; i < r.final_fields.nx; ++i)
      if (m[static_cast<size_t>(j) * r.final_fields.nx + i] >= 2)
        lowest_particle = std::min(lowest_particle, j);
  const int half_d = static_cast<int>(std::lround(0.5 * r.mean_diameter / r.final_fields.dy));
  EXPECT_GT(lowest_particle, half_d);  // there is piston below to crop
  EXPECT_EQ(rows.j0, lowest_particle - half_d);
}

TEST(Figures, EveryRunFigureIsDrawn) {
  const auto& r = paper_run();
  const std::string prefix = (out_dir() / "paper").string();
  const std::vector<std::string> paths =
      mesoshock::write_run_figures(prefix, &r.final_fields, r.frames, paper_context());
  ASSERT_EQ(paths.size(), 4u);
  EXPECT_EQ(paths[0], prefix + "_compaction.png");
  EXPECT_EQ(paths[1], prefix + "_density_pressure.png");
  EXPECT_EQ(paths[2], prefix + "_spin.png");
  EXPECT_EQ(paths[3], prefix + "_plastic_strain.png");
  for (const std::string& p : paths) EXPECT_FALSE(fs::exists(p + ".tmp")) << p;

  const Rgb fig5 = read_png(paths[0]);
  // A bed 6 diameters across and ~3 high once the piston is cropped is wider than 1.6:1, so the
  // profiles go underneath at 1400 px wide.
  EXPECT_EQ(fig5.width, 1400);
  EXPECT_GT(fig5.height, 800);
  // The three curves (2.5 px wide over ~1100 px of plot) and the map's void: thousands of pixels
  // of each curve colour; a blank or curve-less figure has none. (The map's slots 1, 3, 4 share
  // these colours too, so the count is a floor, not the curves' length.)
  for (std::uint32_t c : {0xd62728u, 0x1f77b4u, 0x2ca02cu}) EXPECT_GT(fig5.count(c), 1000) << c;
  EXPECT_GT(fig5.count(0x000000), 500);  // void in the map

  const Rgb fig4 = read_png(paths[1]);
  EXPECT_EQ(fig4.width, 1200);
  EXPECT_EQ(fig4.height, 1000);
  EXPECT_GT(fig4.count(0x1f77b4), 800);  // density curve
  EXPECT_GT(fig4.count(0xd62728), 800);  // pressure curve
  const Rgb fig15 = read_png(paths[2]);
  EXPECT_GT(fig15.count(0x9467bd), 800);  // spin curve
  EXPECT_GT(fig15.count(0x2ca02c), 800);  // microkinetic energy curve
  EXPECT_GT(read_png(paths[3]).count(0x000000), 500);
}

TEST(Figures, LegendStaysClearOfTheCurves) {
  // Curves filling the whole top right (a rising line to the right edge at the top): the
  // legend must take another corner or the side, so no legend pixel (its white box) may hide
  // the top-right corner's curve. The curve's colour is counted in the top-right 60 x 60 px of
  // the plot area, which the curve crosses.
  mesoshock::Chart ch;
  ch.x_label = "x";
  ch.y_label = "y";
  mesoshock::ChartCurve up{"rising", 0xd62728, {0, 1, 2, 3, 4, 5}, {0, 1, 2, 3, 4, 5}};
  mesoshock::ChartCurve flat{"flat", 0x1f77b4, {0, 5}, {4.6, 4.6}};
  ch.curves = {up, flat};
  const std::string path = (out_dir() / "legend.png").string();
  mesoshock::write_chart_png(path, ch, 800, 600);
  const Rgb img = read_png(path);
  ASSERT_EQ(img.width, 800);
  ASSERT_EQ(img.height, 600);
  // The rising curve ends at the top-right corner of the plot: find its last column there.
  int top_right_red = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 600; x < 800; ++x) top_right_red += img.at(x, y) == 0xd62728;
  EXPECT_GT(top_right_red, 50);
}

TEST(Figures, RegimeMapChart) {
  // The regime map as a study will draw it: porosity x velocity points with their majority label
  // and share, Nesterenko's P_c1 / P_c2 as curves, a transition with its interval.
  mesoshock::Chart ch;
  ch.title = "regime map, ni-alloy-1";
  ch.x_label = "initial porosity φ0";
  ch.y_label = "u (km/s)";
  ch.y_log = true;
  ch.curves.push_back({"P_c1", 0x555555, {0.1, 0.4, 0.6}, {0.2, 0.35, 0.5}, true});
  ch.curves.push_back({"P_c2", 0x111111, {0.1, 0.4, 0.6}, {0.6, 0.9, 1.3}, false});
  for (double phi : {0.2, 0.4})
    for (double u : {0.22, 0.75, 1.1}) {
      mesoshock::ChartPoint p;
      p.x = phi;
      p.y = u;
      p.text = u < 0.5 ? "QS 100%" : "D 67%";
      p.colour = u < 0.5 ? 0x1f77b4 : 0xd62728;
      p.legend = u < 0.5 ? "quasistatic" : "dynamic";
      ch.points.push_back(p);
    }
  mesoshock::ChartPoint t;
  t.x = 0.4;
  t.y = 0.45;
  t.y_lo = 0.22;
  t.y_hi = 0.75;
  t.marker = 'd';
  t.colour = 0x2ca02c;
  t.legend = "transition (interval)";
  ch.points.push_back(t);
  const std::string path = (out_dir() / "regime_map.png").string();
  mesoshock::write_chart_png(path, ch, 1000, 700);
  const Rgb img = read_png(path);
  EXPECT_EQ(img.width, 1000);
  EXPECT_EQ(img.height, 700);
  // Three quasistatic and three dynamic markers and the legend's (r = 6.4 px: ~100 px of exact
  // colour each inside the anti-aliased rim) and the transition's bar spanning 0.22-0.75 on a
  // log axis (~150 px tall).
  EXPECT_GT(img.count(0x1f77b4), 200);
  EXPECT_GT(img.count(0xd62728), 200);
  EXPECT_GT(img.count(0x2ca02c), 150);
}

TEST(Figures, BadInputNamesThePathAndWhatIsWrong) {
  FieldSnapshot s = disc_bed();
  s.names[0] = "pressure";
  FigureContext ctx = paper_context();
  const std::string path = (out_dir() / "bad.png").string();
  try {
    mesoshock::write_particle_map(path, s, ctx);
    FAIL() << "no material field accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no material field"), std::string::npos) << e.what();
  }
  ctx.rho_solid = 0;
  EXPECT_THROW(mesoshock::write_compaction_figure(path, disc_bed(), paper_run().frames.back(), ctx),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

}  // namespace
