// Binary collisions and the contact laws against their analytic values (SPEC section 2).
#include <gtest/gtest.h>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

struct Collision {
  double restitution;
  double duration;
};

/// Head-on collision of two equal beads at relative speed v; measured restitution and the time
/// during which the normal force is positive.
Collision binary_collision(NormalLawKind law, double v, double dt_fraction, double en = 0.5,
                           double kn = 25000) {
  auto prm = basic_params(1e-9);
  prm.normal_law = law;
  Simulation sim(prm, single_pair(kn, en, 0, 0), single_material());
  const double gap = 1e-6;
  sim.add_particle(Vec3(-kRadius - gap, 0, 0), Vec3(0.5 * v, 0, 0), kRadius, 0);
  sim.add_particle(Vec3(kRadius + gap, 0, 0), Vec3(-0.5 * v, 0, 0), kRadius, 0);
  const double dt = dt_fraction * sim.time_step_limit().dt_critical;
  sim.set_dt(dt);
  sim.setup();
  double t_on = -1, t_off = -1;
  const double t_end = 2 * gap / v + 4 * wb_duration(kn, en, sphere_mass() / 2);
  while (sim.time() < t_end) {
    sim.step();
    const bool force = sim.particles().f[0].squaredNorm() > 0;  // the contact's force only
    if (force && t_on < 0) t_on = sim.time() - dt;  // force appeared during this step
    if (!force && t_on >= 0 && t_off < 0) t_off = sim.time() - dt;
  }
  const auto& p = sim.particles();
  const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;
  const double vrel_after = p.v[b][0] - p.v[a][0];
  return {vrel_after / v, t_off - t_on};
}

}  // namespace

// Walton-Braun: restitution is e_n at every impact speed (the law is rate independent).
TEST(WaltonBraun, RestitutionIndependentOfSpeed) {
  for (double v : {0.01, 0.1, 1.0, 10.0}) {
    const Collision c = binary_collision(NormalLawKind::WaltonBraun, v, 0.05);
    EXPECT_NEAR(c.restitution, 0.5, 0.5 * 0.005) << "impact speed " << v << " m/s";
  }
}

TEST(WaltonBraun, RestitutionForOtherCoefficients) {
  for (double en : {0.2, 0.8, 1.0}) {
    const Collision c = binary_collision(NormalLawKind::WaltonBraun, 1.0, 0.05, en);
    EXPECT_NEAR(c.restitution, en, en * 0.005) << "e_n = " << en;
  }
}

// The contact lasts a quarter period on k1 plus a quarter period on k2.
TEST(WaltonBraun, ContactDuration) {
  const double expected = wb_duration(25000, 0.5, sphere_mass() / 2);
  EXPECT_NEAR(expected, 1.3e-4, 0.05e-4);  // SPEC: "a binary contact lasts about 1.3e-4 s"
  for (double v : {0.01, 1.0, 10.0}) {
    const Collision c = binary_collision(NormalLawKind::WaltonBraun, v, 0.02);
    EXPECT_NEAR(c.duration, expected, 0.01 * expected) << "impact speed " << v;
  }
}

TEST(LinearSpringDashpot, RestitutionFromDamping) {
  for (double v : {0.01, 1.0, 10.0}) {
    // the dashpot sees the half-step velocity: e converges at first order in dt (1 % at 0.05)
    const Collision c = binary_collision(NormalLawKind::LinearSpringDashpot, v, 0.01);
    EXPECT_NEAR(c.restitution, 0.5, 0.5 * 0.005) << "impact speed " << v;
  }
}

