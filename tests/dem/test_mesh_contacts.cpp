// A triangle mesh that copies a plane acts as the plane, whatever the triangulation: one contact
// per grain per smooth patch, the contact's history carried from triangle to triangle, the same
// force. Grains bounce, slide and roll along and across shared edges and through vertices of
// regular grids (both diagonal directions), fans, jittered and very anisotropic triangulations;
// their rebound, spin, position and contact duration must equal the analytic plane's to 1e-9
// relative, and the mesh must never report more than one contact.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

constexpr double kHalf = 0.05;  // the meshes cover [-kHalf, kHalf]^2 in the plane z = 0

/// A grid of nu x nv cells over the square, each cut by one diagonal: "/" joins (i, j) to
/// (i+1, j+1), "\" joins (i+1, j) to (i, j+1). jitter: interior vertices moved in the plane by up
/// to this fraction of a cell (deterministic), which leaves no edge axis-aligned.
TriangleMesh grid_mesh(int nu, int nv, bool slash, double jitter = 0) {
  TriangleMesh m;
  unsigned state = 12345u;
  auto rnd = [&] {  // uniform in [-1, 1)
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 23) - 1.0;
  };
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      double x = -kHalf + 2 * kHalf * i / nu, y = -kHalf + 2 * kHalf * j / nv;
      if (jitter > 0 && i > 0 && i < nu && j > 0 && j < nv) {
        x += jitter * 2 * kHalf / nu * rnd();
        y += jitter * 2 * kHalf / nv * rnd();
      }
      m.vertices.emplace_back(x, y, 0);
    }
  auto id = [&](int i, int j) { return j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (slash) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  return m;
}

/// A fan of n triangles around the origin, its rim the square's boundary (spokes at every
/// 360/n degrees, starting at `phase` radians).
TriangleMesh fan_mesh(int n, double phase) {
  TriangleMesh m;
  m.vertices.emplace_back(0, 0, 0);
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2 * M_PI * k / n;
    const double s = kHalf / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
    m.vertices.emplace_back(s * std::cos(a), s * std::sin(a), 0);
  }
  for (int k = 0; k < n; ++k) m.triangles.push_back({0, 1 + k, 1 + (k + 1) % n});
  return m;
}

struct Triangulation {
  const char* name;
  TriangleMesh mesh;
};

std::vector<Triangulation> triangulations() {
  return {{"grid 1 cm /", grid_mesh(10, 10, true)},
          {"grid 1 cm \\", grid_mesh(10, 10, false)},
          {"grid 1 mm /", grid_mesh(100, 100, true)},  // cells far smaller than the grain
          {"fan 8", fan_mesh(8, 0)},
          {"fan 7 rotated", fan_mesh(7, 0.3)},
          {"jittered", grid_mesh(12, 12, true, 0.3)},
          {"anisotropic 100:1", grid_mesh(200, 2, true)},
          {"anisotropic 1:100", grid_mesh(2, 200, false)}};
}

using Outcome = GrainOutcome;

using Motion = GrainMotion;

std::vector<Motion> motions() {
  const Vec3 g(0, 0, -9.81);
  const double z_touch = kRadius + 1e-4;  // starts 0.1 mm above the surface
  // resting overlap under gravity on the grain-obstacle pair: m g / k1
  const double z_rest = kRadius - sphere_mass() * 9.81 / 25000;
  const Vec3 diag = Vec3(1, 1, 0).normalized(), anti = Vec3(1, -1, 0).normalized();
  const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  const double s45 = std::sqrt(0.5);
  return {
      // 1 m/s at 30 deg to the surface, the contact point running along the "/" diagonal
      {"bounce along /", Vec3(-0.0101, -0.0101, 0) + z_touch * Vec3::UnitZ(),
       c30 * diag - s30 * Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero(), 0.004},
      {"bounce along \\", Vec3(-0.0101, 0.0101, 0) + z_touch * Vec3::UnitZ(),
       c30 * anti - s30 * Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero(), 0.004},
      // through the fans' centre vertex at 45 deg, with spin
      // (it touches 0.15 mm before the vertex and its centre passes over it during the contact)
      {"vertex at 45 deg", Vec3(-2.5e-4, 0, z_touch), 0.7 * Vec3(s45, 0, -s45), Vec3(0, 50, 0),
       Vec3::Zero(), 0.003},
      // sliding under gravity along the diagonal, through the centre vertex: it slows and
      // starts to roll
      {"slide along /", Vec3(-0.015, -0.015, z_rest), 0.8 * diag, Vec3::Zero(), g, 0.03},
      // rolling without slip along the other diagonal
      {"roll along \\", Vec3(-0.015, 0.015, z_rest), 0.4 * anti,
       (0.4 / kRadius) * Vec3::UnitZ().cross(anti), g, 0.03},
      // sliding across the edges, at 20 deg to the x axis
      {"slide across edges", Vec3(-0.02, -0.007, z_rest),
       0.7 * Vec3(std::cos(0.35), std::sin(0.35), 0), Vec3(0, 0, 30), g, 0.03},
  };
}

void expect_same(const Outcome& mesh, const Outcome& plane, const Motion& mo, const char* tri) {
  const double vs = std::max(mo.v0.norm(), 0.1), ws = vs / kRadius, xs = 0.05;
  const std::string at = std::string(mo.name) + " on " + tri;
  EXPECT_LE((mesh.v - plane.v).norm(), 1e-9 * vs) << at << ": v " << mesh.v.transpose()
                                                  << " against " << plane.v.transpose();
  EXPECT_LE((mesh.w - plane.w).norm(), 1e-9 * ws) << at << ": w " << mesh.w.transpose()
                                                  << " against " << plane.w.transpose();
  EXPECT_LE((mesh.x - plane.x).norm(), 1e-9 * xs) << at;
  EXPECT_EQ(mesh.t_on, plane.t_on) << at;
  EXPECT_EQ(mesh.t_off, plane.t_off) << at << ": contact duration";
  EXPECT_EQ(mesh.max_contacts, 1) << at << ": one contact per smooth patch";
}

}  // namespace

