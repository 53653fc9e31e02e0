// Oblique impacts and rolling (after Chung and Ooi 2011) against rigid-body impulse theory.
#include <gtest/gtest.h>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

// Gross sliding: the tangential impulse is mu times the normal impulse throughout, so
//   dv_t = mu (1 + e) v_n   and   dw = (5/2) mu (1 + e) v_n / r   (solid sphere, I = 2/5 m r^2).
TEST(ObliqueImpact, GrossSlidingMatchesImpulseTheory) {
  const double mu = std::tan(19 * M_PI / 180), e = 0.5, vn = 1.0;
  for (double vt : {4.0, 8.0}) {  // vt / vn above 7/2 mu (1 + e) = 1.8: sliding all along
    auto prm = basic_params(1e-9, Vec3::Zero(), 0.3);
    Simulation sim(prm, paper_pairs(true), paper_materials());
    sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
    sim.add_particle(Vec3(0, 0, kRadius + 1e-5), Vec3(vt, 0, -vn), kRadius, 0);
    sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
    sim.setup();
    while (sim.time() < 3e-3) sim.step();
    const auto& p = sim.particles();
    EXPECT_NEAR(p.v[0][2], e * vn, 0.005 * e * vn);
    const double dvt = mu * (1 + e) * vn;
    EXPECT_NEAR(vt - p.v[0][0], dvt, 0.01 * dvt) << "vt = " << vt;
    const double dw = 2.5 * mu * (1 + e) * vn / kRadius;
    EXPECT_NEAR(p.w[0][1], dw, 0.01 * dw) << "vt = " << vt;
  }
}

// The same between two equal free beads (a pair contact, so the pair loops' tangential law):
// J_n = m* (1 + e) v_n with m* = m/2, J_t = mu J_n, hence each bead's tangential velocity changes
// by mu (1 + e) v_n / 2 and its spin by (5/4) mu (1 + e) v_n / r (both beads spin the same way),
// while the relative normal velocity reverses to e v_n. Gross sliding holds all along when the
// relative tangential speed exceeds 7/2 mu (1 + e) v_n (3.0 v_n at mu = tan 30). The theory holds
// the normal fixed, but the line of centres turns as the beads slide past each other, by
// v_t t / 2r, and then feeds v_t into the normal: at 1 m/s and v_t = 4 v_n that is a few % of v_n
// (measured: e 5 % low at 1 cm/s with 0.5 ms of approach). The laws' impulses do not depend on
// speed, so the beads meet at 1 mm/s after a 2 nm gap: the turn stays below 1e-4 rad. Run with
// the batched pair loop (no ledger) and the per-pair loop (ledger on): tolerances as above
// (measured in both: e -0.06 %, dv_t -0.03 %, dw -0.02 %; a Coulomb cap 10 % low in the batched
// law gives -6 %).
TEST(ObliqueImpact, PairGrossSlidingMatchesImpulseTheory) {
  const double mu = std::tan(30 * M_PI / 180), e = 0.5, vn = 0.001, vt = 0.004;
  for (bool ledger : {false, true}) {
    auto prm = basic_params(1e-9, Vec3::Zero(), 0.3);
    prm.track_energy = ledger;
    Simulation sim(prm, paper_pairs(true), paper_materials());
    const double z = kRadius + 1e-9;  // contact after 2 us
    sim.add_particle(Vec3(0, 0, z), Vec3(vt / 2, 0, -vn / 2), kRadius, 0);
    sim.add_particle(Vec3(0, 0, -z), Vec3(-vt / 2, 0, vn / 2), kRadius, 0);
    sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
    sim.setup();
    while (sim.time() < 5e-4) sim.step();  // the contact lasts 1.3e-4 s
    const auto& p = sim.particles();
    const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;  // a: the upper bead
    EXPECT_NEAR(p.v[a][2] - p.v[b][2], e * vn, 0.005 * e * vn) << "ledger " << ledger;
    const double dvt = mu * (1 + e) * vn / 2;
    EXPECT_NEAR(vt / 2 - p.v[a][0], dvt, 0.01 * dvt) << "ledger " << ledger;
    EXPECT_NEAR(p.v[b][0] + vt / 2, dvt, 0.01 * dvt) << "ledger " << ledger;
    const double dw = 1.25 * mu * (1 + e) * vn / kRadius;
    EXPECT_NEAR(p.w[a][1], dw, 0.01 * dw) << "ledger " << ledger;
    EXPECT_NEAR(p.w[b][1], dw, 0.01 * dw) << "ledger " << ledger;
  }
}

