#pragma once
// A straight line y = a + b (x - x_mean) by least squares (Eigen), with what the inverse
// prediction of the transition finder needs: the residual variance and the design's sums.
#include <Eigen/Dense>
#include <algorithm>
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

// The line y = a + b (x - x0) + c_seed with one offset per packing seed, by least squares
// (Eigen): the same packings recur at every velocity of a study, and one packing that is high at
// one velocity is high at all (its arrangement, not chance), so its offset is a parameter, not
// scatter. The offsets are effect-coded (they sum to zero over the seeds present), so a, b are
// the line of the seeds' mean; sigma2 is the scatter left within each packing. The columns are
// 1, x - x0, then for seed k < K: [seed = k] - [seed = K].
struct OffsetLineFit {
  int n = 0, params = 0;
  double x0 = 0;
  double a = 0, b = 0;
  double sigma2 = 0;            // residual sum of squares / (n - params); 0 if n <= params
  Eigen::MatrixXd xtx;          // the design's X^T X (params x params)
  std::vector<int> seeds;       // the distinct seeds, in the columns' order
  std::vector<double> offsets;  // each seed's fitted offset, in seeds' order (they sum to zero)
  bool ok = false;              // the design has full rank and residual degrees of freedom
  int dof() const { return n - params; }
  // The row of the design for (x, seed); seed must be one of seeds.
  Eigen::VectorXd row(double x, int seed) const {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(params);
    r(0) = 1.0;
    r(1) = x - x0;
    const int k = static_cast<int>(seeds.size());
    for (int j = 0; j + 1 < k; ++j)
      r(2 + j) = seed == seeds[j] ? 1.0 : (seed == seeds[k - 1] ? -1.0 : 0.0);
    return r;
  }
  // The variance of the crossing x* = x0 + (y_t - a) / b by the delta method, with X^T X as
  // given (the fitted one, or one with planned rows added): sigma^2 g^T (X^T X)^-1 g, g = the
  // gradient of x* in (a, b, offsets) = (-1/b, -(x* - x0)/b, 0...).
  double crossing_var(double x_star, const Eigen::MatrixXd& m) const {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(params);
    g(0) = -1.0 / b;
    g(1) = -(x_star - x0) / b;
    return sigma2 * g.dot(m.ldlt().solve(g));
  }
  // Fieller's interval of the crossing x* = x0 + (y_t - a) / b: the x where the line of the
  // seeds' mean is within q standard errors of y_t, (y_t - a - b t)^2 <= q^2 var(a + b t),
  // t = x - x0, var(a + b t) = sigma^2 v^T (X^T X)^-1 v, v = (1, t, 0...). Unlike the delta
  // method it does not linearise x* in the slope, so it widens (and skews) as the slope
  // becomes uncertain. With q^2 var(b) >= b^2 (the slope not distinguished from zero at this
  // level) the set is unbounded: returns false.
  bool crossing_interval(double y_t, double q, double* lo, double* hi) const {
    const Eigen::MatrixXd inv = xtx.ldlt().solve(Eigen::MatrixXd::Identity(params, params));
    const double vaa = sigma2 * inv(0, 0), vab = sigma2 * inv(0, 1), vbb = sigma2 * inv(1, 1);
    const double d = y_t - a, q2 = q * q;
    const double qa = b * b - q2 * vbb;  // t^2 (b^2 - q^2 vbb) - 2t (d b + q^2 vab)
    if (!(qa > 0)) return false;         //   + (d^2 - q^2 vaa) <= 0
    const double qb = d * b + q2 * vab, qc = d * d - q2 * vaa;
    // Real roots: at t = d / b the left side is -q^2 var(a + b t) <= 0.
    const double root = std::sqrt(std::max(qb * qb - qa * qc, 0.0));
    *lo = x0 + (qb - root) / qa;
    *hi = x0 + (qb + root) / qa;
    return true;
  }
  // The packings' spread: the standard deviation of the fitted offsets over the seeds (K - 1
  // degrees of freedom); 0 with fewer than two seeds.
  double offset_sd() const {
    const int k = static_cast<int>(offsets.size());
    if (k < 2) return 0;
    double ss = 0;
    for (double c : offsets) ss += c * c;
    return std::sqrt(ss / (k - 1));
  }
  // The slope's standard error, sigma sqrt([(X^T X)^-1]_bb).
  double slope_se() const {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(params);
    e(1) = 1.0;
    return std::sqrt(sigma2 * e.dot(xtx.ldlt().solve(e)));
  }
};

