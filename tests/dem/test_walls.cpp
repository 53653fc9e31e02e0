// Sphere-wall impacts: planes, rectangles, boxes (faces, edges, corners) and triangle meshes.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

struct Impact {
  Vec3 v_after;
  double duration;
};

/// Fires a grain (material 0) at velocity v0 from x0 towards wall `add_wall` (material 1, the
/// canal wall pair of Table 1(b)); returns the velocity after the contact ends.
template <class AddWall>
Impact wall_impact(const Vec3& x0, const Vec3& v0, AddWall add_wall, double dt_fraction = 0.02,
                   NormalLawKind law = NormalLawKind::WaltonBraun, bool friction = false) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  prm.normal_law = law;
  Simulation sim(prm, paper_pairs(friction), paper_materials());
  add_wall(sim.walls());
  sim.add_particle(x0, v0, kRadius, 0);
  sim.set_dt(dt_fraction * sim.time_step_limit().dt_critical);
  sim.setup();
  double t_on = -1, t_off = -1;
  const double dist = 0.01;  // scenes start within 1 cm of the wall
  const double t_end = dist / v0.norm() + 3 * wb_duration(964, 0.5, sphere_mass());
  while (sim.time() < t_end) {
    sim.step();
    int n = 0;  // contacts carrying a force (a Walton-Braun contact unloads to zero force
                // at delta_0 = delta_max (1 - e^2) while the grain still overlaps)
    for (const auto& w : sim.walls().walls) n += w.force.norm() > 0;
    if (n > 0 && t_on < 0) t_on = sim.time();
    if (n == 0 && t_on >= 0 && t_off < 0) t_off = sim.time();
  }
  return {sim.particles().v[0], t_off - t_on};
}

}  // namespace

// Normal impact on a plane with the grain-wall pair: e_n = 0.5 and the Walton-Braun duration
// with m* = m (the wall is the infinite-mass, infinite-radius limit of a grain).
TEST(PlaneWall, NormalImpactRestitutionAndDuration) {
  for (double v : {0.05, 0.5, 2.0}) {  // 2 m/s overlaps the soft wall by 0.33 r
    const Impact im = wall_impact(Vec3(0, 0, kRadius + 1e-4), Vec3(0, 0, -v), [](WallSet& w) {
      w.add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
    });
    EXPECT_NEAR(im.v_after[2] / v, 0.5, 0.5 * 0.005) << "v = " << v;
    EXPECT_NEAR(im.v_after[0], 0.0, 1e-12);
    const double expected = wb_duration(964, 0.5, sphere_mass());
    EXPECT_NEAR(im.duration, expected, 0.02 * expected) << "v = " << v;
  }
}

TEST(RectangleWall, FaceAndEdgeImpacts) {
  auto rect = [](WallSet& w) {
    Rectangle r;
    r.half_u = r.half_v = 0.01;
    w.add(r, 1, "plate");
  };
  const Impact face = wall_impact(Vec3(0.005, 0, kRadius + 1e-4), Vec3(0, 0, -1), rect);
  EXPECT_NEAR(face.v_after[2], 0.5, 0.0025);
  // hitting the straight edge x = 0.01 along the edge's outward diagonal: rebounds along it
  const Vec3 dir = Vec3(1, 0, 1).normalized();
  const Vec3 x0 = Vec3(0.01, 0, 0) + (kRadius + 1e-4) * dir;
  const Impact edge = wall_impact(x0, -1.0 * dir, rect);
  EXPECT_NEAR(edge.v_after.dot(dir), 0.5, 0.0025);
  EXPECT_NEAR((edge.v_after - edge.v_after.dot(dir) * dir).norm(), 0.0, 1e-9);
}

// An oriented box (the obstacle at 45 deg yaw): a face, an edge and a corner impact each rebound
// with e_n along the contact normal (grain-obstacle pair).
TEST(BoxWall, FaceEdgeCornerImpactsAtYaw45) {
  Box b;
  b.half = Vec3(0.02, 0.02, 0.02);
  b.rot = Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()).toRotationMatrix();
  auto add = [&](WallSet& w) { w.add(b, 2, "obstacle"); };
  const Vec3 face_n = b.rot.col(0);
  const Vec3 edge_n = (b.rot.col(0) + b.rot.col(1)).normalized();
  const Vec3 corner_n = (b.rot.col(0) + b.rot.col(1) + b.rot.col(2)).normalized();
  const Vec3 face_p = b.rot * Vec3(0.02, 0.005, 0.0);
  const Vec3 edge_p = b.rot * Vec3(0.02, 0.02, 0.0);
  const Vec3 corner_p = b.rot * Vec3(0.02, 0.02, 0.02);
  struct Case { const char* name; Vec3 p, n; };
  for (const Case& c : {Case{"face", face_p, face_n}, Case{"edge", edge_p, edge_n},
                        Case{"corner", corner_p, corner_n}}) {
    const Vec3 x0 = c.p + (kRadius + 1e-4) * c.n;
    const Impact im = wall_impact(x0, -2.0 * c.n, add);
    EXPECT_NEAR(im.v_after.dot(c.n), 1.0, 0.005) << c.name;
    EXPECT_NEAR((im.v_after - im.v_after.dot(c.n) * c.n).norm(), 0.0, 1e-9) << c.name;
  }
}

