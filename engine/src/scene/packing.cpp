// generate_packing(): the geometry of section 3.1 of the seed paper.
//
// 1. Diameters are drawn by Monte Carlo from the requested distribution (uniform on an interval,
//    or a weighted mixture of intervals).
// 2. They are packed by pseudo-gravity deposition (deposition.cpp) until the packing is
//    complete above H0 = particles_along * E[d] plus one mean diameter (so no later disk could
//    still reach below H0). The bed is [0, W0] x [0, H0] with W0 = particles_across * E[d]:
//    - BedSides::kWalls (default): the deposition box is the bed, its side walls the solver's
//      symmetry planes. Disks against a flat wall stack into an ordered layer with large pores
//      (porosity 0.24-0.40 in the outermost diameter-wide bands of a 10-across bed at
//      phi = 0.19, against 0.11-0.22 inside), which the symmetry planes mirror into channels.
//    - BedSides::kCut: the bed is a window cut from the middle of a box two largest diameters
//      wider on each side, so its sides are bulk packing (section 3.1 rejects pores of sizes
//      that real powders lack, because they jet); the raw packing is then at 0.19-0.21
//      porosity, the paper's "approximately 80%" (0.22-0.25 with the walls).
//    Disks wholly outside the bed are dropped, disks crossing its edges are clipped by it, and
//    disks reaching less than a quarter radius into it are dropped (slivers: see is_sliver).
//    The floor stays a wall in both: it is the piston face.
// 3. The paper packs the distribution scaled by S and rescales the packed diameters by 1/S with
//    the centres fixed; S is chosen so that the bed has the requested porosity. Equivalently (and
//    so the final particles have exactly the drawn diameters, as the paper keeps "the original
//    size distribution"): with the packing done at the drawn diameters, find S by bisection such
//    that the disks shrunk by 1/S about their centres give the porosity, then magnify the whole
//    bed by S. Final bed: width S W0, height S H0, diameters as drawn.
// 4. Porosity is exact: sum of disk-rectangle intersection areas when S >= 1 (disks do not
//    overlap). Below the packing's own porosity (~0.2) S < 1 and disks overlap (sintered necks);
//    then the exact area of the union (Green's theorem) is used. Porosity 0 exactly is a solid
//    block (Packing::solid_bed) with no disks.
// 5. Touching disks are coloured into material slots (colouring.cpp); "touching" means closer
//    than contact_gap in the final bed or in the deposited packing, since at porosity >= 0.3
//    the rescale has opened every contact wider than the default gap.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mesoshock/spec_limits.hpp"
#include "scene/scene_internal.hpp"

namespace mesoshock {
namespace {

template <class T>
[[noreturn]] void reject(const std::string& field, const std::string& allowed, T got) {
  std::ostringstream os;
  os << field << " must be " << allowed << " (got " << got << ")";
  throw std::invalid_argument(os.str());
}

void validate(const PackingRequest& req) {
  if (req.sizes.empty()) throw std::invalid_argument("sizes must list at least one interval");
  for (size_t k = 0; k < req.sizes.size(); ++k) {
    const SizeInterval& s = req.sizes[k];
    const std::string name = "sizes[" + std::to_string(k) + "].";
    if (!(s.d_min > 0) || !std::isfinite(s.d_min)) reject(name + "d_min", "> 0", s.d_min);
    if (!(s.d_max >= s.d_min) || !std::isfinite(s.d_max))
      reject(name + "d_max", ">= d_min = " + std::to_string(s.d_min), s.d_max);
    if (!(s.weight > 0) || !std::isfinite(s.weight)) reject(name + "weight", "> 0", s.weight);
  }
  // The negated comparisons also reject NaN.
  namespace l = limits;
  if (!l::within(l::kPorosity, req.porosity))
    reject("porosity", "in " + l::range_text(l::kPorosity), req.porosity);
  if (!l::within(l::kParticlesAcross, req.particles_across))
    reject("particles_across", "in " + l::range_text(l::kParticlesAcross), req.particles_across);
  if (!l::within(l::kParticlesAlong, req.particles_along))
    reject("particles_along", "in " + l::range_text(l::kParticlesAlong), req.particles_along);
  if (!(req.contact_gap >= 0) || !std::isfinite(req.contact_gap))
    reject("contact_gap", ">= 0", req.contact_gap);
}

struct SizeSampler {
  const std::vector<SizeInterval>& sizes;
  double total_weight = 0;
  double mean = 0;  // expected diameter of the distribution
  double d_max = 0;

