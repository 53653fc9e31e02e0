#pragma once
// The DEM system and its time loop.
//
// One step (velocity Verlet with angular velocities, as LAMMPS' nve/sphere):
//   1. kick:  v += dt/2 (f/m + g),  w += dt/2 t/I;   drift: x += dt v
//   2. walls move; walls whose removal time has passed vanish
//   3. if a pair or a particle and a wall may have closed by the skin since the last build
//      (bounds from the displacements since the build: dem/neighbour.h), or particles were added
//      or removed by the scene, or walls changed: removal (of the particles the scene removed and
//      of those that left the domain since the last build: outflow removal waits for a build
//      that is due anyway), spatial sort, ghosts, lists, history transfer
//   4. forward ghost exchange; contact forces: particle pairs, then walls
//   5. kick:  v += dt/2 (f/m + g),  w += dt/2 t/I;   energy ledger; stability guards
// run(k) does k such steps, with step 5 of one and step 1 of the next in one pass over the
// particles, done by the pair loop itself where it can (each particle as soon as its loads are
// complete; dem/src/pair_batched.h): the same operations, bitwise the same state
// (tests/dem/test_integrator.cpp).
// Forces use the half-step velocities, so the tangential spring increment v_t dt is the actual
// relative displacement of the step. Contact laws are chosen once at setup (NormalLawKind and
// whether any pair has friction): the pair loop is a template instantiation, with no virtual call.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/domain.h"
#include "dem/energy.h"
#include "dem/materials.h"
#include "dem/momentum.h"
#include "dem/neighbour.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace dem {

namespace detail {
struct KickArgs;
struct KickSums;
}

struct SimulationParams {
  double dt = 1e-6;                       ///< time step (s)
  Vec3 gravity = Vec3(0, 0, -9.81);       ///< m/s^2
  Vec3 domain_lo = Vec3::Constant(-1);    ///< particles must stay inside [lo, hi] (m)
  Vec3 domain_hi = Vec3::Constant(1);
  std::array<bool, 3> periodic{false, false, false};
  bool outflow = false;          ///< particles leaving the domain are removed at the next list
                                 ///< build (else: error)
  double skin = 0;               ///< Verlet skin (m); <= 0: 0.2 * mean diameter at setup (set up
                                 ///< empty: of the grains at the first list build holding any)
  int sort_every = 20;           ///< spatial re-sort every this many list builds (0: never)
  NormalLawKind normal_law = NormalLawKind::WaltonBraun;
  bool track_energy = false;
  /// Refuse dt above this fraction of the critical step (2 / omega of the stiffest binary
  /// contact). A dense packing is stiffer than a binary contact: a close-packed elastic lattice
  /// with shear springs (k_s = 0.21 k_n, Table 1(b)'s ratio) goes unstable at 0.46 x critical,
  /// and at 0.2 keeps its energy (tests/dem/test_step_bound.cpp). The step an app uses is its own,
  /// smaller or equal choice (from the run time vs error study).
  double max_dt_fraction = 0.2;
  double max_overlap_fraction = 0.5;  ///< stop when a particle-particle overlap exceeds this
                                      ///< fraction of the smaller radius
  /// the same for particle-wall overlaps (fraction of the radius): at 1 the centre reaches the
  /// wall's surface, beyond which a box or mesh contact's normal is no longer the outer one
  double max_wall_overlap_fraction = 0.5;
  double energy_jump_factor = 10;     ///< stop when KE grows by more than this factor in one step
                                      ///< (above a floor of N m g r_mean)
  /// Sleeping grains (off at 0). A grain whose speed |v| and rim speed r|w| stayed below
  /// sleep_speed (m/s) for sleep_steps steps is frozen: v = w = 0, not integrated, and the
  /// contacts between two sleepers are not evaluated (their histories and forces stay as they
  /// were). Staying that slow for sleep_steps steps bounds the mean net force on the grain by
  /// m sleep_speed / (sleep_steps dt): it was resting, not falling. A sleeper wakes at once when a
  /// grain in contact moves relative to it faster than sleep_speed, when a partner is removed, or
  /// when a wall moves, appears or vanishes; and every sleep_steps steps all contacts are
  /// evaluated and every sleeper touching an awake grain wakes (the edge of a sleeping region is
  /// examined again, so support that an awake neighbour takes away slowly is noticed).
  /// Not with track_energy (the ledger sums every contact each step).
  double sleep_speed = 0;
  int sleep_steps = 1000;
};

