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
