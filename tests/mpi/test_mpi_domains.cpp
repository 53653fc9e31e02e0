// The engine over several MPI ranks (dem/domain.h, dem/mpi/slab_domain.h, rcb_domain.h), run
// with 2 ranks by the test suite (the RCB tests with 4). Every rank also runs the same scene alone (no domain) and compares: the
// distributed run evaluates every pair with the partner's exact state, so it differs from one
// process only by the order in which a particle's contact forces are summed (rounding), and
// the two stay within a few 1e-12 m over the first thousand steps; a missing halo pair, a
// history lost in migration or a stale halo state shows as differences many orders larger.
// Checked: a periodic chute (slabs across the periodic seam, a rough base of fixed spheres whose
// halo copies must stay infinitely heavy), a closed box (slabs of a non-periodic axis, walls on
// both ranks), histories that travelled with their particles, the impulse audit summed over the
// ranks, insertion on every rank alike with outflow, and the refusals.
#include <gtest/gtest.h>
#include <mpi.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "../dem/test_util.h"
#include "dem/mpi/slab_domain.h"
#include "mpi_test_util.h"
#ifdef AVAL_WITH_ZOLTAN
#include "dem/mpi/rcb_domain.h"
#endif

using namespace dem;
using namespace dem::testing;

namespace {

using mpi_test::max_all;
using mpi_test::sum_all;
using mpi_test::world_rank;


/// A periodic chute at 30 deg (x along the slope, periodic in x and y): a block of 16 x 4 x 5
/// beads stacked on a base of fixed spheres, released at 0.3 m/s down the slope, collapses into
/// a dense flow whose contacts last while they cross the slabs' boundaries and the seam.
Simulation make_chute() {
  const double d = 2 * kRadius * 1.0001;
  SimulationParams prm;
  prm.domain_lo = Vec3(0, 0, -0.005);
  prm.domain_hi = Vec3(16 * d, 4 * d, 0.1);
  prm.periodic = {true, true, false};
  prm.skin = 0.02 * kRadius;  // lists rebuilt (and particles migrated) every few dozen steps
  const double a = 30 * M_PI / 180;
  prm.gravity = Vec3(9.81 * std::sin(a), 0, -9.81 * std::cos(a));
  Simulation sim(prm, paper_pairs(true), paper_materials());
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 4; ++j) sim.add_fixed_particle(Vec3((i + 0.5) * d, (j + 0.5) * d, 0), kRadius, 1);
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 1; k <= 5; ++k) {
        const double jit = 2e-5 * ((i * 7 + j * 3 + k * 5) % 11 - 5);
        sim.add_particle(Vec3((i + 0.9) * d + jit, (j + 0.5) * d - jit, k * d),
                         Vec3(0.3, 0.01 * (j - 1.5), 0), kRadius, 0);
      }
  sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
  return sim;
}

/// A closed box (planes all round, x not periodic), a stack of beads across the slabs'
/// boundary at x = 0, resting on the floor, sliding at 0.2 m/s along x as it collapses.
Simulation make_box(double x0 = -0.0003) {
  auto prm = basic_params(1e-6, Vec3(0, 0, -9.81), 0.05);
  prm.skin = 0.02 * kRadius;
  Simulation sim(prm, paper_pairs(true), paper_materials());
  auto plane = [&](Vec3 p, Vec3 n, const char* name) {
    Plane w;
    w.point = p;
    w.normal = n;
    sim.walls().add(w, 1, name);
  };
  plane(Vec3(0, 0, 0), Vec3(0, 0, 1), "floor");
  plane(Vec3(-0.04, 0, 0), Vec3(1, 0, 0), "left");
  plane(Vec3(0.04, 0, 0), Vec3(-1, 0, 0), "right");
  plane(Vec3(0, -0.009, 0), Vec3(0, 1, 0), "front");
  plane(Vec3(0, 0.009, 0), Vec3(0, -1, 0), "back");
  const double s = 2 * kRadius;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 8; ++k) {
        const double jit = 1e-5 * ((i * 5 + j * 7 + k * 3) % 9 - 4);
        sim.add_particle(Vec3(x0 + (i - 2) * s + jit, -0.0052 + j * s, kRadius + k * s),
                         Vec3(0.2, 0, 0), kRadius, 0);
      }
  sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
  return sim;
}

