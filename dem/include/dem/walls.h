#pragma once
// Walls: infinite planes, finite rectangles, oriented boxes and triangle meshes.
//
// Each wall answers one geometric question for a sphere centre x: the closest point c of the wall
// surface (and, for meshes, which triangle and whether c lies on its face, an edge or a vertex).
// The contact normal is then n = (x - c)/|x - c| and the overlap delta = r - |x - c|, except when
// the centre is on or behind a one-sided surface (planes, rectangles) or inside a box, where the
// surface normal is used and delta = r + depth.
//
// Walls move rigidly with a constant translation velocity, optionally until a given time, when
// they stop (a gate lifted to its opening); a wall can also be removed at a given time; mesh vertices can move with individual velocities (set by the coupling), and a contact's
// wall velocity is then interpolated at the contact point with the triangle's barycentric weights.
// Each wall accumulates the force and torque the particles exert on it, and can record its
// individual contacts (point, force) when asked (it costs nothing when not).
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "dem/types.h"

namespace dem {

/// Result of a closest-point query. `region`: 0 face, 1 edge, 2 vertex (meshes, boxes).
struct WallHit {
  Vec3 point;            ///< closest point on the wall surface
  Vec3 normal;           ///< unit contact normal, wall -> particle centre
  double distance;       ///< signed distance centre -> surface along normal (negative: behind/inside)
  Vec3 bary{1, 0, 0};    ///< barycentric weights of point in its triangle (meshes)
  int region = 0;
};

struct Plane {
  Vec3 point{0, 0, 0};
  Vec3 normal{0, 0, 1};  ///< unit, towards the particles' side (one-sided)
};

/// A finite rectangle: centre, unit in-plane axes u and v with half lengths, normal u x v.
struct Rectangle {
  Vec3 centre{0, 0, 0};
  Vec3 u{1, 0, 0}, v{0, 1, 0};
  double half_u = 0.5, half_v = 0.5;
  bool two_sided = false;  ///< one-sided: particles live on the +normal side
};

/// An oriented box: centre, half extents along its local axes, rotation local -> global.
struct Box {
  Vec3 centre{0, 0, 0};
  Vec3 half{0.5, 0.5, 0.5};
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();  ///< columns: local axes in global frame
};

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> vertex_velocity;  ///< same size as vertices (zero when static)
  std::vector<std::array<int, 3>> triangles;
  /// neighbour[t][k]: the triangle across edge k = (v_k, v_{k+1 mod 3}) of t, -1 on a boundary
  /// (filled by WallSet::add; the topology never changes, the vertices may move)
  std::vector<std::array<int, 3>> neighbour;
  /// patch[t]: the smooth surface patch of triangle t (filled by WallSet::add): triangles joined
  /// through shared edges whose face normals differ by less than patch_angle_deg. A grain has
  /// at most one contact per patch (the nearest point), whatever the triangulation.
  std::vector<int> patch;
  double patch_angle_deg = 10;
};

/// Fills mesh.neighbour from the triangles (edges shared by exactly two triangles) and mesh.patch.
void build_mesh_adjacency(TriangleMesh& mesh);
/// Unit normal (b - a) x (c - a) of triangle t of mesh m, as its vertices stand now.
Vec3 triangle_normal(const TriangleMesh& m, int t);
/// Whether the straight path of a point from `from` to `to` passes through triangle abc (its
/// boundary included): a grain's centre crossing a zero-thickness wall within one step.
bool segment_crosses_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& from,
                              const Vec3& to);
/// The same for a rectangle (its edges included).
bool segment_crosses_rectangle(const Rectangle& r, const Vec3& from, const Vec3& to);
/// Edge k of triangle t that a closest point with barycentric weights `bary` lies on.
inline int edge_of_bary(const Vec3& bary) {
  return bary[2] == 0 ? 0 : (bary[0] == 0 ? 1 : 2);
}

enum class WallKind { Plane, Rectangle, Box, Mesh };

/// One recorded wall contact (for measurements and for the coupling).
struct WallContactRecord {
  int wall;            ///< index of the wall in its WallSet
  ParticleId particle;
  int primitive;       ///< triangle index for meshes, 0 otherwise
  Vec3 point;          ///< contact point on the wall (m)
  Vec3 force;          ///< force exerted by the particle on the wall (N)
  Vec3 bary;           ///< barycentric weights of the point in its triangle (meshes)
};

struct Wall {
  std::string name;
  WallKind kind = WallKind::Plane;
  int material = 0;
  int index = 0;                 ///< index into the kind's geometry array in WallSet
  Vec3 velocity = Vec3::Zero();  ///< rigid translation velocity (planes, rectangles, boxes)
  /// the rigid translation stops at this time: the step that passes it moves the wall only up
  /// to it, then velocity becomes zero (a lifted gate stops at its opening height)
  double move_until = std::numeric_limits<double>::infinity();
  double remove_at = std::numeric_limits<double>::infinity();  ///< the wall vanishes at this time
  bool record_contacts = false;
  /// reference point for the torque: moves with a rigid wall, and with the mean of a mesh's
  /// vertex velocities
  Vec3 torque_ref = Vec3::Zero();
  // accumulated over the last force evaluation
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
  int n_contacts = 0;
  double work = 0;  ///< work done by this wall on the particles since the start (J), energy tracking
  std::vector<WallContactRecord> contacts;  ///< filled only when record_contacts
  bool active = true;
};

/// All walls of a scene; geometry stored per kind, flat, for the contact loops.
struct WallSet {
  std::vector<Wall> walls;
  std::vector<Plane> planes;
  std::vector<Rectangle> rectangles;
  std::vector<Box> boxes;
  std::vector<TriangleMesh> meshes;

  int add(const Plane& g, int material, const std::string& name);
  int add(const Rectangle& g, int material, const std::string& name);
  int add(const Box& g, int material, const std::string& name);
  int add(const TriangleMesh& g, int material, const std::string& name);
  int find(const std::string& name) const;  ///< -1 when absent
  std::size_t size() const { return walls.size(); }
  /// Number of primitives (triangles for meshes, 1 otherwise).
  int primitives(int wall) const;
  /// Moves rigid walls by velocity * (the part of [time, time + dt] before their move_until) and
  /// mesh vertices by their velocities * dt; returns the largest displacement of this call (m).
  double advance(double time, double dt);
  /// Deactivates walls whose remove_at time has passed; returns true if any changed.
  bool update_active(double time);
  /// Axis-aligned bounds of a primitive (for the broad phase).
  void bounds(int wall, int primitive, Vec3& lo, Vec3& hi) const;
};

/// Thin walls have no inside: a grain stops at them only while its centre stays on one side
/// (triangle meshes and two-sided rectangles). Planes, one-sided rectangles and boxes push a
/// centre behind or inside them back out.
bool is_thin(const WallSet& ws, int wall);

// Closest-point queries (pure functions).
WallHit closest_on_plane(const Plane& p, const Vec3& x);
WallHit closest_on_rectangle(const Rectangle& r, const Vec3& x);
WallHit closest_on_box(const Box& b, const Vec3& x);
WallHit closest_on_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& x);
/// Closest point of wall `w`, primitive `prim`.
WallHit closest_on_wall(const WallSet& ws, int w, int prim, const Vec3& x);
/// Velocity of the wall surface at a hit (rigid translation or interpolated vertex velocities).
Vec3 wall_velocity_at(const WallSet& ws, int w, int prim, const WallHit& h);

/// Helpers to build common meshes.
TriangleMesh make_box_mesh(const Box& b);
TriangleMesh make_rectangle_mesh(const Rectangle& r, int nu, int nv);

}  // namespace dem
