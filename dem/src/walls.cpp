#include "dem/walls.h"

#include <algorithm>
#include <map>
#include <cmath>
#include <sstream>

namespace dem {

namespace {
int add_wall(WallSet& ws, WallKind kind, int index, int material, const std::string& name,
             const Vec3& ref) {
  if (ws.find(name) >= 0) throw Error("WallSet: a wall named '" + name + "' already exists");
  Wall w;
  w.name = name;
  w.kind = kind;
  w.index = index;
  w.material = material;
  w.torque_ref = ref;
  ws.walls.push_back(w);
  return int(ws.walls.size()) - 1;
}

WallHit from_point(const Vec3& x, const Vec3& c, const Vec3& fallback_normal, int region) {
  WallHit h;
  h.point = c;
  const Vec3 d = x - c;
  const double dist = d.norm();
  if (dist > 1e-14) {
    h.normal = d / dist;
    h.distance = dist;
  } else {
    h.normal = fallback_normal;
    h.distance = 0;
  }
  h.region = region;
  return h;
}
}  // namespace

int WallSet::add(const Plane& g, int material, const std::string& name) {
  Plane p = g;
  const double n = p.normal.norm();
  if (!(n > 0)) throw Error("Plane '" + name + "': normal must be non-zero");
  p.normal /= n;
  planes.push_back(p);
  return add_wall(*this, WallKind::Plane, int(planes.size()) - 1, material, name, p.point);
}

int WallSet::add(const Rectangle& g, int material, const std::string& name) {
  Rectangle r = g;
  if (!(r.half_u > 0) || !(r.half_v > 0)) {
    std::ostringstream s;
    s << "Rectangle '" << name << "': half lengths (" << r.half_u << ", " << r.half_v
      << ") must be > 0";
    throw Error(s.str());
  }
  r.u.normalize();
  r.v = (r.v - r.v.dot(r.u) * r.u).normalized();
  rectangles.push_back(r);
  return add_wall(*this, WallKind::Rectangle, int(rectangles.size()) - 1, material, name,
                  r.centre);
}

int WallSet::add(const Box& g, int material, const std::string& name) {
  if (!(g.half.minCoeff() > 0)) {
    std::ostringstream s;
    s << "Box '" << name << "': half extents (" << g.half.transpose() << ") must be > 0";
    throw Error(s.str());
  }
  boxes.push_back(g);
  return add_wall(*this, WallKind::Box, int(boxes.size()) - 1, material, name, g.centre);
}

int WallSet::add(const TriangleMesh& g, int material, const std::string& name) {
  TriangleMesh m = g;
  if (m.vertex_velocity.size() != m.vertices.size())
    m.vertex_velocity.assign(m.vertices.size(), Vec3::Zero());
  for (const auto& t : m.triangles)
    for (int k : t)
      if (k < 0 || k >= int(m.vertices.size()))
        throw Error("TriangleMesh '" + name + "': vertex index " + std::to_string(k) +
                    " out of range");
  if (!(m.patch_angle_deg >= 0 && m.patch_angle_deg < 90)) {
    std::ostringstream s;
    s << "TriangleMesh '" << name << "': patch_angle_deg = " << m.patch_angle_deg
      << " must be in [0, 90)";
    throw Error(s.str());
  }
  // a degenerate triangle has no normal: refused, not a NaN in the contact loop
  double extent = 0;
  for (const auto& v : m.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Vec3 e1 = m.vertices[tri[1]] - m.vertices[tri[0]];
    const Vec3 e2 = m.vertices[tri[2]] - m.vertices[tri[0]];
    const double area2 = e1.cross(e2).norm();
    const double scale = std::max(e1.squaredNorm(), e2.squaredNorm());
    if (!(area2 > 1e-12 * scale) || !std::isfinite(area2)) {
      std::ostringstream s;
      s << "TriangleMesh '" << name << "': triangle " << t << " (vertices " << tri[0] << ", "
        << tri[1] << ", " << tri[2] << ") is degenerate (area " << 0.5 * area2
        << " m^2): its vertices must not be collinear or coincident";
      throw Error(s.str());
    }
  }
  build_mesh_adjacency(m);
  Vec3 c = Vec3::Zero();
  for (const auto& v : m.vertices) c += v;
  if (!m.vertices.empty()) c /= double(m.vertices.size());
  meshes.push_back(std::move(m));
  return add_wall(*this, WallKind::Mesh, int(meshes.size()) - 1, material, name, c);
}

void build_mesh_adjacency(TriangleMesh& m) {
  m.neighbour.assign(m.triangles.size(), {-1, -1, -1});
  std::map<std::pair<int, int>, std::pair<int, int>> first;  // edge -> (triangle, local edge)
  for (int t = 0; t < int(m.triangles.size()); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      const auto key = std::minmax(a, b);
      auto it = first.find(key);
      if (it == first.end()) {
        first[key] = {t, k};
      } else {
        m.neighbour[t][k] = it->second.first;
        m.neighbour[it->second.first][it->second.second] = t;
      }
    }
  // patches: flood fill across edges whose triangles' normals differ by less than the threshold
  // (either orientation: a two-sided mesh need not be consistently wound)
  const double cos_max = std::cos(m.patch_angle_deg * M_PI / 180);
  m.patch.assign(m.triangles.size(), -1);
  int next = 0;
  std::vector<int> stack;
  for (int t0 = 0; t0 < int(m.triangles.size()); ++t0) {
    if (m.patch[t0] >= 0) continue;
    m.patch[t0] = next;
    stack.assign(1, t0);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      const Vec3 nt = triangle_normal(m, t);
      for (int nb : m.neighbour[t])
        if (nb >= 0 && m.patch[nb] < 0 && std::abs(nt.dot(triangle_normal(m, nb))) >= cos_max) {
          m.patch[nb] = next;
          stack.push_back(nb);
        }
    }
    ++next;
  }
}

