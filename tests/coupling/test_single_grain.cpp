// A single bead hitting a clamped elastic block, coupled through coupling::CoupledSolver.
//
// Contact and structure act as springs in series: with the block's static stiffness k_s at the
// impact point (FE, static solve), 1/k_eff = 1/k_n + 1/k_s on both Walton-Braun branches, so for a
// block much lighter and faster than the contact (quasi-static) the rebound has
//   e = sqrt(k1_eff / k2_eff),   T = pi/2 (sqrt(m/k1_eff) + sqrt(m/k2_eff))
// (coupling::series_contact). A very stiff block gives the rigid-wall values e_n = 0.5 and
// T = pi/2 sqrt(m/k1) (1 + e_n) of the grain-obstacle law.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

// The impact point: off the face centre (a mesh vertex of the interface surface), see the report
// (1.4 mm from the face centre node, farther than the contact footprint sqrt(2 r delta) ~ 0.2 mm)
constexpr double kOffY = 1.2e-3, kOffZ = 0.7e-3;

struct Impact {
  double restitution = 0, duration = 0;
};

// One bead at the upstream face centre of a 1 cm cube, normal impact at v0.
Impact impact(const Block& b, double dt, int substeps, WallMotion motion, double v0 = 1.0) {
  CouplingParams cp;
  cp.substeps = substeps;
  cp.motion = motion;
  CoupledRun run(b, dt, cp);
  run.sim->add_particle({-kRadius - 1e-5, b.height / 2 + kOffY, kOffZ}, {v0, 0, 0}, kRadius, 0);
  // until well after the contact (the rigid one lasts 1.9e-4 s, the softest here about 3e-4 s)
  run.solver->run_until(1e-5 / v0 + 8e-4);
  Impact r;
  long in_contact = 0;  // steps with a non-zero force (a Walton-Braun contact unloads to zero
                        // force at the plastic overlap delta_0 > 0, before it opens)
  for (const auto& f : run.force) in_contact += f.squaredNorm() > 0;
  r.duration = in_contact * dt;
  r.restitution = -run.sim->particles().v[0].x() / v0;
  return r;
}

TEST(SingleGrain, StiffBlockGivesRigidWallRestitutionAndDuration) {
  Block b;
  b.thickness = b.height = b.width = 0.01;
  b.E = 210e9;  // steel: k_s ~ 7e8 N/m, 2.6e4 k_n
  b.rho = 7850;
  const double dt = 5e-7;
  const structure::Parameters prm = block_params(b);
  const double ks = point_stiffness(prm, {0, b.height / 2 + kOffY, kOffZ}, {1, 0, 0});
  const double m = dem::testing::sphere_mass();
  const SeriesContact rigid = series_contact(25000, 0.5, m, INFINITY);
  const SeriesContact series = series_contact(25000, 0.5, m, ks);
  for (WallMotion motion : {WallMotion::synchronous, WallMotion::lagged}) {
    const Impact r = impact(b, dt, 1, motion);
    std::printf("stiff block, %s: k_s = %.4e N/m (%.0f k_n); e = %.5f (rigid 0.5, series %.5f), "
                "T = %.4e s (rigid %.4e, series %.4e)\n",
                wall_motion_name(motion), ks, ks / 25000, r.restitution, series.restitution,
                r.duration, rigid.duration, series.duration);
    EXPECT_NEAR(r.restitution, 0.5, 0.5 * 5e-3) << wall_motion_name(motion);
    EXPECT_NEAR(r.duration, rigid.duration, rigid.duration * 5e-3 + dt) << wall_motion_name(motion);
  }
}

TEST(SingleGrain, ModerateStiffnessApproachesSeriesSprings) {
  // E is set so that k_s = k_n at the impact point: the series model then predicts e = 0.791 and
  // T = 1.69 times the rigid duration. The model assumes a massless structure; a real block rings
  // at its own frequencies during the contact, the overlap oscillates and Walton-Braun's
  // delta_max ratchets up with the oscillation peaks (more loss: lower e), so the FE result
  // departs from the series values by a few per cent (measured, see the docs). Light blocks need a
  // small H (interface frequency sqrt(k_n / m_node) ~ 1e6 rad/s here).
  Block b;
  b.thickness = b.height = b.width = 0.01;
  b.E = 1e9;
  const double ks_ref = point_stiffness(block_params(b), {0, b.height / 2 + kOffY, kOffZ}, {1, 0, 0});
  b.E *= 25000 / ks_ref;
  const double ks = point_stiffness(block_params(b), {0, b.height / 2 + kOffY, kOffZ}, {1, 0, 0});
  EXPECT_NEAR(ks, 25000, 1e-6 * 25000);
  const double m = dem::testing::sphere_mass();
  const SeriesContact series = series_contact(25000, 0.5, m, ks);
  const SeriesContact rigid = series_contact(25000, 0.5, m, INFINITY);
  const double dt = 1e-7;
  const double rho = 1.0;
  b.rho = rho;  // block mass 1e-6 kg against the bead's 1.6e-4 kg
  for (WallMotion motion : {WallMotion::synchronous, WallMotion::predicted}) {
    const Impact r = impact(b, dt, 1, motion);
    const double err_e = std::abs(r.restitution / series.restitution - 1);
    const double err_T = std::abs(r.duration / series.duration - 1);
    std::printf("k_s = k_n block (E = %.4e Pa, rho = %.2g kg/m^3, %s, dt = H = %.0e s):"
                " e = %.5f (series %.5f, %.2f %%; rigid 0.5), T = %.4e s (series %.4e, %.2f %%; "
                "rigid %.4e)\n",
                b.E, rho, wall_motion_name(motion), dt, r.restitution, series.restitution, 100 * err_e, r.duration,
                series.duration, 100 * err_T, rigid.duration);
    // measured: e 6.3 % below the series value (the ringing loss above), T 1.3 % below
    const char* name = wall_motion_name(motion);
    EXPECT_GT(r.restitution, 0.5 + 0.75 * (series.restitution - 0.5)) << name;
    EXPECT_LT(r.restitution, series.restitution) << name;
    EXPECT_LT(err_e, 0.08) << name;
    EXPECT_LT(err_T, 0.03) << name;
    EXPECT_GT(r.duration, rigid.duration + 0.9 * (series.duration - rigid.duration)) << name;
  }
}

}  // namespace
