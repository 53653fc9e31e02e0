// Contact impulses -> consistent structural point loads (interface_load.h).
#include "coupling/interface_load.h"

#include <structure/elastic_obstacle.h>

#include <algorithm>

#include <deal.II/lac/vector.h>


namespace coupling {

void InterfaceImpulse::clear() {
  points_.clear();
  impulses_.clear();
  triangles_.clear();
  std::fill(vertex_impulses_.begin(), vertex_impulses_.end(), dem::Vec3::Zero());
  impulse_ = moment_ = dem::Vec3::Zero();
  work_ = 0;
  max_contacts_ = 0;
  step_contacts_.clear();
}

void InterfaceImpulse::add_step(const std::vector<dem::WallContactRecord>& contacts,
                                const InterfaceSurface& surface,
                                const dem::TriangleMesh& wall, double dt) {
  max_contacts_ = std::max(max_contacts_, int(contacts.size()));
  step_contacts_.push_back(double(contacts.size()));
  vertex_impulses_.resize(surface.reference.size(), dem::Vec3::Zero());
  for (const auto& c : contacts) {
    const dem::Vec3 X = reference_point(surface, c.primitive, c.bary);
    const dem::Vec3 J = c.force * dt;
    points_.push_back(X);
    triangles_.push_back(c.primitive);
    impulses_.push_back(J);
    impulse_ += J;
    moment_ += X.cross(J);
    const auto& t = wall.triangles[std::size_t(c.primitive)];
    for (int i = 0; i < 3; ++i) vertex_impulses_[std::size_t(t[i])] += c.bary[i] * J;
    const dem::Vec3 vw = c.bary[0] * wall.vertex_velocity[t[0]] +
                         c.bary[1] * wall.vertex_velocity[t[1]] +
                         c.bary[2] * wall.vertex_velocity[t[2]];
    work_ += J.dot(vw);
  }
}

void InterfaceImpulse::sum_over(dem::Domain& domain) {
  // one reduction: the vertex impulses, the resultant, the moment, the work, the step counts
  // (every process makes the same steps on the same surface: the same sizes)
  std::vector<double> v;
  v.reserve(3 * vertex_impulses_.size() + 7 + step_contacts_.size());
  for (const dem::Vec3& J : vertex_impulses_) v.insert(v.end(), {J.x(), J.y(), J.z()});
  v.insert(v.end(), {impulse_.x(), impulse_.y(), impulse_.z(), moment_.x(), moment_.y(), moment_.z(), work_});
  v.insert(v.end(), step_contacts_.begin(), step_contacts_.end());
  domain.sum_all(v.data(), int(v.size()));
  std::size_t at = 0;
  auto next = [&] { const dem::Vec3 x(v[at], v[at + 1], v[at + 2]); at += 3; return x; };
  for (dem::Vec3& J : vertex_impulses_) J = next();
  impulse_ = next();
  moment_ = next();
  work_ = v[at++];
  max_contacts_ = 0;
  for (double& c : step_contacts_) max_contacts_ = std::max(max_contacts_, int(c = v[at++]));
}

void InterfaceImpulse::apply_to(structure::ElasticObstacle& obstacle,
                                const InterfaceSurface& surface, double interval) const {
  dealii::Vector<double> f(obstacle.n_dofs());
  for (std::size_t k = 0; k < vertex_impulses_.size(); ++k) {
    const dem::Vec3& J = vertex_impulses_[k];
    if (J.isZero(0.0)) continue;
    for (std::size_t e = surface.start[k]; e < surface.start[k + 1]; ++e)
      f[surface.dof[e]] += surface.weight[e] * J[surface.component[e]] / interval;
  }
  obstacle.set_nodal_loads(f);
}

void InterfaceImpulse::add_by_triangle(std::vector<dem::Vec3>& J) const {
  for (std::size_t p = 0; p < impulses_.size(); ++p) {
    const std::size_t t = std::size_t(triangles_[p]);
    if (t >= J.size()) J.resize(t + 1, dem::Vec3::Zero());
    J[t] += impulses_[p];
  }
}

void LoadAverage::add(const InterfaceImpulse& in, double interval) {
  duration_ += interval;
  for (std::size_t p = 0; p < in.points().size(); ++p) {
    const std::size_t t = std::size_t(in.triangles()[p]);
    if (t >= J_.size()) {
      J_.resize(t + 1, dem::Vec3::Zero());
      weighted_X_.resize(t + 1, dem::Vec3::Zero());
      weight_.resize(t + 1, 0.0);
    }
    const double w = in.impulses()[p].norm();
    J_[t] += in.impulses()[p];
    weighted_X_[t] += w * in.points()[p];
    weight_[t] += w;
  }
}

dem::Vec3 LoadAverage::mean_force() const {
  dem::Vec3 f = dem::Vec3::Zero();
  for (const auto& j : J_) f += j;
  return duration_ > 0 ? dem::Vec3(f / duration_) : f;
}

void LoadAverage::merge(const LoadAverage& other) {
  duration_ += other.duration_;
  if (other.J_.size() > J_.size()) {
    J_.resize(other.J_.size(), dem::Vec3::Zero());
    weighted_X_.resize(other.J_.size(), dem::Vec3::Zero());
    weight_.resize(other.J_.size(), 0.0);
  }
  for (std::size_t t = 0; t < other.J_.size(); ++t) {
    J_[t] += other.J_[t];
    weighted_X_[t] += other.weighted_X_[t];
    weight_[t] += other.weight_[t];
  }
}

std::vector<PointForce> LoadAverage::mean_loads() const {
  std::vector<PointForce> out;
  if (!(duration_ > 0)) return out;
  for (std::size_t t = 0; t < J_.size(); ++t)
    if (weight_[t] > 0) out.push_back({weighted_X_[t] / weight_[t], J_[t] / duration_});
  return out;
}

void LoadAverage::apply_to(structure::ElasticObstacle& obstacle) const {
  std::vector<structure::PointLoad> loads;
  for (std::size_t t = 0; t < J_.size(); ++t) {
    if (!(weight_[t] > 0)) continue;
    structure::PointLoad l;
    const dem::Vec3 X = weighted_X_[t] / weight_[t];
    for (unsigned d = 0; d < 3; ++d) {
      l.point[d] = X[d];
      l.force[d] = J_[t][d] / duration_;
    }
    loads.push_back(l);
  }
  obstacle.set_point_loads(loads);
}

void LoadAverage::save_state(dem::io::Writer& out) const {
  out.pod(duration_), out.vec(J_), out.vec(weighted_X_), out.vec(weight_);
}

void LoadAverage::load_state(dem::io::Reader& in) {
  in.pod(duration_), in.vec(J_), in.vec(weighted_X_), in.vec(weight_);
  if (weighted_X_.size() != J_.size() || weight_.size() != J_.size()) in.corrupt();
}

}  // namespace coupling
