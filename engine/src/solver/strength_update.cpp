// The strength update after the Lagrange step: the hypoelastic deviator with
// the Jaumann rate, eq (16), and the J2 radial return onto the Steinberg-Guinan
// yield surface, eqs (17)-(22).
//
// Row by row, in three passes over row buffers. The strain rate and spin of
// each cell, shared by its materials, and the update of the deviators are loops
// on plain pointers with selects (they vectorise); the strength model is
// evaluated over the span of a row's cells that need it
// (SteinbergGuinan::evaluate_range, which vectorises its common states), with
// the melt energy (eq 22) and temperature (eq 25) of the slot's own EOS. The
// arithmetic per cell is that of the cell-by-cell form (evaluate and
// radial_return in mesoshock/strength.hpp), operation for operation, so the
// bits are the same.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "solver/solver.hpp"

namespace mesoshock::solver {
namespace {
// The shear modulus row's value at the cells pass 3 leaves alone (absent, or at rest and
// unstressed): no modulus is negative, so pass 3 tells them from the others by G alone. Its
// loop then reads doubles only, which keeps it four doubles wide with AVX2 (a byte row read
// there makes GCC pick a narrower vector or none).
constexpr double kLeftAlone = -1.0;

// Pass 1's rows, shared by the materials of the row's cells: the deviatoric strain rate and the
// spin.
struct StrainRateRow {
  double* dxx;
  double* dyy;
  double* dzz;
  double* dxy;
  double* spin;
  std::uint8_t* still;  // 1 where the velocity gradient is exactly zero
};

// The helpers below are inlined into update_strength, so that its AVX2 version has them in
// AVX2 too (hot_loops.hpp).

// 1. Strain rate and spin of the end-of-step velocity, with the nodal forces' discrete gradient
//    (centred_gradient). Plane strain: d_zz = 0. The deviator is advanced with the velocity its
//    own forces produced, the leapfrog of Wilkins' HEMP (there the nodal velocity lives half a
//    step after the stress), which keeps the elastic modes neutrally stable up to the CFL
//    limit. Advanced with the time-centred velocity instead, the deviator at step n drives the
//    nodes and then follows their mean velocity: every mode grows by about
//    1 + (omega dt)^2 b / 4 a step, b = (4G/3) / (rho c_L^2), which the viscosity damps only at
//    high pressure. The cell work stays s^n : d(time-centred velocity) dt, the work of the
//    forces, so the step conserves energy exactly; summed over steps of one size it is the
//    trapezoidal work (s^n + s^(n+1))/2 : d dt of each increment, which a reversal of the strain
//    rate cannot make negative beyond the elastic energy stored.
__attribute__((always_inline)) inline void strain_rate_row(const StrainRateRow& r,
                                                           const double* u_lo, const double* u_hi,
                                                           const double* v_lo, const double* v_hi,
                                                           std::size_t nx, double two_dx,
                                                           double two_dy) {
  double *dxx = r.dxx, *dyy = r.dyy, *dzz = r.dzz, *dxy = r.dxy, *spin = r.spin;
  std::uint8_t* still = r.still;
#pragma omp simd
  for (std::size_t i = 0; i < nx; ++i) {
    const VelocityGradient gr = velocity_gradient(u_lo, u_hi, v_lo, v_hi, i, two_dx, two_dy);
    const double dudx = gr.dudx, dvdy = gr.dvdy, dudy = gr.dudy, dvdx = gr.dvdx;
    const double tr = (dudx + dvdy) / 3.0;
    dxx[i] = dudx - tr;
    dyy[i] = dvdy - tr;
    dzz[i] = -tr;
    dxy[i] = 0.5 * (dudy + dvdx);
    spin[i] = 0.5 * (dvdx - dudy);  // eq (37)
    still[i] = (dudx == 0) & (dvdy == 0) & (dudy == 0) & (dvdx == 0) ? 1 : 0;
  }
}

// Pass 2's choice of cells: wanted[i] = 1 where the material is present and not at rest and
// unstressed (material ahead of the front stays so: the trial deviator is zero, the return
// leaves it zero and adds no plastic strain, so it skips the strength model). Returns the span
// [lo, hi) of the wanted cells (lo = nx, hi = 0 when there are none).
__attribute__((always_inline)) inline std::pair<std::size_t, std::size_t> mark_wanted_cells(
    std::size_t nx, const std::uint8_t* still, const double* vol, const double* sxx,
    const double* syy, const double* szz, const double* sxy, std::uint8_t* wanted) {
  std::size_t lo = nx, hi = 0;
  for (std::size_t i = 0; i < nx; ++i) {
    wanted[i] = 0;
    if (vol[i] <= 0) continue;
    if (still[i] != 0 && sxx[i] == 0 && syy[i] == 0 && szz[i] == 0 && sxy[i] == 0) continue;
    lo = std::min(lo, i);
    hi = i + 1;
    wanted[i] = 1;
  }
  return {lo, hi};
}

// 3. Hypoelastic trial deviator with the Jaumann (objective) rate, eq (16), made traceless
//    against round-off, and the radial return (Krieg and Key) when its von Mises stress,
//    eq (18), exceeds Y: s = s_trial Y / sigma_vm, with the plastic strain increment
//    (sigma_vm - Y) / 3G of eq (17), over the span [lo, hi) of pass 2. Cells left alone
//    (G = kLeftAlone) are rewritten with their own values.
__attribute__((always_inline)) inline void return_deviators(
    std::size_t lo, std::size_t hi, double dt, double g_min, const StrainRateRow& r,
    const double* shear, const double* yield, double* sxx, double* syy, double* sxy, double* szz,
    double* eps) {
  const double *dxx = r.dxx, *dyy = r.dyy, *dzz = r.dzz, *dxy = r.dxy, *spin = r.spin;
#pragma omp simd
  for (std::size_t i = lo; i < hi; ++i) {
    // Elastoplastic where G is above g_min. At the melt energy G and Y vanish
    // (eqs 19-20): no deviator in a liquid, and the plastic strain increment
    // (vm - Y)/3G would diverge.
    const bool active = shear[i] > g_min, molten = !active && shear[i] >= 0.0;
    const double G = active ? shear[i] : 1.0;  // 1.0: a harmless divisor elsewhere
    const double g2 = 2.0 * G, w = spin[i];
    const double s_xx = sxx[i], s_yy = syy[i], s_xy = sxy[i], s_zz = szz[i];
    double t_xx = s_xx + dt * (g2 * dxx[i] - 2.0 * w * s_xy);
    double t_yy = s_yy + dt * (g2 * dyy[i] + 2.0 * w * s_xy);
    double t_zz = s_zz + dt * g2 * dzz[i];
    const double t_xy = s_xy + dt * (g2 * dxy[i] + w * (s_xx - s_yy));
    const double mean = (t_xx + t_yy + t_zz) / 3.0;
    t_xx -= mean;
    t_yy -= mean;
    t_zz -= mean;
    const double j2 = 0.5 * (t_xx * t_xx + t_yy * t_yy + t_zz * t_zz) + t_xy * t_xy;
    const double vm = std::sqrt(3.0 * j2);
    const double y = std::max(active ? yield[i] : 0.0, 0.0);
    // The same relative slack as radial_return: a deviator already on the
    // surface is left alone.
    const bool plastic = !(vm <= y * (1.0 + 1e-12));
    const double scale = y / vm;
    const double r_xx = plastic ? t_xx * scale : t_xx;
    const double r_yy = plastic ? t_yy * scale : t_yy;
    const double r_xy = plastic ? t_xy * scale : t_xy;
    const double r_zz = plastic ? t_zz * scale : t_zz;
    const double d_eps = plastic ? (vm - y) / (3.0 * G) : 0.0;
    sxx[i] = active ? r_xx : (molten ? 0.0 : s_xx);
    syy[i] = active ? r_yy : (molten ? 0.0 : s_yy);
    sxy[i] = active ? r_xy : (molten ? 0.0 : s_xy);
    szz[i] = active ? r_zz : (molten ? 0.0 : s_zz);
    eps[i] = active ? eps[i] + d_eps : eps[i];
  }
}
}  // namespace

MESOSHOCK_HOT_LOOPS void Solver::update_strength(double dt) {
  if (!any_strength()) return;  // fluids: no strength update at all
  const auto& g = grid_;
  const int j_end = std::min(g.ny, active_rows_);
  const std::size_t nx = static_cast<std::size_t>(g.nx);
  const double two_dx = 2 * g.dx, two_dy = 2 * g.dy;
#pragma omp parallel num_threads(threads_)
  {
    std::vector<double> rows(10 * nx);
    std::vector<std::uint8_t> flags(2 * nx);
    double* d = rows.data();
    const StrainRateRow rate{d, d + nx, d + 2 * nx, d + 3 * nx, d + 4 * nx, flags.data()};
    double* shear = d + 5 * nx;
    double* yield = d + 6 * nx;
    std::uint8_t* wanted = flags.data() + nx;  // 1 where the strength model must be evaluated
    // The EOS's melt states of the row (eqs 22, 25), which the strength model reads.
    const MeltStateArrays melt{yield + nx, yield + 2 * nx, yield + 3 * nx};
    const RowBalance::Share share(row_balance_, 0, j_end);
    for (int j = share.begin; j < share.end; ++j) {
      // 1. Strain rate and spin of the row's cells.
      strain_rate_row(rate, &nodes_.u[g.n(0, j)], &nodes_.u[g.n(0, j + 1)], &nodes_.v[g.n(0, j)],
                      &nodes_.v[g.n(0, j + 1)], nx, two_dx, two_dy);
      for (auto& s : slots_) {
        if (!s.has_strength()) continue;
        const std::size_t c0 = g.c(0, j);
        const double* rho = &s.rho[c0];
        const double* e = &s.e[c0];
        const double* p_half = &s.p[c0];  // half-step pressure since the predictor
        double* sxx = &s.sxx[c0];
        double* syy = &s.syy[c0];
        double* sxy = &s.sxy[c0];
        double* szz = &s.szz[c0];
        double* eps = &s.eps[c0];
        // 2. G and Y where the material needs them (mark_wanted_cells), evaluated over the
        //    span of those cells at once (a loop that vectorises), the cells in the span that
        //    do not need them skipped where they would cost.
        const auto [lo, hi] =
            mark_wanted_cells(nx, rate.still, &s.vol[c0], sxx, syy, szz, sxy, wanted);
        if (fast_paths_) {
          s.strength->evaluate_range(lo, hi, wanted, rho, e, p_half, eps, shear, yield, melt);
        } else {
          // The general form of the range's vector loop, cell by cell (set_fast_paths).
          for (std::size_t i = lo; i < hi; ++i) {
            if (wanted[i] == 0) continue;
            const StrengthState st = s.strength->evaluate(rho[i], e[i], p_half[i], eps[i]);
            shear[i] = st.shear_modulus;
            yield[i] = st.yield;
          }
        }
#pragma omp simd
        for (std::size_t i = lo; i < hi; ++i) {
          shear[i] = wanted[i] != 0 ? shear[i] : kLeftAlone;
        }
        // 3. The deviators' update and return over the span pass 2 touched.
        return_deviators(lo, hi, dt, 1e-6 * s.params.g0, rate, shear, yield, sxx, syy, sxy, szz,
                         eps);
      }
    }
  }
}

}  // namespace mesoshock::solver