Vec3 triangle_normal(const TriangleMesh& m, int t) {
  const auto& tri = m.triangles[t];
  const Vec3& a = m.vertices[tri[0]];
  return (m.vertices[tri[1]] - a).cross(m.vertices[tri[2]] - a).normalized();
}

namespace {
/// Where the segment from -> to meets the plane through p with normal n; false when it does not
/// reach it (both ends strictly on one side, or the segment within the plane).
bool segment_meets_plane(const Vec3& p, const Vec3& n, const Vec3& from, const Vec3& to,
                         Vec3& at) {
  const double s0 = (from - p).dot(n), s1 = (to - p).dot(n);
  if ((s0 > 0 && s1 > 0) || (s0 < 0 && s1 < 0) || s0 == s1) return false;
  at = from + s0 / (s0 - s1) * (to - from);
  return true;
}
}  // namespace

bool segment_crosses_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& from,
                              const Vec3& to) {
  const Vec3 n = (b - a).cross(c - a);
  Vec3 q;
  if (!segment_meets_plane(a, n, from, to, q)) return false;
  // q inside abc: on the inner side of each edge (within rounding of the edge counts as inside)
  const double tol = -1e-12 * n.squaredNorm();
  return (b - a).cross(q - a).dot(n) >= tol && (c - b).cross(q - b).dot(n) >= tol &&
         (a - c).cross(q - c).dot(n) >= tol;
}

bool segment_crosses_rectangle(const Rectangle& r, const Vec3& from, const Vec3& to) {
  Vec3 q;
  if (!segment_meets_plane(r.centre, r.u.cross(r.v), from, to, q)) return false;
  const Vec3 d = q - r.centre;
  const double eps = 1e-12 * std::max(r.half_u, r.half_v);
  return std::abs(d.dot(r.u)) <= r.half_u + eps && std::abs(d.dot(r.v)) <= r.half_v + eps;
}

bool is_thin(const WallSet& ws, int wall) {
  const Wall& w = ws.walls[wall];
  return w.kind == WallKind::Mesh ||
         (w.kind == WallKind::Rectangle && ws.rectangles[w.index].two_sided);
}

int WallSet::find(const std::string& name) const {
  for (std::size_t i = 0; i < walls.size(); ++i)
    if (walls[i].name == name) return int(i);
  return -1;
}

int WallSet::primitives(int w) const {
  return walls[w].kind == WallKind::Mesh ? int(meshes[walls[w].index].triangles.size()) : 1;
}