  explicit SizeSampler(const std::vector<SizeInterval>& s) : sizes(s) {
    for (const SizeInterval& i : s) {
      total_weight += i.weight;
      mean += i.weight * 0.5 * (i.d_min + i.d_max);
      d_max = std::max(d_max, i.d_max);
    }
    mean /= total_weight;
  }
  // Interval by weight, then uniform inside it.
  double draw(scene::Rng& rng) const {
    double u = rng.uniform() * total_weight;
    size_t k = 0;
    while (k + 1 < sizes.size() && u >= sizes[k].weight) u -= sizes[k++].weight;
    return rng.uniform(sizes[k].d_min, sizes[k].d_max);
  }
};

// Exact porosity of the bed [0, w] x [0, h]. Disjoint disks: sum of clipped areas; overlapping
// ones (S < 1): area of the union.
double bed_porosity(const std::vector<Disk>& d, double w, double h, bool overlapping) {
  double area = 0;
  if (overlapping) {
    area = disk_union_area(d, w, h);
  } else {
    for (const Disk& k : d) area += disk_rectangle_area(k.x, k.y, k.r, 0, 0, w, h);
  }
  return 1.0 - area / (w * h);
}

// Porosity with every radius divided by s, centres fixed.
double porosity_at(const std::vector<Disk>& packed, double w, double h, double s) {
  std::vector<Disk> d = packed;
  for (Disk& k : d) k.r /= s;
  return bed_porosity(d, w, h, s < 1);
}

// S such that the disks shrunk by 1/S about their centres give the target porosity in the
// window [0, w0] x [0, h0]. Porosity grows monotonically with S (the disks shrink), so a bracket
// is found by stepping out from S = 1, then narrowed by the Illinois variant of false position:
// bracketing like bisection, but ~10 area evaluations instead of ~45 (each one is a union over
// all disks when S < 1).
double solve_scale(const std::vector<Disk>& packed, double w0, double h0, double target) {
  auto f = [&](double s) { return porosity_at(packed, w0, h0, s) - target; };
  double lo = 1, hi = 1, flo = f(1.0), fhi = flo;
  if (flo < 0) {
    while (fhi < 0 && hi < 64) lo = hi, flo = fhi, hi *= 1.25, fhi = f(hi);
  } else {
    while (flo > 0 && lo > 0.05) hi = lo, fhi = flo, lo *= 0.8, flo = f(lo);
  }
  double s = flo == 0 ? lo : hi;
  int side = 0;
  for (int it = 0; it < 200 && flo < 0 && fhi > 0 && hi - lo > 1e-13 * hi; ++it) {
    s = (lo * fhi - hi * flo) / (fhi - flo);
    if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);  // rounding at a tiny bracket
    const double fs = f(s);
    if (std::abs(fs) < 1e-12) break;
    if (fs < 0) {
      lo = s, flo = fs;
      if (side == -1) fhi *= 0.5;  // Illinois: halve the stale end's weight
      side = -1;
    } else {
      hi = s, fhi = fs;
      if (side == 1) flo *= 0.5;
      side = 1;
    }
  }
  return s;
}

// A disk reaching less than a quarter of its radius into the window at scale s: clipped to a
// sliver thinner than a cell of the coarsest preset, a speck of material whose fate in the
// solver turns on round-off (and, mirrored by a symmetry plane, a lens no powder has).
bool is_sliver(const Disk& d, double w0, double h0, double s) {
  const double r = d.r / s, depth = 0.25 * r;
  const bool inside = d.x + r > 0 && d.x - r < w0 && d.y - r < h0;
  return inside && (d.x + r < depth || w0 - (d.x - r) < depth || h0 - (d.y - r) < depth);
}

}  // namespace

