#pragma once
// The remap's arithmetic for one face or cell and material, written once: the sweep calls it
// from its general loop (any slot count, mixed donors, PLIC shares) and from its fast paths
// (runs of faces inside one material, rows of one fluid), which differ only in the shape of
// the loop. Inline and branch-free (selects), so that the fast paths vectorise.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "solver/remap_arrays.hpp"

namespace mesoshock::solver {

// The fraction of a cell's volume vol_lag that a material (or the void) of volume vol fills;
// zero in a cell of no volume.
inline double volume_fraction(double vol, double vol_lag) {
  return vol_lag > 0 ? vol / vol_lag : 0.0;
}

// van Leer's harmonic slope, zero at extrema: the monotonic limiter of MUSCL. The extremum test
// is a select: the quotient is formed either way (a + b may then be zero) and dropped at an
// extremum.
inline double van_leer_slope(double up, double mid, double down) {
  const double a = mid - up, b = down - mid;
  const double slope = 2 * a * b / (a + b);
  return a * b <= 0 ? 0.0 : slope;
}

// MUSCL face value of a quantity whose cells along the flux are first (upwind of the donor),
// donor and last (the acceptor), for a face that sweeps the fraction w of the donor.
inline double muscl_face_value(double first, double donor, double last, double w) {
  return donor + 0.5 * (1.0 - w) * van_leer_slope(first, donor, last);
}

// The fraction of the donor's volume vd that a face sweeping aflux takes, at most all of it.
inline double swept_fraction(double aflux, double vd) {
  return std::min(aflux / vd, 1.0);
}

// The donor's share of what it holds that may leave through a face sweeping aflux: all of it,
// or, when its other face along the sweep takes other_out out too, the part in proportion to
// the volumes the two faces sweep (each face capped alone at all the donor holds let the two
// together take more than that).
inline double donor_out_share(double aflux, double other_out) {
  return other_out > 0 ? aflux / (aflux + other_out) : 1.0;
}

// A material's fluxes through face k that takes the volume fv of it, sgn the flux's sign along
// the sweep: its volume, its mass at the face density, and its energy, stress x volume and
// plastic strain x mass at the face values face(q) of the material's fields q (the stress and
// plastic strain when kStrength). Returns the signed mass flux.
template <bool kStrength, class FaceValue>
inline double store_face_fluxes(const SlotArrays& s, std::ptrdiff_t k, double sgn, double fv,
                                FaceValue&& face) {
  const double rho_f = face(s.rho);
  const double fm = fv * rho_f;
  s.f_vol[k] = sgn * fv;
  s.f_mass[k] = sgn * fm;
  s.f_energy[k] = sgn * fm * face(s.e);
  if constexpr (kStrength) {
    s.f_sxx[k] = sgn * fv * face(s.sxx);
    s.f_syy[k] = sgn * fv * face(s.syy);
    s.f_sxy[k] = sgn * fv * face(s.sxy);
    s.f_szz[k] = sgn * fv * face(s.szz);
    s.f_eps[k] = sgn * fm * face(s.eps);
  }
  return sgn * fm;
}

// A material's cell after a sweep: volume, mass and specific energy from the old volume, mass
// and energy and the fluxes of volume, mass and energy in through the low face and out through
// the high one.
struct AdvectedState {
  double vol, mass, e;
};
inline AdvectedState advected_state(double vol, double mass, double e, double vol_in,
                                    double vol_out, double mass_in, double mass_out,
                                    double energy_in, double energy_out) {
  const double vol_new = vol + (vol_in - vol_out);
  const double mass_new = mass + (mass_in - mass_out);
  return {vol_new, mass_new, (mass * e + energy_in - energy_out) / mass_new};
}

// A cell's void volume after a sweep, from the void fluxes in through its low face and out
// through its high one; never negative (the void is what the materials leave).
inline double advected_void(double void_vol, double in, double out) {
  return std::max(0.0, void_vol + in - out);
}

}  // namespace mesoshock::solver
