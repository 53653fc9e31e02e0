// Cost of the structure's time step (ElasticObstacle::do_timestep: one sparse Cholesky
// back-substitution, then the next step's load-free right-hand side -(K y + M x) and the damping
// audit's K v_f in one fused pass over K and M) and of its factorization, for the coupled app's
// plate (4 x 4 cm x 5 mm aluminium, Q2) at refinements 0, 1, 2 and the structure tests' post.
// Prints per case: DoFs, factorization (s), median step (ms) over 5 repeats of 50 steps under a
// point load, and the other per-interval costs of the coupled app: the trial step of the default
// wall motion (ElasticObstacle::trial_displacement from the state the step left: its products
// are the step's, so one back-substitution), the coupled interval's pair of a step and a trial
// step, the stress envelope's update (update_stress_envelope: the recovery's nine scalar
// products G_l u_k in one pass, B_c u from them and six back-substitutions, the nodal von Mises and principal stresses, the 18
// hot-spot read-outs; its recovery alone beside it), and last the coupled interval's concurrent
// form: the envelope of the state the interval starts from as an OpenMP task beside the step
// and the trial step (CoupledSolver::advance with the app's envelope; on two threads the
// products of both are row-block tasks either thread takes). A benchmark, not a test: run it
// alone, pinned (taskset -c 0; -c 0,1 for two threads); an optional argument sets the finest
// refinement (default 2).
#include <structure/elastic_obstacle.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <omp.h>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// median over 5 repeats of 50 calls (s per call)
template <class F>
double median_cost(F&& f) {
  std::vector<double> per_call;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 50; ++k) f();
    per_call.push_back(seconds_since(t0) / 50);
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[2];
}

void bench(const char* name, structure::Parameters prm, double dt) {
  structure::ElasticObstacle o(prm);
  o.setup();
  const auto& g = prm.geometry;
  o.set_point_loads({{dealii::Point<3>(g.x_front, g.base_y + 0.9 * g.height, g.z_centre),
                      dealii::Tensor<1, 3>({5.0, 0.0, 0.0})}});
  auto t0 = std::chrono::steady_clock::now();
  o.do_timestep(dt);  // assembles and factorizes the effective matrix
  const double factorize = seconds_since(t0);
  const double step = median_cost([&] { o.do_timestep(dt); });
  dealii::Vector<double> u_next;
  const dealii::Vector<double> load(o.load());
  const double trial = median_cost([&] { o.trial_displacement(dt, load, u_next); });
  // the trial-step coupling's interval: the step, then the trial step from the new state (whose
  // load-free right-hand side the next interval's step reuses)
  const double interval = median_cost([&] {
    o.do_timestep(dt);
    o.trial_displacement(dt, load, u_next);
  });
  const double envelope = median_cost([&] { o.update_stress_envelope(); });
  // the coupled interval's concurrent form (CoupledSolver::advance with the app's envelope): the
  // envelope of the state the interval starts from as a task beside the step and trial step
  dealii::Vector<double> u_start;
  const double concurrent = median_cost([&] {
    u_start = o.displacement();
    const double t = o.time();
#pragma omp parallel num_threads(2) if (omp_get_max_threads() > 1)
#pragma omp single
    {
#pragma omp task shared(o, u_start)
      o.update_stress_envelope(u_start, t);
      o.do_timestep(dt);
      o.trial_displacement(dt, load, u_next);
#pragma omp taskwait
    }
  });
  structure::NodalStress nodal;
  const double recovery = median_cost([&] { o.stress_recovery().recover(o.displacement(), nodal); });
  std::printf("%-28s %7u DoFs  first step (factorization) %8.4f s  step %8.3f ms  trial step "
              "%8.3f ms  step + trial step %8.3f ms  stress envelope %8.3f ms (its recovery %8.3f ms)  step + trial step with the envelope beside %8.3f ms (medians of 5)\n",
              name, o.n_dofs(), factorize, 1e3 * step, 1e3 * trial, 1e3 * interval,
              1e3 * envelope, 1e3 * recovery, 1e3 * concurrent);
}

}  // namespace

int main(int argc, char** argv) {
  // optional argument: the finest refinement (default 2)
  const unsigned finest = argc > 1 ? unsigned(std::atoi(argv[1])) : 2u;
  for (unsigned ref = 0; ref <= finest; ++ref) {
    structure::Parameters p;
    p.geometry.thickness = 0.005, p.geometry.height = 0.04, p.geometry.width = 0.04;
    p.refinement = ref;
    char name[64];
    std::snprintf(name, sizeof name, "plate 4x4x0.5 cm, ref %u", ref);
    bench(name, p, 1.0874e-5);
  }
  structure::Parameters post;  // the structure tests' post, 0.05 x 1 x 0.05 m
  post.refinement = 0;
  bench("post 0.05x1x0.05 m, ref 0", post, 1e-4);
}
