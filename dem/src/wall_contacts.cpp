// The contact selection of wall_contacts.h: nearest first, one contact per smooth patch of a mesh.
#include "wall_contacts.h"

#include <algorithm>
#include <cmath>

namespace dem::detail {

namespace {

bool point_on_triangle(const TriangleMesh& m, int tri, const Vec3& x, double eps) {
  const auto& t = m.triangles[tri];
  const WallHit h = closest_on_triangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], x);
  return h.distance < eps;
}

/// True when x lies on the inner side of edge k of triangle t's neighbour across that edge, i.e.
/// over the neighbour rather than in the edge's outer region: then the neighbour's face contact,
/// not this edge contact, is the right one.
bool over_neighbour(const TriangleMesh& m, int t, int k, const Vec3& x, const Vec3& q, double eps) {
  const int nb = m.neighbour.empty() ? -1 : m.neighbour[t][k];
  if (nb < 0) return false;
  const auto& tri = m.triangles[t];
  const Vec3& a = m.vertices[tri[k]];
  const Vec3& b = m.vertices[tri[(k + 1) % 3]];
  const auto& nt = m.triangles[nb];
  int third = 0;
  while (nt[third] == tri[k] || nt[third] == tri[(k + 1) % 3]) ++third;
  const Vec3& c = m.vertices[nt[third]];
  const Vec3 e = (b - a).normalized();
  Vec3 inward = (c - a) - (c - a).dot(e) * e;  // in the neighbour's plane, towards its interior
  const double len = inward.norm();
  if (!(len > 0)) return false;
  return (x - q).dot(inward / len) > eps;
}

/// Planes, rectangles and boxes: nearest first, a contact whose point lies on the surface of
/// one already accepted is the same contact (coplanar tiles meeting at a seam, a box stacked on
/// another with the same side): one grain, one point, one force.
void dedup_flat(const WallSet& walls, const WallList& wl, double r,
                std::vector<WallCandidate>& cand) {
  thread_local std::vector<std::size_t> flat;
  flat.clear();
  for (std::size_t k = 0; k < cand.size(); ++k)
    if (walls.walls[wl.wall[cand[k].entry]].kind != WallKind::Mesh) flat.push_back(k);
  if (flat.size() < 2) return;
  std::sort(flat.begin(), flat.end(), [&](std::size_t a, std::size_t c) {
    if (cand[a].hit.distance != cand[c].hit.distance)
      return cand[a].hit.distance < cand[c].hit.distance;
    return cand[a].entry < cand[c].entry;
  });
  const double eps = 1e-9 * std::max(r, 1e-12) + 1e-12;
  for (std::size_t a = 1; a < flat.size(); ++a) {
    WallCandidate& cd = cand[flat[a]];
    for (std::size_t b = 0; b < a && cd.accepted; ++b) {
      const WallCandidate& other = cand[flat[b]];
      if (!other.accepted) continue;
      const int ow = wl.wall[other.entry];
      const WallHit on = closest_on_wall(walls, ow, wl.prim[other.entry], cd.hit.point);
      if (std::abs(on.distance) < eps) cd.accepted = false;
    }
  }
}

}  // namespace

void select_wall_contacts(const WallSet& walls, const WallList& wl, const Vec3& x, double r,
                          std::size_t b, std::size_t e, std::vector<WallCandidate>& cand) {
  cand.clear();
  bool any_mesh = false;
  for (std::size_t q = b; q < e; ++q) {
    const int w = wl.wall[q];
    if (!walls.walls[w].active) continue;
    const WallHit h = closest_on_wall(walls, w, wl.prim[q], x);
    const double delta = r - h.distance;
    if (delta > 0) {
      const bool mesh = walls.walls[w].kind == WallKind::Mesh;
      cand.push_back({q, h, delta, !mesh});
      any_mesh = any_mesh || mesh;
    }
  }
  dedup_flat(walls, wl, r, cand);
  if (!any_mesh) return;
  thread_local std::vector<std::size_t> order;
  thread_local std::vector<Vec3> face_n;  // oriented towards x, per candidate
  order.clear();
  face_n.assign(cand.size(), Vec3::Zero());
  for (std::size_t k = 0; k < cand.size(); ++k) {
    if (cand[k].accepted) continue;  // not a mesh
    order.push_back(k);
    const int w = wl.wall[cand[k].entry];
    const TriangleMesh& m = walls.meshes[walls.walls[w].index];
    const int t = wl.prim[cand[k].entry];
    Vec3 n = triangle_normal(m, t);
    if ((x - m.vertices[m.triangles[t][0]]).dot(n) < 0) n = -n;
    face_n[k] = n;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c2) {
    const WallHit &ha = cand[a].hit, &hc = cand[c2].hit;
    if (ha.distance != hc.distance) return ha.distance < hc.distance;
    if (ha.region != hc.region) return ha.region < hc.region;
    return cand[a].entry < cand[c2].entry;
  });
  const double eps = 1e-9 * std::max(r, 1e-12) + 1e-12;
  for (std::size_t k : order) {
    WallCandidate& cd = cand[k];
    const int w = wl.wall[cd.entry];
    const TriangleMesh& m = walls.meshes[walls.walls[w].index];
    const int t = wl.prim[cd.entry];
    const double cos_patch = std::cos(m.patch_angle_deg * M_PI / 180);
    bool dup = cd.hit.region == 1 && over_neighbour(m, t, edge_of_bary(cd.hit.bary), x,
                                                    cd.hit.point, eps);
    for (std::size_t o = 0; o < cand.size() && !dup; ++o) {
      const WallCandidate& other = cand[o];
      if (!other.accepted || wl.wall[other.entry] != w) continue;
      const int ot = wl.prim[other.entry];
      dup = (m.patch[ot] == m.patch[t] && face_n[o].dot(face_n[k]) >= cos_patch) ||
            point_on_triangle(m, ot, cd.hit.point, eps);
    }
    cd.accepted = !dup;
  }
}

}  // namespace dem::detail
