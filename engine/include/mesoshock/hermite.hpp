#pragma once
// Cubic Hermite interpolation on a uniform grid, for the material tables read per cell (the
// principal isentrope and its companions, the work-hardening curve): values and exact slopes at
// the nodes, error O(h^4 f'''') between them.
#include <vector>

namespace mesoshock {

// The four basis weights at fraction t in [0, 1] of an interval of width h; several tables on
// one grid share them.
struct HermiteWeights {
  double h00, h10, h01, h11;
  HermiteWeights(double t, double h) {
    const double t2 = t * t, t3 = t2 * t;
    h00 = 2 * t3 - 3 * t2 + 1;
    h10 = (t3 - 2 * t2 + t) * h;
    h01 = -2 * t3 + 3 * t2;
    h11 = (t3 - t2) * h;
  }
  // The interpolant of values f and slopes df between nodes i and i + 1.
  double operator()(const std::vector<double>& f, const std::vector<double>& df, int i) const {
    return (*this)(f.data(), df.data(), i);
  }
  double operator()(const double* f, const double* df, int i) const {
    return h00 * f[i] + h10 * df[i] + h01 * f[i + 1] + h11 * df[i + 1];
  }
};

}  // namespace mesoshock