// A mesh wall gives the same rebound as the analytic wall it copies, wherever it is hit:
// a face interior, a shared edge and a shared vertex of the triangulation.
TEST(MeshWall, SameReboundAsPlaneAtFaceEdgeAndVertex) {
  Rectangle r;
  r.half_u = r.half_v = 0.02;
  const TriangleMesh m = make_rectangle_mesh(r, 4, 4);  // vertices every 1 cm
  auto add = [&](WallSet& w) { w.add(m, 1, "mesh"); };
  const Impact plane = wall_impact(Vec3(0, 0, kRadius + 1e-4), Vec3(0, 0, -1), [](WallSet& w) {
    w.add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
  });
  for (const Vec3& at : {Vec3(0.0033, 0.0012, 0), Vec3(0.005, 0.005, 0) /*diagonal edge*/,
                         Vec3(0.0, 0.005, 0) /*grid edge*/, Vec3(0.0, 0.0, 0) /*vertex*/,
                         // near an interior vertex: triangles that share only the vertex with
                         // the one in contact must not add a contact
                         Vec3(0.0102, 0.0004, 0), Vec3(0.0098, -0.0003, 0), Vec3(0.0097, 0.0001, 0),
                         Vec3(0.0003, 0.0099, 0)}) {
    const Impact im = wall_impact(at + Vec3(0, 0, kRadius + 1e-4), Vec3(0, 0, -1), add);
    EXPECT_NEAR(im.v_after[2], plane.v_after[2], 1e-9) << "at " << at.transpose();
    EXPECT_NEAR(im.duration, plane.duration, 1e-12) << "at " << at.transpose();
    EXPECT_NEAR(im.v_after.head<2>().norm(), 0.0, 1e-9) << "at " << at.transpose();
  }
}

// A moving wall: the contact uses the wall velocity, so a grain at rest hit by a plane moving at
// U leaves at (1 + e) U.
TEST(PlaneWall, MovingWallVelocityEntersTheContact) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  Simulation sim(prm, paper_pairs(false), paper_materials());
  const int w = sim.walls().add(Plane{Vec3(0, 0, -1e-4), Vec3::UnitZ()}, 1, "piston");
  sim.walls().walls[w].velocity = Vec3(0, 0, 1.0);
  sim.add_particle(Vec3(0, 0, kRadius), Vec3::Zero(), kRadius, 0);
  sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
  sim.setup();
  while (sim.time() < 5e-3) sim.step();
  EXPECT_NEAR(sim.particles().v[0][2], 1.5, 1.5 * 0.005);
}

// A gate that vanishes at a given time releases the grains it held.
TEST(RectangleWall, GateRemovedAtTime) {
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 0.2);
  Simulation sim(prm, paper_pairs(false), paper_materials());
  Rectangle gate;
  gate.half_u = gate.half_v = 0.05;
  const int g = sim.walls().add(gate, 1, "gate");
  sim.walls().walls[g].remove_at = 0.02;
  sim.add_particle(Vec3(0, 0, kRadius - 1e-5), Vec3::Zero(), kRadius, 0);
  sim.set_dt(0.05 * sim.time_step_limit().dt_critical);
  sim.setup();
  while (sim.time() < 0.0199) sim.step();
  EXPECT_GT(sim.particles().x[0][2], 0.0);
  while (sim.time() < 0.05) sim.step();
  EXPECT_LT(sim.particles().x[0][2], kRadius - 0.004);  // free fall of 1/2 g (0.03 s)^2 = 4.4 mm
}