/// Equal slabs for good (no balance: the tests' decompositions must not depend on timings; the
/// balance has a test of its own).
std::shared_ptr<mpi::SlabDomain> attach_slabs(Simulation& sim, int axis = 0) {
  mpi::SlabDomain::Balance fixed;
  fixed.threshold = 0;
  auto d = mpi::make_slabs(MPI_COMM_WORLD, sim.params(), axis, fixed);
  sim.set_domain(d);
  return d;
}

/// Differences between this rank's owned particles and the same ids of the run alone (minimum
/// image along periodic axes), over all ranks.
struct StateDiff {
  double x = 0, v = 0, w = 0;
  double missing = 0;  ///< owned ids the run alone does not have
};
StateDiff compare_states(const Simulation& alone, const Simulation& dist) {
  std::unordered_map<ParticleId, std::size_t> at;
  const ParticleStore& a = alone.particles();
  for (std::size_t i = 0; i < a.size(); ++i) at[a.id[i]] = i;
  const ParticleStore& p = dist.particles();
  const SimulationParams& prm = dist.params();
  StateDiff d;
  for (std::size_t i = 0; i < dist.owned_count(); ++i) {
    auto it = at.find(p.id[i]);
    if (it == at.end()) {
      ++d.missing;
      continue;
    }
    Vec3 dx = p.x[i] - a.x[it->second];
    for (int k = 0; k < 3; ++k)
      if (prm.periodic[k]) {
        const double L = prm.domain_hi[k] - prm.domain_lo[k];
        dx[k] -= L * std::round(dx[k] / L);
      }
    d.x = std::max(d.x, dx.norm());
    d.v = std::max(d.v, (p.v[i] - a.v[it->second]).norm());
    d.w = std::max(d.w, (p.w[i] - a.w[it->second]).norm());
  }
  d.x = max_all(d.x);
  d.v = max_all(d.v);
  d.w = max_all(d.w);
  d.missing = sum_all(d.missing);
  return d;
}

/// The pair histories by (smaller id, larger id), spring force on the smaller id.
std::map<std::pair<ParticleId, ParticleId>, ContactState> histories(const Simulation& sim) {
  std::map<std::pair<ParticleId, ParticleId>, ContactState> out;
  const ParticleStore& p = sim.particles();
  const PairList& l = sim.pair_list();
  const GhostLayer& g = sim.ghosts();
  const std::vector<ContactState> st = l.states();
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < l.rows(); ++i)
    for (std::size_t q = l.start[i]; q < l.start[i + 1]; ++q) {
      if (!l.has_history(q)) continue;
      const std::size_t k = l.partner(q);
      const ParticleId a = p.id[i], b = p.id[k < n ? k : g.owner[k - n]];
      ContactState h = st[q];
      if (b < a) h.ft = -h.ft;
      out[{std::min(a, b), std::max(a, b)}] = h;
    }
  return out;
}

/// Every history with an owned particle of this rank against the run alone: the largest
/// difference of the tangential springs (N), the largest spring, and the histories missing on
/// either side (summed over ranks).
struct HistoryDiff {
  double ft = 0, ft_max = 0, delta = 0, missing = 0, extra = 0, compared = 0;
};
HistoryDiff compare_histories(const Simulation& alone, const Simulation& dist) {
  const auto ha = histories(alone), hd = histories(dist);
  std::unordered_set<ParticleId> owned;
  for (std::size_t i = 0; i < dist.owned_count(); ++i) owned.insert(dist.particles().id[i]);
  HistoryDiff d;
  for (const auto& [key, h] : hd) {
    auto it = ha.find(key);
    if (it == ha.end()) {
      ++d.extra;
      continue;
    }
    ++d.compared;
    d.ft = std::max(d.ft, (h.ft - it->second.ft).norm());
    d.ft_max = std::max(d.ft_max, it->second.ft.norm());
    d.delta = std::max(d.delta, std::abs(h.signed_delta_max - it->second.signed_delta_max));
  }
  for (const auto& [key, h] : ha)
    if ((owned.count(key.first) || owned.count(key.second)) && !hd.count(key)) ++d.missing;
  d.ft = max_all(d.ft);
  d.ft_max = max_all(d.ft_max);
  d.delta = max_all(d.delta);
  d.missing = sum_all(d.missing);
  d.extra = sum_all(d.extra);
  d.compared = sum_all(d.compared);
  return d;
}

