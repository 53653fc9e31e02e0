#include "paper_rules.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

namespace drag {

namespace {

using dem::Error;

std::string num(double v) { return std::to_string(v); }

void require_positive(const char* what, double v) {
  if (!(v > 0.0)) throw Error(std::string(what) + " = " + num(v) + ": must be > 0");
}

// Median of v[i0..i1] (inclusive).
double median(const std::vector<double>& v, std::size_t i0, std::size_t i1) {
  std::vector<double> a(v.begin() + static_cast<long>(i0), v.begin() + static_cast<long>(i1) + 1);
  const std::size_t mid = a.size() / 2;
  std::nth_element(a.begin(), a.begin() + static_cast<long>(mid), a.end());
  const double hi = a[mid];
  if (a.size() % 2 == 1) return hi;
  const double lo = *std::max_element(a.begin(), a.begin() + static_cast<long>(mid));
  return 0.5 * (lo + hi);
}

// Longest run of consecutive samples in [i0, i1] with |y - level| <= tol |level| (inclusive
// bounds); empty (first > second) when none.
std::pair<std::size_t, std::size_t> longest_run_near(const std::vector<double>& t,
                                                     const std::vector<double>& y,
                                                     std::size_t i0, std::size_t i1,
                                                     double level, double tol) {
  std::pair<std::size_t, std::size_t> best{1, 0};
  double best_len = -1.0;
  std::size_t start = i0;
  bool in_run = false;
  for (std::size_t i = i0; i <= i1; ++i) {
    const bool near = std::abs(y[i] - level) <= tol * std::abs(level);
    if (near && !in_run) start = i;
    in_run = near;
    if (near && t[i] - t[start] > best_len) {
      best_len = t[i] - t[start];
      best = {start, i};
    }
  }
  return best;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::vector<double> paper_ds_over_lo() { return {2.5, 5.0, 7.5, 10.0, 12.5}; }

MeasurementWindow window_at(double ds, double l_o, double x_face, double z_centre, double side) {
  require_positive("obstacle width l_o", l_o);
  require_positive("measurement window side", side);
  return MeasurementWindow{ds / l_o, ds, dem::centred_window(x_face - ds, z_centre, side, side)};
}

std::vector<MeasurementWindow> measurement_windows(const std::vector<double>& ds_over_lo,
                                                   double l_o, double x_face, double z_centre,
                                                   double side) {
  std::vector<MeasurementWindow> out;
  out.reserve(ds_over_lo.size());
  for (double r : ds_over_lo) out.push_back(window_at(r * l_o, l_o, x_face, z_centre, side));
  return out;
}

// ---------------------------------------------------------------------------------------------

namespace {

// the smoothed signal (NaN as 0) and its active flow [ia, ib]: avg >= active_fraction * max
struct ActiveFlow {
  std::vector<double> avg;
  std::size_t ia = 0, ib = 0;
};

ActiveFlow active_flow(const char* who, const std::vector<double>& t, const std::vector<double>& y,
                       const SteadyPhaseOptions& opt) {
  if (t.size() != y.size())
    throw Error(std::string(who) + ": " + std::to_string(t.size()) + " times but " +
                std::to_string(y.size()) + " values");
  if (t.size() < 3)
    throw Error(std::string(who) + ": " + std::to_string(t.size()) +
                " samples; at least 3 are needed");
  std::vector<double> clean(y);
  for (double& v : clean)
    if (std::isnan(v)) v = 0.0;
  ActiveFlow a;
  a.avg = dem::moving_average(t, clean, opt.smoothing_window);
  const double peak = *std::max_element(a.avg.begin(), a.avg.end());
  if (!(peak > 0.0))
    throw Error(std::string(who) + ": the smoothed signal is never positive (max " + num(peak) +
                "); no flow to analyse");
  a.ib = a.avg.size() - 1;
  while (a.avg[a.ia] < opt.active_fraction * peak) ++a.ia;
  while (a.avg[a.ib] < opt.active_fraction * peak) --a.ib;
  return a;
}

SteadyPhase central_part(const std::vector<double>& t, const ActiveFlow& a) {
  SteadyPhase out;
  const double duration = t[a.ib] - t[a.ia];
  out.fallback = true;
  out.t0 = t[a.ia] + 0.2 * duration;
  out.t1 = t[a.ib] - 0.2 * duration;
  std::size_t j0 = a.ia, j1 = a.ib;
  while (j0 < a.ib && t[j0] < out.t0) ++j0;
  while (j1 > j0 && t[j1] > out.t1) --j1;
  out.level = median(a.avg, j0, j1);
  return out;
}

}  // namespace

SteadyPhase central_three_fifths(const std::vector<double>& t, const std::vector<double>& y,
                                 const SteadyPhaseOptions& opt) {
  SteadyPhase s = central_part(t, active_flow("central_three_fifths", t, y, opt));
  s.fallback = false;
  return s;
}

SteadyPhase detect_steady_phase(const std::vector<double>& t, const std::vector<double>& y,
                                const SteadyPhaseOptions& opt) {
  const ActiveFlow a = active_flow("detect_steady_phase", t, y, opt);
  const auto& avg = a.avg;
  const std::size_t ia = a.ia, ib = a.ib;
  const double duration = t[ib] - t[ia];

  SteadyPhase out;
  double level = median(avg, ia, ib);
  std::pair<std::size_t, std::size_t> run{1, 0};
  for (int pass = 0; pass < 3; ++pass) {
    const auto next = longest_run_near(t, avg, ia, ib, level, opt.tolerance);
    if (next.first > next.second) break;
    const bool same = next == run;
    run = next;
    level = median(avg, run.first, run.second);
    if (same) break;
  }
  if (run.first <= run.second && duration > 0.0 &&
      t[run.second] - t[run.first] >= opt.min_fraction * duration) {
    out.t0 = t[run.first];
    out.t1 = t[run.second];
    out.level = level;
    return out;
  }
  return central_part(t, a);
}

BlockError block_average(const std::vector<double>& y, std::size_t min_blocks) {
  std::vector<double> v;
  for (double x : y)
    if (std::isfinite(x)) v.push_back(x);
  if (min_blocks < 2 || v.size() < 2 * min_blocks)
    throw Error("block_average: " + std::to_string(v.size()) + " finite samples; at least " +
                std::to_string(2 * std::max<std::size_t>(min_blocks, 2)) + " are needed");
  BlockError out;
  out.n = v.size();
  double sum = 0;
  for (double x : v) sum += x;
  out.mean = sum / double(v.size());
  for (std::size_t b = 1; v.size() / b >= min_blocks; b *= 2) {
    const std::size_t nb = v.size() / b;
    double s1 = 0, s2 = 0;
    for (std::size_t k = 0; k < nb; ++k) {
      double m = 0;
      for (std::size_t j = 0; j < b; ++j) m += v[k * b + j];
      m /= double(b);
      s1 += m, s2 += m * m;
    }
    const double mb = s1 / double(nb);
    const double var = std::max(0.0, s2 / double(nb) - mb * mb) * double(nb) / double(nb - 1);
    const double se = std::sqrt(var / double(nb));
    if (b == 1) out.se_naive = se;
    if (se >= out.se) out.se = se, out.block_size = b;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

std::optional<double> detect_influence_zone(const std::vector<double>& distance,
                                            const std::vector<double>& velocity,
                                            const InfluenceZoneOptions& opt) {
  if (distance.size() != velocity.size())
    throw Error("detect_influence_zone: " + std::to_string(distance.size()) +
                " distances but " + std::to_string(velocity.size()) + " velocities");
  if (distance.size() < 3)
    throw Error("detect_influence_zone: " + std::to_string(distance.size()) +
                " points; at least 3 are needed");
  std::vector<std::size_t> order(distance.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return distance[a] < distance[b]; });
  std::vector<double> d, u;
  for (std::size_t i : order) {
    d.push_back(distance[i]);
    u.push_back(velocity[i]);
  }

  std::size_t far = 0;
  while (far + 1 < d.size() && d[far] < opt.plateau_from * d.back()) ++far;
  const double plateau = median(u, far, u.size() - 1);
  if (!(plateau > 0.0))
    throw Error("detect_influence_zone: plateau velocity " + num(plateau) +
                " m/s (median beyond " + num(opt.plateau_from * d.back()) +
                "); it must be > 0 (downstream flow)");
  // undisturbed velocity: flat plateau, or a robust (Theil-Sen) line through the far points:
  // slope = median of the pairwise slopes, intercept = median of u - slope d
  double a = plateau, b = 0.0;
  if (opt.follow_trend && u.size() - far >= 3) {
    std::vector<double> slopes;
    for (std::size_t i = far; i < u.size(); ++i)
      for (std::size_t j = i + 1; j < u.size(); ++j)
        if (d[j] > d[i]) slopes.push_back((u[j] - u[i]) / (d[j] - d[i]));
    if (!slopes.empty()) {
      b = median(slopes, 0, slopes.size() - 1);
      std::vector<double> rest;
      for (std::size_t i = far; i < u.size(); ++i) rest.push_back(u[i] - b * d[i]);
      a = median(rest, 0, rest.size() - 1);
    }
  }
  auto excess = [&](std::size_t i) { return u[i] - (1.0 - opt.drop) * (a + b * d[i]); };

  if (excess(0) >= 0) return std::nullopt;
  for (std::size_t i = 1; i < u.size(); ++i) {
    if (excess(i) < 0) continue;
    const double s = -excess(i - 1) / (excess(i) - excess(i - 1));
    return d[i - 1] + s * (d[i] - d[i - 1]);
  }
  return std::nullopt;
}

double basal_shape_index(const dem::BinnedProfile& p, double z_centre, double l_o, double width,
                         double wall_margin) {
  double sc = 0, nc = 0, sf = 0, nf = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.count[k] == 0 || !std::isfinite(p.mean[k].x())) continue;
    const double z = p.centre(k);
    const double w = double(p.count[k]);
    if (std::abs(z - z_centre) < 0.5 * l_o)
      sc += w * p.mean[k].x(), nc += w;
    else if (z >= wall_margin && z <= width - wall_margin)
      sf += w * p.mean[k].x(), nf += w;
  }
  if (nc == 0 || nf == 0 || !(sf > 0)) return std::numeric_limits<double>::quiet_NaN();
  return (sc / nc) / (sf / nf);
}

std::optional<double> influence_zone_from_shape(const std::vector<double>& distance,
                                                const std::vector<double>& shape, double s_ref,
                                                double drop) {
  if (distance.size() != shape.size())
    throw Error("influence_zone_from_shape: " + std::to_string(distance.size()) +
                " distances but " + std::to_string(shape.size()) + " shape indices");
  if (!(s_ref > 0)) throw Error("influence_zone_from_shape: S_ref = " + num(s_ref) + " must be > 0");
  std::vector<std::pair<double, double>> pts;
  for (std::size_t k = 0; k < distance.size(); ++k)
    if (std::isfinite(distance[k]) && std::isfinite(shape[k])) pts.emplace_back(distance[k], shape[k]);
  if (pts.size() < 2)
    throw Error("influence_zone_from_shape: " + std::to_string(pts.size()) +
                " finite points; at least 2 are needed");
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const double thr = (1 - drop) * s_ref;
  if (pts.front().second < thr) return std::nullopt;  // slowed already at the farthest window
  for (std::size_t k = 1; k < pts.size(); ++k) {
    if (pts[k].second >= thr) continue;
    const auto& a = pts[k - 1];  // at or above the threshold, farther
    const auto& b = pts[k];      // below it, nearer
    const double f = (a.second - thr) / (a.second - b.second);
    return a.first + f * (b.first - a.first);
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------

double reference_height(double h_top, double h_o) { return std::min(h_top, h_o); }

double drag_coefficient(double force, double rho_glass, double phi_mean, double ux_mean,
                        double l_o, double h_ref) {
  const double dynamic = 0.5 * rho_glass * phi_mean * ux_mean * ux_mean * l_o * h_ref;
  if (!(dynamic > 0.0))
    throw Error("drag_coefficient: 0.5 rho <Phi> <U_x>^2 l_o h_ref = " + num(dynamic) +
                " N (rho " + num(rho_glass) + ", <Phi> " + num(phi_mean) + ", <U_x> " +
                num(ux_mean) + ", l_o " + num(l_o) + ", h_ref " + num(h_ref) +
                "); it must be > 0");
  return force / dynamic;
}

double normal_gravity(double g, double slope_deg) { return g * std::cos(slope_deg * M_PI / 180.0); }

double froude_number(double ux, double h_f, double g) {
  require_positive("flow thickness h_f", h_f);
  require_positive("gravity g", g);
  return ux / std::sqrt(g * h_f);
}

double pressure_coefficient(double force, double rho, double v, double h, double w) {
  const double denom = rho * v * v * h * w;
  if (!(denom > 0.0))
    throw Error("pressure_coefficient: rho v^2 h w = " + num(denom) + " N (rho " + num(rho) +
                ", v " + num(v) + ", h " + num(h) + ", w " + num(w) + "); it must be > 0");
  return force / denom;
}

double thibert_drag_coefficient(double froude) {
  require_positive("Froude number", froude);
  return 10.8 * std::pow(froude, -1.3);
}

}  // namespace drag
