// A settled packing under gravity, checkpoint/restart, insertion and removal during a run.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {
/// Beads rained into a laterally periodic cell over a frictional base (the grain-wall pair).
Simulation make_column(int nx, int layers, unsigned seed, double dt_fraction = 0.1) {
  const double L = nx * 2.2 * kRadius;
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 1.0);
  prm.domain_lo = Vec3(0, 0, -0.01);
  prm.domain_hi = Vec3(L, L, 0.5);
  prm.periodic = {true, true, false};
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i)
        sim.add_particle(Vec3((i + 0.5) * L / nx + 0.1 * kRadius * u(rng),
                              (j + 0.5) * L / nx + 0.1 * kRadius * u(rng), (1.2 + 2.3 * k) * kRadius),
                         Vec3(0.05 * u(rng), 0.05 * u(rng), 0), kRadius * (1 + 0.02 * u(rng)), 0);
  sim.set_dt(dt_fraction * sim.time_step_limit().dt_critical);
  return sim;
}
}  // namespace

// At rest, the base carries the whole weight (the lateral boundaries are periodic, so no wall
// takes a share by friction): the time-averaged base reaction equals sum m g within 0.5 %.
TEST(Packing, BaseReactionEqualsWeight) {
  Simulation sim = make_column(6, 6, 2);
  sim.setup();
  double weight = 0;
  for (double m : sim.particles().m) weight += m * 9.81;
  while (sim.time() < 0.3) sim.step();  // settle
  double fz = 0;
  long n = 0;
  while (sim.time() < 0.35) {
    sim.step();
    fz += sim.walls().walls[0].force[2];
    ++n;
  }
  double ke = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    ke += 0.5 * sim.particles().m[i] * sim.particles().v[i].squaredNorm();
  EXPECT_LT(ke, 1e-3 * weight * kRadius);  // settled
  EXPECT_NEAR(-fz / n, weight, 0.005 * weight);
}

// A run resumed from a checkpoint repeats the uninterrupted run bit for bit (contact histories,
// lists, ghosts, walls and counters restored), here across a gate removal and an outflow.
TEST(Checkpoint, ResumedRunIsBitwiseIdentical) {
  const std::string path = ::testing::TempDir() + "dem_ckpt_test.bin";
  auto build = [] {
    Simulation sim = make_column(4, 4, 9, 0.1);
    Rectangle lid;
    lid.centre = Vec3(0, 0, 0.05);
    lid.u = Vec3::UnitX();
    lid.v = -Vec3::UnitY();  // normal -z: holds grains from above
    lid.half_u = lid.half_v = 1.0;
    const int g = sim.walls().add(lid, 1, "lid");
    sim.walls().walls[g].remove_at = 0.01;
    return sim;
  };
  Simulation a = build();
  a.setup();
  a.run(3000);
  a.save_checkpoint(path);
  a.run(3000);
  Simulation b = build();
  b.load_checkpoint(path);
  EXPECT_EQ(b.step_count(), 3000);
  b.run(3000);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles().id[i], b.particles().id[i]);
    EXPECT_EQ(a.particles().x[i], b.particles().x[i]) << "particle " << i;
    EXPECT_EQ(a.particles().w[i], b.particles().w[i]) << "particle " << i;
  }
  EXPECT_EQ(a.walls().walls[0].force, b.walls().walls[0].force);
  std::remove(path.c_str());
}

TEST(Checkpoint, WrongSceneIsRefused) {
  const std::string path = ::testing::TempDir() + "dem_ckpt_test2.bin";
  Simulation a = make_column(3, 2, 1);
  a.setup();
  a.save_checkpoint(path);
  auto prm = basic_params(1e-6);
  Simulation b(prm, paper_pairs(), paper_materials());
  try {
    b.load_checkpoint(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("walls"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// Particles inserted during a run and particles removed keep ids stable and unique; mass balance:
// in the system + removed = inserted.
TEST(Insertion, AddAndRemoveDuringRun) {
  Simulation sim = make_column(4, 2, 3);
  sim.setup();
  sim.run(100);
  const ParticleId id = sim.add_particle(Vec3(0.005, 0.005, 0.1), Vec3::Zero(), kRadius, 0);
  EXPECT_EQ(id, 32u);
  sim.run(100);
  sim.remove_particles({0, 5});
  sim.run(100);
  EXPECT_EQ(sim.particles().size() + sim.removed_count(), sim.inserted_count());
  EXPECT_EQ(sim.particles().size(), 31u);
  std::vector<ParticleId> ids(sim.particles().id.begin(), sim.particles().id.end());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
}
