// Sleeping grains (SimulationParams::sleep_speed > 0): a settled pile freezes, the contacts
// between sleepers are skipped, and the pile wakes where the physics says it must (an impact, a
// wall that vanishes, a net force, a removed partner). Fast and deterministic.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {
constexpr double kBox = 0.03;  // half width of the bin (m)

/// 384 beads poured into a square bin (floor, four sides; the side at +x is a gate that can be
/// removed at gate_time) under gravity.
Simulation pile(double sleep_speed, double gate_time = -1, bool ledger = false) {
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 0.2);
  prm.track_energy = ledger;
  prm.sleep_speed = sleep_speed;
  prm.sleep_steps = 500;
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "floor");
  for (int k = 0; k < 2; ++k)
    for (int s : {-1, 1}) {
      Plane pl;
      pl.point = Vec3::Zero();
      pl.point[k] = s * kBox;
      pl.normal = Vec3::Zero();
      pl.normal[k] = -s;
      const int w = sim.walls().add(pl, 1, "side" + std::to_string(2 * k + (s > 0)));
      if (k == 0 && s > 0 && gate_time > 0) sim.walls().walls[w].remove_at = gate_time;
    }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = 2.3 * kRadius;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i)
        sim.add_particle(Vec3(-kBox + (i + 0.6) * h * 1.2, -kBox + (j + 0.6) * h * 1.2, kRadius * 1.1 + k * h) +
                             0.1 * kRadius * Vec3(u(rng), u(rng), 0),
                         Vec3::Zero(), kRadius * (1 + 0.03 * u(rng)), 0);
  sim.set_dt(0.2 * sim.time_step_limit().dt_critical);
  return sim;
}

double mean_height(const Simulation& sim) {
  double z = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) z += sim.particles().x[i][2];
  return z / double(sim.particles().size());
}
}  // namespace

// A settled pile goes to sleep (almost every bead), and the frozen pile is the pile that the run
// without sleeping reaches: the mean height agrees within 5 % of a radius. The settling is chaotic
// and sleeping changes its course slightly: over the seeds 3-8 of this pile the difference was
// -0.022 to +0.009 r (Release build), and -0.038 r for seed 3 in the Debug build (no fused
// multiply-adds), while piles poured from different seeds differ by up to 0.08 r.
TEST(Sleep, SettledPileSleepsWhereItWouldRest) {
  Simulation a = pile(0.0), b = pile(2e-3);
  // settled by then: over the seeds 3-8 at 0.6 s every pile has 96-100 % of its beads asleep
  // (at 0.5 s one can still have 20 % awake)
  const double t_end = 0.6;
  while (a.time() < t_end) a.step();
  while (b.time() < t_end) b.step();
  EXPECT_EQ(a.sleeping_count(), 0u);
  EXPECT_GT(b.sleeping_count(), 0.9 * b.particles().size());
  EXPECT_NEAR(mean_height(b), mean_height(a), 0.05 * kRadius);
  // sleepers do not move at all
  const auto x0 = b.particles().x;
  const auto motion0 = b.particles().motion;
  b.run(200);
  for (std::size_t i = 0; i < x0.size(); ++i)
    if (motion0[i] && b.particles().motion[i]) {
      ASSERT_EQ(b.particles().x[i], x0[i]) << i;
    }
}

// A bead dropped on the sleeping pile wakes the beads it hits (they move), comes to rest on the
// pile (it never passes into it), and the pile falls asleep again. "On the pile": above the top
// layer's centres, i.e. less than 2 r below the highest bead (the surface is rough by about a
// radius, and a hollow between top-layer beads holds the bead up to ~1.6 r below the highest one:
// measured 1.1 r below it in the Debug build, less than 1 r in Release).
TEST(Sleep, ImpactWakesThePile) {
  Simulation sim = pile(2e-3);
  while (sim.time() < 0.5) sim.step();
  const std::size_t asleep0 = sim.sleeping_count();
  double top = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) top = std::max(top, sim.particles().x[i][2]);
  sim.add_particle(Vec3(0.001, 0.0005, top + 4 * kRadius), Vec3(0, 0, -1.0), kRadius, 0);
  const ParticleId dropped = ParticleId(sim.particles().size() - 1);
  std::size_t fewest = asleep0;
  while (sim.time() < 0.55) {
    sim.step();
    fewest = std::min(fewest, sim.sleeping_count());
  }
  EXPECT_LT(fewest, asleep0);  // the impact woke beads
  while (sim.time() < 1.0) sim.step();
  const auto& p = sim.particles();
  std::size_t k = 0;
  while (p.id[k] != dropped) ++k;
  EXPECT_GT(p.x[k][2], top - 2 * kRadius);  // it rests on the pile
  EXPECT_LT(p.v[k].norm(), 0.01);
  EXPECT_GT(sim.sleeping_count(), 0.9 * p.size());  // and the pile sleeps again
}

