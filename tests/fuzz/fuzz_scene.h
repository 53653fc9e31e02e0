#pragma once
// The fixed scene of the DEM checkpoint fuzz target (fuzz_dem_checkpoint.cpp) and of its seed
// writer (make_dem_checkpoint_seed.cpp): two materials, every wall kind (plane, rectangle, box,
// triangle mesh), laterally periodic so that the file holds ghosts, and a few grains dropped
// onto the floor and the obstacle. A checkpoint loads only into the scene
// that wrote it, so both files build it here.
#include <random>

#include "dem/simulation.h"

namespace fuzz {

inline dem::Simulation checkpoint_scene() {
  using dem::Vec3;
  constexpr double r = 2.5e-3, L = 8 * 2.2 * r;
  dem::SimulationParams prm;
  prm.dt = 1e-9;
  prm.gravity = Vec3(0, 0, -9.81);
  prm.domain_lo = Vec3(0, 0, -0.01);
  prm.domain_hi = Vec3(L, L, 0.1);
  prm.periodic = {true, true, false};
  dem::PairTable pairs(2);
  pairs.set(0, 0, dem::make_pair_params(25000, 0.5, 5250, 30));
  pairs.set(0, 1, dem::make_pair_params(964, 0.5, 566, 19));
  pairs.set(1, 1, dem::make_pair_params(964, 0.5, 566, 19));
  dem::Simulation sim(prm, pairs, {{"grain", 2500, 1e7, 0.21}, {"wall", 2500, 1e7 / 26, 0.31}});
  sim.walls().add(dem::Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
  dem::Box b;
  b.centre = Vec3(0.5 * L, 0.5 * L, 0.002);
  b.half = Vec3(0.004, 0.004, 0.002);
  sim.walls().add(b, 1, "obstacle");
  dem::Rectangle side;
  side.centre = Vec3(0.2 * L, 0.5 * L, 0.05);
  side.u = Vec3::UnitX();
  side.v = Vec3::UnitY();
  side.half_u = side.half_v = 0.1 * L;
  sim.walls().add(side, 1, "shelf");
  dem::Rectangle lid;
  lid.centre = Vec3(0.5 * L, 0.5 * L, 0.08);
  lid.half_u = lid.half_v = 0.3 * L;
  sim.walls().add(dem::make_rectangle_mesh(lid, 2, 2), 1, "lid");
  return sim;
}

/// The grains of the seed: a 4 x 4 layer dropped onto the floor and the obstacle.
inline void add_seed_grains(dem::Simulation& sim) {
  constexpr double r = 2.5e-3, L = 8 * 2.2 * r;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      sim.add_particle(dem::Vec3((i + 0.5) * L / 4 + 0.1 * r * u(rng),
                                 (j + 0.5) * L / 4 + 0.1 * r * u(rng), 0.0045 + 1.3 * r),
                       dem::Vec3(0.05 * u(rng), 0.05 * u(rng), 0), r * (1 + 0.02 * u(rng)), 0);
}

}  // namespace fuzz