// A wall translating until move_until (a lifted gate) stops there exactly, whatever the step phase:
// displaced by velocity x (move_until - start), then at rest, and a checkpoint taken while it
// moves or after it stopped restores its position (a loaded scene with the wall at its start).
TEST(BoxWall, MovingWallStopsAtMoveUntil) {
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 0.2);
  auto make = [&] {
    auto sim = std::make_unique<Simulation>(prm, paper_pairs(false), paper_materials());
    Box b;
    b.centre = Vec3(0.03, 0, 0.02);
    b.half = Vec3(0.005, 0.05, 0.02);
    sim->walls().add(b, 1, "gate");
    sim->add_particle(Vec3(0, 0, kRadius + 1e-4), Vec3::Zero(), kRadius, 0);
    sim->set_dt(0.05 * sim->time_step_limit().dt_critical);
    sim->setup();
    return sim;
  };
  auto sim = make();
  for (int k = 0; k < 7; ++k) sim->step();
  const double t0 = sim->time(), lift = 0.0123, speed = 0.4;
  Wall& w = sim->walls().walls[0];
  w.velocity = Vec3(0, 0, speed);
  w.move_until = t0 + lift / speed;
  const std::string ckpt = ::testing::TempDir() + "moving_gate.ckpt";
  bool saved = false;
  while (sim->time() < t0 + 2 * lift / speed) {
    sim->step();
    if (!saved && sim->time() > t0 + 0.5 * lift / speed) sim->save_checkpoint(ckpt), saved = true;
  }
  EXPECT_NEAR(sim->walls().boxes[0].centre.z() - 0.02, lift, 1e-15);
  EXPECT_EQ(w.velocity.norm(), 0.0);
  // resumed from the mid-lift checkpoint into a scene whose gate stands at its start
  auto again = make();
  again->load_checkpoint(ckpt);
  while (again->step_count() < sim->step_count()) again->step();
  EXPECT_EQ(again->walls().boxes[0].centre, sim->walls().boxes[0].centre);
  EXPECT_EQ(again->particles().x[0], sim->particles().x[0]);
}

// A mesh whose vertices move: the contact uses the velocity interpolated at the contact point, so
// a rising mesh launches a grain at rest like a rising plane, (1 + e) U; the recorded contacts
// (point, force) add up to the wall's force.
TEST(MeshWall, MovingVerticesAndContactRecords) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  Simulation sim(prm, paper_pairs(false), paper_materials());
  Rectangle r;
  r.centre = Vec3(0, 0, -1e-4);
  r.half_u = r.half_v = 0.02;
  TriangleMesh m = make_rectangle_mesh(r, 3, 3);
  for (auto& v : m.vertex_velocity) v = Vec3(0, 0, 1.0);
  const int w = sim.walls().add(m, 1, "piston");
  sim.walls().walls[w].record_contacts = true;
  sim.add_particle(Vec3(0.001, 0.002, kRadius), Vec3::Zero(), kRadius, 0);
  sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
  sim.setup();
  int checked = 0;
  while (sim.time() < 5e-3) {
    sim.step();
    const Wall& wall = sim.walls().walls[w];
    Vec3 sum = Vec3::Zero();
    for (const auto& c : wall.contacts) sum += c.force;
    EXPECT_EQ(int(wall.contacts.size()), wall.n_contacts);
    EXPECT_NEAR((sum - wall.force).norm(), 0.0, 1e-15);
    checked += wall.n_contacts;
  }
  EXPECT_GT(checked, 10);
  EXPECT_NEAR(sim.particles().v[0][2], 1.5, 1.5 * 0.005);
}

// Recorded contacts stay exact when the wall loop switches between several threads and one
// (a layer of 2 500 grains on a recorded base, then 1 500 after removals): every step's records
// add up to the wall force, none is left over from an earlier step.
TEST(PlaneWall, ContactRecordsExactAcrossThreadCounts) {
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 0.5);
  Simulation sim(prm, paper_pairs(true), paper_materials());
  const int w = sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
  sim.walls().walls[w].record_contacts = true;
  const double dz = sphere_mass() * 9.81 / 964;
  for (int j = 0; j < 50; ++j)
    for (int i = 0; i < 50; ++i)
      sim.add_particle(Vec3(-0.25 + (i + 0.5) * 2.1 * kRadius, -0.25 + (j + 0.5) * 2.1 * kRadius,
                            kRadius - dz),
                       Vec3::Zero(), kRadius, 0);
  sim.set_dt(0.05 * sim.time_step_limit().dt_critical);
  sim.setup();
  auto check = [&] {
    const Wall& wall = sim.walls().walls[w];
    Vec3 sum = Vec3::Zero();
    for (const auto& c : wall.contacts) sum += c.force;
    EXPECT_EQ(int(wall.contacts.size()), wall.n_contacts);
    EXPECT_NEAR((sum - wall.force).norm(), 0.0, 1e-12 * wall.force.norm());
  };
  for (int s = 0; s < 5; ++s) {
    sim.step();
    check();
  }
  std::vector<std::size_t> gone;
  for (std::size_t i = 0; i < 1000; ++i) gone.push_back(i);
  sim.remove_particles(gone);
  for (int s = 0; s < 5; ++s) {
    sim.step();
    check();
  }
  EXPECT_EQ(sim.walls().walls[w].n_contacts, 1500);
}

