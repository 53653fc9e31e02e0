// Planes, rectangles and boxes that continue each other act as the one surface they make up.
// Coplanar rectangles tiled along a seam (straight, diagonal, four meeting at a vertex) and boxes
// side by side or stacked: a grain bouncing, sliding and rolling along and across the seams and
// through the tiles' common vertex must move as on the analytic plane to 1e-9 relative, with the
// same contact duration and never more than one contact in all the walls together (the same
// point on two tiles is one contact; the tangential history passes from tile to tile).
// Also: a sphere centre within rounding of a box face gets that face's outward normal, and a
// mesh's torque reference point follows its vertices.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

constexpr double kHalf = 0.05;  // the tiles cover at least [-kHalf, kHalf]^2 of the plane z = 0

using Outcome = GrainOutcome;

Rectangle tile(const Vec3& centre, const Vec3& u, double hu, double hv) {
  Rectangle r;
  r.centre = centre;
  r.u = u.normalized();
  r.v = Vec3::UnitZ().cross(r.u);  // normal u x v = +z
  r.half_u = hu;
  r.half_v = hv;
  return r;
}

/// A box whose top face is the plane z = 0 over [x0, x1] x [y0, y1] (depth 1 cm), z shift dz
/// for stacking.
Box slab(double x0, double x1, double y0, double y1, double z0, double z1) {
  Box b;
  b.centre = Vec3(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1));
  b.half = Vec3(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * (z1 - z0));
  return b;
}

struct Tiling {
  const char* name;
  std::function<void(WallSet&)> add;
};

std::vector<Tiling> tilings() {
  const double L = 2 * kHalf;
  const Vec3 diag = Vec3(1, 1, 0).normalized(), anti = Vec3(1, -1, 0).normalized();
  return {
      {"two rectangles, seam x = 0",
       [=](WallSet& w) {
         w.add(tile(Vec3(-L / 2, 0, 0), Vec3::UnitX(), L / 2, L), 2, "a");
         w.add(tile(Vec3(L / 2, 0, 0), Vec3::UnitX(), L / 2, L), 2, "b");
       }},
      {"two rectangles, diagonal seam",
       [=](WallSet& w) {
         w.add(tile(-L * anti, diag, 2 * L, L), 2, "a");
         w.add(tile(L * anti, diag, 2 * L, L), 2, "b");
       }},
      {"four rectangles meeting at the origin",
       [=](WallSet& w) {
         int k = 0;
         for (double sx : {-1.0, 1.0})
           for (double sy : {-1.0, 1.0})
             w.add(tile(Vec3(sx * L / 2, sy * L / 2, 0), Vec3::UnitX(), L / 2, L / 2), 2,
                   "tile " + std::to_string(k++));
       }},
      {"two boxes side by side, seam x = 0",
       [=](WallSet& w) {
         w.add(slab(-L, 0, -L, L, -0.01, 0), 2, "a");
         w.add(slab(0, L, -L, L, -0.01, 0), 2, "b");
       }},
      {"four boxes meeting at the origin",
       [=](WallSet& w) {
         int k = 0;
         for (double sx : {-1.0, 1.0})
           for (double sy : {-1.0, 1.0})
             w.add(slab(std::min(0.0, sx * L), std::max(0.0, sx * L), std::min(0.0, sy * L),
                        std::max(0.0, sy * L), -0.01, 0),
                   2, "box " + std::to_string(k++));
       }},
  };
}

using Motion = GrainMotion;

std::vector<Motion> motions() {
  const Vec3 g(0, 0, -9.81);
  const double z_touch = kRadius + 1e-4;
  const double z_rest = kRadius - sphere_mass() * 9.81 / 25000;
  const Vec3 diag = Vec3(1, 1, 0).normalized(), anti = Vec3(1, -1, 0).normalized();
  const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  const double s45 = std::sqrt(0.5);
  return {
      // 1 m/s at 30 deg to the surface, the contact point running along the seam x = 0
      {"bounce along x = 0", Vec3(0, -0.0101, z_touch), Vec3(0, c30, -s30), Vec3::Zero(),
       Vec3::Zero(), 0.004},
      // the same along the diagonal (the diagonal seam; across the straight ones at the origin)
      {"bounce along the diagonal", Vec3(-0.0101, -0.0101, 0) + z_touch * Vec3::UnitZ(),
       c30 * diag - s30 * Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero(), 0.004},
      // through the common vertex at 45 deg, with spin
      {"vertex at 45 deg", Vec3(-2.5e-4, 0, z_touch), 0.7 * Vec3(s45, 0, -s45), Vec3(0, 50, 0),
       Vec3::Zero(), 0.003},
      // sliding under gravity across the seams, through the origin: it slows and starts to roll
      {"slide through the origin", Vec3(-0.015, -0.015, z_rest), 0.8 * diag, Vec3::Zero(), g,
       0.03},
      {"roll across the seams", Vec3(-0.015, 0.015, z_rest), 0.4 * anti,
       (0.4 / kRadius) * Vec3::UnitZ().cross(anti), g, 0.03},
      {"slide along x = 0", Vec3(0, -0.02, z_rest), Vec3(0, 0.7, 0), Vec3(0, 0, 30), g, 0.03},
  };
}

}  // namespace

