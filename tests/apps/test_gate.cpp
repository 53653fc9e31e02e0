// The tank's gate (apps/common/canal_scene.h, open_gate): lifted to a slot at the base, it holds
// a bead larger than the slot and lets a smaller one through.
#include <gtest/gtest.h>

#include <cmath>

#include "canal_scene.h"

namespace {

using dem::Vec3;

// One bead of radius r in a short canal, against the gate on the base; the gate opens to `slot`
// at t = 2 ms in 1 ms; returns the bead's x after 0.1 s (or +inf once it has left the domain).
double bead_after_gate(double r, double slot) {
  canal::CanalParams p;
  p.tank_length = 0.05;
  p.flow_length = 0.15;
  p.width = 0.03;
  p.wall_height = 0.05;
  p.obstacle = false;
  p.l_o = p.h_o = p.thickness = 0.01;
  p.radius = r;
  p.radius_scatter = 0;
  p.n_particles = 1;
  p.gate_opening = slot;
  p.gate_opening_time = 1e-3;
  p.dt_fraction = 0.2;
  auto sc = canal::build_canal(p);
  auto& sim = *sc.sim;
  sim.setup();
  bool opened = false;
  while (sim.time() < 0.1) {
    sim.step();
    if (!opened && sim.time() >= 2e-3) canal::open_gate(sim, p, sc.geom), opened = true;
    if (sim.particles().size() == 0) return INFINITY;
  }
  return sim.particles().x[0].x();
}

}  // namespace

// A bead of diameter 2r = 4.932 mm: a slot of 0.8 x its diameter holds it against the gate's lower
// edge (it stays in the tank, x < x_gate = 0.05 m); a slot of 1.2 x lets it out into the flow zone.
TEST(GateSlot, HoldsABeadLargerThanTheSlotAndPassesASmallerOne) {
  const double r = 2.466e-3;
  const double held = bead_after_gate(r, 0.8 * 2 * r);
  EXPECT_LT(held, 0.05) << "a bead larger than the slot passed";
  EXPECT_GT(held, 0.05 - 2 * r) << "the held bead should rest against the gate";
  const double passed = bead_after_gate(r, 1.2 * 2 * r);
  EXPECT_GT(passed, 0.05 + 0.01) << "a bead smaller than the slot stayed in the tank";
}
