#include "dem/measure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace dem {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require_positive(const char* what, double value) {
  if (!(value > 0.0))
    throw Error(std::string(what) + " = " + std::to_string(value) + ": must be > 0");
}

// Index of the bin of width w from origin that holds s, or -1 when outside [origin, origin+n w).
long bin_of(double s, double origin, double w, std::size_t n) {
  const double u = (s - origin) / w;
  if (!(u >= 0.0)) return -1;
  const auto k = static_cast<std::size_t>(u);
  return k < n ? static_cast<long>(k) : -1;
}

// Mean velocity of the particles that pass `select`, binned on the coordinate `axis` of x.
template <class Select>
BinnedProfile binned_velocity(const ParticleStore& p, int axis, double origin, double width,
                              std::size_t n_bins, Select select) {
  require_positive("profile bin width", width);
  BinnedProfile prof;
  prof.origin = origin;
  prof.width = width;
  prof.mean.assign(n_bins, Vec3::Zero());
  prof.count.assign(n_bins, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!select(i)) continue;
    const long k = bin_of(p.x[i][axis], origin, width, n_bins);
    if (k < 0) continue;
    prof.mean[k] += p.v[i];
    ++prof.count[k];
  }
  for (std::size_t k = 0; k < n_bins; ++k)
    prof.mean[k] = prof.count[k] > 0 ? Vec3(prof.mean[k] / static_cast<double>(prof.count[k]))
                                     : Vec3::Constant(kNaN);
  return prof;
}

// Volume of a sphere of radius r centred at height 0 between the planes s0 < s1 (m^3).
double sphere_slab_volume(double r, double s0, double s1) {
  s0 = std::max(s0, -r);
  s1 = std::min(s1, r);
  if (s1 <= s0) return 0.0;
  auto primitive = [r](double s) { return r * r * s - s * s * s / 3.0; };
  return M_PI * (primitive(s1) - primitive(s0));
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Window centred_window(double x_c, double z_c, double lx, double lz) {
  require_positive("window length lx", lx);
  require_positive("window length lz", lz);
  return Window{x_c - 0.5 * lx, x_c + 0.5 * lx, z_c - 0.5 * lz, z_c + 0.5 * lz};
}

std::vector<std::size_t> select_in_window(const ParticleStore& p, const Window& win) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (win.contains(p.x[i])) out.push_back(i);
  return out;
}

std::optional<double> highest_grain_in_contact(const ParticleStore& p, const Window& win,
                                               int min_contacts) {
  std::optional<double> top;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.contacts[i] < min_contacts || !win.contains(p.x[i])) continue;
    const double y = p.x[i].y() + p.r[i];
    if (!top || y > *top) top = y;
  }
  return top;
}

// ---------------------------------------------------------------------------------------------

BinnedProfile velocity_profile(const ParticleStore& p, const Window& win, double dy,
                               std::size_t n_bins) {
  return binned_velocity(p, 1, 0.0, dy, n_bins,
                         [&](std::size_t i) { return win.contains(p.x[i]); });
}

BinnedProfile wall_velocity_profile(const ParticleStore& p, double x_min, double x_max,
                                    double z_wall, double d_out, double dy, std::size_t n_bins) {
  require_positive("wall distance d_out", d_out);
  return binned_velocity(p, 1, 0.0, dy, n_bins, [&](std::size_t i) {
    const Vec3& c = p.x[i];
    return c.x() >= x_min && c.x() < x_max && std::abs(c.z() - z_wall) < d_out;
  });
}

BinnedProfile basal_lateral_profile(const ParticleStore& p, double x_min, double x_max,
                                    double y_max, double z_min, double dz, std::size_t n_bins) {
  return binned_velocity(p, 2, z_min, dz, n_bins, [&](std::size_t i) {
    const Vec3& c = p.x[i];
    return c.x() >= x_min && c.x() < x_max && c.y() < y_max;
  });
}

Vec3 height_average(const BinnedProfile& prof, double h) {
  Vec3 sum = Vec3::Zero();
  double weight = 0.0;
  for (std::size_t k = 0; k < prof.size(); ++k) {
    if (prof.count[k] == 0) continue;
    const double lo = prof.origin + static_cast<double>(k) * prof.width;
    const double overlap = std::min(lo + prof.width, h) - lo;
    if (overlap <= 0.0) continue;
    sum += overlap * prof.mean[k];
    weight += overlap;
  }
  return weight > 0.0 ? Vec3(sum / weight) : Vec3::Constant(kNaN);
}

// ---------------------------------------------------------------------------------------------

