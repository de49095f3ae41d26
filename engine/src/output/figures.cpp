// The run's figures after the seed paper: Fig. 5 (particle map and energy profiles), Fig. 4
// (density and pressure profiles), Fig. 14 (plastic strain), Fig. 15 (spin). Energies per unit
// volume are converted "into kJ/kg by dividing the computed results by the density of
// completely consolidated material" (section 3.3.2), as the paper's figures are.
#include "mesoshock/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "output/chart_internal.hpp"
#include "output/field_map.hpp"
#include "run/powder_diagnostics.hpp"

namespace mesoshock {
namespace {

using output::Canvas;
using output::Rect;

// Tableau 10 for the particles: distinct for neighbours, readable on black.
constexpr std::uint32_t kPalette[] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                      0x8c564b, 0xe377c2, 0xbcbd22, 0x17becf, 0xaec7e8};
constexpr std::uint32_t kPistonGrey = 0x9a9a9a;
// The paper's curve numbering of Fig. 5(b): total kinetic (1), internal (2), microkinetic (3).
constexpr std::uint32_t kTkin = 0xd62728, kInt = 0x1f77b4, kMkin = 0x2ca02c;

std::string time_text(double t_s) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "t = %.3g ns", t_s * 1e9);
  return buf;
}

void check_context(const std::string& who, const std::string& path, const FigureContext& ctx) {
  if (!(ctx.rho_solid > 0) || !(ctx.mean_diameter > 0))
    throw std::runtime_error(who + ": " + path + ": rho_solid and mean_diameter must be > 0 (got " +
                             std::to_string(ctx.rho_solid) + " kg/m^3, " +
                             std::to_string(ctx.mean_diameter) + " m)");
}

// Rows of the frame that hold powder (density > 0): the piston's own rows and the void above the
// bed carry none, and the x axis spans what is left.
std::vector<std::size_t> data_rows(const ProfileFrame& f) {
  std::vector<std::size_t> k;
  for (std::size_t i = 0; i < f.y_m.size() && i < f.density_kg_m3.size(); ++i)
    if (f.density_kg_m3[i] > 0) k.push_back(i);
  if (k.empty())
    for (std::size_t i = 0; i < f.y_m.size(); ++i) k.push_back(i);
  return k;
}

ChartCurve curve(const ProfileFrame& f, const std::vector<double>& q, double scale, double d,
                 const std::string& label, std::uint32_t colour) {
  ChartCurve c;
  c.label = label;
  c.colour = colour;
  for (std::size_t k : data_rows(f))
    if (k < q.size()) {
      c.x.push_back(f.y_m[k] / d);
      c.y.push_back(q[k] * scale);
    }
  return c;
}

// y/d of complete densification in this frame (section 3.3.2, the arrows of Figs. 5 and 15), when
// the frame has one: the row of complete pore collapse behind the compaction front, more than a
// diameter above the lowest row of powder (the piston face).
std::optional<double> densification_x(const ProfileFrame& f, const FigureContext& ctx) {
  if (!(ctx.porosity0 > 0) || f.porosity.size() != f.y_m.size() ||
      f.density_kg_m3.size() != f.y_m.size() || f.y_m.empty())
    return std::nullopt;
  const std::vector<std::size_t> rows = data_rows(f);
  const double y_front = run::compaction_front(f, ctx.porosity0);
  const auto k = run::complete_densification_row(f, ctx.porosity0, y_front,
                                                 f.y_m[rows.front()] + ctx.mean_diameter);
  if (!k) return std::nullopt;
  return f.y_m[*k] / ctx.mean_diameter;
}

void mark_densification(Chart& ch, const ProfileFrame& f, const FigureContext& ctx) {
  if (const auto x = densification_x(f, ctx))
    ch.vlines.push_back({*x, "complete densification", 0x555555, true});
}

Chart energy_chart(const ProfileFrame& f, const FigureContext& ctx, const std::string& title) {
  // J/m^3 / (kg/m^3) = J/kg; / 1000 = kJ/kg.
  const double s = 1.0 / ctx.rho_solid / 1000.0, d = ctx.mean_diameter;
  Chart ch;
  ch.title = title;
  ch.x_label = "distance y / d (mean particle diameters)";
  ch.y_label = "E (kJ/kg)";
  ch.y_from_zero = true;
  ch.curves = {curve(f, f.e_tkin, s, d, "1  total kinetic", kTkin),
               curve(f, f.e_int, s, d, "2  internal", kInt),
               curve(f, f.e_mkin, s, d, "3  microkinetic", kMkin)};
  mark_densification(ch, f, ctx);
  return ch;
}

std::string header(const FigureContext& ctx, double t_s) {
  return ctx.conditions.empty() ? time_text(t_s) : ctx.conditions + ",  " + time_text(t_s);
}

