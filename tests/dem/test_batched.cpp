// The batched pair loop (scenes without sleeping or the energy ledger: the contact law over SIMD
// lanes) against the per-pair loop (taken when the ledger or sleeping is on): the same physics,
// so the same results up to rounding. Also on a rough base of fixed spheres, with beads of one
// material and of two (the batched loop reads one material's pair parameters once, and gathers
// them per contact otherwise), and with a row of the list longer than one batch (a big sphere in
// a shell of small ones). A pile is poured and settles (per-pair loop) into a
// dense bed creeping under a sideways gravity in an x-y periodic box (ghosts); from its
// checkpoint each loop continues, for both normal laws, with and without friction, on 1 and 2
// threads (2048 beads). After one step every bead's force and torque / r agree within 1e-9 of the
// largest force, and after 200 steps positions within 1e-9 r and velocities within 1e-6 of the
// fastest bead's speed. Measured: 1e-11 and 1e-13 r .. 1e-10 r; the two loops round differently
// (FMA contraction over SIMD lanes, the overlap r_i + r_j - |d| a difference of close numbers), and
// a dense granular bed amplifies such differences, so longer runs drift apart as two runs of one
// loop on 1 and 2 threads do. A law error (a wrong stiffness, branch or cap) shows at the first
// step at 1e-3 or more.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <random>
#include <string>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

constexpr int kSettle = 15000, kSteps = 200;
constexpr double kSpeed = 0.2;  // initial random velocities (m/s)

/// The beads' materials, of the paper's table: all grains (one material, whose pair is the table's
/// first); all of the obstacle material (one material, whose pair with itself is not the first);
/// grains and obstacle material alternating (grain-obstacle pairs are stiffer in shear, 18 deg).
enum class Mix { kGrains, kObstacle, kGrainsAndObstacle };

/// nx * nx * 8 beads poured onto a floor in an x-y periodic box, with a sideways gravity. Rough:
/// onto a layer of fixed spheres on the floor instead, 1.9 r apart (so that neighbours overlap:
/// pairs of two fixed spheres, which neither loop evaluates). per_pair: the run takes the
/// per-pair loop, through the energy ledger, or (rough: the ledger refuses fixed spheres) through
/// sleeping on with a speed no moving grain is slower than (none ever sleeps).
Simulation pour(NormalLawKind law, bool friction, bool per_pair, int nx, bool rough = false,
                Mix mix = Mix::kGrains) {
  const double half = nx * 0.0055 / 2;
  auto prm = basic_params(1e-9, Vec3(0.3, 0.1, -9.81), half);
  prm.normal_law = law;
  prm.track_energy = per_pair && !rough;
  if (per_pair && rough) {
    prm.sleep_speed = 1e-30;
    prm.sleep_steps = 1 << 30;
  }
  prm.periodic = {true, true, false};
  prm.domain_lo = Vec3(-half, -half, -0.001);
  prm.domain_hi = Vec3(half, half, 0.1);
  PairTable t = paper_pairs(friction);
  Simulation sim(prm, t, paper_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "floor");
  const int nb = rough ? int(2 * half / (1.9 * kRadius)) : 0;  // fixed spheres per row
  for (int j = 0; j < nb; ++j)
    for (int i = 0; i < nb; ++i)
      sim.add_fixed_particle(Vec3(-half + (i + 0.5) * 2 * half / nb,
                                  -half + (j + 0.5) * 2 * half / nb, kRadius), kRadius, 0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = 2.3 * kRadius, z0 = rough ? 2 * kRadius : 0.0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i)
        sim.add_particle(Vec3(-half + (i + 0.5) * 0.0055, -half + (j + 0.5) * 0.0055,
                              z0 + kRadius * 1.05 + k * h) +
                             0.05 * kRadius * Vec3(u(rng), u(rng), u(rng)),
                         kSpeed * Vec3(u(rng), u(rng), u(rng)), kRadius * (1 + 0.05 * u(rng)),
                         mix == Mix::kObstacle || (mix == Mix::kGrainsAndObstacle && (i + j + k) % 2)
                             ? 2
                             : 0);
  sim.set_dt(0.2 * sim.time_step_limit().dt_critical);
  return sim;
}

