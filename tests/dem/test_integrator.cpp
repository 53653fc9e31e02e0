// Simulation::run(k) against k calls of step(). run() does the second half kick of a step and the
// first half kick and drift of the next in one pass over the particles (dem/src/simulation.cpp,
// kick_pass), or in the pair loop, each particle as soon as its loads are complete (pair_batched.h,
// pair_forces_batched): the same floating-point operations in the same order as step()'s two
// passes, so the state must be bitwise the same (positions, velocities, angular velocities,
// forces, torques, contact histories, the energy ledger), not merely close. Scenes: a frictional
// pile poured into an x-y periodic box with a floor (rebuilds, ghosts, wall contacts), with and
// without the energy ledger, with fixed spheres (the masked kick), on 1 and 2 threads, and a
// larger pile on 2 and 3 threads (the pair loop's deferred kicks); and free flight under
// gravity, where velocity Verlet is exact: z(t) = z0 + v0 t - g t^2 / 2 to rounding.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <random>
#include <vector>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

Simulation pile(bool ledger, bool fixed, int side = 6, int layers = 6) {
  const double half = side * 0.0055 / 2;
  auto prm = basic_params(1e-9, Vec3(0.3, 0.1, -9.81), half);
  prm.track_energy = ledger;
  prm.periodic = {true, true, false};
  prm.domain_lo = Vec3(-half, -half, -0.001);
  prm.domain_hi = Vec3(half, half, 0.1);
  Simulation sim(prm, paper_pairs(true), paper_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "floor");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i)
        sim.add_particle(Vec3(-half + (i + 0.5) * 0.0055, -half + (j + 0.5) * 0.0055,
                              kRadius * (fixed ? 3.3 : 1.05) + k * 2.3 * kRadius) +
                             0.05 * kRadius * Vec3(u(rng), u(rng), u(rng)),
                         0.3 * Vec3(u(rng), u(rng), u(rng)), kRadius * (1 + 0.05 * u(rng)), 0);
  if (fixed)
    for (int i = 0; i < 3; ++i)
      sim.add_fixed_particle(Vec3(-half + (2 * i + 1) * 0.0055, 0.0, kRadius), kRadius, 0);  // on the floor
  sim.set_dt(0.2 * sim.time_step_limit().dt_critical);
  return sim;
}

template <class A>
bool same_bits(const A& a, const A& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(typename A::value_type)) == 0;
}

void expect_run_is_steps(bool ledger, bool fixed, int threads, bool large = false) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  // large: 2 352 beads, enough for the loops to use the threads (detail::kParallelMin)
  Simulation a = large ? pile(ledger, fixed, 14, 12) : pile(ledger, fixed);
  Simulation b = large ? pile(ledger, fixed, 14, 12) : pile(ledger, fixed);
  // several run() calls of different lengths, so that runs start and end at arbitrary steps
  const std::vector<long> legs = large ? std::vector<long>{1, 7, 1500, 1, 993}
                                       : std::vector<long>{1, 7, 4000, 1, 9993};
  for (long k : legs) {  // small: 0.1 s, the pile lands and settles
    a.run(k);
    for (long s = 0; s < k; ++s) b.step();
  }
  omp_set_num_threads(before);
  ASSERT_EQ(a.step_count(), b.step_count());
  EXPECT_GT(a.list_builds(), 3);  // the runs crossed rebuilds
  const auto &pa = a.particles(), &pb = b.particles();
  EXPECT_TRUE(same_bits(pa.x, pb.x));
  EXPECT_TRUE(same_bits(pa.v, pb.v));
  EXPECT_TRUE(same_bits(pa.w, pb.w));
  EXPECT_TRUE(same_bits(pa.f, pb.f));
  EXPECT_TRUE(same_bits(pa.t, pb.t));
  const auto sta = a.pair_list().states(), stb = b.pair_list().states();
  ASSERT_EQ(sta.size(), stb.size());
  std::size_t active = 0;
  for (std::size_t q = 0; q < sta.size(); ++q) {
    const auto &sa = sta[q], &sb = stb[q];
    EXPECT_EQ(std::memcmp(&sa.ft, &sb.ft, sizeof sa.ft), 0) << q;
    EXPECT_EQ(sa.signed_delta_max, sb.signed_delta_max) << q;
    active += sa.active();
  }
  EXPECT_GT(active, 200u);  // a bed in contact, not a gas
  EXPECT_EQ(a.energy().kinetic_translation, b.energy().kinetic_translation);
  EXPECT_EQ(a.energy().dissipated_friction, b.energy().dissipated_friction);
  EXPECT_EQ(a.energy().gravity, b.energy().gravity);
}

TEST(RunFusedKicks, BitwiseAsStepCalls) { expect_run_is_steps(false, false, 1); }
TEST(RunFusedKicks, BitwiseWithLedger) { expect_run_is_steps(true, false, 1); }
TEST(RunFusedKicks, BitwiseWithFixedSpheres) { expect_run_is_steps(false, true, 1); }
TEST(RunFusedKicks, BitwiseOnTwoThreads) { expect_run_is_steps(false, false, 2); }
// run() kicks in the pair loop; on several threads the particles that other threads' rows read
// are kicked after the barrier (kick_plan.h, KickPlan)
TEST(RunFusedKicks, BitwiseOnTwoThreadsLarge) { expect_run_is_steps(false, false, 2, true); }
TEST(RunFusedKicks, BitwiseOnThreeThreadsLarge) { expect_run_is_steps(false, false, 3, true); }

TEST(RunFusedKicks, FreeFlightIsExact) {
  // velocity Verlet integrates a constant acceleration exactly
  const double g = 9.81, dt = 1e-5;
  auto prm = basic_params(dt, Vec3(0, 0, -g), 50.0);
  Simulation sim(prm, single_pair(1e3, 0.5, 0, 0), single_material());
  const Vec3 v0(0.5, -0.2, 3.0);
  sim.add_particle(Vec3(0.1, 0.2, 0.3), v0, 0.001, 0);
  const long n = 200000;
  sim.run(n);  // 2 s
  const double t = n * dt;
  const auto& p = sim.particles();
  // what rounding allows: n additions of at most half an ulp of the result each
  const double tol_t = n * 0.5 * 2.2e-16 * t, tol_v = n * 0.5 * 2.2e-16 * 20, tol_x = tol_v * t;
  EXPECT_NEAR(sim.time(), t, tol_t);
  EXPECT_NEAR(p.x[0].z(), 0.3 + v0.z() * t - 0.5 * g * t * t, tol_x);
  EXPECT_NEAR(p.x[0].x(), 0.1 + v0.x() * t, tol_x);
  EXPECT_NEAR(p.v[0].z(), v0.z() - g * t, tol_v);
  EXPECT_EQ(p.v[0].x(), v0.x());
}

}  // namespace
