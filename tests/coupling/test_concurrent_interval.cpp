// The coupled interval's concurrent work: CoupledSolver::advance runs the caller's work beside the
// structure's step and the trial step, on a second OpenMP thread, the sparse products of both
// shared as tasks. As the app does, the work is the stress envelope of the state the interval
// starts from (a copy of its displacement), the last state folded in at the end. The results must
// not depend on it: the structure's state, the wall's vertices, the balances and the envelope
// (every state once, its peak time that state's) after a stream of beads are bitwise those of
// advance() followed by the envelope update, on one thread or two.
#include <gtest/gtest.h>
#include <omp.h>

#include <functional>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

struct Outcome {
  dealii::Vector<double> u, v;
  std::vector<dem::Vec3> wall;
  double work = 0, dem_work = 0, peak = 0, peak_time = 0;
  unsigned updates = 0;
  dealii::Vector<double> max_von_mises;
};

Outcome run(bool beside, int threads) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  Block b;
  b.rho_infinity = 0.8;  // the app's default integrator
  CouplingParams cp;
  cp.substeps = 2;
  CoupledRun r(b, 2e-6, cp);
  add_stream(*r.sim, lanes(3, 0.02, 0.01), lanes(3, 0.0, 0.01), 2.0, 3e-4, 2e-5);
  structure::ElasticObstacle& plate = *r.obstacle;
  bool pending = false;  // the current state not in the envelope yet
  dealii::Vector<double> u_start;
  while (r.sim->time() < 1.5e-3) {
    if (beside) {
      std::function<void()> envelope;
      if (pending) {
        u_start = plate.displacement();
        const double t = plate.time();
        envelope = [&plate, &u_start, t] { plate.update_stress_envelope(u_start, t); };
      }
      r.solver->advance(envelope);
      pending = true;
    } else {
      r.solver->advance();
      plate.update_stress_envelope();
    }
  }
  if (pending) plate.update_stress_envelope();
  omp_set_num_threads(before);
  Outcome o;
  o.u = plate.displacement();
  o.v = plate.velocity();
  const dem::Wall& w = r.sim->walls().walls[std::size_t(r.solver->wall_index())];
  o.wall = r.sim->walls().meshes[std::size_t(w.index)].vertices;
  const CouplingBalance bal = r.solver->balance();
  o.work = bal.structure_work, o.dem_work = bal.dem_work;
  o.peak = plate.stress_envelope().peak_von_mises;
  o.peak_time = plate.stress_envelope().peak_time;
  o.updates = plate.stress_envelope().updates;
  o.max_von_mises = plate.stress_envelope().max_von_mises;
  return o;
}

void expect_same(const Outcome& a, const Outcome& b, const char* what) {
  ASSERT_EQ(a.u.size(), b.u.size());
  for (unsigned i = 0; i < a.u.size(); ++i) {
    ASSERT_EQ(a.u[i], b.u[i]) << what << ": u[" << i << "]";
    ASSERT_EQ(a.v[i], b.v[i]) << what << ": v[" << i << "]";
  }
  ASSERT_EQ(a.wall.size(), b.wall.size());
  for (std::size_t k = 0; k < a.wall.size(); ++k) ASSERT_EQ(a.wall[k], b.wall[k]) << what;
  EXPECT_EQ(a.work, b.work) << what;
  EXPECT_EQ(a.dem_work, b.dem_work) << what;
  EXPECT_EQ(a.peak, b.peak) << what;
  EXPECT_EQ(a.peak_time, b.peak_time) << what;
  EXPECT_EQ(a.updates, b.updates) << what;
  for (unsigned i = 0; i < a.max_von_mises.size(); ++i)
    ASSERT_EQ(a.max_von_mises[i], b.max_von_mises[i]) << what << ": node " << i;
}

TEST(ConcurrentInterval, EnvelopeBesideTheStructureStepChangesNothing) {
  const Outcome serial = run(false, 1);
  std::printf("after the stream: W_FE %.6e J, peak recovered von Mises %.4e Pa\n", serial.work,
              serial.peak);
  ASSERT_GT(serial.work, 0.0);  // the beads hit the plate
  ASSERT_GT(serial.peak, 0.0);
  expect_same(run(true, 1), serial, "beside, one thread");
  expect_same(run(true, 2), serial, "beside, two threads");
}

}  // namespace
