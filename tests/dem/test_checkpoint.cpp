// Checkpoints stand alone: loading derives the kernels (friction, rotation) and the one-material
// shortcut from the file's particles, not from the simulation it loads into; a scene that differs
// from the file's (materials, pairs, walls' kinds, materials, shapes and static positions) is
// refused with what differs, and leaves the simulation as it was; one explicit call replaces
// named walls (another obstacle in a loaded deposit).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

/// Materials 0 grain, 1 wall (Table 1(b), with friction) and 2 "smooth", frictionless with all.
std::vector<Material> three_materials() {
  return {{"grain", kDensity, 1e7, 0.21}, {"wall", kDensity, 1e7 / 26, 0.31},
          {"smooth", 1000, 1e7, 0.3}};
}
PairTable three_pairs() {
  PairTable t(3);
  t.set(0, 0, make_pair_params(25000, 0.5, 5250, 30));
  t.set(0, 1, make_pair_params(964, 0.5, 566, 19));
  t.set(1, 1, make_pair_params(964, 0.5, 566, 19));
  for (int m = 0; m < 3; ++m) t.set(2, m, make_pair_params(5000, 0.9, 0, 0));
  return t;
}

constexpr double kL = 8 * 2.2 * kRadius;

/// The scene: a floor, a box obstacle of the given half height and a static mesh plate, in a
/// laterally periodic cell.
Simulation scene(double obstacle_half_height = 0.004, int obstacle_material = 1) {
  auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 1.0);
  prm.domain_lo = Vec3(0, 0, -0.01);
  prm.domain_hi = Vec3(kL, kL, 0.5);
  prm.periodic = {true, true, false};
  Simulation sim(prm, three_pairs(), three_materials());
  sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 1, "base");
  Box b;
  b.centre = Vec3(0.5 * kL, 0.5 * kL, obstacle_half_height);
  b.half = Vec3(0.005, 0.005, obstacle_half_height);
  sim.walls().add(b, obstacle_material, "obstacle");
  Rectangle r;
  r.centre = Vec3(0.5 * kL, 0.5 * kL, 0.2);
  r.half_u = r.half_v = 0.3 * kL;
  sim.walls().add(make_rectangle_mesh(r, 3, 3), 1, "lid");
  return sim;
}

/// Frictional grains rained onto the floor and the obstacle.
void add_grains(Simulation& sim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i)
        sim.add_particle(Vec3((i + 0.5) * kL / 8 + 0.1 * kRadius * u(rng),
                              (j + 0.5) * kL / 8 + 0.1 * kRadius * u(rng),
                              0.0085 + (1.2 + 2.3 * k) * kRadius),
                         Vec3(0.05 * u(rng), 0.05 * u(rng), 0), kRadius * (1 + 0.02 * u(rng)),
                         0);
}

double dt_of(Simulation& sim) { return 0.1 * sim.time_step_limit().dt_critical; }

void expect_same_state(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);
    EXPECT_EQ(a.particles().x[i], b.particles().x[i]) << "particle " << i;
    EXPECT_EQ(a.particles().v[i], b.particles().v[i]) << "particle " << i;
    EXPECT_EQ(a.particles().w[i], b.particles().w[i]) << "particle " << i;
  }
  for (std::size_t w = 0; w < a.walls().size(); ++w)
    EXPECT_EQ(a.walls().walls[w].force, b.walls().walls[w].force) << a.walls().walls[w].name;
}

struct Saved {
  std::string path;
  Simulation reference;  // the uninterrupted run, 2000 steps past the checkpoint
};

Saved save_deposit(const std::string& name) {
  Simulation a = scene();
  add_grains(a, 7);
  a.set_dt(dt_of(a));
  a.setup();
  a.run(16000);  // the grains have landed on the floor and the obstacle's top
  const std::string path = ::testing::TempDir() + name;
  a.save_checkpoint(path);
  a.run(2000);
  return {path, std::move(a)};
}

}  // namespace

// Loaded into the scene with no particles, the run goes on bitwise as the uninterrupted one.
TEST(CheckpointStandsAlone, LoadIntoAnEmptySimulation) {
  Saved s = save_deposit("ckpt_alone_empty.bin");
  Simulation b = scene();
  b.load_checkpoint(s.path);
  EXPECT_EQ(b.step_count(), 16000);
  b.run(2000);
  expect_same_state(s.reference, b);
  std::remove(s.path.c_str());
}

// Loaded into a simulation that was set up with other particles (frictionless, of one other
// material: setup chose the frictionless kernels and that material's pair), the frictional
// grains of the file still run with friction and their own pair: bitwise the uninterrupted run.
TEST(CheckpointStandsAlone, LoadIntoOneWithOtherParticles) {
  Saved s = save_deposit("ckpt_alone_other.bin");
  Simulation b = scene();
  for (int k = 0; k < 5; ++k) b.add_particle(Vec3(0.008 * k + 0.005, 0.01, 0.1), Vec3::Zero(),
                                             2e-3, 2);
  b.set_dt(s.reference.params().dt);
  b.setup();
  b.run(10);
  b.load_checkpoint(s.path);
  b.run(2000);
  expect_same_state(s.reference, b);
  // and loading before any setup at all
  Simulation c = scene();
  c.load_checkpoint(s.path);
  c.run(2000);
  expect_same_state(s.reference, c);
  std::remove(s.path.c_str());
}

