#pragma once
// Exact solution of the Riemann problem for an ideal gas (Toro, "Riemann Solvers and Numerical
// Methods for Fluid Dynamics", ch. 4): Newton iteration on the star pressure, then sampling.
#include <cmath>

namespace mesoshock::testing {

struct GasState {
  double rho, u, p;
};

class ExactRiemann {
 public:
  ExactRiemann(GasState l, GasState r, double gamma) : l_(l), r_(r), g_(gamma) {
    cl_ = std::sqrt(g_ * l_.p / l_.rho);
    cr_ = std::sqrt(g_ * r_.p / r_.rho);
    double p = 0.5 * (l_.p + r_.p);
    for (int it = 0; it < 100; ++it) {
      double fl, dfl, fr, dfr;
      f(p, l_, cl_, fl, dfl);
      f(p, r_, cr_, fr, dfr);
      const double dp = (fl + fr + r_.u - l_.u) / (dfl + dfr);
      p = std::max(1e-12, p - dp);
      if (std::abs(dp) < 1e-14 * p) break;
    }
    ps_ = p;
    double fl, dfl, fr, dfr;
    f(p, l_, cl_, fl, dfl);
    f(p, r_, cr_, fr, dfr);
    us_ = 0.5 * (l_.u + r_.u + fr - fl);
  }
  // State at similarity coordinate s = x / t.
  GasState sample(double s) const {
    const double g = g_;
    if (s <= us_) {
      if (ps_ > l_.p) {  // left shock
        const double sl =
            l_.u - cl_ * std::sqrt((g + 1) / (2 * g) * ps_ / l_.p + (g - 1) / (2 * g));
        if (s <= sl) return l_;
        const double r =
            l_.rho * (ps_ / l_.p + (g - 1) / (g + 1)) / ((g - 1) / (g + 1) * ps_ / l_.p + 1);
        return {r, us_, ps_};
      }
      const double shl = l_.u - cl_;
      const double cml = cl_ * std::pow(ps_ / l_.p, (g - 1) / (2 * g));
      const double stl = us_ - cml;
      if (s <= shl) return l_;
      if (s >= stl) return {l_.rho * std::pow(ps_ / l_.p, 1 / g), us_, ps_};
      const double u = 2 / (g + 1) * (cl_ + (g - 1) / 2 * l_.u + s);
      const double c = 2 / (g + 1) * (cl_ + (g - 1) / 2 * (l_.u - s));
      const double rho = l_.rho * std::pow(c / cl_, 2 / (g - 1));
      return {rho, u, l_.p * std::pow(c / cl_, 2 * g / (g - 1))};
    }
    if (ps_ > r_.p) {  // right shock
      const double sr = r_.u + cr_ * std::sqrt((g + 1) / (2 * g) * ps_ / r_.p + (g - 1) / (2 * g));
      if (s >= sr) return r_;
      const double r =
          r_.rho * (ps_ / r_.p + (g - 1) / (g + 1)) / ((g - 1) / (g + 1) * ps_ / r_.p + 1);
      return {r, us_, ps_};
    }
    const double shr = r_.u + cr_;
    const double cmr = cr_ * std::pow(ps_ / r_.p, (g - 1) / (2 * g));
    const double str = us_ + cmr;
    if (s >= shr) return r_;
    if (s <= str) return {r_.rho * std::pow(ps_ / r_.p, 1 / g), us_, ps_};
    const double u = 2 / (g + 1) * (-cr_ + (g - 1) / 2 * r_.u + s);
    const double c = 2 / (g + 1) * (cr_ - (g - 1) / 2 * (r_.u - s));
    const double rho = r_.rho * std::pow(c / cr_, 2 / (g - 1));
    return {rho, u, r_.p * std::pow(c / cr_, 2 * g / (g - 1))};
  }
  double star_pressure() const { return ps_; }

 private:
  void f(double p, const GasState& k, double ck, double& fv, double& df) const {
    const double g = g_;
    if (p > k.p) {
      const double a = 2 / ((g + 1) * k.rho), b = (g - 1) / (g + 1) * k.p;
      const double q = std::sqrt(a / (p + b));
      fv = (p - k.p) * q;
      df = q * (1 - 0.5 * (p - k.p) / (p + b));
    } else {
      fv = 2 * ck / (g - 1) * (std::pow(p / k.p, (g - 1) / (2 * g)) - 1);
      df = 1 / (k.rho * ck) * std::pow(p / k.p, -(g + 1) / (2 * g));
    }
  }
  GasState l_, r_;
  double g_, cl_, cr_, ps_ = 0, us_ = 0;
};

}  // namespace mesoshock::testing