inline OffsetLineFit fit_line_with_offsets(const std::vector<double>& x,
                                           const std::vector<double>& y,
                                           const std::vector<int>& seed) {
  OffsetLineFit f;
  f.n = static_cast<int>(x.size());
  if (f.n == 0) return f;
  for (double v : x) f.x0 += v;
  f.x0 /= f.n;
  for (int s : seed)
    if (std::find(f.seeds.begin(), f.seeds.end(), s) == f.seeds.end()) f.seeds.push_back(s);
  std::sort(f.seeds.begin(), f.seeds.end());
  f.params = 1 + static_cast<int>(f.seeds.size());
  Eigen::MatrixXd design(f.n, f.params);
  Eigen::VectorXd rhs(f.n);
  for (int i = 0; i < f.n; ++i) {
    design.row(i) = f.row(x[i], seed[i]).transpose();
    rhs(i) = y[i];
  }
  f.xtx = design.transpose() * design;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < f.params || f.n <= f.params) return f;
  const Eigen::VectorXd coef = qr.solve(rhs);
  f.a = coef(0);
  f.b = coef(1);
  f.sigma2 = (design * coef - rhs).squaredNorm() / (f.n - f.params);
  // Effect coding: seeds 1..K-1 carry their column's coefficient, the last minus their sum.
  double sum = 0;
  for (int j = 0; j + 2 < f.params; ++j) {
    f.offsets.push_back(coef(2 + j));
    sum += coef(2 + j);
  }
  f.offsets.push_back(-sum);
  f.ok = true;
  return f;
}

// Where the parabola y = c0 + c1 t + c2 t^2 + c_seed (t = x - x0, offsets as above) of the
// seeds' mean crosses y_t, the root nearest x_near; NaN without one, with fewer than three
// abscissae or a design short of rank.
inline double quadratic_crossing_with_offsets(const std::vector<double>& x,
                                              const std::vector<double>& y,
                                              const std::vector<int>& seed, double x0, double y_t,
                                              double x_near) {
  const int n = static_cast<int>(x.size());
  std::vector<double> distinct_x;
  std::vector<int> seeds;
  for (int i = 0; i < n; ++i) {
    if (std::find(distinct_x.begin(), distinct_x.end(), x[i]) == distinct_x.end())
      distinct_x.push_back(x[i]);
    if (std::find(seeds.begin(), seeds.end(), seed[i]) == seeds.end()) seeds.push_back(seed[i]);
  }
  if (distinct_x.size() < 3) return NAN;
  std::sort(seeds.begin(), seeds.end());
  const int k = static_cast<int>(seeds.size());
  const int params = 2 + k;
  if (n <= params) return NAN;
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(n, params);
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) {
    const double t = x[i] - x0;
    design(i, 0) = 1.0;
    design(i, 1) = t;
    design(i, 2) = t * t;
    for (int j = 0; j + 1 < k; ++j)
      design(i, 3 + j) = seed[i] == seeds[j] ? 1.0 : (seed[i] == seeds[k - 1] ? -1.0 : 0.0);
    rhs(i) = y[i];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < params) return NAN;
  const Eigen::VectorXd c = qr.solve(rhs);
  const double c0 = c(0) - y_t, c1 = c(1), c2 = c(2);
  if (std::abs(c2) < 1e-12 * (std::abs(c1) + 1e-300)) return c1 != 0 ? x0 - c0 / c1 : NAN;
  const double disc = c1 * c1 - 4 * c2 * c0;
  if (disc < 0) return NAN;
  const double r1 = x0 + (-c1 + std::sqrt(disc)) / (2 * c2);
  const double r2 = x0 + (-c1 - std::sqrt(disc)) / (2 * c2);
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
