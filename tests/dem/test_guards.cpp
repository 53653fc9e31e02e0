// Bad input gets a clear error naming the parameter, its value and what is allowed; a run that
// goes wrong stops at once with a diagnostic.
#include <gtest/gtest.h>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {
/// Runs f, expects a dem::Error whose message contains every one of `words`.
template <class F>
void expect_error(F&& f, std::initializer_list<const char*> words) {
  try {
    f();
    FAIL() << "no error thrown";
  } catch (const Error& e) {
    const std::string m = e.what();
    for (const char* w : words) EXPECT_NE(m.find(w), std::string::npos) << "message: " << m;
  }
}
Simulation make(double dt = 1e-6) {
  return Simulation(basic_params(dt), paper_pairs(), paper_materials());
}
}  // namespace

TEST(BadInput, RadiusMustBePositive) {
  auto sim = make();
  expect_error([&] { sim.add_particle(Vec3::Zero(), Vec3::Zero(), 0.0, 0); }, {"radius", "0", "> 0"});
  expect_error([&] { sim.add_particle(Vec3::Zero(), Vec3::Zero(), -1e-3, 0); }, {"radius", "-0.001"});
}

TEST(BadInput, RestitutionRange) {
  expect_error([] { make_pair_params(25000, 0.0, 5250, 30); }, {"e_n", "(0, 1]"});
  expect_error([] { make_pair_params(25000, 1.2, 5250, 30); }, {"e_n", "1.2"});
}

TEST(BadInput, FrictionAngleRange) {
  expect_error([] { make_pair_params(25000, 0.5, 5250, 95); }, {"phi", "95", "[0, 90)"});
  expect_error([] { make_pair_params(25000, 0.5, 5250, -1); }, {"phi", "-1"});
}

TEST(BadInput, StiffnessAndMaterial) {
  expect_error([] { make_pair_params(-5, 0.5, 5250, 30); }, {"kn1", "-5"});
  auto sim = make();
  expect_error([&] { sim.add_particle(Vec3::Zero(), Vec3::Zero(), kRadius, 7); }, {"material", "7"});
}

TEST(BadInput, ParticleOutsideDomain) {
  auto sim = make();
  expect_error([&] { sim.add_particle(Vec3(0.5, 0, 0), Vec3::Zero(), kRadius, 0); },
               {"outside the domain", "0.5"});
}

// The engine computes the critical step from the stiffest branch (k2) and the smallest mass, and
// refuses a larger step, naming both numbers.
TEST(BadInput, TimeStepAboveCritical) {
  auto sim = make(1e-4);
  sim.add_particle(Vec3::Zero(), Vec3::Zero(), kRadius, 0);
  const TimeStepLimit lim = sim.time_step_limit();
  // grain-grain on k2 = 1e5 N/m with m* = m/2: 2 / sqrt(2 k2 / m)
  EXPECT_NEAR(lim.dt_critical, 2.0 / std::sqrt(2 * 1e5 / sphere_mass()), 1e-12);
  expect_error([&] { sim.setup(); }, {"dt = 0.0001", "critical step", "k2", "smallest mass"});
  expect_error([&] { sim.set_dt(lim.dt_critical); }, {"max_dt_fraction"});
  expect_error([&] { sim.set_dt(0.25 * lim.dt_critical); }, {"max_dt_fraction 0.2"});
  EXPECT_NO_THROW(sim.set_dt(0.2 * lim.dt_critical));
}

TEST(BadInput, WallIncludedInTimeStep) {
  // a stiff wall pair is the stiffest contact: it sets the critical step
  PairTable t(2);
  t.set(0, 0, make_pair_params(1000, 0.5, 0, 0));
  t.set(0, 1, make_pair_params(1e6, 0.5, 0, 0));
  t.set(1, 1, make_pair_params(1000, 0.5, 0, 0));
  Simulation sim(basic_params(1e-6), t, {{"grain", 2500, 1e7, 0.2}, {"steel", 7800, 1e9, 0.3}});
  sim.walls().add(Plane{Vec3(0, 0, -0.05), Vec3::UnitZ()}, 1, "floor");
  sim.add_particle(Vec3::Zero(), Vec3::Zero(), kRadius, 0);
  const TimeStepLimit lim = sim.time_step_limit();
  EXPECT_NEAR(lim.dt_critical, 2.0 / std::sqrt(4e6 / sphere_mass()), 1e-12);
  EXPECT_NE(lim.reason.find("particle-wall"), std::string::npos) << lim.reason;
}