// A grain added after setup (an inflow into a scene set up empty) gets the contact law of its
// pair, friction included: on a 20 deg plane of the grain-grain pair (mu = tan 30 > the 2/7 tan 20
// that rolling needs) a frictional sphere rolls (v = 5/7 g sin(theta) t, r w = v) instead of
// sliding (v = g sin(theta) t, w = 0). Set up with the grain present and set up empty with the
// grain added afterwards must give the same motion.
// The default skin is 0.2 x the mean diameter of the grains at setup; a scene set up empty (an
// inflow, a hopper filled later) takes it from the grains of its first list build, whatever their
// size, and a checkpoint keeps it: not a fixed length chosen without grains (1 mm was 5 diameters
// of these 0.1 mm grains).
TEST(Insertion, SceneSetUpEmptyTakesItsSkinFromItsFirstGrains) {
  const double r = 5e-5;
  auto prm = basic_params(1e-7, Vec3(0, 0, -9.81), 0.01);
  Simulation sim(prm, single_pair(1e3, 0.5, 500, 30), single_material());
  sim.setup();
  EXPECT_EQ(sim.skin(), 0.0);
  sim.step();
  sim.add_particle(Vec3(0, 0, 0), Vec3::Zero(), r, 0);
  sim.add_particle(Vec3(4 * r, 0, 0), Vec3::Zero(), 2 * r, 0);
  sim.step();
  EXPECT_DOUBLE_EQ(sim.skin(), 0.2 * 2 * 1.5 * r);
  sim.add_particle(Vec3(0, 8 * r, 0), Vec3::Zero(), 4 * r, 0);  // later grains change nothing
  for (int k = 0; k < 10; ++k) sim.step();
  EXPECT_DOUBLE_EQ(sim.skin(), 0.2 * 2 * 1.5 * r);
  const std::string path = ::testing::TempDir() + "skin_from_first_grains.ckpt";
  sim.save_checkpoint(path);
  Simulation resumed(prm, single_pair(1e3, 0.5, 500, 30), single_material());
  resumed.load_checkpoint(path);
  EXPECT_DOUBLE_EQ(resumed.skin(), sim.skin());
  // set up with grains: their mean diameter at once
  Simulation filled(prm, single_pair(1e3, 0.5, 500, 30), single_material());
  filled.add_particle(Vec3(0, 0, 0), Vec3::Zero(), r, 0);
  filled.add_particle(Vec3(4 * r, 0, 0), Vec3::Zero(), 3 * r, 0);
  filled.setup();
  EXPECT_DOUBLE_EQ(filled.skin(), 0.2 * 2 * 2 * r);
}

TEST(Insertion, GrainAddedAfterSetupGetsItsPairsFriction) {
  const double th = 20 * M_PI / 180, g = 9.81;
  auto roll = [&](bool add_after_setup) {
    auto prm = basic_params(1e-6, g * Vec3(std::sin(th), 0, -std::cos(th)), 0.2);
    Simulation sim(prm, paper_pairs(true), paper_materials());
    sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 0, "plane");  // the grain-grain pair
    const Vec3 x0(0, 0, kRadius * (1 - 1e-4));
    if (!add_after_setup) sim.add_particle(x0, Vec3::Zero(), kRadius, 0);
    sim.setup();
    if (add_after_setup) sim.add_particle(x0, Vec3::Zero(), kRadius, 0);
    sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
    while (sim.time() < 0.05) sim.step();
    return std::make_pair(sim.particles().v[0], sim.particles().w[0]);
  };
  const auto [v_ref, w_ref] = roll(false);
  const auto [v, w] = roll(true);
  const double t = 0.05, rolling = 5.0 / 7.0 * g * std::sin(th) * t;
  EXPECT_NEAR(v_ref.x(), rolling, 0.03 * rolling);
  EXPECT_NEAR(kRadius * w_ref.y(), v_ref.x(), 0.03 * v_ref.x());  // rolls without slipping
  // (the added grain misses the first half kick's contact force: 2e-5 apart; sliding would be
  // 40 % faster with w = 0)
  EXPECT_NEAR(v.x(), v_ref.x(), 1e-3 * v_ref.x());
  EXPECT_NEAR(w.y(), w_ref.y(), 1e-3 * std::abs(w_ref.y()));
}
