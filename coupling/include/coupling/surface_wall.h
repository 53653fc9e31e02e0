#pragma once
// The structure's exposed surface as a DEM triangle-mesh wall, and its motion.
//
// The interface surface samples every exposed boundary face (all but the clamped base) on a
// (s+1) x (s+1) lattice of its reference coordinates, s = the element degree by default, so that
// for Q2 the lattice points are the face's Lagrange nodes: each face becomes 2 s^2 flat triangles
// (outward, counter-clockwise seen from outside), shared points merged so the mesh is conforming.
// A vertex's displacement is the FE field at that point, u(X_k) = sum_s w_s U_{dof_s} (for nodes
// a single weight 1), so the wall moves with the FE surface at its nodes: at a face centre (a Q2
// node) the wall's motion is the structure's, not the average of the cell's corners (what the
// structure's vertex-only SurfaceMesh would give, which makes a point-loaded coarse Q2 face look
// several times stiffer to the grains).
//
// Over one coupling interval H = n dt the DEM moves every vertex with a constant velocity
//     v_k = (x_target,k - x_wall,k) / H,
// so after the n DEM steps (WallSet::advance adds v_k dt each step) the wall is at the target
// exactly (to round-off); a contact's wall velocity is the barycentric interpolation of v_k.
// Units: m, m/s.
#include <array>
#include <vector>

#include "dem/walls.h"

namespace structure {
class ElasticObstacle;
}

namespace coupling {

struct InterfaceSurface {
  std::vector<dem::Vec3> reference;           ///< X (m)
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, outward CCW
  std::vector<int> boundary_id;               ///< of the face each triangle lies on
  // per vertex k, entries [start[k], start[k+1]): u_c(X_k) += weight * U[dof], c = component
  std::vector<std::size_t> start;
  std::vector<unsigned> dof, component;
  std::vector<double> weight;

  /// x_k = X_k + u(X_k) for the nodal vector U (size n_dofs).
  void evaluate(const double* U, std::vector<dem::Vec3>& u) const;
};

/// The exposed faces of `obstacle` (set up) sampled with `subdivisions` per face edge (0: the
/// element degree).
InterfaceSurface make_interface_surface(const structure::ElasticObstacle& obstacle,
                                        unsigned subdivisions = 0);

/// A wall mesh at the positions `x` (one per surface vertex), velocities zero.
dem::TriangleMesh make_wall_mesh(const InterfaceSurface& s, const std::vector<dem::Vec3>& x);

/// Sets the vertex velocities that carry the wall from where it is now to `target` in `interval`
/// seconds. Returns the largest vertex displacement (m).
double set_wall_motion(dem::TriangleMesh& wall, const std::vector<dem::Vec3>& target,
                       double interval);

/// Reference (undeformed) position of a point given by its triangle and barycentric weights.
inline dem::Vec3 reference_point(const InterfaceSurface& s, int triangle, const dem::Vec3& bary) {
  const auto& t = s.triangles[std::size_t(triangle)];
  return bary[0] * s.reference[std::size_t(t[0])] + bary[1] * s.reference[std::size_t(t[1])] +
         bary[2] * s.reference[std::size_t(t[2])];
}

}  // namespace coupling
