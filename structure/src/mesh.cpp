#include <structure/mesh.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <cmath>

namespace structure
{
  using namespace dealii;

  std::array<unsigned int, 3>
  coarse_subdivisions(const Geometry &g)
  {
    const double h = std::min({g.thickness, g.height, g.width});
    auto n = [h](double L) {
      return std::max(1u, static_cast<unsigned int>(std::lround(L / h)));
    };
    return {n(g.thickness), n(g.height), n(g.width)};
  }

  Point<3>
  to_canal_frame(const Geometry &g, const Point<3> &p)
  {
    const double a  = g.yaw_degrees * M_PI / 180.0;
    const double c  = std::cos(a), s = std::sin(a);
    const double dx = p[0] - g.x_front, dz = p[2] - g.z_centre;
    // Right-handed rotation about +y.
    return Point<3>(g.x_front + c * dx + s * dz, p[1], g.z_centre - s * dx + c * dz);
  }

  Tensor<1, 3>
  rotate_direction(const Geometry &g, const Tensor<1, 3> &d)
  {
    const double a = g.yaw_degrees * M_PI / 180.0;
    const double c = std::cos(a), s = std::sin(a);
    Tensor<1, 3> r;
    r[0] = c * d[0] + s * d[2];
    r[1] = d[1];
    r[2] = -s * d[0] + c * d[2];
    return r;
  }

  Point<3>
  tip_point(const Geometry &g)
  {
    return to_canal_frame(g, Point<3>(g.x_front, g.base_y + g.height, g.z_centre));
  }

  void
  make_obstacle_mesh(const Geometry &g, unsigned int refinement, Triangulation<3> &tria)
  {
    const auto               n = coarse_subdivisions(g);
    const std::vector<unsigned int> reps = {n[0], n[1], n[2]};
    const Point<3> lo(g.x_front, g.base_y, g.z_centre - 0.5 * g.width);
    const Point<3> hi(g.x_front + g.thickness, g.base_y + g.height, g.z_centre + 0.5 * g.width);
    GridGenerator::subdivided_hyper_rectangle(tria, reps, lo, hi, /*colorize=*/true);
    tria.refine_global(refinement);
    if (g.yaw_degrees != 0.0)
      GridTools::transform([&g](const Point<3> &p) { return to_canal_frame(g, p); }, tria);
  }
} // namespace structure