namespace {
/// A bead released at rest on a plane inclined at theta (gravity tilted instead); returns the
/// down-slope acceleration fitted from x(t) = a t^2 / 2 over 0.1 s, and the final slip speed.
std::pair<double, double> incline(double theta_deg) {
  const double th = theta_deg * M_PI / 180, g = 9.81;
  auto prm = basic_params(1e-9, Vec3(g * std::sin(th), 0, -g * std::cos(th)), 0.5);
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
  const double m = sphere_mass();
  const double delta = m * g * std::cos(th) / 964;  // static overlap on the loading branch
  sim.add_particle(Vec3(0, 0, kRadius - delta), Vec3::Zero(), kRadius, 0);
  sim.set_dt(0.05 * sim.time_step_limit().dt_critical);
  sim.setup();
  const double T = 0.1;
  while (sim.time() < T) sim.step();
  const auto& p = sim.particles();
  const double a = 2 * p.x[0][0] / (sim.time() * sim.time());
  const double slip = p.v[0][0] - p.w[0][1] * kRadius;
  return {a, slip};
}
}  // namespace

// Below the friction limit (tan theta < 7/2 mu) the bead rolls without slipping: a = 5/7 g sin.
TEST(Incline, RollsWithoutSlippingBelowFrictionLimit) {
  const double th = 20 * M_PI / 180;
  const auto [a, slip] = incline(20);
  EXPECT_NEAR(a, 5.0 / 7.0 * 9.81 * std::sin(th), 0.01 * 5.0 / 7.0 * 9.81 * std::sin(th));
  EXPECT_LT(std::abs(slip), 1e-3);
}

// Above it the bead slides: a = g (sin theta - mu cos theta).
TEST(Incline, SlidesAboveFrictionLimit) {
  const double th = 60 * M_PI / 180, mu = std::tan(19 * M_PI / 180);
  const auto [a, slip] = incline(60);
  const double expected = 9.81 * (std::sin(th) - mu * std::cos(th));
  EXPECT_NEAR(a, expected, 0.01 * expected);
  EXPECT_GT(slip, 0.1);
}

// Rolling across the shared edges of a flat triangle mesh feels no bump: the normal force and
// the trajectory are those of the analytic plane.
TEST(MeshWall, RollingAcrossSharedEdgesHasNoBump) {
  auto run = [](bool mesh, std::vector<double>& fz) {
    const double g = 9.81;
    auto prm = basic_params(1e-9, Vec3(0, 0, -g), 0.3);
    Simulation sim(prm, paper_pairs(true), paper_materials());
    if (mesh) {
      Rectangle r;
      r.half_u = r.half_v = 0.05;
      sim.walls().add(make_rectangle_mesh(r, 7, 5), 1, "base");
    } else {
      sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
    }
    const double delta = sphere_mass() * g / 964;
    const double v = 0.3;
    sim.add_particle(Vec3(-0.04, -0.011, kRadius - delta), Vec3(v, 0.05, 0), kRadius, 0);
    sim.particles_mutable().w[0] = Vec3(-0.05 / kRadius, v / kRadius, 0);  // rolling
    sim.set_dt(0.05 * sim.time_step_limit().dt_critical);
    sim.setup();
    while (sim.time() < 0.25) {
      sim.step();
      fz.push_back(sim.walls().walls[0].force[2]);
    }
    return sim.particles().x[0];
  };
  std::vector<double> fm, fp;
  const Vec3 xm = run(true, fm), xp = run(false, fp);
  EXPECT_GT(xm[0], 0.03);  // crossed several edges and the diagonals
  EXPECT_NEAR((xm - xp).norm(), 0.0, 1e-9);
  double worst = 0;
  for (std::size_t k = 0; k < fm.size(); ++k) worst = std::max(worst, std::abs(fm[k] - fp[k]));
  EXPECT_LT(worst, 1e-9 * sphere_mass() * 9.81);
}
