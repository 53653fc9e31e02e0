// Impulse and energy balances of the coupled system (coupling::CouplingBalance).
//
// Impulse: summing the Newmark equations over all DoFs of one component d (e_d^T K = 0, no mass-
// proportional damping) gives  p_{n+1} - p_n = H (F_d + R_d): the contacts' impulse on the
// structure equals its momentum change plus the clamp reaction's impulse, to round-off.
// Energy: the structure's external work (impulse-averaged load . displacement increments) equals
// E_kin + E_strain + D (exact for the trapezoidal rule); the DEM-side work of the grains on the
// moving wall equals -Wall::work of the engine, and differs from the FE-side work by the
// staggering mismatch, which is reported.
#include <gtest/gtest.h>

#include <cstdio>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

TEST(Balances, ImpulseAndEnergy) {
  Block b;  // aluminium plate 4 x 4 cm, 5 mm thick, stiffness-proportional damping only
  CouplingParams cp;
  cp.substeps = 4;
  const double dt = 2e-6;
  b.rayleigh_stiffness = 2e-6;  // zeta = 1.6 % at the first mode (2.6 kHz)
  CoupledRun run(b, dt, cp, /*track_energy=*/true);
  // oblique beads (friction acts) on a few lanes
  int k = 0;
  for (double y : {0.008, 0.02, 0.032})
    for (double z : {-0.01, 0.01}) {
      run.sim->add_particle({-kRadius - 2e-5 - 1e-4 * k, y, z}, {2.0, -0.5 + 0.2 * k, 0.3}, kRadius, 0);
      ++k;
    }
  run.solver->run_until(1.2e-3);
  const CouplingBalance bal = run.solver->balance();
  const dem::Vec3 r = bal.impulse_residual();
  const double J = bal.contact_impulse.norm();
  std::printf("contact impulse (%.6e, %.6e, %.6e) N s, clamp impulse (%.6e, %.6e, %.6e) N s, "
              "momentum change (%.6e, %.6e, %.6e) N s, residual %.3e relative\n",
              bal.contact_impulse.x(), bal.contact_impulse.y(), bal.contact_impulse.z(),
              bal.clamp_impulse.x(), bal.clamp_impulse.y(), bal.clamp_impulse.z(),
              (bal.momentum - bal.momentum_initial).x(), (bal.momentum - bal.momentum_initial).y(),
              (bal.momentum - bal.momentum_initial).z(), r.norm() / J);
  ASSERT_GT(J, 1e-5);  // every bead hit: 6 x 1.5 m v ~ 3e-3 N s
  EXPECT_LT(r.norm(), 1e-6 * J);
  // for the trapezoidal rule the scheme's momentum is int rho v (an independent quadrature)
  const dem::Vec3 p_quadrature = structure_momentum(*run.obstacle);
  EXPECT_LT((p_quadrature - bal.momentum).norm(), 1e-9 * bal.momentum.norm() + 1e-15);
  // the DEM side: sum of recorded impulses equals the time integral of Wall::force
  dem::Vec3 wall_impulse = dem::Vec3::Zero();
  for (const auto& f : run.force) wall_impulse += f * dt;
  EXPECT_LT((wall_impulse - bal.contact_impulse).norm(), 1e-12 * J);

  const double W = bal.structure_work;
  std::printf("energy: W_FE = %.6e J = E_kin %.6e + E_strain %.6e + D %.6e (residual %.2e); "
              "W_DEM = %.6e J (engine -Wall::work %.6e); staggering mismatch %.3e J (%.2f %%)\n",
              W, bal.kinetic, bal.strain, bal.damping, bal.structure_residual(), bal.dem_work,
              bal.engine_wall_work, bal.staggering_mismatch(),
              100 * bal.staggering_mismatch() / W);
  ASSERT_GT(W, 0);
  EXPECT_LT(std::abs(bal.structure_residual()), 1e-9 * W);
  EXPECT_NEAR(bal.dem_work, bal.engine_wall_work, 1e-9 * std::abs(bal.dem_work) + 1e-18);
  // the default scheme (trial step, quadratic load) at n = 4: measured +0.018 % (the linear
  // extrapolation's -0.22 % fails)
  EXPECT_LT(std::abs(bal.staggering_mismatch()), 0.001 * W);
}

TEST(Balances, ResultantAndMomentOfLoadsEqualContacts) {
  Block b;
  CouplingParams cp;
  cp.substeps = 3;
  CoupledRun run(b, 2e-6, cp);
  for (int k = 0; k < 5; ++k)
    run.sim->add_particle({-kRadius - 1e-5, 0.006 + 0.007 * k, -0.012 + 0.006 * k},
                          {1.5, 0.2, -0.1}, kRadius, 0);
  long checked = 0;
  for (int j = 0; j < 60; ++j) {
    run.solver->advance();
    const InterfaceImpulse& imp = run.solver->last_impulse();
    if (imp.points().empty()) continue;
    const double H = run.solver->interval();
    const dem::Vec3 about(0.01, 0.02, 0.0);
    const auto res = run.obstacle->load_resultant(dealii::Point<3>(about.x(), about.y(), about.z()));
    const dem::Vec3 F(res.force[0], res.force[1], res.force[2]);
    const dem::Vec3 M(res.moment[0], res.moment[1], res.moment[2]);
    const dem::Vec3 F_c = imp.impulse() / H;
    const dem::Vec3 M_c = (imp.moment_impulse() - about.cross(imp.impulse())) / H;
    EXPECT_LE((F - F_c).norm(), 1e-10 * F_c.norm());
    EXPECT_LE((M - M_c).norm(), 1e-10 * (M_c.norm() + 0.02 * F_c.norm()));
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

}  // namespace