TEST(Stability, NonFiniteStateStops) {
  auto sim = make(1e-6);
  sim.add_particle(Vec3::Zero(), Vec3::Zero(), kRadius, 0);
  sim.setup();
  sim.particles_mutable().v[0] = Vec3(std::nan(""), 0, 0);
  expect_error([&] { sim.step(); }, {"step 0", "particle id 0", "non-finite", "unstable"});
}

TEST(Stability, RunawayOverlapStops) {
  auto sim = make(1e-6);
  sim.add_particle(Vec3(-0.001, 0, 0), Vec3::Zero(), kRadius, 0);
  sim.add_particle(Vec3(0.001, 0, 0), Vec3::Zero(), kRadius, 0);  // overlap 0.6 r
  expect_error([&] { sim.setup(); }, {"overlap", "particle id 1", "max_overlap_fraction"});
}

TEST(Stability, WallOverlapHasItsOwnLimit) {
  // a bead 0.7 r into a floor: refused at the default wall limit 0.5, accepted at 0.9 (a soft
  // wall under a heavy load: the paper's grain-wall stiffness in a force chain), refused again
  // beyond; the message names the wall and the parameter
  for (double limit : {0.5, 0.9, 0.6}) {
    auto prm = basic_params(1e-6);
    prm.max_wall_overlap_fraction = limit;
    Simulation sim(prm, paper_pairs(), paper_materials());
    sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "floor");
    sim.add_particle(Vec3(0, 0, 0.3 * kRadius), Vec3::Zero(), kRadius, 0);
    if (limit > 0.7)
      EXPECT_NO_THROW(sim.setup());
    else
      expect_error([&] { sim.setup(); }, {"overlap", "wall 'floor'", "max_wall_overlap_fraction"});
  }
  auto prm = basic_params(1e-6);
  prm.max_wall_overlap_fraction = 1.5;
  EXPECT_THROW(Simulation(prm, paper_pairs(), paper_materials()), Error);
}

TEST(Stability, OutflowWaitsForADueListBuild) {
  // 20 beads leave the domain one after the other (one every 10 steps); they are removed at list
  // builds that the displacement criterion asks for anyway, not by a build each: far fewer
  // builds than departures, and every bead is gone at the end
  auto prm = basic_params(1e-6, Vec3::Zero(), 0.02);
  prm.outflow = true;
  Simulation sim(prm, paper_pairs(), paper_materials());
  for (int k = 0; k < 20; ++k)  // 1 m/s: bead k crosses x = 0.02 at step about 10 (k + 1)
    sim.add_particle(Vec3(0.02 - 1e-5 * (k + 1), 0.006 * (k % 4) - 0.009, 0.006 * (k / 4) - 0.012),
                     Vec3(1, 0, 0), kRadius, 0);
  sim.setup();
  const long before = sim.list_builds();
  sim.run(2000);  // 2 mm of travel: about 2 builds for the skin (0.2 d ~ 1 mm)
  EXPECT_EQ(sim.particles().size(), 0u);
  EXPECT_EQ(sim.removed_outflow(), 20u);
  EXPECT_LE(sim.list_builds() - before, 5);
}

TEST(Stability, LeavingTheDomainIsExplained) {
  auto prm = basic_params(1e-6, Vec3::Zero(), 0.01);
  Simulation sim(prm, paper_pairs(), paper_materials());
  sim.add_particle(Vec3(0.0099, 0, 0), Vec3(10, 0, 0), kRadius, 0);
  sim.setup();
  expect_error([&] { sim.run(100); }, {"left the domain", "particle id 0", "outflow"});
  // with outflow the particle is removed and the removal is logged with its id
  prm.outflow = true;
  Simulation s2(prm, paper_pairs(), paper_materials());
  s2.add_particle(Vec3(0.0099, 0, 0), Vec3(10, 0, 0), kRadius, 0);
  s2.run(100);
  EXPECT_EQ(s2.particles().size(), 0u);
  EXPECT_EQ(s2.removed_count(), 1u);
  EXPECT_EQ(s2.removed_outflow(), 1u);
  ASSERT_EQ(s2.removal_log().size(), 1u);
  EXPECT_NE(s2.removal_log()[0].find("particle id 0"), std::string::npos);
}