TEST(SharedEdge, EveryTriangulationActsAsThePlane) {
  const auto plane = [](WallSet& w) { w.add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 2, "wall"); };
  for (const Motion& mo : motions()) {
    const Outcome ref = run_grain(plane, mo.x0, mo.v0, mo.w0, mo.g, mo.t_end);
    ASSERT_GT(ref.t_on, 0) << mo.name << ": the grain must touch the plane";
    for (const auto& tr : triangulations()) {
      const Outcome o = run_grain([&](WallSet& w) { w.add(tr.mesh, 2, "wall"); }, mo.x0, mo.v0,
                                  mo.w0, mo.g, mo.t_end);
      expect_same(o, ref, mo, tr.name);
    }
  }
}

// The case that two contacts once acted at: a 1 m/s, 30 deg impact with friction whose contact
// point runs exactly along a diagonal shared edge. The plane's rebound is checked against the
// Walton-Braun restitution (e_n = 0.5 on the normal velocity), so the reference itself is sound.
TEST(SharedEdge, DiagonalImpactReboundIsThePlanes) {
  const Motion mo = motions()[0];
  const Outcome ref = run_grain(
      [](WallSet& w) { w.add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 2, "wall"); }, mo.x0, mo.v0,
      mo.w0, mo.g, mo.t_end);
  EXPECT_NEAR(ref.v[2], 0.5 * 0.5, 0.5 * 0.5 * 0.01);  // e_n v_n, v_n = sin 30 deg
  const Outcome o = run_grain([](WallSet& w) { w.add(grid_mesh(10, 10, true), 2, "wall"); },
                              mo.x0, mo.v0, mo.w0, mo.g, mo.t_end);
  expect_same(o, ref, mo, "grid 1 cm /");
}

// Faces at an angle above the patch threshold keep their own contacts: a grain resting in the
// 90 deg corner of a floor and a wall of one mesh touches both, as it touches two planes.
TEST(SharedEdge, ConcaveCornerTouchesBothFaces) {
  TriangleMesh m;
  m.vertices = {{-0.05, -0.05, 0}, {0.05, -0.05, 0}, {0.05, 0.05, 0}, {-0.05, 0.05, 0},
                {0.05, -0.05, 0.05}, {0.05, 0.05, 0.05}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};  // floor z = 0, wall x = 0.05
  const Vec3 x0(0.05 - kRadius + 1e-5, 0.001, kRadius - 1e-5);
  auto run = [&](const std::function<void(WallSet&)>& add) {
    return run_grain(add, x0, Vec3::Zero(), Vec3::Zero(), Vec3(0, 0, -9.81), 0.002);
  };
  const Outcome mesh = run([&](WallSet& w) { w.add(m, 2, "wall"); });
  EXPECT_EQ(mesh.max_contacts, 2);
  const Outcome planes = run([](WallSet& w) {
    w.add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 2, "wall");
    w.add(Plane{Vec3(0.05, 0, 0), -Vec3::UnitX()}, 2, "side");
  });
  EXPECT_LE((mesh.v - planes.v).norm(), 1e-9);
  EXPECT_LE((mesh.x - planes.x).norm(), 1e-12);
}

TEST(SharedEdge, PatchesFollowTheAngleThreshold) {
  TriangleMesh flat = grid_mesh(4, 4, true, 0.3);
  WallSet ws;
  ws.add(flat, 0, "flat");
  for (int p : ws.meshes[0].patch) EXPECT_EQ(p, 0);
  ws.add(make_box_mesh(Box{}), 0, "box");
  std::vector<int> seen(ws.meshes[1].patch.begin(), ws.meshes[1].patch.end());
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  EXPECT_EQ(seen.size(), 6u) << "a box's six faces are six patches";
  // a ridge folded by 5 deg is one patch at the default 10 deg, two at 4 deg
  TriangleMesh ridge;
  const double s = std::sin(5 * M_PI / 180);
  ridge.vertices = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {-1, 0, s}};
  ridge.triangles = {{0, 2, 1}, {0, 1, 3}};
  ws.add(ridge, 0, "ridge");
  EXPECT_EQ(ws.meshes[2].patch[0], ws.meshes[2].patch[1]);
  ridge.patch_angle_deg = 4;
  ws.add(ridge, 0, "sharp ridge");
  EXPECT_NE(ws.meshes[3].patch[0], ws.meshes[3].patch[1]);
}

TEST(SharedEdge, DegenerateTrianglesAreRefused) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 3}, {0, 1, 2}};  // the second is collinear
  WallSet ws;
  try {
    ws.add(m, 0, "plate");
    FAIL() << "a collinear triangle was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'plate'"), std::string::npos) << what;
    EXPECT_NE(what.find("triangle 1"), std::string::npos) << what;
    EXPECT_NE(what.find("degenerate"), std::string::npos) << what;
  }
  m.triangles = {{0, 1, 3}, {3, 3, 1}};  // coincident vertices
  EXPECT_THROW(ws.add(m, 0, "plate2"), Error);
  m.triangles = {{0, 1, 3}};
  m.patch_angle_deg = 95;
  EXPECT_THROW(ws.add(m, 0, "plate3"), Error);
}
