#include "figure_context.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "job_kind.hpp"
#include "mesoshock/material.hpp"

namespace mesoshock::service {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

FigureContext figure_context(const v1::JobSpec& given, double mean_diameter_m) {
  FigureContext ctx;
  const v1::JobSpec spec = upgraded_spec(given);
  const JobKind kind = job_kind(spec);
  const v1::PowderJob& powder = spec.powder();
  const v1::MaterialRef ref = kind == JobKind::kPowder            ? powder.material()
                              : kind == JobKind::kSlab            ? spec.solid_slab().material()
                              : spec.scene().materials_size() > 0 ? spec.scene().materials(0)
                                                                  : v1::MaterialRef{};
  std::string name = ref.name();
  if (ref.has_params()) {
    ctx.rho_solid = ref.params().rho0_g_cc() * 1000.0;
    if (name.empty()) name = ref.params().name().empty() ? "custom material" : ref.params().name();
  } else if (!name.empty()) {
    if (auto m = find_material(name)) ctx.rho_solid = m->rho0;
  }
  if (!(ctx.rho_solid > 0)) ctx.rho_solid = 1000.0;

  double sum = 0, wsum = 0, dmin = 0, dmax = 0;
  for (const auto& s : powder.sizes()) {
    const double w = s.weight() > 0 ? s.weight() : 1.0;
    sum += w * 0.5 * (s.d_min_um() + s.d_max_um());
    wsum += w;
    dmin = dmin > 0 ? std::min(dmin, s.d_min_um()) : s.d_min_um();
    dmax = std::max(dmax, s.d_max_um());
  }
  ctx.mean_diameter = mean_diameter_m > 0     ? mean_diameter_m
                      : (wsum > 0 && sum > 0) ? sum / wsum * 1e-6
                                              : 1e-6;
  switch (kind) {
    case JobKind::kScene:
      ctx.piston_material = 0;
      ctx.conditions = "general scene" + (name.empty() ? std::string() : ", " + name);
      return ctx;
    case JobKind::kSlab:
      ctx.piston_material = 0;
      ctx.conditions =
          name + " slab, u = " + fmt("%.3g", spec.solid_slab().velocity_km_s()) + " km/s";
      return ctx;
    case JobKind::kPowder:
      break;
  }
  ctx.porosity0 = powder.porosity();
  ctx.piston_material = 1;
  ctx.conditions = name + ", φ0 = " + fmt("%.2f", powder.porosity()) +
                   ", u = " + fmt("%.3g", powder.velocity_km_s()) + " km/s";
  if (dmax > 0) ctx.conditions += ", d = " + fmt("%.3g", dmin) + "–" + fmt("%.3g", dmax) + " µm";
  return ctx;
}

}  // namespace mesoshock::service
