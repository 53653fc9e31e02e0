// Interface surface sampled on the exposed FE faces, the DEM wall built from it, and its motion
// over one coupling interval (surface_wall.h).
#include "coupling/surface_wall.h"

#include <structure/elastic_obstacle.h>
#include <structure/mesh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

namespace coupling {

void InterfaceSurface::evaluate(const double* U, std::vector<dem::Vec3>& x) const {
  x.resize(reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    dem::Vec3 u = dem::Vec3::Zero();
    for (std::size_t e = start[k]; e < start[k + 1]; ++e) u[component[e]] += weight[e] * U[dof[e]];
    x[k] = reference[k] + u;
  }
}

InterfaceSurface make_interface_surface(const structure::ElasticObstacle& obstacle,
                                        unsigned subdivisions) {
  using namespace dealii;
  const auto& dh = obstacle.dof_handler();
  const auto& fe = dh.get_fe();
  const unsigned s = subdivisions > 0 ? subdivisions : fe.degree;
  const MappingQ1<3> mapping;
  InterfaceSurface out;
  out.start.push_back(0);
  // merge coincident points (key: coordinates rounded to 1e-9 of the obstacle's size)
  const auto& g = obstacle.parameters().geometry;
  const double quantum = 1e-9 * std::max({g.thickness, g.height, g.width});
  std::map<std::tuple<long, long, long>, int> index;
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  for (const auto& cell : dh.active_cell_iterators())
    for (const unsigned f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() == structure::boundary::base)
        continue;
      cell->get_dof_indices(dofs);
      const unsigned a = f / 2, i = (a + 1) % 3, j = (a + 2) % 3;
      std::vector<int> lattice((s + 1) * (s + 1));
      for (unsigned p = 0; p <= s; ++p)
        for (unsigned q = 0; q <= s; ++q) {
          Point<3> unit;
          unit[a] = f % 2;
          unit[i] = double(p) / s;
          unit[j] = double(q) / s;
          const Point<3> X = mapping.transform_unit_to_real_cell(cell, unit);
          const auto key = std::make_tuple(std::lround(X[0] / quantum), std::lround(X[1] / quantum),
                                           std::lround(X[2] / quantum));
          auto it = index.find(key);
          if (it == index.end()) {
            it = index.emplace(key, int(out.reference.size())).first;
            out.reference.emplace_back(X[0], X[1], X[2]);
            for (unsigned k = 0; k < dofs.size(); ++k) {
              const double w = fe.shape_value(k, unit);
              if (std::abs(w) > 1e-13) {
                out.dof.push_back(unsigned(dofs[k]));
                out.component.push_back(fe.system_to_component_index(k).first);
                out.weight.push_back(w);
              }
            }
            out.start.push_back(out.dof.size());
          }
          lattice[p * (s + 1) + q] = it->second;
        }
      // outward direction: from the cell centre to the face centre
      const Point<3> cc = cell->center(), fc = cell->face(f)->center();
      const dem::Vec3 outward(fc[0] - cc[0], fc[1] - cc[1], fc[2] - cc[2]);
      auto add = [&](int v0, int v1, int v2) {
        const dem::Vec3 n = (out.reference[std::size_t(v1)] - out.reference[std::size_t(v0)])
                                .cross(out.reference[std::size_t(v2)] - out.reference[std::size_t(v0)]);
        if (n.dot(outward) < 0) std::swap(v1, v2);
        out.triangles.push_back({v0, v1, v2});
        out.boundary_id.push_back(int(cell->face(f)->boundary_id()));
      };
      for (unsigned p = 0; p < s; ++p)
        for (unsigned q = 0; q < s; ++q) {
          const int v00 = lattice[p * (s + 1) + q], v10 = lattice[(p + 1) * (s + 1) + q];
          const int v01 = lattice[p * (s + 1) + q + 1], v11 = lattice[(p + 1) * (s + 1) + q + 1];
          add(v00, v10, v11);
          add(v00, v11, v01);
        }
    }
  return out;
}

dem::TriangleMesh make_wall_mesh(const InterfaceSurface& s, const std::vector<dem::Vec3>& x) {
  dem::TriangleMesh m;
  m.vertices = x;
  m.vertex_velocity.assign(m.vertices.size(), dem::Vec3::Zero());
  m.triangles = s.triangles;
  return m;
}

double set_wall_motion(dem::TriangleMesh& wall, const std::vector<dem::Vec3>& target,
                       double interval) {
  if (target.size() != wall.vertices.size())
    throw std::invalid_argument("coupling: surface has " + std::to_string(target.size()) +
                                " vertices, the DEM wall " +
                                std::to_string(wall.vertices.size()));
  if (!(interval > 0))
    throw std::invalid_argument("coupling: interval " + std::to_string(interval) +
                                " s is not allowed; it must be > 0");
  double dmax = 0;
  for (std::size_t k = 0; k < target.size(); ++k) {
    const dem::Vec3 d = target[k] - wall.vertices[k];
    wall.vertex_velocity[k] = d / interval;
    dmax = std::max(dmax, d.norm());
  }
  return dmax;
}

}  // namespace coupling
