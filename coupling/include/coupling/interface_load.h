#pragma once
// What the grains give the structure over one coupling interval: the impulse of every
// grain-obstacle contact, handed to the surface vertices of the triangle it touches.
//
// A DEM force evaluation F_k (force of the grain on the wall, at the contact point of step k) acts
// on the grain over one step dt (the two half kicks of velocity Verlet around it), so the impulse
// it carries is J_k = F_k dt. The wall moves its contact point with the barycentric interpolation
// v_wall = sum_i b_i v_i of the triangle's vertex velocities, and each vertex with the FE field at
// its point, u(X_i) = sum_s w_s U_s (surface_wall.h): the wall's motion is the linear map
// U -> sum_i b_i u(X_i). The load is its transpose: the contact's impulse goes to the triangle's
// vertices with the same weights, J_i += b_i J_k (b_i >= 0), and from each vertex to the DoFs of
// its stencil, f_s = sum_i w_s J_i / H. So the interface power of the two sides is the same
// bilinear form: for any nodal velocity, sum_s f_s dU_s/dt = sum_k F_k . v_wall(point_k), and
// without a lag between wall and structure the work given equals the work received exactly;
// what remains is the coupling scheme's. The resultant force and its moment about any point
// are the contacts' (sum_i b_i = 1, sum_i b_i X_i = X_k; the stencil weights sum to one and
// reproduce linear fields). Over the interval [t_j, t_j + H], H = n dt, the structure receives
// the impulse-averaged nodal load f / H held over its step: impulse given = impulse received.
//
// The same pass accumulates the DEM-side work of the grains on the moving wall,
//     W_dem = sum_k F_k . v_wall(point_k) dt,  v_wall = sum_i b_i v_i (the vertex velocities),
// which is -Wall::work (the engine's work of the wall on the grains, kept when energy tracking is
// on), and the contacts' reference points X_k = sum_i b_i X_i (for the per-triangle load
// averages). Units: N s, N m s, J.
#include <vector>

#include "dem/binary_io.h"
#include "dem/domain.h"
#include "dem/walls.h"
#include "coupling/surface_wall.h"

namespace structure {
class ElasticObstacle;
}

namespace coupling {

class InterfaceImpulse {
 public:
  void clear();
  /// Adds the contacts recorded in one DEM step of length dt on `wall` (its mesh geometry and
  /// vertex velocities) whose triangles are those of `surface`.
  void add_step(const std::vector<dem::WallContactRecord>& contacts,
                const InterfaceSurface& surface, const dem::TriangleMesh& wall, double dt);

  /// Applies the vertex impulses over `interval` as the structure's nodal loads, f_s =
  /// sum_i w_s J_i / interval (replacing the previous point loads).
  void apply_to(structure::ElasticObstacle& obstacle, const InterfaceSurface& surface,
                double interval) const;
  /// Impulse handed to each surface vertex, J_i = sum_k b_i J_k (N s; one per vertex of the
  /// surface of the last add_step, empty before).
  const std::vector<dem::Vec3>& vertex_impulses() const { return vertex_impulses_; }

  /// Over several processes (dem/domain.h), each holding its own particles' contacts: replaces
  /// the vertex impulses, the resultant, the moment, the DEM-side work and the contact counts
  /// by their sums over the processes (collective; the same on every process). The contacts'
  /// own lists (points(), impulses(), triangles()) stay this process's.
  void sum_over(dem::Domain& domain);

  /// Adds every contact's impulse to J[its surface triangle] (J grows to fit; N s).
  void add_by_triangle(std::vector<dem::Vec3>& J) const;

  const std::vector<dem::Vec3>& points() const { return points_; }      ///< reference, m
  const std::vector<int>& triangles() const { return triangles_; }      ///< surface triangle
  const std::vector<dem::Vec3>& impulses() const { return impulses_; }  ///< N s
  dem::Vec3 impulse() const { return impulse_; }                ///< sum of J_p (N s)
  dem::Vec3 moment_impulse() const { return moment_; }          ///< sum X_p x J_p about 0 (N m s)
  double dem_work() const { return work_; }                     ///< W_dem over the interval (J)
  int max_contacts() const { return max_contacts_; }            ///< most contacts in one step

 private:
  std::vector<dem::Vec3> points_, impulses_, vertex_impulses_;
  std::vector<int> triangles_;
  dem::Vec3 impulse_ = dem::Vec3::Zero(), moment_ = dem::Vec3::Zero();
  double work_ = 0;
  int max_contacts_ = 0;
  std::vector<double> step_contacts_;  // contacts in each add_step (sum_over's max of sums)
};

/// A point force (N) at a reference point of the obstacle surface (m).
struct PointForce {
  dem::Vec3 point, force;
};

/// Time average of the interface load per surface triangle (for a quasi-static reference solve):
/// per triangle t the summed impulse J_t = sum J_p and its |J|-weighted mean reference point
/// X_t = sum |J_p| X_p / sum |J_p|, over the accumulated time T; the mean load is F_t = J_t / T
/// at X_t. The resultant force is exact; the moment is exact where the loads of a triangle are
/// parallel. Averages over disjoint times merge into the average over their union.
class LoadAverage {
 public:
  void add(const InterfaceImpulse& interval_impulse, double interval);
  /// Adds the sums of `other` (its time, impulses and weights), triangle by triangle.
  void merge(const LoadAverage& other);
  double duration() const { return duration_; }
  /// The mean point loads F_t at X_t of the loaded triangles, in triangle order; empty when no
  /// time has been accumulated.
  std::vector<PointForce> mean_loads() const;
  /// Mean point loads over the accumulated time (N at m), applied to `obstacle` (replacing).
  void apply_to(structure::ElasticObstacle& obstacle) const;
  dem::Vec3 mean_force() const;  ///< N
  /// Checkpoint: the time, then per triangle J, sum |J| X and sum |J|.
  void save_state(dem::io::Writer& out) const;
  void load_state(dem::io::Reader& in);

 private:
  std::vector<dem::Vec3> J_, weighted_X_;
  std::vector<double> weight_;
  double duration_ = 0;
};

}  // namespace coupling