/// Pours the pile (per-pair loop), lets it settle into a dense bed creeping under the sideways
/// gravity, then continues it kSteps steps with each loop from the same checkpoint.
void expect_same_run(NormalLawKind law, bool friction, int threads, int nx = 8,
                     bool rough = false, Mix mix = Mix::kGrains) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const std::string path = ::testing::TempDir() + "batched_" + std::to_string(int(law)) +
                           std::to_string(friction) + std::to_string(threads) +
                           std::to_string(rough) + std::to_string(int(mix)) + ".ckpt";
  {
    Simulation s = pour(law, friction, true, nx, rough, mix);
    s.run(kSettle);
    s.save_checkpoint(path);
  }
  Simulation a = pour(law, friction, false, nx, rough, mix),
             b = pour(law, friction, true, nx, rough, mix);
  a.load_checkpoint(path);
  b.load_checkpoint(path);
  std::remove(path.c_str());
  // the same push along x for both: the settled bed may have jammed (over a rough base it then
  // creeps at under 1e-3 m/s, how fast depends on round-off in the settling), and the loops
  // would be compared on beads at rest
  for (Simulation* s : {&a, &b}) {
    ParticleStore& p = s->particles_mutable();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.motion[i] != kFixed) p.v[i].x() += 0.02;
    s->wake_all();
  }
  // one step: the loads from the same state
  a.step();
  b.step();
  double df = 0, fmax = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    const auto& pa = a.particles();
    const auto& pb = b.particles();
    df = std::max({df, (pa.f[i] - pb.f[i]).norm(), (pa.t[i] - pb.t[i]).norm() / pa.r[i]});
    fmax = std::max(fmax, pb.f[i].norm());
  }
  EXPECT_LT(df, 1e-9 * fmax);
  a.run(kSteps - 1);
  b.run(kSteps - 1);
  omp_set_num_threads(before);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  std::size_t touching = 0;
  double dx = 0, dv = 0, vmax = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    // storage order is the same (same list builds and sorts): compare index by index
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);
    dx = std::max(dx, (a.particles().x[i] - b.particles().x[i]).norm());
    dv = std::max({dv, (a.particles().v[i] - b.particles().v[i]).norm(),
                   a.particles().r[i] * (a.particles().w[i] - b.particles().w[i]).norm()});
    vmax = std::max(vmax, b.particles().v[i].norm());
  }
  a.update_contact_counts();
  for (std::size_t i = 0; i < a.particles().size(); ++i) touching += a.particles().contacts[i];
  EXPECT_GT(touching, 2 * a.particles().size());  // a dense bed: over one contact per bead
  EXPECT_GT(vmax, 1e-3);                          // and moving
  EXPECT_LT(dx, 1e-9 * kRadius);
  EXPECT_LT(dv, 1e-6 * vmax);
  std::printf("%zu contacts, fastest bead %.3g m/s; largest differences: loads %.2g of the "
              "largest, after %d steps %.2g r, %.2g of that speed\n",
              touching / 2, vmax, df / fmax, kSteps, dx / kRadius, dv / vmax);
}

}  // namespace