SliceProfile solid_fraction_profile(const ParticleStore& p, const Window& win, double dy,
                                    std::size_t n_levels) {
  require_positive("slice step dy", dy);
  require_positive("window area", win.area());
  SliceProfile prof;
  prof.dy = dy;
  prof.phi.assign(n_levels, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!win.contains(p.x[i])) continue;
    const double yc = p.x[i].y(), r = p.r[i];
    // levels k with |k dy - yc| < r
    const long k0 = std::max(0L, static_cast<long>(std::ceil((yc - r) / dy)));
    const long k1 = std::min(static_cast<long>(n_levels) - 1,
                             static_cast<long>(std::floor((yc + r) / dy)));
    for (long k = k0; k <= k1; ++k) {
      const double s = static_cast<double>(k) * dy - yc;
      const double disc = r * r - s * s;
      if (disc > 0.0) prof.phi[k] += M_PI * disc;
    }
  }
  const double inv_area = 1.0 / win.area();
  for (double& v : prof.phi) v *= inv_area;
  return prof;
}

double solid_fraction_in_slab(const ParticleStore& p, const Window& win, double y_lo,
                              double y_hi) {
  require_positive("slab thickness y_hi - y_lo", y_hi - y_lo);
  require_positive("window area", win.area());
  double volume = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!win.contains(p.x[i])) continue;
    const double yc = p.x[i].y();
    volume += sphere_slab_volume(p.r[i], y_lo - yc, y_hi - yc);
  }
  return volume / (win.area() * (y_hi - y_lo));
}

double height_average(const SliceProfile& prof, double h) {
  const double top = prof.size() > 1 ? static_cast<double>(prof.size() - 1) * prof.dy : 0.0;
  if (!(h > 0.0) || h > top * (1.0 + 1e-12))
    throw Error("height_average: h = " + std::to_string(h) + " m must be in (0, " +
                std::to_string(top) + "] (the top of the sampled profile)");
  double integral = 0.0;
  for (std::size_t k = 0; k + 1 < prof.size(); ++k) {
    const double y0 = prof.y(k);
    if (y0 >= h) break;
    const double y1 = std::min(prof.y(k + 1), h);
    const double f0 = prof.phi[k];
    const double f1 = prof.phi[k] + (prof.phi[k + 1] - prof.phi[k]) * (y1 - y0) / prof.dy;
    integral += 0.5 * (f0 + f1) * (y1 - y0);
  }
  return integral / h;
}

// ---------------------------------------------------------------------------------------------

void RunningStats::add(double value) {
  ++n;
  const double d = value - mean;
  mean += d / static_cast<double>(n);
  m2 += d * (value - mean);
}

double RunningStats::stddev() const { return std::sqrt(std::max(0.0, variance())); }

void SliceProfileAverage::add(const SliceProfile& sample) {
  if (samples_ == 0) {
    dy_ = sample.dy;
    stats_.assign(sample.size(), RunningStats{});
  } else if (sample.dy != dy_ || sample.size() != stats_.size()) {
    throw Error("SliceProfileAverage::add: sample with dy = " + std::to_string(sample.dy) +
                " and " + std::to_string(sample.size()) + " levels; the average has dy = " +
                std::to_string(dy_) + " and " + std::to_string(stats_.size()) + " levels");
  }
  for (std::size_t k = 0; k < stats_.size(); ++k) stats_[k].add(sample.phi[k]);
  ++samples_;
}

SliceProfile SliceProfileAverage::mean() const {
  SliceProfile out;
  out.dy = dy_;
  out.phi.reserve(stats_.size());
  for (const auto& s : stats_) out.phi.push_back(s.n > 0 ? s.mean : kNaN);
  return out;
}

std::vector<double> SliceProfileAverage::stddev() const {
  std::vector<double> out;
  out.reserve(stats_.size());
  for (const auto& s : stats_) out.push_back(s.n > 0 ? s.stddev() : kNaN);
  return out;
}

void ProfileAverage::add(const BinnedProfile& sample) {
  if (samples_ == 0) {
    origin_ = sample.origin;
    width_ = sample.width;
    visits_.assign(sample.size(), 0);
    mean_.assign(sample.size(), Vec3::Zero());
    m2_.assign(sample.size(), Vec3::Zero());
  } else if (sample.origin != origin_ || sample.width != width_ ||
             sample.size() != visits_.size()) {
    throw Error("ProfileAverage::add: sample with origin " + std::to_string(sample.origin) +
                ", width " + std::to_string(sample.width) + ", " +
                std::to_string(sample.size()) + " bins; the average has origin " +
                std::to_string(origin_) + ", width " + std::to_string(width_) + ", " +
                std::to_string(visits_.size()) + " bins");
  }
  // weighted Welford (West 1979): weight = grain count of the bin in this sample
  for (std::size_t k = 0; k < visits_.size(); ++k) {
    const std::size_t c = sample.count[k];
    if (c == 0) continue;
    visits_[k] += c;
    const Vec3 d = sample.mean[k] - mean_[k];
    mean_[k] += (static_cast<double>(c) / static_cast<double>(visits_[k])) * d;
    m2_[k] += static_cast<double>(c) * d.cwiseProduct(sample.mean[k] - mean_[k]);
  }
  ++samples_;
}

