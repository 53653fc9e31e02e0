// The obstacle surface exposed to the flow (every boundary face except the clamped base), as a
// triangle mesh in plain types so that a DEM wall can be built from it without deal.II types.
// Each quadrilateral face is split into two triangles, oriented with the outward normal
// (counter-clockwise seen from outside). Only the cell vertices are used (also for Q2).
// Vertex and triangle numbering is computed once in setup() and never changes.
#pragma once

#include <array>
#include <vector>

namespace structure
{
  struct SurfaceMesh
  {
    std::vector<std::array<double, 3>> reference_positions; ///< X (m)
    std::vector<std::array<double, 3>> positions;           ///< x = X + u (m)
    std::vector<std::array<double, 3>> velocities;          ///< du/dt (m/s)
    std::vector<std::array<unsigned int, 3>> triangles;     ///< vertex indices, outward CCW
    std::vector<unsigned int> triangle_face;        ///< deal.II face index (face->index())
    std::vector<unsigned int> triangle_boundary_id; ///< boundary id of that face
  };
} // namespace structure
