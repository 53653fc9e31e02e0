#pragma once
// Small scene builders shared by the DEM tests. Glass beads of Favier et al. 2009 by default.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "dem/simulation.h"

namespace dem::testing {

constexpr double kRadius = 2.466e-3;  // m
constexpr double kDensity = 2500;     // kg/m^3

inline double sphere_mass(double r = kRadius, double rho = kDensity) {
  return rho * 4.0 / 3.0 * M_PI * r * r * r;
}

/// Materials: 0 grain, 1 wall (canal), 2 obstacle; pairs from Table 1(b).
inline std::vector<Material> paper_materials() {
  return {{"grain", kDensity, 1e7, 0.21}, {"wall", kDensity, 1e7 / 26, 0.31},
          {"obstacle", kDensity, 1e7, 0.34}};
}
inline PairTable paper_pairs(bool friction = true) {
  PairTable t(3);
  const double f = friction ? 1.0 : 0.0;
  t.set(0, 0, make_pair_params(25000, 0.5, 5250 * f, 30 * f, "grain-grain"));
  t.set(0, 1, make_pair_params(964, 0.5, 566 * f, 19 * f, "grain-wall"));
  t.set(0, 2, make_pair_params(25000, 0.5, 6490 * f, 18 * f, "grain-obstacle"));
  // wall-wall and obstacle pairs never occur; set them so the table is complete
  t.set(1, 1, make_pair_params(964, 0.5, 566, 19));
  t.set(1, 2, make_pair_params(964, 0.5, 566, 19));
  t.set(2, 2, make_pair_params(25000, 0.5, 6490, 18));
  return t;
}

/// A single-material table with one pair for particles and walls alike.
inline PairTable single_pair(double kn, double en, double ks, double phi) {
  PairTable t(1);
  t.set(0, 0, make_pair_params(kn, en, ks, phi));
  return t;
}
inline std::vector<Material> single_material(double rho = kDensity) {
  return {{"grain", rho, 1e7, 0.21}};
}

inline SimulationParams basic_params(double dt, Vec3 g = Vec3::Zero(), double half = 0.1) {
  SimulationParams p;
  p.dt = dt;
  p.gravity = g;
  p.domain_lo = Vec3::Constant(-half);
  p.domain_hi = Vec3::Constant(half);
  return p;
}

/// Walton-Braun binary contact: w_i = sqrt(k_i / m*), duration pi/(2 w1) + pi/(2 w2).
inline double wb_duration(double k1, double en, double m_eff) {
  const double k2 = k1 / (en * en);
  return M_PI / 2 / std::sqrt(k1 / m_eff) + M_PI / 2 / std::sqrt(k2 / m_eff);
}

/// A grain's end state after a run against walls, and when it touched them.
struct GrainOutcome {
  Vec3 x, v, w;
  double t_on = -1, t_off = -1;  // first step with a wall force, first after it without one
  int max_contacts = 0;          // the most contacts of all walls together in one step
};

/// A grain's start and what acts on it: position, velocity, spin, gravity, and how long it runs.
struct GrainMotion {
  const char* name;
  Vec3 x0, v0, w0, g;
  double t_end;
};

/// One grain (material 0) fired at the walls add_walls builds (materials of paper_materials(),
/// the pairs of Table 1(b) with friction), under gravity g, for time t_end at 0.02 x the critical
/// step; contacts and loads are counted over all walls.
inline GrainOutcome run_grain(const std::function<void(WallSet&)>& add_walls, const Vec3& x0,
                              const Vec3& v0, const Vec3& w0, const Vec3& g, double t_end) {
  auto prm = basic_params(1e-9, g, 0.2);
  Simulation sim(prm, paper_pairs(true), paper_materials());
  add_walls(sim.walls());
  sim.add_particle(x0, v0, kRadius, 0);
  sim.particles_mutable().w[0] = w0;
  sim.set_dt(0.02 * sim.time_step_limit().dt_critical);
  sim.setup();
  GrainOutcome o;
  while (sim.time() < t_end) {
    sim.step();
    int n = 0;
    double f = 0;
    for (const Wall& w : sim.walls().walls) {
      n += w.n_contacts;
      f += w.force.norm();
    }
    o.max_contacts = std::max(o.max_contacts, n);
    const bool loaded = f > 0;
    if (loaded && o.t_on < 0) o.t_on = sim.time();
    if (!loaded && o.t_on >= 0 && o.t_off < 0) o.t_off = sim.time();
  }
  o.x = sim.particles().x[0];
  o.v = sim.particles().v[0];
  o.w = sim.particles().w[0];
  return o;
}

}  // namespace dem::testing