BinnedProfile ProfileAverage::mean() const {
  BinnedProfile out;
  out.origin = origin_;
  out.width = width_;
  out.count = visits_;
  out.mean.resize(visits_.size());
  for (std::size_t k = 0; k < visits_.size(); ++k)
    out.mean[k] = visits_[k] > 0 ? mean_[k] : Vec3::Constant(kNaN);
  return out;
}

std::vector<Vec3> ProfileAverage::stddev() const {
  std::vector<Vec3> out(visits_.size());
  for (std::size_t k = 0; k < visits_.size(); ++k)
    out[k] = visits_[k] > 0
                 ? Vec3((m2_[k] / static_cast<double>(visits_[k])).cwiseMax(0.0).cwiseSqrt())
                 : Vec3::Constant(kNaN);
  return out;
}

// ---------------------------------------------------------------------------------------------

void ForceHistory::add(double time, const Vec3& force) {
  if (!t.empty() && time < t.back())
    throw Error("ForceHistory::add: time " + std::to_string(time) + " s is before the last (" +
                std::to_string(t.back()) + " s); times must not decrease");
  t.push_back(time);
  f.push_back(force);
}

std::vector<double> ForceHistory::component(const Vec3& direction) const {
  std::vector<double> out;
  out.reserve(f.size());
  for (const auto& fj : f) out.push_back(fj.dot(direction));
  return out;
}

namespace {
// Centred moving average with a sliding window [t_j - w/2, t_j + w/2] on sorted times.
template <class T>
std::vector<T> centred_average(const std::vector<double>& t, const std::vector<T>& y, double w,
                               T zero) {
  if (t.size() != y.size())
    throw Error("moving_average: " + std::to_string(t.size()) + " times but " +
                std::to_string(y.size()) + " values");
  if (!(w > 0.0)) return y;
  const double half = 0.5 * w * (1.0 + 1e-12);  // symmetric samples at exactly w/2 included
  std::vector<T> out(y.size(), zero);
  std::size_t lo = 0, hi = 0;  // window holds samples [lo, hi)
  T sum = zero;
  for (std::size_t j = 0; j < t.size(); ++j) {
    while (hi < t.size() && t[hi] <= t[j] + half) sum += y[hi++];
    while (t[lo] < t[j] - half) sum -= y[lo++];
    out[j] = sum / static_cast<double>(hi - lo);
  }
  return out;
}
}  // namespace

std::vector<double> moving_average(const std::vector<double>& t, const std::vector<double>& y,
                                   double window) {
  return centred_average<double>(t, y, window, 0.0);
}

std::vector<Vec3> moving_average(const ForceHistory& h, double window) {
  return centred_average<Vec3>(h.t, h.f, window, Vec3::Zero());
}

SeriesStats stats_over(const std::vector<double>& t, const std::vector<double>& y, double t0,
                       double t1) {
  if (t.size() != y.size())
    throw Error("stats_over: " + std::to_string(t.size()) + " times but " +
                std::to_string(y.size()) + " values");
  RunningStats s;
  for (std::size_t j = 0; j < t.size(); ++j)
    if (t[j] >= t0 && t[j] <= t1) s.add(y[j]);
  return SeriesStats{s.n > 0 ? s.mean : kNaN, s.n > 0 ? s.stddev() : kNaN, s.n};
}

double relative_scatter(const std::vector<double>& t, const std::vector<double>& y,
                        const std::vector<double>& avg, double t0, double t1) {
  if (t.size() != y.size() || t.size() != avg.size())
    throw Error("relative_scatter: sizes differ (t " + std::to_string(t.size()) + ", y " +
                std::to_string(y.size()) + ", avg " + std::to_string(avg.size()) + ")");
  double sq = 0.0, sum_avg = 0.0;
  std::size_t n = 0;
  for (std::size_t j = 0; j < t.size(); ++j) {
    if (t[j] < t0 || t[j] > t1) continue;
    sq += (y[j] - avg[j]) * (y[j] - avg[j]);
    sum_avg += avg[j];
    ++n;
  }
  if (n == 0 || sum_avg == 0.0) return kNaN;
  return std::sqrt(sq / static_cast<double>(n)) / std::abs(sum_avg / static_cast<double>(n));
}

}  // namespace dem
