#pragma once
// The canal scene of Favier et al. 2009 (sec. 2 and 3; SPEC section 3), built through dem's public
// API from a plain parameter struct. SI units (m, kg, s, N, deg for angles).
//
// Canal frame: x along the slope pointing downstream (x = 0 at the tank's upper end), y normal to
// the base pointing up (base at y = 0), z across the width (lateral walls at z = 0 and z = W).
// Gravity g (sin a, -cos a, 0) for a slope a from horizontal.
//
//   x in [0, L_tank]            the tank, closed at x = L_tank by the gate (lifted to a slot)
//   x in [L_tank, L_tank+L_flow] the flow zone; the obstacle sits on the centre line near its end
//   x > L_tank + L_flow          grains fall off the canal's end and leave the domain (removed)
//
// Walls (one-sided rectangles facing the grains, material "wall"): base, left (z = 0), right
// (z = W), the tank's back wall (x = 0). The gate (material "wall") is a box of thickness
// gate_thickness just downstream of x = L_tank, spanning the width and the wall height; open_gate
// lifts it (along +y, normal to the base) by gate_opening in gate_opening_time at constant speed,
// which leaves a slot of that height at the base through which the tank discharges, as the
// experiment's manual gate (paper sec. 2). gate_opening >= the deposit's depth is a dam break.
// The obstacle is an
// oriented box (material "obstacle") standing on the base: "frontal" is a flat plate of width l_o
// (z), height h_o (y) and thickness t (x) whose upstream face is at x = face_x; "45deg" is a square
// prism of side l_o / sqrt(2) yawed 45 deg about y, an edge pointing upstream at x = face_x: its
// projected width across the flow is l_o, as for the frontal plate (so A = l_o h_ref in eq. 8).
//
// Materials: 0 grain, 1 wall, 2 obstacle. Pairs from Table 1(b) by default; optionally derived
// from Table 1(a) (E, nu) and the mean radius by eqs (4) and (6) (dem::derive_pair_params).
//
// Beads: radius uniform in [R (1 - dR), R (1 + dR)] (the paper's "scattering of 2 %" read as the
// half width of a uniform distribution; std = dR R / sqrt(3)), density rho. Placed without overlap
// on a jittered simple cubic lattice in the tank: the lattice sites are sorted by their potential
// energy (-g . x, so the grains start where they will settle, against the gate and the base) and
// the lowest n sites are filled; each site is jittered uniformly by at most the lattice gap,
// which keeps every pair apart. Seeded std::mt19937_64: the same parameters give the same scene.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dem/simulation.h"