/// Why the critical step is what it is.
struct TimeStepLimit {
  double dt_critical = 0;  ///< s
  double omega = 0;        ///< highest contact angular frequency (rad/s)
  std::string reason;      ///< which pair, branch and mass set it
};

class Simulation {
 public:
  Simulation(const SimulationParams& params, const PairTable& pairs,
             std::vector<Material> materials);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // --- scene building
  /// Adds a sphere of the given material (its density sets the mass); returns its global id.
  ParticleId add_particle(const Vec3& x, const Vec3& v, double radius, int material);
  /// Adds a fixed sphere (e.g. a grain of a rough base): never integrated and never woken; a
  /// bead touching it sees an infinite mass (reduced mass = the bead's, as at a wall; LAMMPS'
  /// fix freeze), and contacts between two fixed spheres are never evaluated. Returns its id.
  ParticleId add_fixed_particle(const Vec3& x, double radius, int material);
  WallSet& walls() { return walls_; }
  const WallSet& walls() const { return walls_; }
  /// Marks particles for removal (by storage index) at the next step.
  void remove_particles(const std::vector<std::size_t>& indices);

  /// Advances this scene together with other processes (dem/domain.h): called on every process
  /// alike before setup, with the same scene (walls, and particles added alike: each process
  /// keeps those in its region at the list builds). Not with sleeping grains, the energy ledger
  /// or checkpoints (refused with the setting named). A domain of one process changes nothing.
  void set_domain(std::shared_ptr<Domain> domain);
  const Domain* domain() const { return domain_.get(); }
  /// The particles this process owns: [0, owned_count()) of particles(); past them (a domain of
  /// several processes) the halo copies of other processes' particles, then any added since the
  /// last list build. Without a domain: all of them.
  std::size_t owned_count() const { return distributed() ? n_owned_ : p_.size(); }

  // --- running
  /// Validates the time step, builds the lists and computes the initial forces.
  void setup();
  void step();
  /// `steps` calls of step(), bitwise the same state; without sleeping grains the second half
  /// kick of a step and the first of the next run in one pass over the particles (the loop does
  /// not stop in between, so nothing can observe the half-step velocities).
  void run(long steps);

  // --- state
  const ParticleStore& particles() const { return p_; }
  ParticleStore& particles_mutable() { return p_; }  ///< changing x/v between steps is allowed
  double time() const { return time_; }
  long step_count() const { return step_; }
  const SimulationParams& params() const { return prm_; }
  const PairTable& pairs() const { return pairs_; }
  const std::vector<Material>& materials() const { return materials_; }
  const EnergyLedger& energy() const { return ledger_; }
  /// The impulse audit (dem/momentum.h), booked every half kick; always on.
  const MomentumLedger& momentum() const { return momentum_; }
  /// sum m v over the particles present (N s).
  Vec3 total_momentum() const;
  /// Whether the impulse audit must close: no sleeping grain and no fixed sphere (whose weight and
  /// loads the kicks skip) in the run.
  bool momentum_audit_exact() const { return prm_.sleep_speed <= 0 && !any_fixed_; }
  TimeStepLimit time_step_limit() const;
  long list_builds() const { return builds_; }
  /// The neighbour skin in use (m): SimulationParams::skin, or the default chosen at setup (0
  /// while a scene set up empty holds no grain).
  double skin() const { return skin_; }
  /// Number of sleeping grains (0 unless SimulationParams::sleep_speed > 0).
  std::size_t sleeping_count() const;
  /// Wakes every grain (call after changing x or v of grains by hand while sleeping is on).
  void wake_all();
  std::size_t removed_count() const { return removed_total_; }
  /// Removals by reason: particles that left the domain (outflow) and removals the scene asked for.
  std::size_t removed_outflow() const { return removed_outflow_; }
  std::size_t removed_requested() const { return removed_total_ - removed_outflow_; }
  std::size_t inserted_count() const { return inserted_total_; }
  /// Log of removals: (id, reason) for the last removals (bounded).
  const std::vector<std::string>& removal_log() const { return removal_log_; }
  /// Number of active particle-particle contacts of each particle (fills particles().contacts).
  void update_contact_counts();
  /// The half pair list and its contact histories; the wall candidate lists.
  const PairList& pair_list() const { return pairs_list_; }
  const WallList& wall_list() const { return wall_list_; }
  /// The periodic ghosts of the last build (a pair list partner j >= particles().size() is ghost
  /// j - size()).
  const GhostLayer& ghosts() const { return ghosts_; }
  /// Requests a list rebuild at the next step (e.g. after moving particles by hand).
  void invalidate_lists() { need_rebuild_ = true; }
  void set_dt(double dt);

