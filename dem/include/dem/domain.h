#pragma once
// A decomposition of the particles over processes: the interface a Simulation calls so that
// several processes advance one scene together (the MPI slabs of dem/mpi/slab_domain.h implement
// it; this header needs no MPI).
//
// Each process owns the particles in its region and holds, past them, halo copies of the other
// processes' particles within the halo width W = 2 r_max + skin of its region:
//   store = [ owned particles | halo copies ]  (Simulation::owned_count())
// Every pair with an owned particle is in the list, evaluated with the partner's exact state;
// a pair of two halo copies is not (its owner evaluates it). A pair across the boundary is so
// evaluated by both owners, each booking the force on its own particle (the loads of halo copies
// are dropped): no reverse exchange. The halo copies are not integrated; each step, before the
// forces, their positions and velocities are refreshed from their owners (refresh_halo).
//
// The lists stay valid while no pair can have closed by the skin: the bounds of
// Simulation::after_first_kick are combined over all processes (max_all), so every process
// rebuilds at the same step. At a build each process sends the owned particles outside its
// region, with their contact histories (pairs and walls), to the process that owns them, drops
// its halo copies and receives fresh ones (migrate, exchange_halo).
//
// Walls are held by every process alike; a wall's load on one process is the share of its own
// particles (their sum over processes is the wall's load). Particles are added on every process
// alike (the same global ids); each keeps those in its region at the next list build.
//
// Checkpoints: the root gathers every process's particles, loads and histories and writes one
// file of the one-process format (lists holding the histories; rebuilt at the next step), which
// one process or any number of them loads (each keeping its region's particles at its first
// build).
#include <cstdint>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/particles.h"
#include "dem/types.h"

namespace dem {

class Domain {
 public:
  /// A particle as it travels between processes.
  struct Particle {
    ParticleId id;
    double x[3], v[3], w[3];
    double r, m, inv_m, inv_I;
    std::int32_t material;
    std::int32_t motion;  ///< a MotionState
  };
  /// A contact history of particle `id` with `partner` (a particle id, or a wall primitive's
  /// wall * 2^32 + prim), oriented as `id`'s: the tangential spring force on `id`.
  struct History {
    ParticleId id, partner;
    ContactState state;
  };

  virtual ~Domain() = default;
  /// Number of processes (1: nothing to exchange, no halo), and this one's (0: the root).
  virtual int size() const = 0;
  virtual int rank() const = 0;
  /// The axis the regions split (0, 1, 2). When it is periodic the domain handles its seam (halo
  /// images shifted by the period, owned coordinates wrapped at migrate): the simulation makes
  /// no periodic ghosts along it.
  virtual int axis() const = 0;
  /// Whether this process's region holds x.
  virtual bool owns(const Vec3& x) const = 0;
  /// Replaces v[0..n) by its maximum over all processes.
  virtual void max_all(double* v, int n) = 0;
  /// Replaces v[0..n) by its sum over all processes.
  virtual void sum_all(double* v, int n) = 0;
  /// The bytes of every process, in rank order, on the root (empty elsewhere).
  virtual void gather(const std::vector<char>& mine, std::vector<char>& on_root) = 0;
  /// At a list build, before the particles outside this region are chosen: the domain may move
  /// its regions' bounds (load balance), alike on every process. Nothing by default.
  virtual void balance(const ParticleStore& p, std::size_t n_owned) {}
  /// Sends every particle of `leaving` to the process whose region holds it, with the histories
  /// of `pair_h` and `wall_h` whose id is that particle's; returns in `arrived` (and its
  /// histories in `arrived_pairs`, `arrived_walls`) what the others sent here. `leaving`'s
  /// positions may be wrapped across a periodic seam first.
  virtual void migrate(std::vector<Particle>& leaving, const std::vector<History>& pair_h,
                       const std::vector<History>& wall_h, std::vector<Particle>& arrived,
                       std::vector<History>& arrived_pairs, std::vector<History>& arrived_walls) = 0;
  /// Sends to each neighbouring process copies of the owned particles [0, n_owned) of p within
  /// `width` of its region, and returns in `halo` the copies sent here, in an order that
  /// refresh_halo keeps.
  virtual void exchange_halo(const ParticleStore& p, std::size_t n_owned, double width,
                             std::vector<Particle>& halo) = 0;
  /// Overwrites the halo copies of p (from n_owned on, exchange_halo's order) with their owners'
  /// current x, v and w.
  virtual void refresh_halo(ParticleStore& p, std::size_t n_owned) = 0;
};

/// Particle i of p as it travels (its loads stay behind: they are rebuilt each step).
Domain::Particle pack_particle(const ParticleStore& p, std::size_t i);
/// Appends a travelled particle to p (zero loads and sleep counter); returns its storage index.
std::size_t unpack_particle(const Domain::Particle& q, ParticleStore& p);

}  // namespace dem
