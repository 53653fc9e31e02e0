#pragma once
// Staggered DEM-FEM coupling of the grains (dem::Simulation) and the elastic obstacle
// (structure::ElasticObstacle), sub-cycled: the structure makes one Newmark step of H = n dt for
// every n DEM steps of dt. One coupling interval [t_j, t_j + H] (advance()):
//
//   1. n DEM steps; the obstacle wall moves with constant vertex velocities set at the end of the
//      previous interval; every contact's impulse F_k dt is accumulated at its reference point
//   2. the structure steps t_j -> t_j + H under the impulse average F = J / H (constant over its
//      step: impulse given = impulse received, exactly)
//   3. the surface motion is handed back: vertex velocities (x_target - x_wall) / H, so the wall
//      reaches x_target exactly at the end of the next interval, with
//        WallMotion::lagged     x_target = X + u_{j+1}           (one-interval lag, first order)
//        WallMotion::predicted  x_target = X + u_{j+1} + H v_{j+1} (linear predictor of u_{j+2})
//      (u and v the FE fields at the interface surface's vertices, surface_wall.h)
//
// The scheme is explicit in the interface (conventional serial staggered, CSS): the structure is
// implicit (trapezoidal rule, unconditionally stable), the DEM explicit (dt below its own critical
// step), and the interface stable for H omega_i < 2, omega_i^2 = k_c / m_s with k_c the summed
// contact stiffness and m_s the structure's effective mass at the contacts (the lag makes the
// contact a delayed spring on the structure). Accuracy asks more: H well below the grain-obstacle
// contact duration T_c and the period of the highest structural mode the impacts excite
// (choose_substeps). See docs/structural-response.md.
//
// Balances (CouplingBalance) are kept from the start: impulse (contacts, clamp, structure
// momentum) and energy (structure: W = E_kin + E_strain + D exactly; DEM side: work of the grains
// on the moving wall; their difference is the staggering mismatch).
#include <functional>
#include <string>

#include "coupling/interface_load.h"
#include "dem/simulation.h"

namespace structure {
class ElasticObstacle;
}

namespace coupling {

enum class WallMotion { lagged, predicted };

struct CouplingParams {
  int substeps = 1;                          ///< n: DEM steps per structure step, >= 1
  WallMotion motion = WallMotion::lagged;
  int wall_material = 2;                     ///< DEM material of the obstacle wall
  unsigned surface_subdivisions = 0;         ///< per face edge (0: the element degree)
  std::string wall_name = "elastic_obstacle";
};

/// Running balances since the start of the coupling (SI: N s, J).
struct CouplingBalance {
  dem::Vec3 contact_impulse = dem::Vec3::Zero();  ///< sum of contact impulses on the structure
  dem::Vec3 clamp_impulse = dem::Vec3::Zero();    ///< sum of clamp reaction * H
  dem::Vec3 momentum_initial = dem::Vec3::Zero(); ///< structure momentum int rho v at the start
  dem::Vec3 momentum = dem::Vec3::Zero();         ///< now
  double structure_work = 0;      ///< external_work: sum F . du (work of the grains, FE side)
  double kinetic = 0, strain = 0, damping = 0;    ///< structure E_kin, E_strain, D now
  double energy_initial = 0;      ///< E_kin + E_strain at the start
  double dem_work = 0;            ///< sum F_k . v_wall dt (work of the grains, DEM side)
  double engine_wall_work = 0;    ///< -Wall::work (equals dem_work when energy tracking is on)
  /// W - (E_kin + E_strain - E_0 + D): round-off for the Newmark step
  double structure_residual() const { return structure_work - (kinetic + strain - energy_initial + damping); }
  /// FE-side minus DEM-side work of the grains: what the staggering creates or loses
  double staggering_mismatch() const { return structure_work - dem_work; }
  /// impulse balance residual: momentum change - contact impulse - clamp impulse
  dem::Vec3 impulse_residual() const {
    return momentum - momentum_initial - contact_impulse - clamp_impulse;
  }
};

/// One coupling interval's outcome.
struct IntervalResult {
  double time = 0;                           ///< at the end of the interval (s)
  dem::Vec3 mean_force = dem::Vec3::Zero();  ///< impulse / H of the contacts (N)
  int max_contacts = 0;
  double interface_gap = 0;  ///< max over vertices |x_structure - x_wall| at the interval end (m):
                             ///< the interface error estimate (compare with contact overlaps)
};

class CoupledSolver {
 public:
  /// `obstacle` must be set up; adds the obstacle wall (recording its contacts) to `sim`'s walls.
  /// Call before sim.setup() (or the lists are rebuilt at the next step). The structure's time
  /// step is n * sim.params().dt.
  CoupledSolver(dem::Simulation& sim, structure::ElasticObstacle& obstacle,
                const CouplingParams& prm);

  /// One interval: n DEM steps, impulse accumulated, one structure step, surface motion back.
  IntervalResult advance();
  /// advance() until the DEM time reaches t (s).
  void run_until(double t);

  /// Called after every DEM step with the simulation and the obstacle wall (histories).
  void set_step_observer(std::function<void(const dem::Simulation&, const dem::Wall&)> f) {
    observer_ = std::move(f);
  }

  int wall_index() const { return wall_; }
  double interval() const;              ///< H = n dt (s)
  /// The balances now (the structure's momentum is integrated on this call).
  CouplingBalance balance() const;
  const InterfaceImpulse& last_impulse() const { return impulse_; }
  const InterfaceSurface& surface() const { return surface_; }
  const CouplingParams& params() const { return prm_; }
  long intervals() const { return intervals_; }

 private:
  void hand_back_surface_motion(IntervalResult& r);
  void update_balance();

  dem::Simulation& sim_;
  structure::ElasticObstacle& obstacle_;
  CouplingParams prm_;
  int wall_ = -1;
  InterfaceSurface surface_;
  std::vector<dem::Vec3> x_, v_;  // FE positions and velocities at the surface vertices
  InterfaceImpulse impulse_;
  CouplingBalance balance_;
  long intervals_ = 0;
  std::function<void(const dem::Simulation&, const dem::Wall&)> observer_;
};

/// Sub-cycling ratio n = max(1, floor(min(T_c / points_per_contact,
/// 1 / (f_max points_per_period)) / dt)): H resolves the contact duration T_c (s) and the period of
/// the highest structural frequency of interest f_max (Hz; <= 0: ignored).
int choose_substeps(double dt, double contact_duration, double f_max, int points_per_contact = 20,
                    int points_per_period = 20);

/// Walton-Braun wall contact duration pi/2 (sqrt(m/k1) + sqrt(m/k2)) with stiffnesses in series
/// with a structure stiffness k_s (N/m; infinite: rigid): 1/k_eff = 1/k + 1/k_s. Also the series
/// restitution sqrt(k1_eff / k2_eff) (massless structure, its strain energy given back).
struct SeriesContact {
  double duration, restitution;
};
SeriesContact series_contact(double k1, double e_n, double mass, double k_structure);

}  // namespace coupling