double wall_force_difference(const Simulation& alone, const Simulation& dist, double& scale) {
  double diff = 0;
  scale = 0;
  for (std::size_t w = 0; w < alone.walls().size(); ++w) {
    const Vec3 total = sum_all(dist.walls().walls[w].force);
    diff = std::max(diff, (total - alone.walls().walls[w].force).norm());
    scale = std::max(scale, alone.walls().walls[w].force.norm());
  }
  return diff;
}

/// Differences of `other` from `alone`: states, histories, wall loads (summed over ranks).
struct Diff {
  StateDiff state;
  HistoryDiff hist;
  double wall = 0, wall_scale = 0;
};
Diff differences(const Simulation& alone, const Simulation& other) {
  Diff d;
  d.state = compare_states(alone, other);
  d.hist = compare_histories(alone, other);
  d.wall = wall_force_difference(alone, other, d.wall_scale);
  return d;
}

/// Runs the scene on the ranks (dist), alone, and alone with every bead nudged by a rounding-sized
/// step (1e-17 m, 1e-16 m/s: the twin),
/// in chunks of 100 steps. The flow is chaotic: a difference of rounding grows by orders of
/// magnitude in a few thousand steps, as the twin's shows. So at every chunk while the twin
/// stays within kHorizon of the run alone (far inside the linear growth of a difference), the
/// ranks' run must be about as close to it as the twin (within kFactor x the twin's difference,
/// and a floor of rounding: the two differences start unlike and grow alike) in positions, velocities,
/// spins, springs, overlaps and wall loads, and hold exactly the same contacts.
constexpr double kHorizon = 1e-10;  // m
constexpr double kFactor = 30;