void fail(const std::string& who, const std::string& path, const std::exception& e) {
  throw std::runtime_error(who + ": " + path + ": " + e.what());
}

}  // namespace

std::uint32_t material_colour(int material, int piston_material) {
  if (material <= 0) return 0x000000;
  if (material == piston_material) return kPistonGrey;
  // Particle slots count from the one after the piston, so the first particle colour is the
  // palette's first whatever the piston's slot.
  const int k = piston_material > 0 && material > piston_material ? material - 2 : material - 1;
  return kPalette[k % 10];
}

void write_compaction_figure(const std::string& path, const FieldSnapshot& fields,
                             const ProfileFrame& frame, const FigureContext& ctx) {
  check_context("write_compaction_figure", path, ctx);
  try {
    const double fs = 17;
    const double aspect = output::map_aspect(fields, ctx);
    // A bed much wider than tall reads best with its profiles underneath; otherwise side by side,
    // as the paper prints them.
    const bool stacked = aspect > 1.6;
    const int W = stacked ? 1400 : 1800;
    const double map_h = stacked ? std::clamp((W - 11 * fs) / aspect + 6 * fs, 260.0, 760.0) : 820;
    const int H = stacked ? static_cast<int>(map_h + 640) : 880;
    Canvas c(W, H);
    const double head = 2.2 * fs;
    c.text(fs, 0.6 * fs, header(ctx, frame.time_s), 1.1 * fs, output::HAlign::kLeft,
           output::VAlign::kTop, output::kInk, true);
    const Rect map_panel =
        stacked ? Rect{fs, head, W - fs, head + map_h} : Rect{fs, head, 0.45 * W, H - fs};
    const Rect prof_panel = stacked ? Rect{fs, head + map_h + fs, W - 2 * fs, H - fs}
                                    : Rect{0.45 * W + fs, head, W - 2 * fs, H - fs};
    output::draw_field_map(c, map_panel, fields, ctx, output::MapKind::kMaterial,
                           "(a) particles (void black)", fs);
    output::draw_chart(c, prof_panel, energy_chart(frame, ctx, "(b) energy profiles"), fs);
    c.write_png(path);
  } catch (const std::runtime_error& e) {
    fail("write_compaction_figure", path, e);
  }
}

void write_energy_profiles(const std::string& path, const ProfileFrame& frame,
                           const FigureContext& ctx) {
  check_context("write_energy_profiles", path, ctx);
  try {
    const double fs = 17;
    Canvas c(1200, 700);
    c.text(fs, 0.6 * fs, header(ctx, frame.time_s), 1.1 * fs, output::HAlign::kLeft,
           output::VAlign::kTop, output::kInk, true);
    output::draw_chart(c, {fs, 2.2 * fs, 1200 - 2 * fs, 700 - fs},
                       energy_chart(frame, ctx, "energy profiles"), fs);
    c.write_png(path);
  } catch (const std::runtime_error& e) {
    fail("write_energy_profiles", path, e);
  }
}

namespace {
// One map figure: the header, then the map of `kind` filling the width. key_width_fs: the
// room the map's key takes beside it, in font sizes (the height follows the bed's aspect).
void write_map_figure(const char* what, const std::string& path, const FieldSnapshot& fields,
                      const FigureContext& ctx, output::MapKind kind, const std::string& title,
                      double key_width_fs) {
  try {
    const double fs = 17, aspect = output::map_aspect(fields, ctx);
    const int W = 1400;
    const int H =
        static_cast<int>(std::clamp((W - key_width_fs * fs) / aspect + 8.5 * fs, 300.0, 1500.0));
    Canvas c(W, H);
    c.text(fs, 0.6 * fs, header(ctx, fields.time_s), 1.1 * fs, output::HAlign::kLeft,
           output::VAlign::kTop, output::kInk, true);
    output::draw_field_map(c, {fs, 2.2 * fs, W - fs, H - fs}, fields, ctx, kind, title, fs);
    c.write_png(path);
  } catch (const std::runtime_error& e) {
    fail(what, path, e);
  }
}
}  // namespace

void write_particle_map(const std::string& path, const FieldSnapshot& fields,
                        const FigureContext& ctx) {
  write_map_figure("write_particle_map", path, fields, ctx, output::MapKind::kMaterial,
                   "particles (void black)", 9);
}

void write_plastic_strain_map(const std::string& path, const FieldSnapshot& fields,
                              const FigureContext& ctx) {
  write_map_figure("write_plastic_strain_map", path, fields, ctx, output::MapKind::kPlasticStrain,
                   "equivalent plastic strain (void black; scale to the 99th percentile)", 14);
}