  // --- checkpoint: the whole state, so that a resumed run repeats the uninterrupted one bitwise
  // (over several processes, dem/domain.h: both collective; the root writes one file of the
  // one-process format, which one process or any number of them loads; the resumed run rebuilds
  // its lists at its first step, so it repeats the uninterrupted one to rounding)
  /// The file also describes the scene (materials, pair table, normal law, each wall's kind,
  /// material and geometry) so that loading can check it.
  void save_checkpoint(const std::string& path) const;
  /// Replaces the whole state by the file's and derives from it what setup() derives from the
  /// particles (the kernels, the one-material shortcut): the simulation before loading may be
  /// empty or hold other particles. The scene must be the file's: the same materials, pair table
  /// and normal law, and the same walls (names, kinds, materials, shapes; positions where a wall
  /// only translates with its velocity; a mesh's triangles), or loading is refused with what
  /// differs, and this simulation is left as it was. Walls named in replace_walls are the
  /// exception, and the only one: they take the scene's kind, material and geometry (a sweep
  /// placing another obstacle in a shared deposit), their contacts start afresh, and the lists
  /// are rebuilt at the next step.
  void load_checkpoint(const std::string& path, const std::vector<std::string>& replace_walls = {});

 private:
  void rebuild();
  /// Chooses the pair and wall loops for the particles and walls present (setup, loading).
  void choose_kernels();
  /// uniform_pair_ for the particles present.
  void update_uniform_pair();
  /// load_checkpoint's work, on a fresh simulation whose walls are the scene's.
  void read_checkpoint(const std::string& path, const std::vector<std::string>& replace_walls);
  /// Step 4; with kick, also step 5 and the next step's step 1 where the pair loop can do them
  /// (returns whether it did).
  bool compute_forces(bool kick = false);
  /// Steps 2-4 of step(): walls, rebuild when due, forces (kick: as compute_forces).
  bool advance_and_forces(bool kick = false);
  /// Step 5 (Second) and/or step 1 (First) in one pass over the particles; then their guards.
  template <bool Second, bool First>
  void kick_pass();
  detail::KickArgs kick_args();
  /// The sums of a kick's threads, in thread order, to the guards (after_*_kick).
  template <bool Second, bool First>
  void after_kicks(const std::vector<detail::KickSums>& part);
  void after_first_kick(const detail::KickSums& k);
  void after_second_kick(double kt, double kr, double pg, long bad);
  void update_sleep(bool full);
  /// Stops the run when a grain moved more than its radius in the last step while a thin wall
  /// is active (its crossing could escape the wall rows' check).
  void check_step_lengths() const;
  void check_time_step() const;
  [[noreturn]] void fail(const std::string& what, std::size_t i) const;
  /// A domain of several processes is attached.
  bool distributed() const { return domain_ && domain_->size() > 1; }
  /// rebuild()'s domain work (dem/domain.h): drops the halo copies and the particles added alike
  /// outside this region; then (migrate) sends the owned particles outside the region with their
  /// histories and takes in those arriving, whose histories go to `arrived`.
  void drop_halo_and_foreign();
  void migrate(const HistorySnapshot& sp, const HistorySnapshot& sw,
               const std::vector<ParticleId>& id_at_snapshot, HistorySnapshot& arrived_pairs,
               HistorySnapshot& arrived_walls);
  /// Appends the halo copies for a list cutoff (the halo width).
  void append_halo(double cutoff);
  /// save_checkpoint over several processes: the root writes every process's state as one file.
  void save_distributed(const std::string& path) const;
  /// The root's part of it: the gathered parts written as one process's file.
  void write_gathered(const std::vector<char>& all, const std::string& path) const;
  /// After every process loaded one file: the ledgers stay the root's, and each process keeps
  /// its region's particles at the next build without booking them as inserted.
  void adopt_loaded();

