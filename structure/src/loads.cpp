// Loads and surface of ElasticObstacle: consistent nodal loads of point forces
// (f_i = phi_i(x_p) . F, with phi_i evaluated in the cell of the boundary face that holds x_p)
// and of face tractions (f_i = int_Gamma phi_i . t), the exposed triangle surface, and point
// evaluation of the displacement.
#include <structure/elastic_obstacle.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

namespace structure
{
  using namespace dealii;

  namespace
  {
    std::string
    format_point(const Point<3> &p)
    {
      std::ostringstream s;
      s.precision(10);
      s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
      return s.str();
    }

    // f_i += int_{faces with id b} phi_i . t(n) dA
    template <typename TractionOfNormal>
    void
    add_face_load(const Mapping<3> &mapping, const FESystem<3> &fe,
                  const DoFHandler<3> &dof_handler_, types::boundary_id b,
                  const TractionOfNormal &traction, Vector<double> &f)
    {
      const QGauss<2> quadrature(fe.degree + 1);
      FEFaceValues<3> fv(mapping, fe, quadrature,
                         update_values | update_normal_vectors | update_JxW_values);
      std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
      Vector<double>                       cell_rhs(fe.n_dofs_per_cell());
      unsigned int                         n_faces = 0;
      for (const auto &cell : dof_handler_.active_cell_iterators())
        for (const unsigned int face_no : cell->face_indices())
          if (cell->face(face_no)->at_boundary() && cell->face(face_no)->boundary_id() == b)
            {
              ++n_faces;
              fv.reinit(cell, face_no);
              cell_rhs = 0.0;
              for (const unsigned int q : fv.quadrature_point_indices())
                {
                  const Tensor<1, 3> t = traction(fv.normal_vector(q));
                  for (unsigned int k = 0; k < fe.n_dofs_per_cell(); ++k)
                    cell_rhs[k] +=
                      fv.shape_value(k, q) * t[fe.system_to_component_index(k).first] *
                      fv.JxW(q);
                }
              cell->get_dof_indices(dofs);
              for (unsigned int k = 0; k < dofs.size(); ++k)
                f[dofs[k]] += cell_rhs[k];
            }
      if (n_faces == 0)
        throw std::invalid_argument("structure: surface load on boundary id " +
                                    std::to_string(b) +
                                    " is not allowed; no face has that id (ids 0..5, see "
                                    "structure/mesh.h)");
    }
  } // namespace

  PointStencil
  ElasticObstacle::locate_on_surface(const Point<3> &p) const
  {
    const double tol  = prm.load_point_tolerance;
    double       best = std::numeric_limits<double>::infinity();
    const ExposedFace *best_face = nullptr;
    Point<3>           best_unit;
    for (const auto &f : exposed_faces)
      {
        bool near = true;
        for (unsigned int d = 0; d < 3; ++d)
          near = near && p[d] >= f.lo[d] - tol && p[d] <= f.hi[d] + tol;
        if (!near)
          continue;
        Point<3> unit;
        try
          {
            unit = mapping.transform_real_to_unit_cell(f.cell, p);
          }
        catch (const Mapping<3>::ExcTransformationFailed &)
          {
            continue;
          }
        for (unsigned int d = 0; d < 3; ++d)
          unit[d] = std::clamp(unit[d], 0.0, 1.0);
        unit[f.face_no / 2] = f.face_no % 2; // onto the face
        const double dist   = p.distance(mapping.transform_unit_to_real_cell(f.cell, unit));
        if (dist < best)
          {
            best      = dist;
            best_face = &f;
            best_unit = unit;
          }
      }
    if (best_face == nullptr || best > tol)
      {
        std::ostringstream msg;
        msg << "structure: point load at " << format_point(p) << " is not allowed; it is "
            << (best_face ? std::to_string(best) + " m" : std::string("more than"))
            << " from the obstacle surface (load_point_tolerance = " << tol
            << " m, the clamped base excluded)";
        throw std::invalid_argument(msg.str());
      }

    PointStencil s;
    s.distance = best;
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    best_face->cell->get_dof_indices(dofs);
    for (unsigned int k = 0; k < dofs.size(); ++k)
      {
        const double w = fe.shape_value(k, best_unit);
        if (w != 0.0)
          {
            s.dofs.push_back(dofs[k]);
            s.components.push_back(fe.system_to_component_index(k).first);
            s.weights.push_back(w);
          }
      }
    return s;
  }

  void
  ElasticObstacle::set_point_loads(const std::vector<PointLoad> &loads)
  {
    const Vector<double> previous(point_load_vector);
    point_load_vector = 0.0;
    try
      {
        add_point_loads(loads);
      }
    catch (...)
      {
        point_load_vector = previous;
        throw;
      }
  }

  void
  ElasticObstacle::add_point_loads(const std::vector<PointLoad> &loads)
  {
    // Locate all points first, so that a rejected point leaves the loads unchanged.
    std::vector<PointStencil> stencils;
    stencils.reserve(loads.size());
    for (const auto &load : loads)
      stencils.push_back(locate_on_surface(load.point));
    for (unsigned int p = 0; p < loads.size(); ++p)
      {
        const PointStencil &s = stencils[p];
        for (unsigned int k = 0; k < s.dofs.size(); ++k)
          point_load_vector[s.dofs[k]] += s.weights[k] * loads[p].force[s.components[k]];
      }
  }

