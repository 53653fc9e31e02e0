#include "response_analysis.h"

#include <structure/elastic_obstacle.h>

#include <cmath>
#include <limits>
#include <string>

namespace structural_response {

void LoadBins::add(const coupling::InterfaceImpulse& in, double interval, double t) {
  // the interval [t - interval, t] goes to the bin of its midpoint
  const double mid = t - 0.5 * interval;
  const std::size_t k = mid > 0 ? std::size_t(std::floor(mid / width_)) : 0;
  if (k >= bins_.size()) bins_.resize(k + 1);
  bins_[k].add(in, interval);
}

double LoadBins::duration(double t0, double t1) const {
  double d = 0;
  for (std::size_t k = 0; k < bins_.size(); ++k) {
    const double c = (double(k) + 0.5) * width_;
    if (c >= t0 && c <= t1) d += bins_[k].duration();
  }
  return d;
}

std::vector<LoadPoint> LoadBins::mean_loads(double t0, double t1) const {
  coupling::LoadAverage sum;
  for (std::size_t k = 0; k < bins_.size(); ++k) {
    const double c = (double(k) + 0.5) * width_;
    if (c >= t0 && c <= t1) sum.merge(bins_[k]);
  }
  return sum.mean_loads();
}

void LoadBins::save_state(dem::io::Writer& out) const {
  out.pod(width_);
  out.list(bins_, [&](const coupling::LoadAverage& b) { b.save_state(out); });
}

void LoadBins::load_state(dem::io::Reader& in) {
  double width = 0;
  in.pod(width);
  if (width != width_)
    throw dem::Error("checkpoint '" + in.name() + "': load bins of " + std::to_string(width) +
                     " s, this run's Response/Load bin is " + std::to_string(width_) + " s");
  in.list(bins_, [&](coupling::LoadAverage& b) { b.load_state(in); });
}

StaticResponse quasi_static_response(const structure::Parameters& prm,
                                     const std::vector<LoadPoint>& loads) {
  structure::ElasticObstacle obstacle(prm);
  obstacle.setup();
  std::vector<structure::PointLoad> pl;
  StaticResponse r;
  for (const auto& l : loads) {
    structure::PointLoad p;
    for (unsigned d = 0; d < 3; ++d) p.point[d] = l.point[d], p.force[d] = l.force[d];
    pl.push_back(p);
    r.load += l.force;
  }
  obstacle.set_point_loads(pl);
  obstacle.solve_static();
  const auto u = obstacle.tip_displacement();
  const auto R = obstacle.clamp_reaction();
  const auto peak = obstacle.peak_von_mises();
  r.tip_displacement = dem::Vec3(u[0], u[1], u[2]);
  r.clamp_reaction = dem::Vec3(R[0], R[1], R[2]);
  r.peak_von_mises = peak.von_mises;
  r.peak_location = dem::Vec3(peak.location[0], peak.location[1], peak.location[2]);
  return r;
}

double peak_factor(double peak_dynamic, double static_response) {
  const double s = std::abs(static_response);
  return s > 0 ? std::abs(peak_dynamic) / s : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace structural_response