TEST(Batched, WaltonBraunCoulombMatchesThePairLoop) { expect_same_run(NormalLawKind::WaltonBraun, true, 1); }
TEST(Batched, WaltonBraunFrictionlessMatchesThePairLoop) { expect_same_run(NormalLawKind::WaltonBraun, false, 1); }
TEST(Batched, SpringDashpotCoulombMatchesThePairLoop) { expect_same_run(NormalLawKind::LinearSpringDashpot, true, 1); }
TEST(Batched, SpringDashpotFrictionlessMatchesThePairLoop) { expect_same_run(NormalLawKind::LinearSpringDashpot, false, 1); }
// 2048 beads: above the size at which the loops go parallel
TEST(Batched, TwoThreadsMatchThePairLoop) { expect_same_run(NormalLawKind::WaltonBraun, true, 2, 16); }
// on a rough base of fixed spheres (the reduced mass of a contact with one is the other's mass)
TEST(Batched, RoughBaseSpringDashpotMatchesThePairLoop) {
  expect_same_run(NormalLawKind::LinearSpringDashpot, true, 1, 8, true);
}
TEST(Batched, RoughBaseWaltonBraunMatchesThePairLoop) {
  expect_same_run(NormalLawKind::WaltonBraun, true, 1, 8, true);
}
TEST(Batched, RoughBaseTwoThreadsMatchThePairLoop) {
  expect_same_run(NormalLawKind::LinearSpringDashpot, true, 2, 16, true);
}
// the beads of one material other than the first (the batched loop reads that pair's parameters
// once), and of two (it gathers each contact's); the tests above: all of the first material
TEST(Batched, ObstacleMaterialWaltonBraunMatchesThePairLoop) {
  expect_same_run(NormalLawKind::WaltonBraun, true, 1, 8, false, Mix::kObstacle);
}
TEST(Batched, TwoMaterialsWaltonBraunMatchesThePairLoop) {
  expect_same_run(NormalLawKind::WaltonBraun, true, 1, 8, false, Mix::kGrainsAndObstacle);
}
TEST(Batched, TwoMaterialsSpringDashpotTwoThreadsMatchThePairLoop) {
  expect_same_run(NormalLawKind::LinearSpringDashpot, true, 2, 16, false,
                  Mix::kGrainsAndObstacle);
}

namespace {
/// A sphere of radius 15 r, particle 0, with a shell of 600 beads of radius r around it, each
/// overlapping it by 0.005 r and moving in on it: the big sphere's row of the list (the list is
/// not re-sorted, so its row holds every pair with it) is longer than one batch of the batched
/// loop (512 entries) and goes over two, with contacts in both.
Simulation big_sphere(bool per_pair) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  prm.normal_law = NormalLawKind::LinearSpringDashpot;
  prm.track_energy = per_pair;
  prm.sort_every = 0;
  Simulation sim(prm, paper_pairs(true), paper_materials());
  const double R = 15 * kRadius, rho = R + 0.995 * kRadius;
  sim.add_particle(Vec3::Zero(), Vec3::Zero(), R, 0);
  constexpr int kShell = 600;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < kShell; ++k) {  // a Fibonacci lattice: about 2.3 r apart
    const double z = 1 - (k + 0.5) * 2.0 / kShell, s = std::sqrt(1 - z * z);
    const double phi = k * M_PI * (3 - std::sqrt(5.0));
    const Vec3 n(s * std::cos(phi), s * std::sin(phi), z);
    sim.add_particle(rho * n, -0.3 * n + 0.05 * Vec3(u(rng), u(rng), u(rng)), kRadius, 0);
  }
  sim.set_dt(0.2 * sim.time_step_limit().dt_critical);
  return sim;
}
}  // namespace

TEST(Batched, RowLongerThanABatchMatchesThePairLoop) {
  Simulation a = big_sphere(false), b = big_sphere(true);
  a.step();
  b.step();
  a.update_contact_counts();
  const int touching = a.particles().contacts[0];
  EXPECT_GT(touching, 512);  // the contacts of the second batch too
  const std::size_t row = a.pair_list().start[1] - a.pair_list().start[0];
  ASSERT_EQ(a.particles().r[0], 15 * kRadius);  // storage order as added (no sort)
  EXPECT_GT(row, 512u);                         // the big sphere's row: over one batch
  double df = 0, fmax = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    df = std::max({df, (a.particles().f[i] - b.particles().f[i]).norm(),
                   (a.particles().t[i] - b.particles().t[i]).norm() / a.particles().r[i]});
    fmax = std::max(fmax, b.particles().f[i].norm());
  }
  a.run(300);
  b.run(300);
  double dx = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    dx = std::max(dx, (a.particles().x[i] - b.particles().x[i]).norm());
  EXPECT_GT(fmax, 0);
  EXPECT_LT(df, 1e-9 * fmax);
  EXPECT_LT(dx, 1e-9 * kRadius);
  std::printf("row of the big sphere %zu entries, %d contacts on it at the first step; largest differences: loads "
              "%.2g of the largest, after 301 steps %.2g r\n",
              row, touching, df / fmax,
              dx / kRadius);
}
