#pragma once
// Internal: which of a particle's candidate walls it touches (overlap delta = r - distance to the
// closest point > 0), with a triangle mesh counted as the surface it stands for: one contact per
// smooth patch however it is triangulated.
#include <cstddef>
#include <vector>

#include "dem/neighbour.h"
#include "dem/walls.h"

namespace dem::detail {

/// One candidate wall contact of a particle's row.
struct WallCandidate {
  std::size_t entry;
  WallHit hit;
  double delta;
  bool accepted;
};

/// Selects the contacts of a particle (centre x, radius r) with its candidate walls, the wall
/// list entries [b, e), into cand (in entry order; `accepted` marks the contacts). Contacts with
/// planes, rectangles and boxes are taken nearest first, and one counts unless its point lies on
/// the surface of one already counted (coplanar tiles at their seam, stacked boxes: the same
/// point, so one contact; its tangential history starts afresh when the grain passes from one
/// such wall to the next). On a triangle mesh the candidates are taken nearest first
/// (ties: face before edge before vertex, then list order), and one counts unless
/// - an accepted one lies on the same smooth patch with a face normal within the patch angle
///   (TriangleMesh::patch: a grain touches a smooth surface once, however it is triangulated;
///   the two sides of a thin plate, or a pipe's opposite walls, are not alike and both count),
/// - its point lies on a triangle already in contact (a convex edge or vertex between patches:
///   the point is the same on both, as on the analytic box), or
/// - it is an edge point while the centre lies over the triangle across that edge.
/// So a point within rounding of a shared edge, classified "face" in both triangles, still gives
/// one contact, and which triangle carries it changes only the history's slot (handed over in
/// wall_row), not the force.
void select_wall_contacts(const WallSet& walls, const WallList& wl, const Vec3& x, double r,
                          std::size_t b, std::size_t e, std::vector<WallCandidate>& cand);

}  // namespace dem::detail
