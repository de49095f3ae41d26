#pragma once
// The discrete velocity gradient of a cell from its four nodes: the gradient of the bilinear
// interpolant at the cell centre, the same one the nodal forces' F = -int sigma grad N dA
// uses, so that the work the cells receive is the work the forces do. The viscosity (its
// divergence), the corrector's deviator work and the strength update (strain rate and spin)
// all take it from here.
#include <cstddef>

namespace mesoshock::solver {

struct VelocityGradient {
  double dudx, dvdy, dudy, dvdx;
};

// Cell i of a row: u_lo, v_lo point at the row's lower node row (node i is the cell's
// lower-left node), u_hi, v_hi at the upper one; two_dx = 2 dx, two_dy = 2 dy. Inline and
// branch-free: the row loops that call it vectorise.
inline VelocityGradient velocity_gradient(const double* u_lo, const double* u_hi,
                                          const double* v_lo, const double* v_hi, std::size_t i,
                                          double two_dx, double two_dy) {
  return {(u_lo[i + 1] + u_hi[i + 1] - u_lo[i] - u_hi[i]) / two_dx,
          (v_hi[i] + v_hi[i + 1] - v_lo[i] - v_lo[i + 1]) / two_dy,
          (u_hi[i] + u_hi[i + 1] - u_lo[i] - u_lo[i + 1]) / two_dy,
          (v_lo[i + 1] + v_hi[i + 1] - v_lo[i] - v_hi[i]) / two_dx};
}

}  // namespace mesoshock::solver