  SimulationParams prm_;
  PairTable pairs_;
  std::vector<Material> materials_;
  ParticleStore p_;
  WallSet walls_;
  GhostLayer ghosts_;
  PairList pairs_list_;
  HistorySnapshot snapshot_pairs_, snapshot_walls_;  ///< rebuild scratch, kept to reuse storage
  WallList wall_list_;
  BigArray<Vec3> x_at_build_;
  double wall_disp_since_build_ = 0;
  bool need_rebuild_ = true;
  bool setup_done_ = false;
  /// a particle was added after setup: the kernels (friction or not) are chosen again at the
  /// next list build, for the particles present then (e.g. frictional grains entering a scene
  /// set up empty)
  bool kernels_stale_ = false;
  double time_ = 0;
  long step_ = 0;
  long builds_ = 0;
  long list_version_ = 0;  ///< changes with every list (built or read), never saved
  ParticleId next_id_ = 0;
  std::vector<char> remove_mark_;
  std::size_t removed_total_ = 0, inserted_total_ = 0, removed_outflow_ = 0;
  std::vector<char> outflow_mark_;  ///< removal reason: 1 left the domain
  std::vector<std::string> removal_log_;
  EnergyLedger ledger_;
  MomentumLedger momentum_;
  double free_mass_ = 0;  ///< mass of the particles the kicks integrate (not fixed; kg)
  /// sum m over the particles that are not fixed
  double integrated_mass() const;
  /// the impulse audit's share of one half kick: dt/2 of gravity on free_mass_ and of the walls
  void book_half_kick();
  double last_kinetic_ = 0;
  double reference_kinetic_ = 0;
  double elastic_bound_ = 0, last_elastic_bound_ = 0;
  double energy_floor_ = 0;  ///< N m g r: scale below which KE jumps are not checked
  double skin_ = 0;  // 0 only while a scene set up empty has no grains yet
  double default_skin() const;
  double min_radius_ = 0;  ///< the smallest radius (at the last build)
  std::vector<std::uint8_t> wake_;  ///< set by the pair loop: a sleeper touched by a moving grain
  int uniform_pair_ = -1;  ///< every particle of one material m: m * materials + m (at the last build)
  bool any_fixed_ = false;          ///< a fixed sphere exists (the kicks and pair loop mask then)
  /// the fused kick pass zeroed f and t after its last use of them: the next force evaluation
  /// adds to them without clearing them first (one pass over the loads fewer per step)
  bool loads_cleared_ = false;
  bool masks() const { return prm_.sleep_speed > 0 || any_fixed_ || added_after_halo(); }
  /// Particles were added (alike on every process) after the halo copies since the last build.
  bool added_after_halo() const { return n_halo_ > 0 && p_.size() > n_owned_ + n_halo_; }
  /// Every sleep_steps steps all contacts are evaluated and grains may fall asleep.
  bool full_sleep_check() const { return step_ % prm_.sleep_steps == 0; }

  std::shared_ptr<Domain> domain_;
  std::size_t n_owned_ = 0;  ///< owned particles [0, n_owned_) (distributed())
  std::size_t n_halo_ = 0;   ///< halo copies [n_owned_, n_owned_ + n_halo_); added ones past them
  bool halo_fresh_ = false;  ///< the halo was exchanged at this step's build: no refresh needed
  bool adopting_ = false;    ///< loaded on every process: the next build keeps without booking

  struct Kernels;  // the instantiated pair and wall loops, chosen at setup
  std::unique_ptr<Kernels> kernels_;
  struct ThreadBuffers;
  std::unique_ptr<ThreadBuffers> buf_;
};

}  // namespace dem