double WallSet::advance(double time, double dt) {
  double dmax = 0;
  for (auto& w : walls) {
    if (w.kind == WallKind::Mesh) {
      auto& m = meshes[w.index];
      // the torque reference moves with the vertices' mean (rigidly with a rigid motion)
      Vec3 mean = Vec3::Zero();
      for (std::size_t k = 0; k < m.vertices.size(); ++k) {
        m.vertices[k] += dt * m.vertex_velocity[k];
        mean += m.vertex_velocity[k];
        dmax = std::max(dmax, dt * m.vertex_velocity[k].norm());
      }
      if (!m.vertices.empty()) w.torque_ref += dt / double(m.vertices.size()) * mean;
      continue;
    }
    if (w.velocity.squaredNorm() == 0) continue;
    const double moving = std::clamp(w.move_until - time, 0.0, dt);
    const Vec3 d = moving * w.velocity;
    if (time + dt >= w.move_until) w.velocity = Vec3::Zero();
    dmax = std::max(dmax, d.norm());
    w.torque_ref += d;
    switch (w.kind) {
      case WallKind::Plane: planes[w.index].point += d; break;
      case WallKind::Rectangle: rectangles[w.index].centre += d; break;
      case WallKind::Box: boxes[w.index].centre += d; break;
      default: break;
    }
  }
  return dmax;
}

bool WallSet::update_active(double time) {
  bool changed = false;
  for (auto& w : walls) {
    const bool a = time < w.remove_at;
    if (a != w.active) {
      w.active = a;
      changed = true;
    }
  }
  return changed;
}

void WallSet::bounds(int w, int prim, Vec3& lo, Vec3& hi) const {
  const Wall& wall = walls[w];
  const double inf = std::numeric_limits<double>::infinity();
  switch (wall.kind) {
    case WallKind::Plane:
      lo = Vec3::Constant(-inf);
      hi = Vec3::Constant(inf);
      return;
    case WallKind::Rectangle: {
      const auto& r = rectangles[wall.index];
      const Vec3 e = (r.half_u * r.u).cwiseAbs() + (r.half_v * r.v).cwiseAbs();
      lo = r.centre - e;
      hi = r.centre + e;
      return;
    }
    case WallKind::Box: {
      const auto& b = boxes[wall.index];
      const Vec3 e = b.rot.cwiseAbs() * b.half;
      lo = b.centre - e;
      hi = b.centre + e;
      return;
    }
    case WallKind::Mesh: {
      const auto& m = meshes[wall.index];
      const auto& t = m.triangles[prim];
      lo = m.vertices[t[0]].cwiseMin(m.vertices[t[1]]).cwiseMin(m.vertices[t[2]]);
      hi = m.vertices[t[0]].cwiseMax(m.vertices[t[1]]).cwiseMax(m.vertices[t[2]]);
      return;
    }
  }
}

WallHit closest_on_plane(const Plane& p, const Vec3& x) {
  WallHit h;
  h.distance = (x - p.point).dot(p.normal);
  h.point = x - h.distance * p.normal;
  h.normal = p.normal;
  return h;
}

WallHit closest_on_rectangle(const Rectangle& r, const Vec3& x) {
  const Vec3 d = x - r.centre;
  const Vec3 n = r.u.cross(r.v);
  const double a = d.dot(r.u), b = d.dot(r.v), h = d.dot(n);
  const double ac = std::clamp(a, -r.half_u, r.half_u), bc = std::clamp(b, -r.half_v, r.half_v);
  const Vec3 c = r.centre + ac * r.u + bc * r.v;
  if (ac == a && bc == b) {  // over the face
    WallHit hit;
    hit.point = c;
    if (r.two_sided && h < 0) {
      hit.normal = -n;
      hit.distance = -h;
    } else {
      hit.normal = n;
      hit.distance = h;
    }
    return hit;
  }
  const int region = (ac != a && bc != b) ? 2 : 1;
  return from_point(x, c, n, region);
}

WallHit closest_on_box(const Box& b, const Vec3& x) {
  const Vec3 l = b.rot.transpose() * (x - b.centre);
  const Vec3 lc = l.cwiseMax(-b.half).cwiseMin(b.half);
  int clamped = 0;
  Vec3 outward = Vec3::Zero();  // local: the faces whose slab the centre is beyond
  for (int k = 0; k < 3; ++k)
    if (lc[k] != l[k]) {
      ++clamped;
      outward[k] = l[k] > lc[k] ? 1 : -1;
    }
  if (clamped > 0) {
    // a centre within rounding of the surface has no direction to the closest point: the normal
    // is then the outward normal of the face (edge, corner: their faces' mean) it lies beyond
    const Vec3 c = b.centre + b.rot * lc;
    return from_point(x, c, b.rot * outward.normalized(), clamped - 1);
  }
  // centre inside: leave through the nearest face
  int axis = 0;
  double depth = std::numeric_limits<double>::infinity(), sign = 1;
  for (int k = 0; k < 3; ++k) {
    const double dp = b.half[k] - l[k], dm = b.half[k] + l[k];
    if (dp < depth) { depth = dp; axis = k; sign = 1; }
    if (dm < depth) { depth = dm; axis = k; sign = -1; }
  }
  Vec3 lp = l;
  lp[axis] = sign * b.half[axis];
  WallHit h;
  h.point = b.centre + b.rot * lp;
  h.normal = sign * b.rot.col(axis);
  h.distance = -depth;
  h.region = 0;
  return h;
}

