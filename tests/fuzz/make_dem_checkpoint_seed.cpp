// Writes the seed of the DEM checkpoint fuzz target: a checkpoint of the scene of fuzz_scene.h
// after 30,000 steps of its grains falling onto the floor and the obstacle.
// Usage: make_dem_checkpoint_seed <output file>
#include <iostream>

#include "fuzz_scene.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_dem_checkpoint_seed <output file>\n";
    return 2;
  }
  dem::Simulation sim = fuzz::checkpoint_scene();
  fuzz::add_seed_grains(sim);
  sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
  sim.setup();
  sim.run(30000);
  sim.save_checkpoint(argv[1]);
  std::cout << argv[1] << ": " << sim.particles().size() << " particles, step "
            << sim.step_count() << "\n";
  return 0;
}