template <class D>
std::shared_ptr<D> run_and_compare(const std::function<Simulation()>& make, long max_steps,
                                   double min_contacts,
                                   const std::function<std::shared_ptr<D>(Simulation&)>& attach) {
  Simulation alone = make(), twin = make(), dist = make();
  auto domain = attach(dist);
  ParticleStore& tp = twin.particles_mutable();
  for (std::size_t i = 0; i < tp.size(); ++i) {  // a rounding-sized nudge everywhere
    const double sgn = double(int(i * 7919 % 3) - 1);
    tp.x[i][0] += 1e-17 * sgn;
    tp.v[i][0] += 1e-16 * sgn;
  }
  alone.setup();
  twin.setup();
  dist.setup();
  long checked = 0, steps = 0;
  Diff last, last_twin;
  for (; steps < max_steps; steps += 100) {
    alone.run(100);
    twin.run(100);
    dist.run(100);
    const Diff t = differences(alone, twin), d = differences(alone, dist);
    if (t.state.x > kHorizon) break;
    ++checked;
    last = d;
    last_twin = t;
    const double n = sum_all(double(dist.owned_count()));
    EXPECT_EQ(n, double(alone.particles().size())) << "every particle owned by exactly one rank";
    EXPECT_EQ(d.state.missing, 0);
    EXPECT_LE(d.state.x, kFactor * t.state.x + 1e-15) << "positions (m) at step " << steps + 100;
    EXPECT_LE(d.state.v, kFactor * t.state.v + 1e-13) << "velocities (m/s) at step " << steps + 100;
    EXPECT_LE(d.state.w, kFactor * t.state.w + 1e-10) << "spins (rad/s) at step " << steps + 100;
    EXPECT_EQ(d.hist.missing, 0) << "histories of the run alone that the ranks lack";
    EXPECT_EQ(d.hist.extra, 0) << "histories the ranks have and the run alone does not";
    EXPECT_LE(d.hist.ft, kFactor * t.hist.ft + 1e-12 * d.hist.ft_max) << "springs (N) at step " << steps + 100;
    EXPECT_LE(d.hist.delta, kFactor * t.hist.delta + 1e-18) << "largest overlaps (m)";
    EXPECT_LE(d.wall, kFactor * t.wall + 1e-12 * d.wall_scale) << "wall loads (N)";
    // (every rank judges the same global figures: all stop here alike)
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GE(checked, 8) << "the twin left kHorizon after " << steps << " steps";
  EXPECT_GT(last.hist.compared, min_contacts) << "contacts compared at the last check";
  if (world_rank() == 0)
    std::printf("  %ld steps checked: ranks |dx| %.1e m (twin %.1e), |dv| %.1e m/s (%.1e), "
                "|dft| %.1e N (%.1e; largest spring %.1e N, %g contacts), wall loads %.1e N "
                "(%.1e, of %.1e)\n",
                checked * 100, last.state.x, last_twin.state.x, last.state.v, last_twin.state.v,
                last.hist.ft, last_twin.hist.ft, last.hist.ft_max, last.hist.compared, last.wall,
                last_twin.wall, last.wall_scale);
  return domain;
}

/// The same with equal slabs along x.
std::shared_ptr<mpi::SlabDomain> run_and_compare(const std::function<Simulation()>& make,
                                                 long max_steps, double min_contacts) {
  return run_and_compare<mpi::SlabDomain>(make, max_steps, min_contacts,
                                          [](Simulation& s) { return attach_slabs(s, 0); });
}

}  // namespace

TEST(MpiSlab, PeriodicChuteMatchesOneProcess) {
  auto slabs = run_and_compare(make_chute, 20000, 150);
  ASSERT_EQ(slabs->size(), 2) << "run with 2 ranks";
  // particles crossed the boundaries (the seam too), carrying their histories
  EXPECT_GT(sum_all(double(slabs->migrated())), 10);
  EXPECT_GT(sum_all(double(slabs->migrated_histories())), 20);
  EXPECT_GT(sum_all(double(slabs->halo_count())), 50);
}

TEST(MpiSlab, ClosedBoxMatchesOneProcess) {
  auto slabs = run_and_compare([] { return make_box(); }, 20000, 80);
  EXPECT_GT(sum_all(double(slabs->migrated())), 5);
  EXPECT_GT(sum_all(double(slabs->migrated_histories())), 5);
}

TEST(MpiSlab, BalanceMovesTheBoundToTheParticles) {
  // every bead starts in rank 0's half: the bound moves into the beads, and the run still
  // matches the run alone. The balance by particle count (the same arithmetic as by compute
  // time, with each rank's particles as its cost): a decomposition from the state alone, so
  // that the test does not depend on the machine's load (by time, a rank descheduled for a
  // while looks slow and is given fewer particles)
  auto make = [] { return make_box(-0.02); };
  Simulation alone = make(), dist = make();
  mpi::SlabDomain::Balance b;
  b.every = 5;
  b.cost = mpi::SlabDomain::Balance::Cost::Particles;
  auto slabs = mpi::make_slabs(MPI_COMM_WORLD, dist.params(), 0, b);
  dist.set_domain(slabs);
  alone.setup();
  dist.setup();
  EXPECT_EQ(sum_all(double(world_rank() == 1 ? dist.owned_count() : 0)), 0) << "rank 1 starts empty";
  // 1 000 steps (some 50 list builds, 10 looks): far inside the scene's chaotic horizon, whatever
  // decompositions the timings chose on the way
  for (int k = 0; k < 10; ++k) {
    alone.run(100);
    dist.run(100);
  }
  EXPECT_GE(slabs->rebalances(), 1);
  EXPECT_LT(slabs->bounds()[1], -0.005) << "the inner bound moved into the particles";
  const double n = double(alone.particles().size());
  EXPECT_LT(max_all(double(dist.owned_count())), 0.6 * n) << "the ranks hold about half each";
  const Diff d = differences(alone, dist);
  EXPECT_EQ(d.state.missing, 0);
  EXPECT_EQ(sum_all(double(dist.owned_count())), n);
  EXPECT_EQ(d.hist.missing, 0);
  EXPECT_EQ(d.hist.extra, 0);
  EXPECT_LT(d.state.x, 1e-10) << "positions (m) after 1000 steps";
  EXPECT_LT(d.hist.ft, 1e-6 * d.hist.ft_max) << "springs (N)";
}