Packing generate_packing(const PackingRequest& req) {
  validate(req);
  const SizeSampler sizes(req.sizes);
  const double w0 = req.particles_across * sizes.mean;
  const double h0 = req.particles_along * sizes.mean;
  if (sizes.d_max > w0) {
    std::ostringstream os;
    os << "particles_across must be at least " << std::ceil(sizes.d_max / sizes.mean)
       << " for this size distribution: the largest diameter exceeds the bed width (got "
       << req.particles_across << ")";
    throw std::invalid_argument(os.str());
  }

  Packing out;
  if (req.porosity == 0) {
    // A dense block: no finite set of disks fills a rectangle, so the bed is one solid piece.
    out.width = w0;
    out.height = h0;
    out.mean_diameter = sizes.mean;
    out.scale_factor = 1;
    out.achieved_porosity = 0;
    out.n_slots = 1;
    out.solid_bed = true;
    return out;
  }

  scene::Rng rng(req.seed);
  // The deposition box: the bed itself, or (cut) the bed plus a margin on each side whose wall
  // layers are cut away.
  const double margin = req.sides == BedSides::kCut ? 2 * sizes.d_max : 0.0;
  const double box_width = w0 + 2 * margin;
  // A few area-equivalents of the box (~across * along disks at 80% area fraction, plus the
  // layers above H0); the cap only stops a runaway for extreme spreads.
  const int box_across =
      req.particles_across + static_cast<int>(std::ceil(2 * margin / sizes.mean));
  const int max_disks = 4 * box_across * (req.particles_along + 3) + 100;
  std::vector<Disk> packed =
      scene::deposit_disks(box_width, h0 + sizes.mean, sizes.mean, max_disks, 0.5 * sizes.d_max,
                           sizes.mean, rng, [&] { return 0.5 * sizes.draw(rng); });
  for (Disk& d : packed) d.x -= margin;
  // The deposited packing's own porosity in the bed (S = 1), before anything is dropped.
  const double phi1 = porosity_at(packed, w0, h0, 1.0);
  const double target = req.porosity;
  // Disks of the margin that never reach the window add nothing to the clipped areas.
  double s = solve_scale(packed, w0, h0, target);
  // Slivers are dropped and S found again without them, until none is left: each search sees a
  // fixed set of disks (a continuous porosity). Dropping disks raises the porosity at a given S,
  // so S only falls, the disks kept only reach deeper, and only a disk that was just outside
  // can come in as a new sliver; the loop ends because disks are finite.
  while (std::erase_if(packed, [&](const Disk& d) { return is_sliver(d, w0, h0, s); }) > 0)
    s = solve_scale(packed, w0, h0, target);

  // Disks that end up entirely above the bed or beside it are dropped (those crossing its edges
  // are clipped by it; they never changed the porosity, which counts only the window).
  std::erase_if(packed, [&](const Disk& d) {
    const double r = d.r / s;
    return d.y - r >= h0 || d.x + r <= 0 || d.x - r >= w0;
  });
  // Magnify the bed by S: the drawn diameters stay, the gaps open (or close for S < 1).
  double dsum = 0;
  for (Disk& d : packed) {
    d.x *= s;
    d.y *= s;
    dsum += 2 * d.r;
  }
  out.width = s * w0;
  out.height = s * h0;
  out.scale_factor = s;
  out.packing_porosity = phi1;
  out.mean_diameter = packed.empty() ? sizes.mean : dsum / static_cast<double>(packed.size());
  out.achieved_porosity = bed_porosity(packed, out.width, out.height, s < 1);
  const double gap = req.contact_gap > 0 ? req.contact_gap : 0.05 * out.mean_diameter;
  out.n_slots = scene::colour_disks(packed, gap, s);
  out.disks = std::move(packed);
  return out;
}

}  // namespace mesoshock