TEST(TiledWalls, EveryTilingActsAsThePlane) {
  const auto plane = [](WallSet& w) { w.add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 2, "wall"); };
  for (const Motion& mo : motions()) {
    const Outcome ref = run_grain(plane, mo.x0, mo.v0, mo.w0, mo.g, mo.t_end);
    ASSERT_GT(ref.t_on, 0) << mo.name << ": the grain must touch the plane";
    for (const Tiling& tl : tilings()) {
      const Outcome o = run_grain(tl.add, mo.x0, mo.v0, mo.w0, mo.g, mo.t_end);
      const double vs = std::max(mo.v0.norm(), 0.1), ws = vs / kRadius;
      const std::string at = std::string(mo.name) + " on " + tl.name;
      EXPECT_LE((o.v - ref.v).norm(), 1e-9 * vs)
          << at << ": v " << o.v.transpose() << " against " << ref.v.transpose();
      EXPECT_LE((o.w - ref.w).norm(), 1e-9 * ws)
          << at << ": w " << o.w.transpose() << " against " << ref.w.transpose();
      EXPECT_LE((o.x - ref.x).norm(), 1e-9 * 0.05) << at;
      EXPECT_EQ(o.t_on, ref.t_on) << at;
      EXPECT_EQ(o.t_off, ref.t_off) << at << ": contact duration";
      EXPECT_EQ(o.max_contacts, 1) << at << ": one contact on one continuous surface";
    }
  }
}

// A box stacked on another with the same footprint: their common side face is one surface. A
// grain striking the joint head-on rebounds as from one tall box, with one contact.
TEST(TiledWalls, StackedBoxesActAsOneBox) {
  const Vec3 x0(-kRadius - 1e-4, 0, 0), v0(1, 0, 0);  // at the joint z = 0, towards +x
  const Outcome one = run_grain([](WallSet& w) { w.add(slab(0, 0.02, -0.02, 0.02, -0.02, 0.02), 2, "box"); },
                                x0, v0, Vec3::Zero(), Vec3::Zero(), 0.003);
  ASSERT_GT(one.t_on, 0);
  EXPECT_NEAR(one.v[0], -0.5, 0.5 * 0.01);  // e_n = 0.5 (Walton-Braun restitution)
  const Outcome two = run_grain(
      [](WallSet& w) {
        w.add(slab(0, 0.02, -0.02, 0.02, -0.02, 0), 2, "lower");
        w.add(slab(0, 0.02, -0.02, 0.02, 0, 0.02), 2, "upper");
      },
      x0, v0, Vec3::Zero(), Vec3::Zero(), 0.003);
  EXPECT_LE((two.v - one.v).norm(), 1e-9);
  EXPECT_EQ(two.t_off, one.t_off);
  EXPECT_EQ(two.max_contacts, 1);
}

// Walls that meet at an angle keep both contacts: a grain resting in the corner of a floor and a
// side wall (two rectangles sharing an edge) touches both.
TEST(TiledWalls, CornerOfTwoWallsTouchesBoth) {
  const double z_rest = kRadius - sphere_mass() * 9.81 / 25000;
  const Outcome o = run_grain(
      [](WallSet& w) {
        w.add(tile(Vec3::Zero(), Vec3::UnitX(), 0.05, 0.05), 2, "floor");
        Rectangle side;
        side.centre = Vec3(0.05, 0, 0.05);
        side.u = Vec3(0, 0, 1);
        side.v = Vec3(0, 1, 0);  // normal u x v = -x, towards the grain
        side.half_u = side.half_v = 0.05;
        w.add(side, 2, "side");
      },
      Vec3(0.05 - kRadius + 1e-6, 0, z_rest), Vec3::Zero(), Vec3::Zero(), Vec3(0, 0, -9.81),
      0.002);
  EXPECT_EQ(o.max_contacts, 2);
}

TEST(BoxWall, CentreWithinRoundingOfAFaceGetsItsNormal) {
  Box b;
  b.half = Vec3(0.1, 0.05, 0.02);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      Vec3 x = Vec3::Zero();
      x[axis] = sign * (b.half[axis] + 1e-16);  // beyond the face, closer than 1e-14 m
      const WallHit h = closest_on_box(b, x);
      Vec3 n = Vec3::Zero();
      n[axis] = sign;
      EXPECT_LE((h.normal - n).norm(), 1e-15) << "axis " << axis << " sign " << sign << ": "
                                               << h.normal.transpose();
    }
  // an edge: the mean of its two faces' normals
  const WallHit e = closest_on_box(b, Vec3(0.1 + 1e-16, 0.05 + 1e-16, 0));
  EXPECT_LE((e.normal - Vec3(1, 1, 0).normalized()).norm(), 1e-15) << e.normal.transpose();
}

TEST(MeshWall, TorqueReferenceFollowsTheVertices) {
  WallSet ws;
  Box b;
  b.centre = Vec3(0.1, 0.2, 0.3);
  b.half = Vec3(0.01, 0.02, 0.03);
  TriangleMesh m = make_box_mesh(b);
  const Vec3 v(0.5, -0.25, 1.0);
  m.vertex_velocity.assign(m.vertices.size(), v);
  const int w = ws.add(m, 0, "moving box");
  EXPECT_LE((ws.walls[w].torque_ref - b.centre).norm(), 1e-15);  // the vertices' mean
  for (int k = 0; k < 1000; ++k) ws.advance(k * 1e-4, 1e-4);
  EXPECT_LE((ws.walls[w].torque_ref - (b.centre + 0.1 * v)).norm(), 1e-12)
      << ws.walls[w].torque_ref.transpose();
}