TEST(MpiSlab, CheckpointOfTwoRanksResumesOnOneProcessAndOnTwo) {
  // the ranks write one file at step 1000; it resumes on one process and on two ranks, and one
  // process's file resumes on two ranks: each resumed run stays within rounding of the run that
  // went on (300 steps, far inside the twin's 1e-9 m horizon of this scene), with the same
  // contacts, and the impulse audit still closes over the ranks
  int pid = int(::getpid());
  MPI_Bcast(&pid, 1, MPI_INT, 0, MPI_COMM_WORLD);  // one file name for all ranks
  const std::string path = "mpi_slab_test_" + std::to_string(pid) + ".ckpt";
  Simulation dist = make_box(), alone = make_box();
  attach_slabs(dist, 0);
  dist.setup();
  alone.setup();
  dist.run(1000);
  alone.run(1000);
  dist.save_checkpoint(path);
  const std::string path_one = path + ".one" + std::to_string(world_rank());
  alone.save_checkpoint(path_one);
  dist.run(300);
  alone.run(300);

  Simulation one = make_box();  // every rank resumes the ranks' file alone
  one.load_checkpoint(path);
  one.run(300);
  Simulation two = make_box();
  attach_slabs(two, 0);
  two.load_checkpoint(path);
  two.run(300);
  Simulation from_one = make_box();
  attach_slabs(from_one, 0);
  from_one.load_checkpoint(path_one);
  from_one.run(300);
  EXPECT_EQ(one.step_count(), dist.step_count());
  EXPECT_EQ(one.particles().size(), alone.particles().size());
  EXPECT_EQ(sum_all(double(two.owned_count())), double(alone.particles().size()));
  for (const Simulation* s : {&two, &from_one}) {
    const Diff d = differences(one, *s);
    EXPECT_EQ(d.state.missing, 0);
    EXPECT_EQ(d.hist.missing, 0);
    EXPECT_EQ(d.hist.extra, 0);
    EXPECT_LT(d.state.x, 1e-12) << "resumed on two ranks against resumed alone (m)";
    EXPECT_LT(d.hist.ft, 1e-6 * d.hist.ft_max) << "springs (N)";
  }
  const Diff cont = differences(one, dist), cont_one = differences(alone, two);
  EXPECT_LT(cont.state.x, 1e-12) << "resumed alone against the ranks that went on (m)";
  EXPECT_EQ(cont.hist.missing + cont.hist.extra, 0);
  EXPECT_LT(cont_one.state.x, 1e-12) << "resumed on two ranks against the one process that went on (m)";
  const Vec3 residual = sum_all(two.momentum().residual(two.total_momentum()));
  const double scale = sum_all(two.momentum().scale(two.total_momentum()));
  EXPECT_LE(residual.norm(), 1e-12 * scale) << "the audit over the ranks after resuming";
  const Vec3 r1 = one.momentum().residual(one.total_momentum());
  EXPECT_LE(r1.norm(), 1e-12 * one.momentum().scale(one.total_momentum())) << "alone after resuming";
  if (world_rank() == 0)
    std::printf("  300 steps after resuming: alone %.1e m from the ranks that went on, two ranks %.1e m "
                "from the one process that went on, %g contacts\n",
                cont.state.x, cont_one.state.x, cont.hist.compared);
  if (world_rank() == 0) std::remove(path.c_str());
  std::remove(path_one.c_str());
}

