// The coupled obstacle over 2 MPI ranks (coupling/coupled_solver.h, set_domain): the grains in
// slabs, the elastic plate stepped on the root from the impulse summed over the ranks, its wall
// motion broadcast. Every rank also runs the same scene alone (no domain) and compares. The
// beads of the stream never meet each other, only the plate, so the runs part by rounding alone
// (a vertex impulse summed in another order) and the criteria are rounding's: a rank's
// contacts left out of the load (half the beads hit each rank's half of the plate) or a wall
// left unmoved on a rank show as differences many orders larger.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <map>

#include "coupling/coupling_scene.h"
#include "dem/mpi/slab_domain.h"
#include "mpi_test_util.h"

using namespace coupling;
using namespace coupling::testing;

namespace {

using mpi_test::max_all;
using mpi_test::world_rank;

/// A stream of 16 beads on a 4 x 4 grid of lanes (z = -12 ... 12 mm: 8 lanes in each rank's slab
/// of z < 0 and z > 0) at 1.5 m/s onto the clamped aluminium plate, obliquely (friction acts).
void add_beads(dem::Simulation& sim) {
  int k = 0;
  for (double y : lanes(4, 0.02, 0.008))
    for (double z : lanes(4, 0.0, 0.008)) {
      const int order = (7 * k + 3) % 16;
      sim.add_particle({-(kRadius + 2e-5 + order * 8e-4), y, z}, {1.5, -0.1 + 0.02 * k, 0.05},
                       kRadius, 0);
      ++k;
    }
}

struct Outcome {
  std::vector<dem::Vec3> mean_force;        // per interval (summed over the ranks)
  std::map<dem::ParticleId, dem::Vec3> x;   // this rank's beads at the end
  std::vector<dem::Vec3> wall;              // this rank's wall vertices at the end
  CouplingBalance balance;                  // the root's
  std::vector<double> u;                    // the root's plate displacement at the end
};

Outcome run(WallMotion motion, bool distributed) {
  Block b;
  CouplingParams cp;
  cp.substeps = 4;
  cp.motion = motion;
  CoupledRun r(b, 2e-6, cp);
  add_beads(*r.sim);
  if (distributed) {
    dem::mpi::SlabDomain::Balance none;
    none.threshold = 0;  // equal slabs: z < 0 and z > 0
    auto slabs = dem::mpi::make_slabs(MPI_COMM_WORLD, r.sim->params(), 2, none);
    r.sim->set_domain(slabs);
    r.solver->set_domain(slabs);
  }
  Outcome o;
  const double T = 0.016 / 1.5 + 1.2e-3;  // the last bead has come and gone
  while (r.sim->time() + r.solver->interval() <= T) o.mean_force.push_back(r.solver->advance().mean_force);
  const auto& P = r.sim->particles();
  for (std::size_t i = 0; i < r.sim->owned_count(); ++i) o.x[P.id[i]] = P.x[i];
  o.wall = r.sim->walls().meshes[std::size_t(r.sim->walls().walls[std::size_t(r.solver->wall_index())].index)].vertices;
  o.balance = r.solver->balance();
  o.u.assign(r.obstacle->displacement().begin(), r.obstacle->displacement().end());
  return o;
}

void compare(WallMotion motion) {
  const Outcome alone = run(motion, false), ranks = run(motion, true);
  // the load every interval: the same to rounding (a rank's share missing: half of it)
  ASSERT_EQ(alone.mean_force.size(), ranks.mean_force.size());
  double f_max = 0, df = 0;
  for (std::size_t j = 0; j < alone.mean_force.size(); ++j) {
    f_max = std::max(f_max, alone.mean_force[j].norm());
    df = std::max(df, (alone.mean_force[j] - ranks.mean_force[j]).norm());
  }
  // every rank's beads where they are alone
  double dx = 0;
  for (const auto& [id, x] : ranks.x) {
    ASSERT_TRUE(alone.x.count(id)) << "bead " << id;
    dx = std::max(dx, (x - alone.x.at(id)).norm());
  }
  // every rank's wall where the structure is (broadcast): rank 1 against its own run alone
  double dw = 0, w_move = 0;
  for (std::size_t k = 0; k < alone.wall.size(); ++k) dw = std::max(dw, (ranks.wall[k] - alone.wall[k]).norm());
  Block b;
  CoupledRun still(b, 2e-6, CouplingParams{});  // the wall's vertices at rest
  const auto& rest = still.sim->walls().meshes[0].vertices;
  for (std::size_t k = 0; k < alone.wall.size(); ++k) w_move = std::max(w_move, (alone.wall[k] - rest[k]).norm());
  df = max_all(df), dx = max_all(dx), dw = max_all(dw);
  const std::size_t beads = ranks.x.size();
  int n_min = int(beads), n_all = int(beads);
  MPI_Allreduce(MPI_IN_PLACE, &n_min, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &n_all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (world_rank() == 0)
    std::printf("%s: peak load %.4g N, load %.3g N apart; beads %.3g m apart (%d of 16, fewest on "
                "a rank %d); wall %.3g m apart (it moved %.3g m)\n",
                wall_motion_name(motion), f_max, df, dx, n_all, n_min, dw, w_move);
  EXPECT_EQ(n_all, 16);
  EXPECT_GE(n_min, 6);  // both ranks' beads hit the plate
  EXPECT_GT(f_max, 0.1);
  EXPECT_LT(df, 1e-9 * f_max);
  EXPECT_LT(dx, 1e-13);
  ASSERT_GT(w_move, 1e-8);  // the plate moved (micrometres), the walls with it
  EXPECT_LT(dw, 1e-9 * w_move);
  if (world_rank() != 0) return;
  // the root's plate and balances: one process's, and the audits close
  double du = 0, u_max = 0;
  for (std::size_t s = 0; s < alone.u.size(); ++s)
    du = std::max(du, std::abs(alone.u[s] - ranks.u[s])), u_max = std::max(u_max, std::abs(alone.u[s]));
  EXPECT_LT(du, 1e-9 * u_max);
  const CouplingBalance& a = alone.balance;
  const CouplingBalance& d = ranks.balance;
  const double J = a.contact_impulse.norm();
  EXPECT_LT((d.contact_impulse - a.contact_impulse).norm(), 1e-12 * J);
  EXPECT_LT(d.impulse_residual().norm(), 1e-6 * J);
  EXPECT_LT(std::abs(d.structure_residual()), 1e-9 * d.structure_work);
  EXPECT_NEAR(d.dem_work, a.dem_work, 1e-9 * std::abs(a.dem_work));
  EXPECT_NEAR(d.staggering_mismatch(), a.staggering_mismatch(), 1e-6 * d.structure_work);
}

TEST(MpiCoupled, TrialStepPlateMatchesOneProcess) { compare(WallMotion::trial_step); }
TEST(MpiCoupled, SynchronousPlateMatchesOneProcess) { compare(WallMotion::synchronous); }

}  // namespace

int main(int argc, char** argv) { return mpi_test::run_all_tests(argc, argv); }
