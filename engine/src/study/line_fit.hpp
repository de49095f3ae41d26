#pragma once
// A straight line y = a + b (x - x_mean) by least squares (Eigen), with what the inverse
// prediction of the transition finder needs: the residual variance and the design's sums.
#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace mesoshock::study {

struct LineFit {
  int n = 0;
  double x_mean = 0, sxx = 0;  // sum of (x - x_mean)^2
  double a = 0, b = 0;         // y at x_mean, slope
  double sigma2 = 0;           // residual sum of squares / (n - 2); 0 if n <= 2
  double at(double x) const { return a + b * (x - x_mean); }
};

inline LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  f.n = static_cast<int>(x.size());
  if (f.n == 0) return f;
  for (double v : x) f.x_mean += v;
  f.x_mean /= f.n;
  Eigen::MatrixXd design(f.n, 2);
  Eigen::VectorXd rhs(f.n);
  for (int i = 0; i < f.n; ++i) {
    design(i, 0) = 1.0;
    design(i, 1) = x[i] - f.x_mean;
    rhs(i) = y[i];
    f.sxx += design(i, 1) * design(i, 1);
  }
  if (f.sxx <= 0) {  // one abscissa: the mean only
    f.a = rhs.mean();
    return f;
  }
  const Eigen::Vector2d coef = design.colPivHouseholderQr().solve(rhs);
  f.a = coef(0);
  f.b = coef(1);
  if (f.n > 2) f.sigma2 = (design * coef - rhs).squaredNorm() / (f.n - 2);
  return f;
}

// Where the least-squares parabola y = c0 + c1 t + c2 t^2 (t = x - x_mean) crosses y_t, the
// root nearest x_near; NaN without one or with fewer than three abscissae (the caller reads the
// gap to the line's crossing as the model's own uncertainty).
inline double quadratic_crossing(const std::vector<double>& x, const std::vector<double>& y,
                                 double x_mean, double y_t, double x_near) {
  const int n = static_cast<int>(x.size());
  int distinct = 0;
  for (int i = 0; i < n; ++i) {
    bool seen = false;
    for (int j = 0; j < i; ++j) seen |= x[j] == x[i];
    distinct += !seen;
  }
  if (distinct < 3) return NAN;
  Eigen::MatrixXd design(n, 3);
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) {
    const double t = x[i] - x_mean;
    design(i, 0) = 1.0;
    design(i, 1) = t;
    design(i, 2) = t * t;
    rhs(i) = y[i];
  }
  const Eigen::Vector3d c = design.colPivHouseholderQr().solve(rhs);
  const double c0 = c(0) - y_t, c1 = c(1), c2 = c(2);
  if (std::abs(c2) < 1e-12 * (std::abs(c1) + 1e-300)) return c1 != 0 ? x_mean - c0 / c1 : NAN;
  const double disc = c1 * c1 - 4 * c2 * c0;
  if (disc < 0) return NAN;
  const double r1 = x_mean + (-c1 + std::sqrt(disc)) / (2 * c2);
  const double r2 = x_mean + (-c1 - std::sqrt(disc)) / (2 * c2);
  return std::abs(r1 - x_near) <= std::abs(r2 - x_near) ? r1 : r2;
}

// Student's t quantile at (1 + level)/2 for level 0.90 (two-sided 90%), dof >= 1, from the
// standard table; between tabulated dof the next smaller one is used (the wider interval).
inline double student_t_90(int dof) {
  static constexpr double kTable[] = {6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860,
                                      1.833, 1.812, 1.796, 1.782, 1.771, 1.761, 1.753, 1.746,
                                      1.740, 1.734, 1.729, 1.725, 1.721, 1.717, 1.714, 1.711,
                                      1.708, 1.706, 1.703, 1.701, 1.699, 1.697};
  if (dof < 1) dof = 1;
  if (dof <= 30) return kTable[dof - 1];
  if (dof < 60) return 1.697;
  if (dof < 120) return 1.671;
  return 1.658;
}

}  // namespace mesoshock::study