  void
  ElasticObstacle::set_nodal_loads(const Vector<double> &f)
  {
    if (f.size() != point_load_vector.size())
      throw std::invalid_argument("structure: set_nodal_loads: " + std::to_string(f.size()) +
                                  " entries given, the obstacle has " +
                                  std::to_string(point_load_vector.size()) + " DoFs");
    point_load_vector = f;
  }

  void
  ElasticObstacle::add_surface_traction(types::boundary_id b, const Tensor<1, 3> &t)
  {
    add_face_load(mapping, fe, dof_handler_, b, [&t](const Tensor<1, 3> &) { return t; },
                  surface_load_vector);
  }

  void
  ElasticObstacle::add_surface_pressure(types::boundary_id b, double p)
  {
    add_face_load(mapping, fe, dof_handler_, b,
                  [p](const Tensor<1, 3> &n) { return -p * n; }, surface_load_vector);
  }

  void
  ElasticObstacle::clear_loads()
  {
    point_load_vector   = 0.0;
    surface_load_vector = 0.0;
    load_vector         = 0.0;
  }

  void
  ElasticObstacle::assemble_load_vector()
  {
    load_vector = point_load_vector;
    load_vector += surface_load_vector;
  }

  LoadResultant
  ElasticObstacle::load_resultant(const Point<3> &about) const
  {
    std::vector<Point<3>> support(dof_handler_.n_dofs());
    DoFTools::map_dofs_to_support_points(mapping, dof_handler_, support);
    LoadResultant r;
    for (unsigned int i = 0; i < support.size(); ++i)
      {
        Tensor<1, 3> f;
        f[dof_component[i]] = point_load_vector[i] + surface_load_vector[i];
        r.force += f;
        r.moment += cross_product_3d(support[i] - about, f);
      }
    return r;
  }

  void
  ElasticObstacle::setup_surface()
  {
    exposed_faces.clear();
    surface_mesh = SurfaceMesh();
    surface_vertex_dofs.clear();
    std::map<unsigned int, unsigned int> surface_index_of_vertex;

    for (const auto &cell : dof_handler_.active_cell_iterators())
      for (const unsigned int face_no : cell->face_indices())
        {
          const auto face = cell->face(face_no);
          if (!face->at_boundary() || face->boundary_id() == boundary::base)
            continue;

          ExposedFace ef{cell, face_no, face->vertex(0), face->vertex(0)};
          std::array<unsigned int, 4> local;
          for (unsigned int v = 0; v < face->n_vertices(); ++v)
            {
              const Point<3> x = face->vertex(v);
              for (unsigned int d = 0; d < 3; ++d)
                {
                  ef.lo[d] = std::min(ef.lo[d], x[d]);
                  ef.hi[d] = std::max(ef.hi[d], x[d]);
                }
              const auto [it, inserted] = surface_index_of_vertex.emplace(
                face->vertex_index(v), surface_mesh.reference_positions.size());
              if (inserted)
                {
                  surface_mesh.reference_positions.push_back({x[0], x[1], x[2]});
                  surface_vertex_dofs.push_back({face->vertex_dof_index(v, 0),
                                                 face->vertex_dof_index(v, 1),
                                                 face->vertex_dof_index(v, 2)});
                }
              local[v] = it->second;
            }
          exposed_faces.push_back(ef);

          // Lexicographic face vertices 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1): triangles
          // (0,1,3) and (0,3,2), flipped if their normal points into the cell.
          const Tensor<1, 3> outward = face->center() - cell->center();
          const Tensor<1, 3> n =
            cross_product_3d(face->vertex(1) - face->vertex(0), face->vertex(3) - face->vertex(0));
          std::array<unsigned int, 3> t1{local[0], local[1], local[3]};
          std::array<unsigned int, 3> t2{local[0], local[3], local[2]};
          if (n * outward < 0.0)
            {
              std::swap(t1[1], t1[2]);
              std::swap(t2[1], t2[2]);
            }
          for (const auto &t : {t1, t2})
            {
              surface_mesh.triangles.push_back(t);
              surface_mesh.triangle_face.push_back(face->index());
              surface_mesh.triangle_boundary_id.push_back(face->boundary_id());
            }
        }
    surface_mesh.positions = surface_mesh.reference_positions;
    surface_mesh.velocities.assign(surface_mesh.positions.size(), {0.0, 0.0, 0.0});
    tip_stencil = locate_on_surface(tip_point(prm.geometry));
  }

  void
  ElasticObstacle::update_surface()
  {
    for (unsigned int k = 0; k < surface_vertex_dofs.size(); ++k)
      for (unsigned int d = 0; d < 3; ++d)
        {
          const auto i                   = surface_vertex_dofs[k][d];
          surface_mesh.positions[k][d]  = surface_mesh.reference_positions[k][d] + displacement_[i];
          surface_mesh.velocities[k][d] = velocity_[i];
        }
  }

  Tensor<1, 3>
  ElasticObstacle::tip_displacement() const
  {
    Tensor<1, 3> u;
    for (unsigned int k = 0; k < tip_stencil.dofs.size(); ++k)
      u[tip_stencil.components[k]] += tip_stencil.weights[k] * displacement_[tip_stencil.dofs[k]];
    return u;
  }

  Tensor<1, 3>
  ElasticObstacle::displacement_at(const Point<3> &p) const
  {
    const auto [cell, unit] = GridTools::find_active_cell_around_point(mapping, dof_handler_, p);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    cell->get_dof_indices(dofs);
    Tensor<1, 3> u;
    for (unsigned int k = 0; k < dofs.size(); ++k)
      u[fe.system_to_component_index(k).first] += fe.shape_value(k, unit) * displacement_[dofs[k]];
    return u;
  }
} // namespace structure
