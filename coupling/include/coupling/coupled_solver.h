#pragma once
// Partitioned DEM-FEM coupling of the grains (dem::Simulation) and the elastic obstacle
// (structure::ElasticObstacle), sub-cycled: the structure makes one generalized-alpha step of
// H = n dt for every n DEM steps of dt (its rho_infinity: structure/generalized_alpha.h). Three schemes (WallMotion), one coupling interval [t_j, t_j + H] each:
//
// WallMotion::synchronous: structure first, no lag between the wall and the FE
// surface when the grains' forces are evaluated:
//   1. the structure steps t_j -> t_{j+1} under the load F_j (the impulse average J_j / H of the
//      previous interval, evaluated with the wall at u_j): u_{j+1}, v*;
//   2. the wall vertices get the velocities (X + u_{j+1} - x_wall) / H, so over the n DEM steps
//      the wall moves from u_j to u_{j+1} (linear in time) and is exactly at u_{j+1} when the
//      interval's last forces are evaluated;
//   3. n DEM steps; the contacts' impulses sum to J_{j+1};
//   4. the load becomes F_{j+1} = J_{j+1} / H and ElasticObstacle::apply_load_change completes
//      the step: v_{j+1} = v* + H/2 M^{-1} (F_{j+1} - F_j).
//   For n = 1 this is velocity Verlet on the whole system (grains and structure kicked by the
//   contact forces evaluated at the same positions, the structure's internal forces drifted by
//   the trapezoidal rule): symplectic, no negative damping from a lag, stable for
//   H omega_i < 2 (omega_i^2 = contact stiffness / the structure's modal mass at the contacts).
//   For n > 1 the interval's impulse acts as one kick at its end, i.e. (n - 1) dt / 2 late on
//   average. The structure has received sum_j (J_j + J_{j+1}) / 2: half of the last interval's
//   impulse is pending (CouplingBalance::pending_impulse) and goes in at the next interval.
//
// WallMotion::lagged, predicted and trial_step (serial staggered): grains first:
//   1. n DEM steps with the wall moving toward the target set at the end of the previous
//      interval; 2. the structure steps under F = J / H; 3. the target becomes
//        lagged     x_target = X + u_{j+1}                  (one-interval lag, first order)
//        predicted  x_target = X + u_{j+1} + (u_{j+1} - u_j)  (linear predictor of u_{j+2})
//        trial_step x_target = X + u*_{j+2}, u*_{j+2} the structure's own step from its state at
//                   t_{j+1} under the load F_{j+1} held (ElasticObstacle::trial_displacement: one
//                   more back-substitution). The wall follows the integrator's dynamics in every
//                   mode, resolved or not; it misses only the response to the load's change over
//                   one interval, (1 - alpha_f) beta H^2 S^-1 (F_{j+2} - F_{j+1}), so the wall
//                   trails the structure by O(H^2 dF) instead of O(H v): second order. The
//                   default.
//   The wall lags the structure by H (lagged): a delayed contact spring k_c on a modal mass m
//   is a negative damping with growth rate about k_c H / (2 m), independent of the mode's
//   frequency. A single bead stream survives it (tests), but in the canal, where tens of beads
//   press on the plate for tenths of a second, the plate's motion grew without bound
//   (docs/structural-response.md, "Interface accuracy"). The predictor extrapolates with the
//   step-mean velocity (u_{j+1} - u_j)/H, not with the end velocity v_{j+1}: the trapezoidal
//   rule's v_{n+1} = 2 du/H - v_n flips sign every step in the mesh modes with H omega >> 1.
//   Both are kept for comparison.
//
// Accuracy asks more than stability: H well below the grain-obstacle contact duration T_c and
// the period of the highest structural mode the impacts excite (choose_substeps).
//
// The synchronous scheme's split step is the trapezoidal rule's: it needs rho_infinity = 1
// (std::invalid_argument otherwise). The lagged and predicted schemes take any rho_infinity.
//
// Balances (CouplingBalance) are kept from the start: impulse (contacts, clamp, structure
// momentum) and energy (structure: W = E_kin + E_strain + D exactly for the trapezoidal rule, plus
// the integrator's dissipation for rho_infinity < 1; DEM side: work of the grains on the moving
// wall; their difference is the staggering mismatch: the load is the transpose of the wall's
// motion, interface_load.h, so without a lag it would be zero).
//
// Checkpoints: the coupled state lives in three places, each saving its own part: the engine
// (dem::Simulation::save_checkpoint: grains, contacts, the mesh wall's vertices and velocities),
// the structure (ElasticObstacle::save_state: u, v, loads, time, work) and this class (save_state:
// the FE surface positions now and one H ago, the balances, the interval count). Resume order:
//   1. build the same scene (walls in the same order),
//   2. set up the ElasticObstacle with the same parameters,
//   3. construct the CoupledSolver with the same CouplingParams (it adds its mesh wall, so the
//      scene's wall count matches the checkpoint's) and set its step observer,
//   4. sim.load_checkpoint(...), obstacle.load_state(...), coupler.load_state(...).
// The resumed run then repeats the uninterrupted one bit for bit at the same thread count.
//
// Over several processes (dem/domain.h, set_domain): the grains are distributed, the structure
// is not (its DoFs are few). Every process holds the obstacle wall and its own grains' contacts
// with it; each interval their impulses are summed over the processes (one reduction,
// InterfaceImpulse::sum_over), the root alone steps the structure and solves the wall's next
// motion, and that motion is broadcast (every process moves its copy of the wall alike). The
// impulse audit and the energy balance close as on one process, on the root.
#include <functional>
#include <memory>
#include <string>

