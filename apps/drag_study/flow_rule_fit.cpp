// The flow rule's fits (flow_rule.h): Pouliquen's arrest law h_stop(theta) and the line
// Fr = beta h / h_stop - gamma.
#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <limits>

#include "flow_rule.h"

namespace drag_study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = M_PI / 180;

// For a fixed L: tan theta_stop = a (1 - w) + b w, w = 1 / (1 + h / L), linear in (a, b).
struct Linear {
  double a = 0, b = 0, ssr = std::numeric_limits<double>::infinity();
};

Linear solve_for(double L, const std::vector<double>& h, const std::vector<double>& t) {
  double s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double w = 1 / (1 + h[i] / L), u = 1 - w;
    s11 += u * u, s12 += u * w, s22 += w * w, r1 += u * t[i], r2 += w * t[i];
  }
  Linear s;
  const double det = s11 * s22 - s12 * s12;
  if (!(std::abs(det) > 1e-14 * (s11 * s22 + 1e-300))) return s;
  s.a = (r1 * s22 - r2 * s12) / det;
  s.b = (s11 * r2 - s12 * r1) / det;
  s.ssr = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double w = 1 / (1 + h[i] / L);
    const double e = s.a * (1 - w) + s.b * w - t[i];
    s.ssr += e * e;
  }
  return s;
}

}  // namespace

HstopFit fit_hstop(const std::vector<double>& h_d, const std::vector<double>& theta_stop_deg) {
  HstopFit f;
  if (h_d.size() < 3 || h_d.size() != theta_stop_deg.size()) return f;
  std::vector<double> t(h_d.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = std::tan(theta_stop_deg[i] * kDeg);
  // L on a logarithmic grid over 0.01-1000 d, then a golden-section refinement in log L
  double best = -1, best_ssr = std::numeric_limits<double>::infinity();
  const int n = 500;
  for (int k = 0; k <= n; ++k) {
    const double L = std::pow(10.0, -2 + 5.0 * k / n);
    const Linear s = solve_for(L, h_d, t);
    if (s.ssr < best_ssr) best_ssr = s.ssr, best = L;
  }
  if (!(best > 0)) return f;
  double lo = std::log(best) - 5.0 * std::log(10.0) / n, hi = std::log(best) + 5.0 * std::log(10.0) / n;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 100; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (solve_for(std::exp(x1), h_d, t).ssr < solve_for(std::exp(x2), h_d, t).ssr)
      hi = x2;
    else
      lo = x1;
  }
  const double L = std::exp(0.5 * (lo + hi));
  const Linear s = solve_for(L, h_d, t);
  // refused: L at an end of its range (the data do not fix it), theta_2 <= theta_1, theta_1 <= 0
  if (!(L > 0.0101 && L < 990) || !(s.b > s.a) || !(s.a > 0) || !std::isfinite(s.ssr)) return f;
  f.ok = true;
  f.L_d = L;
  f.theta1_deg = std::atan(s.a) / kDeg;
  f.theta2_deg = std::atan(s.b) / kDeg;
  double r2 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double w = 1 / (1 + h_d[i] / L);
    const double e = std::atan(s.a * (1 - w) + s.b * w) / kDeg - theta_stop_deg[i];
    r2 += e * e;
  }
  f.rms_deg = std::sqrt(r2 / double(t.size()));
  return f;
}

double hstop_d(const HstopFit& f, double theta_deg) {
  if (!f.ok) return kNaN;
  const double t = std::tan(theta_deg * kDeg), a = std::tan(f.theta1_deg * kDeg),
               b = std::tan(f.theta2_deg * kDeg);
  if (t <= a) return std::numeric_limits<double>::infinity();
  if (t >= b) return 0;
  return f.L_d * (b - t) / (t - a);
}

LineFit fit_flow_rule(const std::vector<double>& x, const std::vector<double>& fr) {
  LineFit f;
  f.n = int(std::min(x.size(), fr.size()));
  f.beta = f.gamma = f.beta_ci95 = f.gamma_ci95 = f.beta_origin = kNaN;
  if (f.n < 2) return f;
  double mx = 0, my = 0, sxy0 = 0, sxx0 = 0;
  for (int i = 0; i < f.n; ++i) mx += x[i], my += fr[i], sxy0 += x[i] * fr[i], sxx0 += x[i] * x[i];
  mx /= f.n, my /= f.n;
  f.beta_origin = sxx0 > 0 ? sxy0 / sxx0 : kNaN;
  double sxx = 0, sxy = 0;
  for (int i = 0; i < f.n; ++i) sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (fr[i] - my);
  if (!(sxx > 0)) return f;
  f.beta = sxy / sxx;
  f.gamma = -(my - f.beta * mx);
  if (f.n < 3) return f;
  double ssr = 0;
  for (int i = 0; i < f.n; ++i) {
    const double e = fr[i] - (f.beta * x[i] - f.gamma);
    ssr += e * e;
  }
  const double s = std::sqrt(ssr / (f.n - 2));
  const double q = boost::math::quantile(boost::math::students_t(f.n - 2), 0.975);
  f.beta_ci95 = q * s / std::sqrt(sxx);
  f.gamma_ci95 = q * s * std::sqrt(1.0 / f.n + mx * mx / sxx);
  return f;
}

}  // namespace drag_study
