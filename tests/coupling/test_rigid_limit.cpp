// Rigid limit: a stream of 25 beads (one per lane on a 5 x 5 grid at 7.5 mm pitch over the
// upstream face of the 4 x 4 cm, 5 mm plate, 2 m/s, arrivals 25 us apart so that up to ~8
// contacts overlap; lanes aim at the middle of the interface triangles' quads, farther than the
// contact footprint from every mesh vertex, see the report on dem's vertex contacts) against the elastic plate at increasing E, with the structure's static stiffness at
// the face centre k_s from 0.1 to 1000 times the contact stiffness k_n = 25 000 N/m. The mean
// contact force (summed grain-obstacle contact forces, not the clamp reaction) and the force
// history converge to those of the same scene with a rigid obstacle: the same surface as a static
// mesh wall, and a dem::Box.
#include <gtest/gtest.h>

#include <cstdio>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

constexpr double kDt = 2e-6;

double add_beads(dem::Simulation& sim, const Block& b) {
  return add_stream(sim, lanes(5, b.height / 2 - 1.25e-3 + 0.3e-3, 0.0075), lanes(5, 1.25e-3, 0.0075), 2.0, 5e-5, 1e-5);
}

TEST(RigidLimit, ForceConvergesToRigidObstacle) {
  Block b;
  const double T = 1.0e-3;  // last arrival 0.6 ms + contact 0.19 ms + margin
  const long steps = long(T / kDt + 0.5);

  RigidRun mesh(b, kDt, false), box(b, kDt, true);
  add_beads(*mesh.sim, b);
  add_beads(*box.sim, b);
  mesh.run(steps);
  box.run(steps);
  const double F_rigid = mean_x(mesh.force);
  EXPECT_NEAR(mean_x(box.force), F_rigid, 1e-9 * F_rigid);  // mesh wall = analytic box
  EXPECT_LT(history_difference(box.force, mesh.force), 1e-9);
  const double m = dem::testing::sphere_mass();
  // 25 rigid impacts: impulse 25 (1 + e) m v
  EXPECT_NEAR(F_rigid * steps * kDt, 25 * 1.5 * m * 2.0, 25 * 1.5 * m * 2.0 * 5e-3);

  const double ks_al = point_stiffness(block_params(b), {0, b.height / 2, 0}, {1, 0, 0});
  std::printf("aluminium plate: k_s = %.4e N/m at the face centre (%.3f k_n); rigid mean "
              "force %.5e N over %.3e s\n", ks_al, ks_al / 25000, F_rigid, steps * kDt);
  std::printf("%10s %12s %14s %12s %12s %12s\n", "k_s/k_n", "E (Pa)", "mean F (N)", "rel diff",
              "history L2", "peak ratio");
  double last_mean = 1e30, last_hist = 1e30;
  double peak_rigid = 0;
  for (const auto& f : mesh.force) peak_rigid = std::max(peak_rigid, f.x());
  for (double ratio : {0.1, 1.0, 10.0, 100.0, 1000.0}) {
    Block e = b;
    e.E = b.E * ratio * 25000 / ks_al;
    CouplingParams cp;
    cp.substeps = 1;
    CoupledRun run(e, kDt, cp);
    add_beads(*run.sim, e);
    run.solver->run_until(steps * kDt);
    ASSERT_EQ(long(run.force.size()), steps);
    const double F = mean_x(run.force);
    const double rel = std::abs(F - F_rigid) / F_rigid;
    const double hist = history_difference(run.force, mesh.force);
    double peak = 0;
    for (const auto& f : run.force) peak = std::max(peak, f.x());
    std::printf("%10.1f %12.4e %14.6e %12.3e %12.3e %12.4f\n", ratio, e.E, F, rel, hist,
                peak / peak_rigid);
    EXPECT_LE(rel, last_mean * 1.05 + 1e-4);
    EXPECT_LE(hist, last_hist * 1.05);
    last_mean = rel;
    last_hist = hist;
    if (ratio == 1000.0) {
      EXPECT_LT(rel, 0.02);
      EXPECT_LT(hist, 0.02);
    }
  }
}

}  // namespace
