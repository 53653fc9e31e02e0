// The engine's bad inputs, one test each (the catalogue in docs/reliability.md): each gives one
// error that names the parameter, the value and what is allowed, before any step is taken.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <limits>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

/// f must throw dem::Error whose message holds every word of `words`.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> words) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one naming " << *words.begin();
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << what;
  }
}

SimulationParams with(void (*edit)(SimulationParams&)) {
  SimulationParams p = basic_params(1e-6);
  edit(p);
  return p;
}

Simulation make(const SimulationParams& p) { return Simulation(p, paper_pairs(), paper_materials()); }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST(BadInputCatalogue, SimulationParameters) {
  expect_error([] { make(with([](SimulationParams& p) { p.dt = 0; })); }, {"'dt'", "0", "> 0"});
  expect_error([] { make(with([](SimulationParams& p) { p.dt = kNaN; })); }, {"'dt'", "nan"});
  expect_error([] { make(with([](SimulationParams& p) { p.domain_hi[1] = p.domain_lo[1]; })); },
               {"domain_hi[1]", "must exceed domain_lo[1]"});
  expect_error([] { make(with([](SimulationParams& p) { p.max_dt_fraction = 1.5; })); },
               {"'max_dt_fraction'", "1.5", "(0, 1]"});
  expect_error([] { make(with([](SimulationParams& p) { p.max_overlap_fraction = 0; })); },
               {"'max_overlap_fraction'", "0", "(0, 1]"});
  expect_error([] { make(with([](SimulationParams& p) { p.max_wall_overlap_fraction = -1; })); },
               {"'max_wall_overlap_fraction'", "-1", "(0, 1]"});
  expect_error([] { make(with([](SimulationParams& p) { p.sleep_speed = -0.1; })); },
               {"'sleep_speed'", "-0.1", ">= 0"});
  expect_error([] { make(with([](SimulationParams& p) { p.sleep_speed = 0.01; p.sleep_steps = 0; })); },
               {"'sleep_steps'", "0", ">= 1"});
  // contradictory options
  expect_error([] { make(with([](SimulationParams& p) { p.sleep_speed = 0.01; p.track_energy = true; })); },
               {"'sleep_speed'", "'track_energy' = true", "cannot be combined"});
  expect_error([] { Simulation(basic_params(1e-6), paper_pairs(), single_material()); },
               {"1 materials", "pair table has 3"});
}

TEST(BadInputCatalogue, ParticlesAndMaterials) {
  Simulation sim = make(basic_params(1e-6));
  expect_error([&] { sim.add_particle(Vec3::Zero(), Vec3(kNaN, 0, 0), kRadius, 0); },
               {"velocity", "not finite"});
  expect_error([&] { sim.add_particle(Vec3::Zero(), Vec3::Zero(), kRadius, -1); },
               {"material = -1", "allowed: 0..2"});
  expect_error([] { make_pair_params(25000, 0.5, -1, 30, "grain-grain"); },
               {"grain-grain", "ks1", "-1", ">= 0"});
  expect_error([] { derive_pair_params({"glass", 2500, 1e7, 0.6}, {"wall", 2500, 1e7, 0.2}, 2e-3,
                                       0.5, 30); },
               {"glass.nu", "0.6", "(0, 0.5)"});
  EXPECT_EQ(sim.particles().size(), 0u);
}

TEST(BadInputCatalogue, Walls) {
  WallSet ws;
  expect_error([&] { ws.add(Plane{Vec3::Zero(), Vec3::Zero()}, 0, "floor"); },
               {"'floor'", "normal must be non-zero"});
  Rectangle r;
  r.half_u = 0;
  expect_error([&] { ws.add(r, 0, "gate"); }, {"'gate'", "half lengths (0, 0.5)", "> 0"});
  Box b;
  b.half = Vec3(0.1, -0.1, 0.1);
  expect_error([&] { ws.add(b, 0, "obstacle"); }, {"'obstacle'", "half extents", "> 0"});
  TriangleMesh m;
  m.vertices = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()};
  m.triangles = {{0, 1, 3}};
  expect_error([&] { ws.add(m, 0, "plate"); }, {"'plate'", "vertex index 3", "out of range"});
  ws.add(Plane{}, 0, "floor");
  expect_error([&] { ws.add(Plane{}, 0, "floor"); }, {"'floor'", "already exists"});
  // a wall of a material the table lacks is refused at setup, before any step
  Simulation sim = make(basic_params(1e-6));
  sim.walls().add(Plane{}, 5, "base");
  sim.add_particle(Vec3(0, 0, 0.01), Vec3::Zero(), kRadius, 0);
  expect_error([&] { sim.setup(); }, {"wall 'base'", "material = 5", "allowed: 0..2"});
  EXPECT_EQ(sim.step_count(), 0);
}

TEST(BadInputCatalogue, CheckpointFiles) {
  Simulation sim = make(basic_params(1e-6));
  expect_error([&] { sim.load_checkpoint("/nonexistent/dem.ckpt"); },
               {"cannot open checkpoint", "/nonexistent/dem.ckpt"});
  const std::string path = ::testing::TempDir() + "not_a_checkpoint.bin";
  { std::ofstream(path) << "set Obstacle/Height = 0.04\n"; }
  expect_error([&] { sim.load_checkpoint(path); }, {path, "not a DEM checkpoint"});
  std::remove(path.c_str());
  expect_error([&] { sim.save_checkpoint("/nonexistent/folder/dem.ckpt"); },
               {"cannot write checkpoint", "/nonexistent/folder/dem.ckpt.tmp"});
}