TEST(MpiSlab, ImpulseAuditClosesOverTheRanks) {
  Simulation dist = make_box();
  auto slabs = attach_slabs(dist, 0);
  dist.setup();
  dist.run(3000);
  const Vec3 p = sum_all(dist.total_momentum());
  const MomentumLedger& m = dist.momentum();
  const Vec3 residual = sum_all(m.residual(dist.total_momentum()));
  const double scale = sum_all(m.scale(dist.total_momentum()));
  EXPECT_GT(sum_all(double(slabs->migrated())), 0);
  EXPECT_GT(scale, 0);
  EXPECT_LE(residual.norm(), 1e-12 * scale) << "P now " << p.transpose();
  // one rank alone does not close: its pairs across the boundary are external to it
  const double own = m.residual(dist.total_momentum()).norm() / m.scale(dist.total_momentum());
  EXPECT_GT(max_all(own), 1e-9);
}

TEST(MpiSlab, InsertionAlikeAndOutflowMatchOneProcess) {
  auto make = [] {
    auto prm = basic_params(1e-6, Vec3(0, 0, -9.81), 0.05);
    prm.domain_lo = Vec3(-0.05, -0.05, -0.02);
    prm.outflow = true;
    Simulation sim(prm, paper_pairs(true), paper_materials());
    Rectangle floor;
    floor.half_u = 0.03;
    floor.half_v = 0.01;
    sim.walls().add(floor, 1, "floor");
    sim.set_dt(2e-6);
    return sim;
  };
  Simulation alone = make(), dist = make();
  attach_slabs(dist, 0);
  alone.setup();
  dist.setup();  // set up empty: the skin comes from the first grains, alike on every rank
  // beads dropped in on every rank alike, moving along x towards the floor's edges
  for (int round = 0; round < 6; ++round) {
    for (int k = 0; k < 8; ++k) {
      const Vec3 x(-0.02 + 0.005 * k, 0.001 * (k % 3), 0.01 + 0.006 * round);
      const Vec3 v(k < 4 ? -0.6 : 0.6, 0, -0.2);
      alone.add_particle(x, v, kRadius, 0);
      dist.add_particle(x, v, kRadius, 0);
    }
    alone.run(2000);
    dist.run(2000);
  }
  alone.run(30000);
  dist.run(30000);
  EXPECT_GT(alone.removed_outflow(), 5u);
  EXPECT_EQ(sum_all(double(dist.removed_outflow())), double(alone.removed_outflow()));
  EXPECT_EQ(sum_all(double(dist.inserted_count())), double(alone.inserted_count()));
  EXPECT_EQ(sum_all(double(dist.owned_count())), double(alone.particles().size()));
  const StateDiff sd = compare_states(alone, dist);
  EXPECT_EQ(sd.missing, 0);
  EXPECT_LT(sd.x, 1e-9);
}

TEST(MpiSlab, RefusesWhatItCannotDo) {
  {
    Simulation sim = make_box();
    SimulationParams prm = sim.params();
    prm.sleep_speed = 1e-3;
    Simulation sleepy(prm, paper_pairs(true), paper_materials());
    EXPECT_THROW(attach_slabs(sleepy, 0), Error);
  }
  {
    // slabs of 4 mm (periodic x) cannot hold a halo of 2 x 2.5 mm + skin: every rank refuses
    // alike (along a non-periodic axis the end slabs reach to infinity: 2 ranks never are)
    auto prm = basic_params(1e-6, Vec3(0, 0, -9.81), 0.004);
    prm.periodic = {true, false, false};
    Simulation sim(prm, paper_pairs(true), paper_materials());
    sim.add_particle(Vec3(-0.001, 0, 0), Vec3::Zero(), kRadius, 0);
    attach_slabs(sim, 0);
    try {
      sim.setup();
      ADD_FAILURE() << "narrow slabs accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("narrower than the halo width"), std::string::npos)
          << e.what();
    }
  }
}

