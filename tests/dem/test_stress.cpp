// Numerical stability stress tests: time-step sweep, violent impacts, initial overlaps, extreme
// stiffness and mass ratios, a long run. Fast and deterministic.
#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {
/// A small column of beads settling on a plane (the hardest case for the step: many contacts).
Simulation column(double dt_fraction, unsigned seed = 4) {
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 0.2);
  prm.track_energy = true;
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 2, "floor");  // stiff obstacle pair
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        sim.add_particle(Vec3(i * 2.02 * kRadius + 0.1 * kRadius * u(rng), j * 2.02 * kRadius,
                              (1.01 + 2.02 * k) * kRadius),
                         Vec3::Zero(), kRadius * (1 + 0.02 * u(rng)), 0);
  sim.set_dt(dt_fraction * sim.time_step_limit().dt_critical);
  return sim;
}
}  // namespace

// Up to the allowed fraction (SimulationParams::max_dt_fraction, 0.2 of the critical step) a
// settling column stays bounded: it never gains energy beyond what gravity gave it; past the limit
// the guard refuses the step up front.
TEST(Stress, TimeStepSweepUpToAndPastCritical) {
  for (double frac : {0.05, 0.1, 0.15, 0.2}) {
    Simulation sim = column(frac);
    sim.setup();
    const double e0 = sim.energy().mechanical();
    const double t_end = 0.05;
    while (sim.time() < t_end) sim.step();
    EXPECT_LT(sim.energy().mechanical(), e0) << "fraction " << frac;  // dissipative: must lose
    double ke = 0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      ke += 0.5 * sim.particles().m[i] * sim.particles().v[i].squaredNorm();
    EXPECT_LT(ke, 54 * sphere_mass() * 9.81 * 0.03) << "fraction " << frac;
  }
  for (double frac : {0.21, 0.51, 1.0, 2.0, 10.0}) {
    Simulation sim = column(0.1);
    EXPECT_THROW(sim.set_dt(frac * sim.time_step_limit().dt_critical), Error) << frac;
  }
}

// Impacts at 10 to 50 m/s on the soft canal wall, the stiff obstacle (a box) and a thin triangle
// mesh: the grain rebounds on the side it came from, or the engine stops with the overlap error
// that says why; it never passes through silently.
TEST(Stress, ViolentImpactsNeverPassThrough) {
  for (double v : {10.0, 20.0, 50.0}) {
    for (int target = 0; target < 3; ++target) {
      auto prm = basic_params(1e-9, Vec3::Zero(), 0.5);
      Simulation sim(prm, paper_pairs(true), paper_materials());
      if (target == 0) sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "wall");
      if (target == 1) {
        Box b;
        b.centre = Vec3(0, 0, -0.02);
        b.half = Vec3(0.02, 0.02, 0.02);
        sim.walls().add(b, 2, "obstacle");
      }
      if (target == 2) {
        Rectangle r;
        r.half_u = r.half_v = 0.02;
        sim.walls().add(make_rectangle_mesh(r, 2, 2), 2, "mesh");
      }
      sim.add_particle(Vec3(0.001, 0.002, kRadius + 0.001), Vec3(0.1 * v, 0, -v), kRadius, 0);
      sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
      bool stopped = false;
      try {
        while (sim.time() < 2e-3) sim.step();
      } catch (const Error& e) {
        stopped = true;
        EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
      }
      if (!stopped) {
        EXPECT_GT(sim.particles().x[0][2], 0.0) << "v " << v << " target " << target;
        EXPECT_GT(sim.particles().v[0][2], 0.0) << "v " << v << " target " << target;
      }
      // what physics says: overlap v sqrt(m/k) beyond 0.5 r must stop the run
      const double k = target == 0 ? 964.0 : 25000.0;
      const bool too_deep = v * std::sqrt(sphere_mass() / k) > 0.5 * kRadius;
      EXPECT_EQ(stopped, too_deep) << "v " << v << " target " << target;
    }
  }
}