// Removing the gate of a sleeping bin wakes every bead at once and the pile collapses, as it does
// without sleeping.
TEST(Sleep, VanishingWallWakesAll) {
  const double gate = 0.6;  // the pile settled (see SettledPileSleepsWhereItWouldRest)
  // the run without sleeping keeps the energy ledger, so that it takes the per-pair loop as the
  // run with sleeping does: the two then differ by sleeping only, not also by the batched loop's
  // rounding (the slump is chaotic: the two loops alone give 2.1 and 2.8 mm)
  Simulation a = pile(0.0, gate, true), b = pile(2e-3, gate);
  auto mean_x = [](const Simulation& s) {
    double x = 0;
    for (std::size_t i = 0; i < s.particles().size(); ++i) x += s.particles().x[i][0];
    return x / double(s.particles().size());
  };
  while (a.time() < gate - 1e-3) a.step();
  while (b.time() < gate - 1e-3) b.step();
  EXPECT_GT(b.sleeping_count(), 0.9 * b.particles().size());
  const double xa0 = mean_x(a), xb0 = mean_x(b);
  while (b.time() < gate + 2 * b.params().dt) b.step();
  EXPECT_EQ(b.sleeping_count(), 0u);
  while (a.time() < gate + 0.2) a.step();
  while (b.time() < gate + 0.2) b.step();
  const double da = mean_x(a) - xa0, db = mean_x(b) - xb0;
  EXPECT_GT(da, 0.3 * kRadius);  // the pile slumps through the open side
  EXPECT_NEAR(db, da, 0.1 * da) << "with sleeping " << db << " m, without " << da << " m";
}

// A checkpoint keeps the sleep state: the resumed run repeats the uninterrupted one bitwise.
TEST(Sleep, CheckpointKeepsTheSleepState) {
  Simulation a = pile(2e-3);
  while (a.time() < 0.3) a.step();
  const std::string path = ::testing::TempDir() + "sleep.ckpt";
  a.save_checkpoint(path);
  Simulation b = pile(2e-3);
  b.load_checkpoint(path);
  a.run(1500);
  b.run(1500);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  EXPECT_EQ(a.sleeping_count(), b.sleeping_count());
  for (std::size_t i = 0; i < a.particles().size(); ++i) ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
  std::remove(path.c_str());
}

TEST(Sleep, BadParametersAreNamed) {
  auto expect_error = [](SimulationParams prm, const std::string& word) {
    try {
      Simulation sim(prm, paper_pairs(true), paper_materials());
      FAIL() << "no error for " << word;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  auto prm = basic_params(1e-6);
  prm.sleep_speed = -1;
  expect_error(prm, "sleep_speed");
  prm.sleep_speed = 1e-3;
  prm.sleep_steps = 0;
  expect_error(prm, "sleep_steps");
  prm.sleep_steps = 10;
  prm.track_energy = true;
  expect_error(prm, "track_energy");
}

// A fixed sphere (a grain of a rough base) never moves, under gravity or hit; a bead bouncing on
// it sees an infinite mass: the linear dashpot restitutes e_n = 0.5 with m* = m (as on a wall).
TEST(Fixed, NeverMovesAndActsAsInfiniteMass) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  prm.normal_law = NormalLawKind::LinearSpringDashpot;
  Simulation sim(prm, single_pair(25000, 0.5, 0, 0), single_material());
  sim.add_fixed_particle(Vec3::Zero(), kRadius, 0);
  sim.add_fixed_particle(Vec3(0, 0, -1.9 * kRadius), kRadius, 0);  // overlapping: never evaluated
  sim.add_particle(Vec3(0, 0, 2.2 * kRadius), Vec3(0, 0, -1.0), kRadius, 0);
  sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
  sim.setup();
  while (sim.time() < 2e-3) sim.step();
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] == 2) {
      EXPECT_NEAR(p.v[i][2], 0.5, 0.5 * 0.005);  // e_n with the bead's own mass
    } else {
      EXPECT_EQ(p.v[i], Vec3::Zero());
      EXPECT_EQ(p.x[i][0], 0.0);
    }
  }
  // under gravity, with sleeping on and a wall removed, a fixed sphere stays fixed
  auto prm2 = basic_params(1e-9, Vec3(0, 0, -9.81), 0.2);
  prm2.sleep_speed = 1e-3;
  Simulation s2(prm2, paper_pairs(true), paper_materials());
  const int w = s2.walls().add(Plane{Vec3(0, 0, -0.05), Vec3::UnitZ()}, 1, "gate");
  s2.walls().walls[w].remove_at = 1e-3;
  s2.add_fixed_particle(Vec3(0, 0, 0.01), kRadius, 0);
  s2.set_dt(0.1 * s2.time_step_limit().dt_critical);
  while (s2.time() < 3e-3) s2.step();
  EXPECT_EQ(s2.particles().x[0], Vec3(0, 0, 0.01));
  EXPECT_EQ(s2.sleeping_count(), 0u);  // fixed is not asleep
  // not with the energy ledger
  auto prm3 = basic_params(1e-9);
  prm3.track_energy = true;
  Simulation s3(prm3, paper_pairs(true), paper_materials());
  EXPECT_THROW(s3.add_fixed_particle(Vec3::Zero(), kRadius, 0), Error);
}