#include "coupling/interface_load.h"
#include "dem/binary_io.h"
#include "dem/simulation.h"

namespace structure {
class ElasticObstacle;
}

namespace coupling {

enum class WallMotion { synchronous, lagged, predicted, trial_step };
inline const char* wall_motion_name(WallMotion m) {
  return m == WallMotion::synchronous ? "synchronous"
         : m == WallMotion::lagged    ? "lagged"
         : m == WallMotion::predicted ? "predicted"
                                      : "trial-step";
}

struct CouplingParams {
  int substeps = 1;                          ///< n: DEM steps per structure step, >= 1
  WallMotion motion = WallMotion::trial_step;
  /// trial_step: the next interval's load in the trial step, 0 held (F_{j+1}), 1 extrapolated
  /// linearly (2 F_{j+1} - F_j), 2 quadratically (3 F_{j+1} - 3 F_j + F_{j-1}). The work the
  /// staggering creates, sum_j F_{j+1} . (du_j - dw_j) with the wall's error e = u - w of the
  /// order's next difference times the step's compliance A = (1 - alpha_f) beta H^2 S^-1, is
  /// about -sum e_j . dF_{j+1}: with order 1, -A sum d2F_j dF_{j+1}, one signed term at each kink
  /// of F(t) (a contact's onset, the loading-unloading switch of the hysteretic law); with
  /// order 2, -A sum d3F_j dF_{j+1} = A sum d2F_j d2F_{j+2} (summation by parts), which vanishes
  /// for isolated kinks (the default: in the quick canal -6.1 uJ of 66 uJ with order 1, +0.54 uJ
  /// of 59 uJ with order 2)
  int trial_load_order = 2;
  int wall_material = 2;                     ///< DEM material of the obstacle wall
  unsigned surface_subdivisions = 0;         ///< per face edge (0: the element degree)
  std::string wall_name = "elastic_obstacle";
};

/// Running balances since the start of the coupling (SI: N s, J).
struct CouplingBalance {
  dem::Vec3 contact_impulse = dem::Vec3::Zero();  ///< sum of contact impulses on the structure
  dem::Vec3 clamp_impulse = dem::Vec3::Zero();    ///< sum of clamp reaction * H
  /// the structure's momentum as its time integrator conserves it
  /// (ElasticObstacle::scheme_momentum; int rho v for the trapezoidal rule), at the start
  dem::Vec3 momentum_initial = dem::Vec3::Zero();
  dem::Vec3 momentum = dem::Vec3::Zero();         ///< now
  double structure_work = 0;      ///< external_work: sum F . du (work of the grains, FE side)
  double kinetic = 0, strain = 0, damping = 0;    ///< structure E_kin, E_strain, D (balance())
  double energy_initial = 0;      ///< E_kin + E_strain at the start
  double dem_work = 0;            ///< sum F_k . v_wall dt (work of the grains, DEM side)
  double engine_wall_work = 0;    ///< -Wall::work (equals dem_work when energy tracking is on)
  /// W - (E_kin + E_strain - E_0 + D): round-off for the trapezoidal rule (rho_infinity = 1);
  /// for rho_infinity < 1 the energy the time integrator removes (>= 0 over a run)
  double structure_residual() const { return structure_work - (kinetic + strain - energy_initial + damping); }
  /// FE-side minus DEM-side work of the grains: what the staggering creates or loses
  double staggering_mismatch() const { return structure_work - dem_work; }
  /// synchronous scheme: the half of the last interval's impulse the structure gets at the
  /// next interval (zero for the other schemes)
  dem::Vec3 pending_impulse = dem::Vec3::Zero();
  /// impulse balance residual: momentum change - (contact impulse - pending) - clamp impulse
  dem::Vec3 impulse_residual() const {
    return momentum - momentum_initial - (contact_impulse - pending_impulse) - clamp_impulse;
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

  /// Over several processes: call on every process alike with the simulation's domain, after
  /// construction and before the first advance(). From then on the structure's state, balance()
  /// and advance()'s `beside` are the root's (the others' structure stays where it started and
  /// runs no `beside`); last_impulse()'s sums are every process's, its contact lists and the
  /// step observer's wall this process's.
  void set_domain(std::shared_ptr<dem::Domain> domain);

  /// One interval: n DEM steps, impulse accumulated, one structure step, surface motion back.
  /// `beside` (optional) is the caller's work that runs while the structure steps and the wall's
  /// next motion is solved, on a second OpenMP thread when there is one (the DEM's threads wait
  /// there otherwise), else one after the other: it must not read the structure's state or loads (they
  /// change meanwhile; take what it needs before the call, e.g. a copy of the displacement whose
  /// stress envelope it computes, ElasticObstacle::update_stress_envelope(u, t)) and must not
  /// write what the structure or the grains read; the results are the same either way.
  IntervalResult advance(const std::function<void()>& beside = {});
  /// advance() until the DEM time reaches t (s).
  void run_until(double t);

  /// Called after every DEM step with the simulation and the obstacle wall (histories).
  void set_step_observer(std::function<void(const dem::Simulation&, const dem::Wall&)> f) {
    observer_ = std::move(f);
  }

  int wall_index() const { return wall_; }
  double interval() const;              ///< H = n dt (s)
  /// The balances now (the structure's momentum and energies are evaluated on this call).
  CouplingBalance balance() const;
  const InterfaceImpulse& last_impulse() const { return impulse_; }
  const InterfaceSurface& surface() const { return surface_; }
  const CouplingParams& params() const { return prm_; }
  long intervals() const { return intervals_; }

  /// Checkpoint of what neither the engine nor the structure holds: the FE surface positions x_j,
  /// x_{j-1} (the predictor's), the balances and the interval count (dem/binary_io.h format).
  /// last_impulse() is not saved: advance() clears it first. load_state needs a solver built as
  /// in the resume order above; it refuses a state of another surface size (dem::Error).
  void save_state(dem::io::Writer& out) const;
  void load_state(dem::io::Reader& in);

 private:
  /// The wall's next motion after a structure step (target_; on the root over several processes).
  void hand_back_surface_motion(IntervalResult& r);
  /// The wall moves toward `target` over the next interval; over several processes the root's
  /// target, broadcast.
  void move_wall(std::vector<dem::Vec3>& target);
  /// Whether this process steps the structure (one process, or the root of several).
  bool stepping() const { return !domain_ || domain_->rank() == 0; }
  double interface_gap();  // max |X + u - x_wall| over the vertices now (evaluates x_)
  dem::TriangleMesh& wall_mesh();  // the obstacle wall's mesh in the engine
  void update_balance();

  dem::Simulation& sim_;
  structure::ElasticObstacle& obstacle_;
  CouplingParams prm_;
  int wall_ = -1;
  InterfaceSurface surface_;
  std::vector<dem::Vec3> x_, x_prev_;  // FE positions at the surface vertices: now, one H ago
  std::vector<dem::Vec3> target_;      // where the wall goes over the next interval
  std::vector<double> previous_load_;   // trial step: the nodal load of the previous interval
  std::vector<double> previous_load2_;  // and of the one before (trial_load_order 2)
  InterfaceImpulse impulse_;
  CouplingBalance balance_;
  long intervals_ = 0;
  std::function<void(const dem::Simulation&, const dem::Wall&)> observer_;
  std::shared_ptr<dem::Domain> domain_;  // several processes: the simulation's domain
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