// Grains created overlapping by 20 % of the radius push apart without gaining more energy than
// the springs held; at 60 % the guard stops at once.
TEST(Stress, InitialOverlaps) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  prm.track_energy = true;
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.add_particle(Vec3(-0.9 * kRadius, 0, 0), Vec3::Zero(), kRadius, 0);
  sim.add_particle(Vec3(0.9 * kRadius, 0, 0), Vec3::Zero(), kRadius, 0);
  sim.add_particle(Vec3(0, 1.7 * kRadius, 0), Vec3::Zero(), kRadius, 0);
  sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
  sim.setup();
  const double stored0 = sim.energy().stored;
  EXPECT_GT(stored0, 0.0);
  sim.run(2000);
  EXPECT_LT(sim.energy().kinetic(), stored0);
  EXPECT_GT(sim.energy().kinetic(), 0.1 * stored0);
  Simulation s2(prm, paper_pairs(true), paper_materials());
  s2.add_particle(Vec3(-0.7 * kRadius, 0, 0), Vec3::Zero(), kRadius, 0);
  s2.add_particle(Vec3(0.7 * kRadius, 0, 0), Vec3::Zero(), kRadius, 0);
  s2.set_dt(0.1 * s2.time_step_limit().dt_critical);
  EXPECT_THROW(s2.setup(), Error);
}

// Mass ratio 1:1000 (radius ratio 10) and a stiffness 1000 times Table 1(b): the critical step
// follows the smallest mass and the stiffest pair, and the collision restitutes e_n.
TEST(Stress, ExtremeMassAndStiffnessRatios) {
  PairTable t(1);
  t.set(0, 0, make_pair_params(2.5e7, 0.5, 5.25e6, 30));
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  Simulation sim(prm, t, single_material());
  sim.add_particle(Vec3::Zero(), Vec3::Zero(), 10 * kRadius, 0);
  sim.add_particle(Vec3(11 * kRadius + 1e-5, 0, 0), Vec3(-1, 0, 0), kRadius, 0);
  const TimeStepLimit lim = sim.time_step_limit();
  const double m_small = sphere_mass(), m_big = 1000 * m_small;
  const double expected = 2.0 / std::sqrt(1e8 * (1 / m_small + 1 / m_small));  // small-small pair
  EXPECT_NEAR(lim.dt_critical, expected, 1e-12 * expected);
  (void)m_big;
  sim.set_dt(0.05 * lim.dt_critical);
  sim.setup();
  while (sim.time() < 2e-4) sim.step();
  const auto& p = sim.particles();
  const std::size_t big = p.id[0] == 0 ? 0 : 1, small = 1 - big;
  const double vrel = p.v[small][0] - p.v[big][0];
  EXPECT_NEAR(vrel, 0.5, 0.5 * 0.01);
}

// One million steps of a small elastic frictionless system at dt = 0.05 dt_c: no guard fires and
// the energy stays bounded. Each collision that starts inside a step errs with a random sign, so
// the energy random-walks instead of drifting one way. Measured largest excursions over 1e6 steps:
// 2.4 % / 4.3 % at 0.1 dt_c (-O3 / -O1 builds follow different chaotic trajectories), 0.5 % / 1.0 %
// at 0.05 dt_c, 0.07 % at 0.02 dt_c. The bound below is 5x the largest seen at 0.05 dt_c.
TEST(Stress, LongRunStaysBounded) {
  const double L = 0.02;
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.05);
  prm.track_energy = true;
  Simulation sim(prm, single_pair(25000, 1.0, 0, 0), single_material());
  for (int k = 0; k < 3; ++k)
    for (int s : {-1, 1}) {
      Plane pl;
      pl.point = Vec3::Zero();
      pl.point[k] = s * L / 2;
      pl.normal = Vec3::Zero();
      pl.normal[k] = -s;
      sim.walls().add(pl, 0, "w" + std::to_string(2 * k + (s > 0)));
    }
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 8; ++i)
    sim.add_particle(Vec3((i & 1) ? 0.004 : -0.004, (i & 2) ? 0.004 : -0.004, (i & 4) ? 0.004 : -0.004),
                     Vec3(u(rng), u(rng), u(rng)), kRadius, 0);
  sim.set_dt(0.05 * sim.time_step_limit().dt_critical);
  sim.setup();
  const double e0 = sim.energy().mechanical();
  double worst = 0;
  for (long s = 0; s < 1000000; ++s) {
    sim.step();
    if (s % 1000 == 0) worst = std::max(worst, std::abs(sim.energy().mechanical() - e0));
  }
  EXPECT_LT(worst, 0.05 * e0);
}