#ifdef AVAL_WITH_ZOLTAN
// Recursive coordinate bisection (Zoltan) over 4 ranks: the closed box's stack (6 x 3 x 8
// beads, 29 x 15 x 39 mm) is cut across z and then across x, four boxes meeting along a line:
// copies go to up to three ranks, to the diagonal one across the corner too.
TEST(MpiRcb, ClosedBoxOnFourRanksMatchesOneProcess) {
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  ASSERT_EQ(size, 4) << "run with 4 ranks";
  std::function<std::shared_ptr<mpi::RcbDomain>(Simulation&)> attach = [](Simulation& s) {
    mpi::RcbDomain::Balance fixed;
    fixed.threshold = 0;  // the first cut for good
    auto d = std::make_shared<mpi::RcbDomain>(MPI_COMM_WORLD, s.params(), fixed);
    s.set_domain(d);
    return d;
  };
  auto rcb = run_and_compare<mpi::RcbDomain>([] { return make_box(); }, 20000, 80, attach);
  EXPECT_TRUE(rcb->partitioned());
  EXPECT_EQ(rcb->partitions(), 1);
  // copies crossed the cuts, the boxes met along a line (a rank with three neighbours: the
  // diagonal one across the corner too), particles migrated
  EXPECT_GT(sum_all(double(rcb->halo_count())), 40);
  EXPECT_EQ(max_all(double(rcb->neighbours())), 3) << "four boxes meeting along a line";
  EXPECT_GT(sum_all(double(rcb->migrated())), 5);
}

TEST(MpiRcb, RecutsAsTheCountsDriftAndMatchesOneProcess) {
  // the first cut shares the stack; then the whole stack is moved by hand 10 mm along x (in both
  // runs alike), so that most beads lie in the boxes right of the x cut: at the next look the
  // counts are unequal and Zoltan cuts again from the new positions; the run still matches the
  // run alone
  auto make = [] { return make_box(-0.02); };
  Simulation alone = make(), dist = make();
  mpi::RcbDomain::Balance b;
  b.every = 5;
  b.threshold = 0.05;
  auto rcb = std::make_shared<mpi::RcbDomain>(MPI_COMM_WORLD, dist.params(), b);
  dist.set_domain(rcb);
  alone.setup();
  dist.setup();
  const double n0 = double(dist.owned_count());
  EXPECT_EQ(sum_all(n0), double(alone.particles().size()));
  EXPECT_LE(max_all(n0), 0.3 * double(alone.particles().size())) << "the first cut shares them";
  for (Simulation* s : {&alone, &dist}) {
    ParticleStore& p = s->particles_mutable();
    for (std::size_t i = 0; i < s->owned_count(); ++i) p.x[i][0] += 0.01;
    s->invalidate_lists();
  }
  for (int k = 0; k < 10; ++k) {
    alone.run(100);
    dist.run(100);
  }
  const StateDiff d = compare_states(alone, dist);
  if (world_rank() == 0)
    std::printf("  %d partitions, imbalance at the last look %.3f; ranks |dx| %.1e m\n",
                rcb->partitions(), rcb->last_imbalance(), d.x);
  EXPECT_GE(rcb->partitions(), 2) << "cut again";
  EXPECT_EQ(d.missing, 0);
  EXPECT_LT(d.x, 1e-10);
  EXPECT_EQ(sum_all(double(dist.owned_count())), double(alone.particles().size()));
}

TEST(MpiRcb, RefusesAPeriodicDomain) {
  Simulation chute = make_chute();
  try {
    mpi::RcbDomain d(MPI_COMM_WORLD, chute.params());
    ADD_FAILURE() << "a periodic domain was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("periodic[0] = true"), std::string::npos) << e.what();
  }
}
#endif

int main(int argc, char** argv) { return mpi_test::run_all_tests(argc, argv); }
