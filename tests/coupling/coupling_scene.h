#pragma once
// Small coupled scenes for the coupling tests: glass beads (Table 1(b) pairs, materials 0 grain,
// 1 wall, 2 obstacle) hitting a clamped elastic box (x_front = 0, base y = 0, centred on z = 0),
// no gravity. A grain "stream" is one bead per lane on a (y, z) grid in front of the upstream face
// x = 0, all moving at +v along x, starting at staggered distances so that they arrive one after
// the other (every lane once: beads never meet each other).
#include <structure/elastic_obstacle.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "coupling/balances.h"
#include "coupling/coupled_solver.h"
#include "coupling/surface_wall.h"
#include "dem/test_util.h"

namespace coupling::testing {

using dem::testing::kRadius;

struct Block {
  double thickness = 0.005, height = 0.04, width = 0.04;  // m (default: the app's plate)
  double E = 70e9, nu = 0.33, rho = 2700;                 // aluminium
  unsigned refinement = 0;
  double rayleigh_stiffness = 0;  // s
  /// the structure's time integrator; 1 (trapezoidal) for the tests of exact energy balances
  /// and of the synchronous scheme, whose split step needs it
  double rho_infinity = 1.0;
};

inline structure::Parameters block_params(const Block& b) {
  structure::Parameters p;
  p.material = {b.E, b.nu, b.rho};
  p.geometry.thickness = b.thickness;
  p.geometry.height = b.height;
  p.geometry.width = b.width;
  p.geometry.x_front = 0;
  p.geometry.base_y = 0;
  p.geometry.z_centre = 0;
  p.fe_degree = 2;
  p.refinement = b.refinement;
  p.rayleigh_stiffness = b.rayleigh_stiffness;
  p.rho_infinity = b.rho_infinity;
  return p;
}

inline std::unique_ptr<dem::Simulation> make_sim(double dt, bool track_energy = false,
                                                 const dem::Vec3& gravity = dem::Vec3::Zero()) {
  dem::SimulationParams sp = dem::testing::basic_params(dt, gravity, 0.1);
  sp.track_energy = track_energy;
  return std::make_unique<dem::Simulation>(sp, dem::testing::paper_pairs(true),
                                           dem::testing::paper_materials());
}

/// Beads on lanes (y_i, z_j) at x = -(r + gap + k spacing), k a fixed permutation of the lanes;
/// returns the time by which the last one has arrived.
inline double add_stream(dem::Simulation& sim, const std::vector<double>& ys,
                         const std::vector<double>& zs, double v, double spacing, double gap) {
  const int n = int(ys.size() * zs.size());
  int k = 0;
  for (std::size_t i = 0; i < ys.size(); ++i)
    for (std::size_t j = 0; j < zs.size(); ++j, ++k) {
      const int order = (7 * k + 3) % n;  // spread the arrivals over the face (7 coprime to n)
      sim.add_particle({-(kRadius + gap + order * spacing), ys[i], zs[j]}, {v, 0, 0}, kRadius, 0);
    }
  return (gap + (n - 1) * spacing) / v;
}

/// Lane coordinates: n lanes centred in [lo, hi] at pitch p.
inline std::vector<double> lanes(int n, double centre, double pitch) {
  std::vector<double> c;
  for (int i = 0; i < n; ++i) c.push_back(centre + (i - 0.5 * (n - 1)) * pitch);
  return c;
}

/// A coupled run: parameters (outlive the obstacle), obstacle, DEM and solver, with the summed
/// contact force on the obstacle wall recorded every DEM step.
struct CoupledRun {
  structure::Parameters prm;
  std::unique_ptr<structure::ElasticObstacle> obstacle;
  std::unique_ptr<dem::Simulation> sim;
  std::unique_ptr<CoupledSolver> solver;
  std::vector<dem::Vec3> force;  // per DEM step, on the wall (N)
  std::vector<int> contacts;

  CoupledRun(const Block& b, double dt, const CouplingParams& cp, bool track_energy = false,
             const dem::Vec3& gravity = dem::Vec3::Zero())
      : prm(block_params(b)) {
    obstacle = std::make_unique<structure::ElasticObstacle>(prm);
    obstacle->setup();
    sim = make_sim(dt, track_energy, gravity);
    solver = std::make_unique<CoupledSolver>(*sim, *obstacle, cp);
    solver->set_step_observer([this](const dem::Simulation&, const dem::Wall& w) {
      force.push_back(w.force);
      contacts.push_back(w.n_contacts);
    });
  }
};

/// The rigid reference: the same surface as a static mesh wall (or a dem::Box), same DEM.
struct RigidRun {
  std::unique_ptr<dem::Simulation> sim;
  int wall = -1;
  std::vector<dem::Vec3> force;
  RigidRun(const Block& b, double dt, bool box) {
    sim = make_sim(dt);
    if (box) {
      dem::Box bx;
      bx.centre = {b.thickness / 2, b.height / 2, 0};
      bx.half = {b.thickness / 2, b.height / 2, b.width / 2};
      wall = sim->walls().add(bx, 2, "rigid_box");
    } else {
      const structure::Parameters prm = block_params(b);
      structure::ElasticObstacle ob(prm);
      ob.setup();
      const InterfaceSurface s = make_interface_surface(ob);
      wall = sim->walls().add(make_wall_mesh(s, s.reference), 2, "rigid_mesh");
    }
  }
  void run(long steps) {
    for (long s = 0; s < steps; ++s) {
      sim->step();
      force.push_back(sim->walls().walls[std::size_t(wall)].force);
    }
  }
};

/// || a - b ||_2 / || b ||_2 of the x components over the common length.
inline double history_difference(const std::vector<dem::Vec3>& a, const std::vector<dem::Vec3>& b) {
  double num = 0, den = 0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    num += (a[k].x() - b[k].x()) * (a[k].x() - b[k].x());
    den += b[k].x() * b[k].x();
  }
  return std::sqrt(num / den);
}

inline double mean_x(const std::vector<dem::Vec3>& f) {
  double s = 0;
  for (const auto& v : f) s += v.x();
  return s / double(f.size());
}

}  // namespace coupling::testing
