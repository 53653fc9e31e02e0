// The box obstacle as a hexahedral mesh. The coarse mesh is a subdivided_hyper_rectangle with
// n_i = max(1, round(L_i / min(L))) cells along each edge (near-cubic cells), globally refined
// `refinement` times, then turned by the yaw angle (see parameters.h). Boundary ids (colorized,
// kept through the rotation) name the faces of the unrotated box.
#pragma once

#include <structure/parameters.h>

#include <deal.II/base/point.h>
#include <deal.II/base/types.h>
#include <deal.II/grid/tria.h>

#include <array>

namespace structure
{
  namespace boundary
  {
    constexpr dealii::types::boundary_id upstream   = 0; ///< x = x_front (faces the flow)
    constexpr dealii::types::boundary_id downstream = 1; ///< x = x_front + thickness
    constexpr dealii::types::boundary_id base       = 2; ///< y = base_y, clamped
    constexpr dealii::types::boundary_id top        = 3; ///< y = base_y + height
    constexpr dealii::types::boundary_id side_minus = 4; ///< z = z_centre - width/2
    constexpr dealii::types::boundary_id side_plus  = 5; ///< z = z_centre + width/2
  } // namespace boundary

  /// Coarse cells along x, y, z before global refinement.
  std::array<unsigned int, 3>
  coarse_subdivisions(const Geometry &geometry);

  void
  make_obstacle_mesh(const Geometry &geometry, unsigned int refinement,
                     dealii::Triangulation<3> &triangulation);

  /// Maps a point of the unrotated box to the canal frame (applies the yaw).
  dealii::Point<3>
  to_canal_frame(const Geometry &geometry, const dealii::Point<3> &unrotated);

  /// Rotates a direction (e.g. the unrotated upstream normal -x) by the yaw.
  dealii::Tensor<1, 3>
  rotate_direction(const Geometry &geometry, const dealii::Tensor<1, 3> &unrotated);

  /// Top of the upstream face centre: (x_front, base_y + height, z_centre), where the tip
  /// displacement is measured.
  dealii::Point<3>
  tip_point(const Geometry &geometry);
} // namespace structure