namespace {

// A profile chart of one frame: distance in mean diameters along x, the field scaled by `scale`
// along y from zero, the densification marked.
Chart profile_chart(const ProfileFrame& f, const FigureContext& ctx, const char* title,
                    const char* y_label, const std::vector<double>& values, double scale,
                    std::uint32_t colour) {
  Chart ch;
  ch.title = title;
  ch.x_label = "distance y / d (mean particle diameters)";
  ch.y_label = y_label;
  ch.y_from_zero = true;
  ch.curves = {curve(f, values, scale, ctx.mean_diameter, "", colour)};
  return ch;
}

// The two-panel figures (Figs 4 and 15): the run's header, one chart above the other.
void write_two_panel_figure(const char* writer, const std::string& path, const ProfileFrame& f,
                            const FigureContext& ctx, Chart top, Chart bottom) {
  check_context(writer, path, ctx);
  try {
    const double fs = 17;
    const int W = 1200, H = 1000;
    Canvas c(W, H);
    c.text(fs, 0.6 * fs, header(ctx, f.time_s), 1.1 * fs, output::HAlign::kLeft,
           output::VAlign::kTop, output::kInk, true);
    mark_densification(top, f, ctx);
    mark_densification(bottom, f, ctx);
    const double mid = 2.2 * fs + (H - 2.2 * fs) / 2;
    output::draw_chart(c, {fs, 2.2 * fs, W - 2 * fs, mid}, top, fs);
    output::draw_chart(c, {fs, mid + 0.5 * fs, W - 2 * fs, H - fs}, bottom, fs);
    c.write_png(path);
  } catch (const std::runtime_error& e) {
    fail(writer, path, e);
  }
}

}  // namespace

void write_density_pressure_figure(const std::string& path, const ProfileFrame& f,
                                   const FigureContext& ctx) {
  Chart rho = profile_chart(f, ctx, "(a) density", "ρ (g/cm³)", f.density_kg_m3, 1e-3, 0x1f77b4);
  if (!rho.curves[0].x.empty())
    rho.curves.push_back({"solid density ρs",
                          0x808080,
                          {rho.curves[0].x.front(), rho.curves[0].x.back()},
                          {ctx.rho_solid * 1e-3, ctx.rho_solid * 1e-3},
                          true,
                          1.5,
                          0});
  write_two_panel_figure(
      "write_density_pressure_figure", path, f, ctx, std::move(rho),
      profile_chart(f, ctx, "(b) pressure", "P (GPa)", f.pressure_pa, 1e-9, 0xd62728));
}

void write_spin_figure(const std::string& path, const ProfileFrame& f, const FigureContext& ctx) {
  write_two_panel_figure("write_spin_figure", path, f, ctx,
                         profile_chart(f, ctx, "(a) spin, mean |ω| over the row (eq. 37)",
                                       "|ω| (1/µs)", f.spin_1_s, 1e-6, 0x9467bd),
                         profile_chart(f, ctx, "(b) microkinetic energy", "Emkin (kJ/kg)", f.e_mkin,
                                       1.0 / ctx.rho_solid / 1000.0, kMkin));
}

std::vector<std::string> write_run_figures(const std::string& prefix, const FieldSnapshot* fields,
                                           const std::vector<ProfileFrame>& frames,
                                           const FigureContext& ctx) {
  std::vector<std::string> out;
  const bool have_map = fields && std::find(fields->names.begin(), fields->names.end(),
                                            "material") != fields->names.end();
  if (have_map && !frames.empty()) {
    out.push_back(prefix + "_compaction.png");
    write_compaction_figure(out.back(), *fields, frames.back(), ctx);
  } else if (have_map) {
    out.push_back(prefix + "_particles.png");
    write_particle_map(out.back(), *fields, ctx);
  } else if (!frames.empty()) {
    out.push_back(prefix + "_profiles.png");
    write_energy_profiles(out.back(), frames.back(), ctx);
  }
  // Frames from an older server may carry the energies only.
  auto has = [&](const std::vector<double>& q) { return !q.empty(); };
  if (!frames.empty() && (has(frames.back().density_kg_m3) || has(frames.back().pressure_pa))) {
    out.push_back(prefix + "_density_pressure.png");
    write_density_pressure_figure(out.back(), frames.back(), ctx);
  }
  if (!frames.empty() && has(frames.back().spin_1_s)) {
    out.push_back(prefix + "_spin.png");
    write_spin_figure(out.back(), frames.back(), ctx);
  }
  if (have_map) {
    const auto it = std::find(fields->names.begin(), fields->names.end(), "plastic_strain");
    if (it != fields->names.end()) {
      const auto& v = fields->values[static_cast<std::size_t>(it - fields->names.begin())];
      if (std::any_of(v.begin(), v.end(), [](float x) { return x > 0; })) {
        out.push_back(prefix + "_plastic_strain.png");
        write_plastic_strain_map(out.back(), *fields, ctx);
      }
    }
  }
  return out;
}

}  // namespace mesoshock
