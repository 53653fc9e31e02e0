// Thin walls are never crossed silently. A grain fired head-on at a two-sided rectangle, a
// triangle-mesh plate or a closed box mesh, at 1-200 m/s, over 20 phases of the step each, at the
// largest allowed time step and with the smallest, default and largest overlap guard, either
// rebounds on its own side or the run stops with an error that names the particle, the wall and
// the largest safe speed; below that speed (head-on on the loading branch the largest overlap is
// v / omega_1, omega_1 = sqrt(k_n1 / m)) it never stops.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

struct Wallcase {
  const char* name;
  std::function<void(WallSet&)> add;
};

std::vector<Wallcase> thin_walls() {
  Rectangle r;
  r.half_u = r.half_v = 0.02;
  r.two_sided = true;
  return {{"two-sided rectangle", [r](WallSet& w) { w.add(r, 2, "thin"); }},
          {"mesh plate", [r](WallSet& w) { w.add(make_rectangle_mesh(r, 4, 4), 2, "thin"); }},
          {"box mesh", [](WallSet& w) {
             Box b;
             b.centre = Vec3(0, 0, -0.02);  // its top face in z = 0
             b.half = Vec3(0.02, 0.02, 0.02);
             w.add(make_box_mesh(b), 2, "thin");
           }}};
}

/// The largest time step the engine allows for a glass bead on the grain-obstacle pair.
double largest_dt() {
  Simulation sim(basic_params(1e-9), paper_pairs(false), paper_materials());
  sim.add_particle(Vec3::Zero(), Vec3::Zero(), kRadius, 0);
  return sim.params().max_dt_fraction * sim.time_step_limit().dt_critical;
}

struct Shot {
  bool error = false;
  bool crossed = false;  // the centre ended below the surface z = 0
  std::string what;
  double safe_speed = 0;  // f r omega_1
};

/// Fires a grain (the grain-obstacle pair of Table 1(b), no friction) straight down at speed v
/// onto the wall's surface z = 0 from a start whose distance is shifted by `phase` of a step.
Shot fire(const Wallcase& wc, double v, double phase, double guard) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.2);
  prm.max_wall_overlap_fraction = guard;
  Simulation sim(prm, paper_pairs(false), paper_materials());
  wc.add(sim.walls());
  const double dt = largest_dt();
  const double z0 = kRadius + 1e-4 + phase * v * dt;
  sim.add_particle(Vec3(0.003, 0.002, z0), Vec3(0, 0, -v), kRadius, 0);
  sim.set_dt(dt);
  Shot s;
  s.safe_speed = guard * kRadius * std::sqrt(25000 / sphere_mass());
  try {
    sim.setup();
    // long enough to reach the wall and, rebounding, leave it (or to pass well through it)
    const long steps = long((1e-4 + 0.01) / (v * dt)) + long(4 * wb_duration(25000, 0.5,
                                                                              sphere_mass()) / dt);
    for (long k = 0; k < steps && sim.particles().x[0][2] > -0.01; ++k) sim.step();
  } catch (const Error& e) {
    s.error = true;
    s.what = e.what();
    return s;
  }
  s.crossed = sim.particles().x[0][2] < 0;
  return s;
}

}  // namespace

TEST(Tunnel, ThinWallsAreNeverCrossedSilently) {
  const double omega1 = std::sqrt(25000 / sphere_mass());
  for (const Wallcase& wc : thin_walls())
    for (double guard : {0.05, 0.5, 1.0})  // smallest tested, default, largest allowed
      for (double v : {1.0, 3.0, 10.0, 20.0, 30.0, 50.0, 100.0, 150.0, 200.0}) {
        int errors = 0;
        for (int ph = 0; ph < 20; ++ph) {
          const Shot s = fire(wc, v, ph / 20.0, guard);
          const std::string at = std::string(wc.name) + ", guard " + std::to_string(guard) +
                                 ", " + std::to_string(v) + " m/s, phase " + std::to_string(ph);
          EXPECT_FALSE(s.crossed) << at << ": crossed without an error";
          errors += s.error;
          if (s.error) {
            EXPECT_NE(s.what.find("particle id 0"), std::string::npos) << at << ": " << s.what;
            EXPECT_NE(s.what.find("'thin'"), std::string::npos) << at << ": " << s.what;
          }
          if (s.error && s.what.find("centre passed through thin") != std::string::npos) {
            // the stated safe speed is the one the physics gives
            EXPECT_NE(s.what.find(std::to_string(s.safe_speed).substr(0, 4)), std::string::npos)
                << at << ": " << s.what;
          }
        }
        // below the safe speed (with the step's own margin) a grain is always stopped in time
        if (v < 0.9 * guard * kRadius * omega1) {
          EXPECT_EQ(errors, 0) << wc.name << ", guard " << guard << ", " << v << " m/s";
        }
        // far above it, the grain is always stopped by an error (guard or crossing)
        if (v > 1.5 * kRadius * omega1) {
          EXPECT_EQ(errors, 20) << wc.name << ", guard " << guard << ", " << v << " m/s";
        }
      }
}

// At the largest guard (1: the centre may reach the surface) only the crossing check can stop a
// grain that is too fast (50 m/s needs an overlap of 1.6 r to stop on the loading branch).
TEST(Tunnel, CrossingIsReportedWithTheSafeSpeed) {
  const Wallcase wc = thin_walls()[1];
  int crossings = 0;
  for (int ph = 0; ph < 20; ++ph) {
    const Shot s = fire(wc, 50, ph / 20.0, 1.0);  // 1.4 mm a step: under a radius
    EXPECT_TRUE(s.error);
    if (s.what.find("passed through thin wall 'thin'") != std::string::npos) {
      ++crossings;
      EXPECT_NE(s.what.find("largest safe normal speed"), std::string::npos) << s.what;
    }
  }
  EXPECT_EQ(crossings, 20);
}

// A step longer than a radius with a thin wall in the scene is refused before it can jump one.
TEST(Tunnel, StepLongerThanTheRadiusIsRefused) {
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.5);
  Simulation sim(prm, paper_pairs(false), paper_materials());
  thin_walls()[1].add(sim.walls());
  const double dt = largest_dt();
  const double v = 2 * kRadius / dt;  // two radii per step, far from the wall
  sim.add_particle(Vec3(0.1, 0.1, 0.2), Vec3(0, 0, -v), kRadius, 0);
  sim.set_dt(dt);
  sim.setup();
  try {
    for (int k = 0; k < 1000; ++k) sim.step();
    FAIL() << "a step of two radii with a thin wall present was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("more than its radius"), std::string::npos) << what;
    EXPECT_NE(what.find("r / dt"), std::string::npos) << what;
  }
}
