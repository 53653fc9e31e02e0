// Cost of the structure's time step (ElasticObstacle::do_timestep: two sparse products, one
// right-hand side, one sparse Cholesky back-substitution) and of its factorization, for the
// coupled app's plate (4 x 4 cm x 5 mm aluminium, Q2) at refinements 0, 1, 2 and the structure
// tests' post. Prints per case: DoFs, factorization (s), median step (ms) over 5 repeats of 50
// steps under a point load. A benchmark, not a test: run it alone, pinned (taskset -c 0).
#include <structure/elastic_obstacle.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  std::vector<double> per_step;
  for (int r = 0; r < 5; ++r) {
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 50; ++k) o.do_timestep(dt);
    per_step.push_back(seconds_since(t0) / 50);
  }
  std::sort(per_step.begin(), per_step.end());
  std::printf("%-28s %7u DoFs  first step (factorization) %8.4f s  step %8.3f ms (median of 5)\n",
              name, o.n_dofs(), factorize, 1e3 * per_step[2]);
}

}  // namespace

int main() {
  for (unsigned ref = 0; ref <= 2; ++ref) {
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
