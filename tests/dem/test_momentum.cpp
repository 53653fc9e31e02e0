// The impulse audit (dem/momentum.h): the particles' momentum changes by exactly the impulses
// the engine books from the walls and from gravity, less what removed particles carry away and
// plus what inserted ones bring. Checked on a granular scene with friction, a moving wall that
// stops, grains falling off a finite floor out of the domain, grains inserted during the run,
// through both time loops (step() and run()), and across a checkpoint; a velocity changed by hand
// shows in the residual by exactly the momentum it added (the audit sees a missing force).
#include <gtest/gtest.h>

#include <cstdio>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

/// 4 x 4 x 4 beads on a finite floor (a rectangle over [-0.02, 0.02]^2 at z = 0), a box sweeping
/// across it at 0.3 m/s for 0.1 s: beads are pushed over the floor's edge, fall and leave the
/// domain (outflow).
Simulation make_scene() {
  auto prm = basic_params(1e-6, Vec3(0, 0, -9.81), 0.05);
  prm.domain_lo = Vec3(-0.05, -0.05, -0.02);
  prm.outflow = true;
  Simulation sim(prm, paper_pairs(true), paper_materials());
  Rectangle floor;
  floor.half_u = floor.half_v = 0.02;
  sim.walls().add(floor, 1, "floor");
  Box pusher;
  pusher.centre = Vec3(-0.03, 0, 0.01);
  pusher.half = Vec3(0.005, 0.03, 0.01);
  const int p = sim.walls().add(pusher, 2, "pusher");
  sim.walls().walls[p].velocity = Vec3(0.3, 0, 0);
  sim.walls().walls[p].move_until = 0.1;
  const double s = 2.1 * kRadius;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        sim.add_particle(Vec3(-0.015 + i * s, -0.006 + j * s + 1e-4 * k, kRadius * 1.01 + k * s),
                         Vec3(0.01 * (i - j), 0, 0), kRadius * (1 + 0.01 * ((i + j + k) % 3)),
                         0);
  sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
  return sim;
}

double relative_residual(const Simulation& sim) {
  const Vec3 p = sim.total_momentum();
  return sim.momentum().residual(p).norm() / sim.momentum().scale(p);
}

/// Runs the scene for t_end s, inserting two beads once t = 0.02 s has passed; `fused`: through
/// run().
void advance(Simulation& sim, double t_end, bool fused) {
  while (sim.time() < t_end) {
    if (sim.time() >= 0.02 && sim.inserted_count() == 64) {
      sim.add_particle(Vec3(0, 0.015, 0.03), Vec3(0, 0, -0.5), kRadius, 0);
      sim.add_particle(Vec3(0.01, 0.015, 0.03), Vec3(0.2, 0, 0), kRadius, 0);
    }
    if (fused)
      sim.run(50);
    else
      sim.step();
  }
}

}  // namespace

TEST(ImpulseAudit, ClosesWithWallsRemovalAndInsertion) {
  for (bool fused : {false, true}) {
    Simulation sim = make_scene();
    sim.setup();
    ASSERT_TRUE(sim.momentum_audit_exact());
    advance(sim, 0.2, fused);
    EXPECT_GT(sim.removed_count(), 0u) << "beads must have left over the floor's edge";
    EXPECT_EQ(sim.inserted_count(), 66u);
    const MomentumLedger& m = sim.momentum();
    EXPECT_GT(m.wall_impulse.norm(), 0.1 * m.gravity_impulse.norm());
    EXPECT_GT(m.removed.norm(), 0);
    EXPECT_LE(relative_residual(sim), 1e-12)
        << (fused ? "run()" : "step()") << ": residual "
        << m.residual(sim.total_momentum()).transpose() << " N s of scale "
        << m.scale(sim.total_momentum());
  }
}

TEST(ImpulseAudit, FreeFallIsGravityAlone) {
  auto prm = basic_params(1e-5, Vec3(0.3, -0.2, -9.81), 10);
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.add_particle(Vec3(0, 0, 0), Vec3(1, 0, 0), kRadius, 0);
  sim.add_particle(Vec3(0.1, 0, 0), Vec3(0, 2, 0), 2 * kRadius, 0);
  sim.setup();
  sim.run(10000);
  const double M = sphere_mass() + sphere_mass(2 * kRadius);
  const Vec3 expected = M * sim.time() * prm.gravity;
  EXPECT_LE((sim.momentum().gravity_impulse - expected).norm(), 1e-12 * expected.norm());
  EXPECT_LE(relative_residual(sim), 1e-12);  // 20 000 booked increments, each rounded
}

TEST(ImpulseAudit, SeesAVelocityChangedByHand) {
  Simulation sim = make_scene();
  sim.setup();
  sim.run(2000);
  ASSERT_LE(relative_residual(sim), 1e-12);
  const Vec3 kick(0.05, 0, 0);
  sim.particles_mutable().v[3] += kick;  // a force the engine did not apply
  const Vec3 dp = sim.particles().m[3] * kick;
  sim.run(2000);
  const Vec3 res = sim.momentum().residual(sim.total_momentum());
  EXPECT_LE((res - dp).norm(), 1e-6 * dp.norm()) << res.transpose() << " against "
                                                 << dp.transpose();
}

TEST(ImpulseAudit, CheckpointStandsAloneWithItsAudit) {
  const std::string path = ::testing::TempDir() + "impulse_audit.ckpt";
  Simulation a = make_scene();
  a.setup();
  advance(a, 0.03, true);
  a.save_checkpoint(path);
  advance(a, 0.08, true);
  Simulation b(a.params(), a.pairs(), a.materials());
  {  // the same walls, positions from the file
    Simulation scene = make_scene();
    b.walls() = scene.walls();
  }
  b.load_checkpoint(path);
  advance(b, 0.08, true);
  std::remove(path.c_str());
  const MomentumLedger &ma = a.momentum(), &mb = b.momentum();
  EXPECT_EQ(ma.wall_impulse, mb.wall_impulse);
  EXPECT_EQ(ma.gravity_impulse, mb.gravity_impulse);
  EXPECT_EQ(ma.removed, mb.removed);
  EXPECT_EQ(ma.initial, mb.initial);
  EXPECT_LE(relative_residual(b), 1e-12);
}