namespace canal {

/// One pair of Table 1(b): k_n^1, e_n, k_s^1 (N/m), friction angle phi (deg).
struct PairEntry {
  double kn1, en, ks1, phi_deg;
};

struct CanalParams {
  // --- geometry
  double slope_deg = 43.0;     ///< canal inclination from horizontal (deg)
  double tank_length = 1.0;    ///< tank, upstream of the gate (m)
  double flow_length = 1.0;    ///< flow zone, from the gate to the canal's end (m)
  double width = 0.2;          ///< W (m)
  double wall_height = 0.5;    ///< height of the lateral walls and of the gate (m)
  double gate_opening = 0.10;  ///< slot height the gate is lifted to (m), in (0, wall_height]
  double gate_opening_time = 0.1;  ///< time the gate takes to reach its opening (s), > 0
  double gate_thickness = 0.01;    ///< gate box thickness along x (m)
  // --- obstacle
  bool obstacle = true;
  std::string obstacle_shape = "frontal";  ///< "frontal" or "45deg"
  double h_o = 0.04;           ///< obstacle height (m)
  double l_o = 0.04;           ///< obstacle width across the flow (m)
  double thickness = 0.02;     ///< frontal plate thickness along x (m)
  double face_from_end = 0.05; ///< distance from the upstream face (edge) to the canal's end (m)
  /// > 0: a short canal fed through its upstream end (an inflow replay): base and side walls
  /// from x = domain_start to the end, no tank, no gate, no beads placed (m; 0: the whole canal)
  double domain_start = 0;
  // --- grains
  double radius = 2.466e-3;    ///< mean radius R_m (m)
  double radius_scatter = 0.02;  ///< dR: radius uniform in [R(1-dR), R(1+dR)]
  double density = 2500.0;     ///< kg/m^3
  long n_particles = 135000;   ///< beads; <= 0: from fill_volume and fill_solid_fraction
  double fill_volume = 0.015;  ///< bulk volume of the deposit (m^3), used when n_particles <= 0
  double fill_solid_fraction = 0.565;  ///< deposit solid fraction, used when n_particles <= 0
  double lattice_spacing = 1.05;  ///< lattice step / (2 R_max), > 1
  double jitter = 0.8;         ///< jitter as a fraction of the half gap, in [0, 1)
  std::uint64_t seed = 1;
  // --- contact law and materials
  dem::NormalLawKind normal_law = dem::NormalLawKind::WaltonBraun;
  bool derive_from_local = false;  ///< true: pairs from Table 1(a) by eqs (4), (6)
  PairEntry grain_grain{25000, 0.5, 5250, 30};
  PairEntry grain_obstacle{25000, 0.5, 6490, 18};
  PairEntry grain_wall{964, 0.5, 566, 19};
  // Table 1(a) local parameters (E in N/m^2, nu), used when derive_from_local
  double E_grain = 1e7, nu_grain = 0.21;
  double E_wall = 1e7 / 26, nu_wall = 0.31;  ///< eq. (4) gives 1826 N/m, not Table 1(b)'s 964
  double E_obstacle = 1e7, nu_obstacle = 0.34;
  // --- time step
  double dt_fraction = 0.1;    ///< dt = dt_fraction * the engine's critical step, in (0, 0.5]
  double skin = 0;             ///< Verlet skin (m); 0: the engine's default (0.2 d)
  /// engine guard: stop when a bead sinks deeper than this fraction of its radius into a wall
  double max_wall_overlap = 0.9;
  /// sleeping grains (dem::SimulationParams::sleep_speed, m/s; 0: off) and their steps
  double sleep_speed = 0;
  int sleep_steps = 1000;
  /// the engine's energy ledger (dem::SimulationParams::track_energy; not with sleeping grains)
  bool track_energy = false;
};

/// Derived positions of the scene (m), for the measurements.
struct CanalGeometry {
  double x_gate = 0, x_end = 0;
  double face_x = 0;        ///< obstacle's upstream face (frontal) or edge (45deg)
  double z_centre = 0;      ///< W / 2
  double width = 0;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  int wall_base = -1, wall_left = -1, wall_right = -1, wall_gate = -1, wall_obstacle = -1;
};

/// A built scene: the simulation (particles, walls, dt set, not yet set up) and its geometry.
struct CanalScene {
  std::unique_ptr<dem::Simulation> sim;
  CanalGeometry geom;
  double dt_critical = 0;
  std::string dt_reason;
  double mass_inserted = 0;   ///< total bead mass placed (kg)
};

/// Throws dem::Error naming the parameter, its value and the allowed range.
void validate(const CanalParams& p);

/// Number of beads requested (n_particles, or from the fill volume and solid fraction).
long requested_particles(const CanalParams& p);

/// Materials (0 grain, 1 wall, 2 obstacle) and the pair table (Table 1(b) or eqs (4), (6)).
std::vector<dem::Material> make_materials(const CanalParams& p);
dem::PairTable make_pairs(const CanalParams& p);

/// Gravity in the canal frame: 9.81 (sin a, -cos a, 0).
Eigen::Vector3d canal_gravity(double slope_deg);

/// The obstacle as a box (frontal plate or 45 deg prism), on the centre line.
dem::Box obstacle_box(const CanalParams& p, const CanalGeometry& g);

/// The gate box (closed: its lower face on the base).
dem::Box gate_box(const CanalParams& p, const CanalGeometry& g);

/// Starts lifting the gate now: velocity gate_opening / gate_opening_time along +y until
/// now + gate_opening_time (dem::Wall::move_until), when it stops with the slot open.
void open_gate(dem::Simulation& sim, const CanalParams& p, const CanalGeometry& g);

/// The deposit's volumes: solid (sum of the bead volumes) and bulk, the volume under its free
/// surface: the canal floor cut into square columns of side `column` (m) in (x, z); a column's
/// height is the highest bead top (y + r) in it; bulk = sum of column heights x column area over
/// the tank (x < x_gate). The free surface's roughness adds about half a bead radius of height.
struct DepositVolume {
  double solid = 0, bulk = 0;  ///< m^3
};
DepositVolume deposit_volume(const dem::ParticleStore& P, const CanalGeometry& g, double column);
inline DepositVolume deposit_volume(const dem::Simulation& sim, const CanalGeometry& g, double column) {
  return deposit_volume(sim.particles(), g, column);
}

/// Builds the whole scene (validate() first). Throws dem::Error if the lattice cannot hold the
/// requested beads below the wall height.
CanalScene build_canal(const CanalParams& p);

/// Mass balance bookkeeping: beads in the canal + removed = inserted, by count and by mass.
class MassBalance {
 public:
  /// Records the id and mass of every particle now in the simulation as inserted.
  void init(const dem::Simulation& sim) { init(sim.particles()); }
  void init(const dem::ParticleStore& P);
  /// Records the last n particles stored (just added, e.g. by an inflow) as inserted.
  void insert_last(const dem::Simulation& sim, std::size_t n);
  /// Updates the removed mass from the ids that disappeared; throws dem::Error when the balance
  /// fails (count: in + removed != inserted, or an id never inserted; mass to 1e-9 relative).
  void check(const dem::Simulation& sim) {
    check(sim.particles(), sim.time(), sim.removed_count(), sim.inserted_count());
  }
  /// The same for the beads P at time t, given the engine's removed and inserted counts (a run
  /// over several processes: the whole state and the counts summed, dem/gather.h).
  void check(const dem::ParticleStore& P, double t, std::size_t removed_count,
             std::size_t inserted_count);
  std::size_t inserted() const { return inserted_; }
  std::size_t removed() const { return removed_; }
  double mass_inserted() const { return mass_inserted_; }
  double mass_removed() const { return mass_removed_; }
  double mass_in_canal() const { return mass_in_; }
  // state for checkpoints
  std::vector<double> mass_of_id;  ///< indexed by id
  std::vector<char> present;       ///< indexed by id
  void restore(std::size_t inserted, std::size_t removed, double m_ins, double m_rem) {
    inserted_ = inserted, removed_ = removed, mass_inserted_ = m_ins, mass_removed_ = m_rem;
  }

 private:
  std::size_t inserted_ = 0, removed_ = 0;
  double mass_inserted_ = 0, mass_removed_ = 0, mass_in_ = 0;
};

}  // namespace canal