// The law itself, evaluated along a prescribed overlap path: load, unload, reload, load further.
TEST(WaltonBraun, LoadingUnloadingReloadingPath) {
  const PairParams p = make_pair_params(25000, 0.5, 0, 0);
  ContactState s;
  ContactEnergy e;
  ContactGeometry g{Vec3::UnitX(), 0, 0, Vec3::Zero(), 1e-4};
  auto F = [&](double d) {
    g.delta = d;
    return WaltonBraun::normal<false>(p, g, s, 1e-6, e);
  };
  EXPECT_DOUBLE_EQ(F(1e-5), 25000 * 1e-5);  // loading on k1
  EXPECT_DOUBLE_EQ(F(2e-5), 25000 * 2e-5);
  const double d0 = 2e-5 * (1 - 0.25);      // plastic overlap delta_max (1 - k1/k2)
  EXPECT_NEAR(F(1.8e-5), 1e5 * (1.8e-5 - d0), 1e-12);  // unloading on k2
  EXPECT_TRUE(s.unloading());
  EXPECT_DOUBLE_EQ(F(1.0e-5), 0.0);                     // below delta_0: no attraction
  EXPECT_NEAR(F(1.9e-5), 1e5 * (1.9e-5 - d0), 1e-12);  // reloading stays on k2
  EXPECT_NEAR(F(2e-5), 25000 * 2e-5, 1e-12);            // meets the k1 line at delta_max
  EXPECT_DOUBLE_EQ(F(3e-5), 25000 * 3e-5);              // loading again on k1
  EXPECT_FALSE(s.unloading());
  EXPECT_DOUBLE_EQ(s.delta_max(), 3e-5);
}

// Regularized Coulomb: k_s^1 while loading, k_s^2 = k_s^1 k2/k1 while unloading, capped.
TEST(RegularizedCoulomb, StiffnessSwitchAndCap) {
  const PairParams p = make_pair_params(25000, 0.5, 5250, 30);
  EXPECT_DOUBLE_EQ(p.ks2, 5250 * 4);
  ContactState s;
  ContactEnergy e;
  ContactGeometry g{Vec3::UnitX(), 1e-5, 0, Vec3(0, 1e-3, 0), 1e-4};
  const double dt = 1e-6;
  double fn = WaltonBraun::normal<false>(p, g, s, dt, e);
  Vec3 ft = RegularizedCoulomb::tangential<false>(p, g, s, fn, false, dt, e);
  EXPECT_NEAR(ft[1], -5250 * 1e-3 * dt, 1e-15);
  g.delta = 0.9e-5;  // unloading
  fn = WaltonBraun::normal<false>(p, g, s, dt, e);
  ft = RegularizedCoulomb::tangential<false>(p, g, s, fn, false, dt, e);
  EXPECT_NEAR(ft[1], -5250 * 1e-3 * dt - 21000 * 1e-3 * dt, 1e-15);
  // large slip: capped at mu F_n
  g.vt = Vec3(0, 10, 0);
  ft = RegularizedCoulomb::tangential<false>(p, g, s, fn, true, 1e-3, e);
  EXPECT_NEAR(ft.norm(), std::tan(30 * M_PI / 180) * fn, 1e-12);
}

// The spring is rotated into the current tangent plane with its magnitude kept.
TEST(RegularizedCoulomb, SpringRotatesWithContact) {
  const PairParams p = make_pair_params(25000, 0.5, 5250, 30);
  ContactState s;
  s.set_normal(1e-5, false);
  s.ft = Vec3(0, 1e-3, 0);
  ContactEnergy e;
  const double a = 0.1;
  ContactGeometry g{Vec3(std::cos(a), std::sin(a), 0), 1e-5, 0, Vec3::Zero(), 1e-4};
  const Vec3 ft = RegularizedCoulomb::tangential<false>(p, g, s, 0.25, false, 1e-6, e);
  EXPECT_NEAR(ft.dot(g.n), 0.0, 1e-15);
  EXPECT_NEAR(ft.norm(), 1e-3, 1e-15);
}

TEST(PairParams, DerivedFromLocalParametersMatchTable1) {
  const auto m = paper_materials();
  const PairParams gg = derive_pair_params(m[0], m[0], kRadius, 0.5, 30);
  const PairParams go = derive_pair_params(m[0], m[2], kRadius, 0.5, 18);
  // Table 1(b) rounds to 25 000 / 5250 and 25 000 / 6490 N/m: eqs (4), (6) give these within 2.5 %
  EXPECT_NEAR(gg.kn1, 25000, 0.025 * 25000);
  EXPECT_NEAR(gg.ks1, 5250, 0.025 * 5250);
  EXPECT_NEAR(go.kn1, 25000, 0.025 * 25000);
  EXPECT_NEAR(go.ks1, 6490, 0.025 * 6490);
  EXPECT_DOUBLE_EQ(gg.kn2, gg.kn1 / 0.25);
}
