// The canal scene builder (apps/common/canal_scene.h) and the drag study's parameter handling
// (apps/common/study_parameters.h): walls and gate, bead placement (no overlap, radius scatter,
// count from the tank volume), the mass balance of a short outflow run, and input validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "canal_scene.h"
#include "study_parameters.h"
#include "prm_compare.h"

namespace {

using dem::Vec3;

// A tiny canal: 300 beads, 0.1 m tank, 0.15 m flow zone, 6 cm wide, obstacle near the end.
canal::CanalParams tiny() {
  canal::CanalParams p;
  p.tank_length = 0.1;
  p.flow_length = 0.15;
  p.width = 0.06;
  p.wall_height = 0.1;
  p.l_o = 0.02;
  p.h_o = 0.02;
  p.thickness = 0.01;
  p.face_from_end = 0.03;
  p.n_particles = 300;
  p.dt_fraction = 0.2;
  return p;
}

TEST(CanalScene, WallsObstacleAndGravity) {
  auto p = tiny();
  const auto sc = canal::build_canal(p);
  const auto& ws = sc.sim->walls();
  for (const char* name : {"base", "left wall", "right wall", "tank back wall", "gate", "obstacle"})
    EXPECT_GE(ws.find(name), 0) << name;
  EXPECT_EQ(ws.size(), 6u);
  // base: normal +y at y = 0, spans the canal length
  const auto& base = ws.rectangles[ws.walls[sc.geom.wall_base].index];
  EXPECT_NEAR(base.u.cross(base.v).dot(Vec3::UnitY()), 1.0, 1e-12);
  EXPECT_NEAR(2 * base.half_v, 0.25, 1e-12);
  // lateral walls face the grains: +z at z = 0, -z at z = W
  const auto& l = ws.rectangles[ws.walls[sc.geom.wall_left].index];
  const auto& r = ws.rectangles[ws.walls[sc.geom.wall_right].index];
  EXPECT_NEAR(l.u.cross(l.v).z(), 1.0, 1e-12);
  EXPECT_NEAR(r.u.cross(r.v).z(), -1.0, 1e-12);
  EXPECT_NEAR(r.centre.z(), 0.06, 1e-12);
  // the gate: a box whose upstream face closes the tank at x = tank length, from the base to the
  // wall height, across the width, at rest until opened
  const auto& gw = ws.walls[sc.geom.wall_gate];
  ASSERT_EQ(gw.kind, dem::WallKind::Box);
  const auto& g = ws.boxes[gw.index];
  EXPECT_NEAR(g.centre.x() - g.half.x(), 0.1, 1e-12);
  EXPECT_NEAR(2 * g.half.x(), p.gate_thickness, 1e-12);
  EXPECT_NEAR(g.centre.y() - g.half.y(), 0.0, 1e-12);
  EXPECT_NEAR(2 * g.half.y(), p.wall_height, 1e-12);
  EXPECT_NEAR(2 * g.half.z(), p.width, 1e-12);
  EXPECT_EQ(gw.velocity.norm(), 0.0);
  // materials: walls 1 (grain-wall pair), obstacle 2 (grain-obstacle pair), Table 1(b)
  EXPECT_EQ(gw.material, 1);
  EXPECT_EQ(ws.walls[sc.geom.wall_obstacle].material, 2);
  EXPECT_DOUBLE_EQ(sc.sim->pairs()(0, 1).kn1, 964);
  EXPECT_DOUBLE_EQ(sc.sim->pairs()(0, 2).ks1, 6490);
  EXPECT_NEAR(sc.sim->pairs()(0, 0).mu, std::tan(30 * M_PI / 180), 1e-12);
  // frontal obstacle: upstream face at x_end - face_from_end, on the centre line, on the base
  const auto& b = ws.boxes[ws.walls[sc.geom.wall_obstacle].index];
  EXPECT_NEAR(b.centre.x() - b.half.x(), 0.25 - 0.03, 1e-12);
  EXPECT_NEAR(b.centre.y() - b.half.y(), 0.0, 1e-12);
  EXPECT_NEAR(b.centre.z(), 0.03, 1e-12);
  EXPECT_NEAR(2 * b.half.z(), 0.02, 1e-12);
  // gravity 9.81 (sin 43, -cos 43, 0)
  EXPECT_NEAR(sc.geom.gravity.x(), 9.81 * std::sin(43 * M_PI / 180), 1e-12);
  EXPECT_NEAR(sc.geom.gravity.y(), -9.81 * std::cos(43 * M_PI / 180), 1e-12);
  // dt is the requested fraction of the critical step (Walton-Braun k2 = 100 000 N/m)
  EXPECT_NEAR(sc.sim->params().dt, 0.2 * sc.dt_critical, 1e-18);
}

TEST(CanalScene, FortyFiveDegreeObstacleHasAnEdgeUpstream) {
  auto p = tiny();
  p.obstacle_shape = "45deg";
  const auto sc = canal::build_canal(p);
  const auto& b = sc.sim->walls().boxes[sc.sim->walls().walls[sc.geom.wall_obstacle].index];
  // the eight corners: the most upstream one at x = face_x, projected width l_o across z
  double xmin = 1e9, zmin = 1e9, zmax = -1e9;
  for (int c = 0; c < 8; ++c) {
    const Vec3 l((c & 1 ? 1 : -1) * b.half.x(), (c & 2 ? 1 : -1) * b.half.y(),
                 (c & 4 ? 1 : -1) * b.half.z());
    const Vec3 x = b.centre + b.rot * l;
    xmin = std::min(xmin, x.x()), zmin = std::min(zmin, x.z()), zmax = std::max(zmax, x.z());
  }
  EXPECT_NEAR(xmin, sc.geom.face_x, 1e-12);
  EXPECT_NEAR(zmax - zmin, p.l_o, 1e-12);
}

// open_gate lifts the gate along +y at gate_opening / gate_opening_time and stops it exactly at
// the opening, whatever the step phase of the stop
TEST(CanalScene, GateRisesToItsOpeningAndStops) {
  auto p = tiny();
  p.gate_opening = 0.012;
  p.gate_opening_time = 2.5e-4;  // not a whole number of steps
  auto sc = canal::build_canal(p);
  auto& sim = *sc.sim;
  sim.setup();
  for (int k = 0; k < 10; ++k) sim.step();
  const auto& gw = sim.walls().walls[sc.geom.wall_gate];
  const auto& g = sim.walls().boxes[gw.index];
  const double y0 = g.centre.y(), t_open = sim.time();
  canal::open_gate(sim, p, sc.geom);
  EXPECT_NEAR(gw.velocity.y(), 0.012 / 2.5e-4, 1e-9);
  const double dt = sim.params().dt;
  while (sim.time() + dt < t_open + 0.5 * p.gate_opening_time) sim.step();
  // halfway: the gate has risen by the speed times the time since it opened
  EXPECT_NEAR(g.centre.y() - y0, (sim.time() - t_open) * 0.012 / 2.5e-4, 1e-12);
  while (sim.time() < t_open + 2 * p.gate_opening_time) sim.step();
  EXPECT_NEAR(g.centre.y() - y0, 0.012, 1e-12);
  EXPECT_EQ(gw.velocity.norm(), 0.0);
  // its lower face is the slot's top
  EXPECT_NEAR(g.centre.y() - g.half.y(), 0.012, 1e-12);
}

TEST(CanalScene, BeadsWithoutOverlapAndWithTheRadiusScatter) {
  auto p = tiny();
  p.n_particles = 2000;
  p.tank_length = 0.2;
  const auto sc = canal::build_canal(p);
  const auto& P = sc.sim->particles();
  ASSERT_EQ(P.size(), 2000u);
  const double R = p.radius, dR = p.radius_scatter;
  double sum = 0, sum2 = 0, rmin = 1, rmax = 0;
  for (double r : P.r) sum += r, sum2 += r * r, rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  const double n = double(P.size()), mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // uniform in [R(1-dR), R(1+dR)]: mean R, std dR R / sqrt(3); 2000 samples: 5 % on the std
  EXPECT_GE(rmin, R * (1 - dR));
  EXPECT_LE(rmax, R * (1 + dR));
  EXPECT_NEAR(mean, R, 3 * dR * R / std::sqrt(3 * n));
  EXPECT_NEAR(sd, dR * R / std::sqrt(3.0), 0.05 * dR * R / std::sqrt(3.0));
  // no pair overlaps, nothing crosses a wall, everything in the tank
  for (std::size_t i = 0; i < P.size(); ++i) {
    EXPECT_GE(P.x[i].y(), P.r[i]);
    EXPECT_GE(P.x[i].z(), P.r[i]);
    EXPECT_LE(P.x[i].z(), p.width - P.r[i]);
    EXPECT_GE(P.x[i].x(), P.r[i]);
    EXPECT_LE(P.x[i].x(), p.tank_length - P.r[i]);
    for (std::size_t j = i + 1; j < P.size(); ++j)
      ASSERT_GT((P.x[i] - P.x[j]).norm(), P.r[i] + P.r[j]) << i << " " << j;
  }
  // the lowest sites fill first: grains sit against the gate and the base
  double xmax = 0;
  for (const auto& x : P.x) xmax = std::max(xmax, x.x());
  EXPECT_GT(xmax, p.tank_length - 2.2 * 1.05 * R * (1 + dR));
  // same seed, same scene; another seed, another one
  const auto again = canal::build_canal(p);
  EXPECT_EQ(again.sim->particles().x[123], P.x[123]);
  p.seed = 2;
  EXPECT_NE(canal::build_canal(p).sim->particles().x[123], P.x[123]);
}

TEST(CanalScene, CountFromTankVolume) {
  canal::CanalParams p;
  p.n_particles = 0;
  p.fill_volume = 0.015;
  p.fill_solid_fraction = 0.565;
  // 15 l at Phi = 0.565 of beads of radius 2.466 mm (<r^3> = R^3 (1 + dR^2)): about 135 000
  const long n = canal::requested_particles(p);
  const double v = 4.0 / 3.0 * M_PI * std::pow(2.466e-3, 3) * (1 + 0.02 * 0.02);
  EXPECT_EQ(n, std::lround(0.015 * 0.565 / v));
  EXPECT_NEAR(double(n), 135000, 1500);
  p.n_particles = 777;
  EXPECT_EQ(canal::requested_particles(p), 777);
  // too many beads for the tank: a clear error
  auto t = tiny();
  t.n_particles = 100000;
  try {
    canal::build_canal(t);
    FAIL() << "expected an error";
  } catch (const dem::Error& e) {
    EXPECT_NE(std::string(e.what()).find("n_particles"), std::string::npos) << e.what();
  }
}

TEST(CanalScene, ShortRunKeepsTheMassBalance) {
  auto p = tiny();
  p.gate_opening = p.wall_height;  // the whole gate lifted: the tank empties
  p.gate_opening_time = 0.005;
  auto sc = canal::build_canal(p);
  auto& sim = *sc.sim;
  sim.setup();
  canal::MassBalance mb;
  mb.init(sim);
  EXPECT_NEAR(mb.mass_inserted(), sc.mass_inserted, 1e-12 * sc.mass_inserted);
  // a few beads placed past the canal's end leave the domain at once: the balance must see them
  for (int k = 0; k < 5; ++k) {
    sim.particles_mutable().x[k] = Vec3(0.25 + 0.001, 0.005 + 0.006 * k, 0.03);
    sim.particles_mutable().v[k] = Vec3(1.0, -0.5, 0.0);
  }
  sim.invalidate_lists();
  const long steps = 8000;
  for (long s = 1; s <= steps; ++s) {
    sim.step();
    if (sim.walls().walls[sc.geom.wall_gate].move_until > 1e30 && sim.time() >= 0.02)
      canal::open_gate(sim, p, sc.geom);
    if (s % 200 == 0) {
      ASSERT_NO_THROW(mb.check(sim)) << "step " << s;
    }
  }
  EXPECT_GE(mb.removed(), 5u);
  EXPECT_EQ(sim.particles().size() + mb.removed(), mb.inserted());
  EXPECT_NEAR(mb.mass_in_canal() + mb.mass_removed(), mb.mass_inserted(), 1e-12);
  EXPECT_EQ(mb.removed(), sim.removed_count());
  // the flow left the tank once the gate rose at 0.02 s
  double xmax = 0;
  for (const auto& x : sim.particles().x) xmax = std::max(xmax, x.x());
  EXPECT_GT(sim.time(), 0.02);
  EXPECT_GT(xmax, p.tank_length);
}

TEST(CanalScene, BadParametersNameTheValue) {
  auto expect_error = [](canal::CanalParams p, const char* what) {
    try {
      canal::validate(p);
      FAIL() << "expected an error for " << what;
    } catch (const dem::Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto p = tiny();
  p.dt_fraction = 0.8;
  expect_error(p, "dt_fraction");
  p = tiny();
  p.obstacle_shape = "round";
  expect_error(p, "round");
  p = tiny();
  p.radius_scatter = -0.1;
  expect_error(p, "radius_scatter");
  p = tiny();
  p.grain_grain.en = 1.5;
  expect_error(p, "grain-grain");
  // the energy ledger with sleeping grains: contradictory, both entries named
  p = tiny();
  p.track_energy = true;
  p.sleep_speed = 1e-3;
  expect_error(p, "'Output/Energy ledger' (track_energy)");
  expect_error(p, "Time/Sleep speed");
}

TEST(DragStudyParameters, DefaultsArePaperAndQuickReduces) {
  canal::StudyParameters prm;
  const auto paper = prm.get();
  EXPECT_EQ(paper.scene.n_particles, 135000);
  EXPECT_DOUBLE_EQ(paper.scene.slope_deg, 43);
  EXPECT_DOUBLE_EQ(paper.scene.width, 0.2);
  EXPECT_DOUBLE_EQ(paper.scene.tank_length + paper.scene.flow_length, 2.0);
  EXPECT_DOUBLE_EQ(paper.scene.grain_wall.kn1, 964);
  EXPECT_EQ(paper.ds_over_lo.size(), 5u);
  canal::StudyParameters q;
  q.apply_preset("quick");
  const auto quick = q.get();
  EXPECT_LT(quick.scene.n_particles, 20000);
  EXPECT_EQ(quick.preset, "quick");
  // --set overrides, and the documentation lists every entry
  q.set("Obstacle/Shape=45deg");
  q.set("Contact/Grain-wall/phi = 25");
  EXPECT_EQ(q.get().scene.obstacle_shape, "45deg");
  EXPECT_DOUBLE_EQ(q.get().scene.grain_wall.phi_deg, 25);
  std::ostringstream doc;
  q.print(doc);
  EXPECT_NE(doc.str().find("Deposition kinetic energy ratio"), std::string::npos);
  EXPECT_NE(doc.str().find("Table 1(a)"), std::string::npos);
}

TEST(DragStudyParameters, BadValuesGiveAClearError) {
  auto message = [](const std::string& assignment) {
    canal::StudyParameters prm;
    try {
      prm.set(assignment);
      prm.get();
    } catch (const dem::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // out of range: names the entry, the value and the range
  const auto m = message("Obstacle/Height=-1");
  EXPECT_NE(m.find("Obstacle/Height"), std::string::npos) << m;
  EXPECT_NE(m.find("-1"), std::string::npos) << m;
  EXPECT_NE(m.find("0.001"), std::string::npos) << m;
  EXPECT_NE(message("Obstacle/Shape=round").find("45deg"), std::string::npos);
  EXPECT_NE(message("Obstacle/Heigth=0.1").find("unknown parameter"), std::string::npos);
  EXPECT_NE(message("no equals sign").find("Section/Entry=value"), std::string::npos);
  // consistent individually, inconsistent together
  const auto w = message("Canal/Flow zone length=0.3");
  EXPECT_NE(w.find("Flow zone length"), std::string::npos) << w;
  canal::StudyParameters prm;
  EXPECT_THROW(prm.apply_preset("fast"), dem::Error);
}

TEST(DragStudyParameters, ResumeMayChangeOnlyNonPhysicsEntries) {
  canal::StudyParameters a;
  std::ostringstream ta;
  a.print(ta);
  EXPECT_DOUBLE_EQ(a.get().scene.max_wall_overlap, 0.9);
  // the guard and the output cadence may change, nothing else
  canal::StudyParameters b;
  b.set("Time/Maximum wall overlap=0.95");
  b.set("Output/VTK interval=0.1");
  std::ostringstream tb;
  b.print(tb);
  auto d = apps_prm::differences(ta.str(), tb.str());
  EXPECT_EQ(d.allowed.size(), 2u);
  EXPECT_TRUE(d.refused.empty());
  canal::StudyParameters c;
  c.set("Time/Time step fraction=0.05");
  std::ostringstream tc;
  c.print(tc);
  d = apps_prm::differences(ta.str(), tc.str());
  ASSERT_EQ(d.refused.size(), 1u);
  EXPECT_NE(d.refused[0].find("Time/Time step fraction: '0.1' -> '0.05'"), std::string::npos)
      << d.refused[0];
  // an entry the checkpoint's text lacks (written before it existed) is allowed only if it may
  // change
  std::string old_text = ta.str();
  const auto at = old_text.find("set Maximum wall overlap");
  old_text.erase(at, old_text.find('\n', at) - at);
  d = apps_prm::differences(old_text, ta.str());
  EXPECT_EQ(d.allowed.size(), 1u);
  EXPECT_TRUE(d.refused.empty());
  const auto entries = apps_prm::entries("subsection A\n  set x = 1 # c\n  subsection B\n"
                                         "    set y = two words\n  end\nend\n");
  EXPECT_EQ(entries.at("A/x"), "1");
  EXPECT_EQ(entries.at("A/B/y"), "two words");
}

}  // namespace

// A deposit settled with obstacle A (a 2 cm frontal plate) and given obstacle B (a 3 cm 45 deg
// prism) by load_checkpoint's replace_walls equals the deposit settled in a scene built with B:
// the obstacle is far downstream of the tank, so the deposit never touches it, and after the gate
// opens and the flow runs into B both runs stay bitwise equal.
TEST(ObstacleReplacement, SwappedDepositEqualsADepositBuiltWithIt) {
  auto a = tiny();
  auto b = tiny();
  b.obstacle_shape = "45deg";
  b.h_o = 0.03;
  const long settle = 3000, flow = 30000;  // 0.03 s, then 0.33 s (the gate rises in 0.1 s)
  const std::string ckpt = ::testing::TempDir() + "obstacle_swap.ckpt";
  auto run_flow = [&](canal::CanalScene& sc) {
    canal::open_gate(*sc.sim, b, sc.geom);
    for (long s = 0; s < flow; ++s) sc.sim->step();
  };
  // A's deposit, saved; B placed in it
  auto sa = canal::build_canal(a);
  sa.sim->setup();
  for (long s = 0; s < settle; ++s) sa.sim->step();
  sa.sim->save_checkpoint(ckpt);
  auto swapped = canal::build_canal(b);
  EXPECT_THROW(swapped.sim->load_checkpoint(ckpt), dem::Error);  // not without naming it
  swapped.sim->load_checkpoint(ckpt, {"obstacle"});
  run_flow(swapped);
  // B's own deposit; its lists rebuilt where the replacement rebuilds the swapped run's (the
  // list build times set the summation order, hence the last bits)
  auto direct = canal::build_canal(b);
  direct.sim->setup();
  for (long s = 0; s < settle; ++s) direct.sim->step();
  direct.sim->invalidate_lists();
  run_flow(direct);
  const auto& P = swapped.sim->particles();
  const auto& Q = direct.sim->particles();
  ASSERT_EQ(P.size(), Q.size());
  double reached = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    ASSERT_EQ(P.id[i], Q.id[i]);
    EXPECT_EQ(P.x[i], Q.x[i]) << "particle " << P.id[i];
    EXPECT_EQ(P.v[i], Q.v[i]) << "particle " << P.id[i];
    reached = std::max(reached, P.x[i].x());
  }
  const auto& wb = swapped.sim->walls().walls[swapped.geom.wall_obstacle];
  EXPECT_EQ(wb.force, direct.sim->walls().walls[direct.geom.wall_obstacle].force);
  EXPECT_EQ(swapped.sim->walls().boxes[wb.index].half.y(), 0.015);
  EXPECT_GT(reached, swapped.geom.face_x - 0.02) << "the flow should reach obstacle B";
}