WallHit closest_on_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& x) {
  // Voronoi-region walk over the vertices, edges and face of triangle abc.
  const Vec3 ab = b - a, ac = c - a, ax = x - a;
  const Vec3 fn = ab.cross(ac).normalized();
  auto hit = [&](const Vec3& p, const Vec3& bary, int region) {
    WallHit h = from_point(x, p, (x - p).dot(fn) >= 0 ? fn : Vec3(-fn), region);
    h.bary = bary;
    return h;
  };
  const double d1 = ab.dot(ax), d2 = ac.dot(ax);
  if (d1 <= 0 && d2 <= 0) return hit(a, Vec3(1, 0, 0), 2);
  const Vec3 bx = x - b;
  const double d3 = ab.dot(bx), d4 = ac.dot(bx);
  if (d3 >= 0 && d4 <= d3) return hit(b, Vec3(0, 1, 0), 2);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return hit(a + t * ab, Vec3(1 - t, t, 0), 1);
  }
  const Vec3 cx = x - c;
  const double d5 = ab.dot(cx), d6 = ac.dot(cx);
  if (d6 >= 0 && d5 <= d6) return hit(c, Vec3(0, 0, 1), 2);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return hit(a + t * ac, Vec3(1 - t, 0, t), 1);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return hit(b + t * (c - b), Vec3(0, 1 - t, t), 1);
  }
  const double den = 1.0 / (va + vb + vc);
  const double v = vb * den, w = vc * den;
  WallHit h;
  h.point = a + v * ab + w * ac;
  const double s = ax.dot(fn);
  h.normal = s >= 0 ? fn : Vec3(-fn);
  h.distance = std::abs(s);
  h.bary = Vec3(1 - v - w, v, w);
  h.region = 0;
  return h;
}

WallHit closest_on_wall(const WallSet& ws, int w, int prim, const Vec3& x) {
  const Wall& wall = ws.walls[w];
  switch (wall.kind) {
    case WallKind::Plane: return closest_on_plane(ws.planes[wall.index], x);
    case WallKind::Rectangle: return closest_on_rectangle(ws.rectangles[wall.index], x);
    case WallKind::Box: return closest_on_box(ws.boxes[wall.index], x);
    case WallKind::Mesh: {
      const auto& m = ws.meshes[wall.index];
      const auto& t = m.triangles[prim];
      return closest_on_triangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], x);
    }
  }
  return WallHit{};
}

Vec3 wall_velocity_at(const WallSet& ws, int w, int prim, const WallHit& h) {
  const Wall& wall = ws.walls[w];
  if (wall.kind != WallKind::Mesh) return wall.velocity;
  const auto& m = ws.meshes[wall.index];
  const auto& t = m.triangles[prim];
  return h.bary[0] * m.vertex_velocity[t[0]] + h.bary[1] * m.vertex_velocity[t[1]] +
         h.bary[2] * m.vertex_velocity[t[2]];
}

TriangleMesh make_box_mesh(const Box& b) {
  TriangleMesh m;
  for (int k = 0; k < 8; ++k) {
    const Vec3 l((k & 1) ? b.half[0] : -b.half[0], (k & 2) ? b.half[1] : -b.half[1],
                 (k & 4) ? b.half[2] : -b.half[2]);
    m.vertices.push_back(b.centre + b.rot * l);
  }
  const int q[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                       {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  m.vertex_velocity.assign(m.vertices.size(), Vec3::Zero());
  return m;
}

TriangleMesh make_rectangle_mesh(const Rectangle& r, int nu, int nv) {
  TriangleMesh m;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i)
      m.vertices.push_back(r.centre + (-r.half_u + 2 * r.half_u * i / nu) * r.u +
                           (-r.half_v + 2 * r.half_v * j / nv) * r.v);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  m.vertex_velocity.assign(m.vertices.size(), Vec3::Zero());
  return m;
}

}  // namespace dem