// A scene that differs is refused, naming what differs; the simulation is left as it was.
TEST(CheckpointStandsAlone, DifferentSceneIsRefused) {
  Saved s = save_deposit("ckpt_alone_refused.bin");
  auto refused = [&](Simulation b, const std::string& expect) {
    b.add_particle(Vec3(0.01, 0.01, 0.1), Vec3::Zero(), 2e-3, 2);
    const std::size_t n = b.particles().size();
    try {
      b.load_checkpoint(s.path);
      ADD_FAILURE() << "loaded into a scene that differs (" << expect << ")";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
    EXPECT_EQ(b.particles().size(), n) << "a refused load changed the simulation";
    EXPECT_EQ(b.step_count(), 0);
  };
  refused(scene(0.006), "wall 'obstacle' differs from the scene's: half extents");
  refused(scene(0.004, 0), "wall 'obstacle' differs from the scene's: material");
  {
    Simulation b = scene();
    b.walls().add(Plane{Vec3(0, 0, 0.4), -Vec3::UnitZ()}, 1, "top");
    refused(std::move(b), "has 3 walls, the scene has 4");
  }
  {
    Simulation b = scene();
    b.walls().meshes[0].vertices[0] += Vec3(0, 0, 1e-3);  // the lid's corner moved
    refused(std::move(b), "wall 'lid' differs from the scene's: vertex 0");
  }
  {
    auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 1.0);
    prm.domain_lo = Vec3(0, 0, -0.01);
    prm.domain_hi = Vec3(kL, kL, 0.5);
    PairTable t = three_pairs();
    t.set(0, 0, make_pair_params(25000, 0.5, 5250, 25));  // another friction angle
    Simulation b(prm, t, three_materials());
    refused(std::move(b), "the pair of materials 0 and 0 differs");
  }
  // a truncated file is refused too, and so is a replacement of a wall the scene lacks
  {
    std::FILE* f = std::fopen(s.path.c_str(), "rb");
    std::vector<char> bytes(1 << 20);
    const std::size_t n = std::fread(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    const std::string cut = s.path + ".cut";
    f = std::fopen(cut.c_str(), "wb");
    std::fwrite(bytes.data(), 1, n / 2, f);
    std::fclose(f);
    Simulation b = scene();
    EXPECT_THROW(b.load_checkpoint(cut), Error);
    EXPECT_EQ(b.particles().size(), 0u);
    std::remove(cut.c_str());
    EXPECT_THROW(b.load_checkpoint(s.path, {"no such wall"}), Error);
  }
  std::remove(s.path.c_str());
}

// The explicit replacement: the deposit of a scene with obstacle A, loaded into a scene with a
// lower obstacle B (top 2 mm below A's) of another material under the same name, takes B's
// geometry and material, no contact with A carries over, and the grains that rested on A's top
// fall onto B's and rest there.
TEST(CheckpointStandsAlone, ReplaceNamedObstacle) {
  Saved s = save_deposit("ckpt_alone_replace.bin");
  Simulation b = scene(0.003, 0);  // the grain-grain pair for the obstacle, its top at 6 mm
  b.load_checkpoint(s.path, {"obstacle"});
  const int w = b.walls().find("obstacle");
  EXPECT_EQ(b.walls().walls[w].material, 0);
  EXPECT_EQ(b.walls().boxes[0].half[2], 0.003);
  for (std::size_t q = 0; q < b.wall_list().wall.size(); ++q)
    if (b.wall_list().wall[q] == w) {
      EXPECT_FALSE(b.wall_list().state[q].active());
    }
  // the other walls and the grains are the file's
  EXPECT_EQ(b.particles().size(), s.reference.particles().size());
  EXPECT_GT(b.walls().walls[0].force.norm(), 0) << "t = " << b.time();
  b.run(8000);
  // the grains on the obstacle's top now rest on B: some grain centre is at z = 0.006 + r over
  // the obstacle, and B carries weight
  int on_top = 0;
  for (std::size_t i = 0; i < b.particles().size(); ++i) {
    const Vec3& x = b.particles().x[i];
    if (std::abs(x[0] - 0.5 * kL) < 0.004 && std::abs(x[1] - 0.5 * kL) < 0.004 &&
        std::abs(x[2] - (0.006 + kRadius)) < 0.2 * kRadius)
      ++on_top;
  }
  EXPECT_GT(on_top, 0);
  EXPECT_LT(b.walls().walls[w].force[2], 0);  // the grains press B down
  std::remove(s.path.c_str());
}
