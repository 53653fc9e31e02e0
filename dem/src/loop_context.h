#pragma once
// Internal: what the contact loops read (LoopInputs, set up once per force evaluation) and what
// they hand back (LoopResults: the per-thread sums in Buffers, the wake marks, whether the pair
// loop did the kicks). The loops add their loads to the particles' f and t and update the lists'
// contact histories in place.
#include <omp.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/neighbour.h"
#include "dem/particles.h"
#include "dem/walls.h"
#include "kick.h"
#include "kick_plan.h"

namespace dem::detail {

/// Below this many particles a loop runs on one thread: waking threads costs more than it saves
/// (and on a loaded machine a descheduled thread stalls every barrier).
constexpr std::size_t kParallelMin = 2000;
inline int threads_for(std::size_t n) { return n >= kParallelMin ? omp_get_max_threads() : 1; }

/// The first contact that broke the overlap guard in a force evaluation.
struct Violation {
  bool set = false;
  bool crossed = false;  ///< the centre passed through a thin wall (else: overlap too large)
  std::size_t i = 0;
  std::string partner;
  double delta = 0;
  double speed = 0, safe_speed = 0;  ///< crossed: the grain's speed relative to the wall (m/s)
};

struct WallAccum {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
  int n = 0;
  double work = 0;
};

/// A load on a particle of another thread's rows (pair loop with several threads).
struct CrossLoad {
  std::uint32_t o;  ///< storage index of the particle
  Vec3 f, t;        ///< force and torque to add
};

/// Per-thread scratch of the batched pair loop: one batch of at most kCap list entries' contacts
/// in structure-of-arrays form. Fixed-size arrays: each is at a constant offset from the batch,
/// so the distance test's stores all go through one register (with a pointer per array the loop
/// ran out of registers and spilled them).
struct ContactBatch {
  static constexpr std::size_t kCap = 512;
  alignas(64) std::uint32_t h[kCap];  ///< old history's slot in the store
  alignas(64) std::uint32_t i[kCap];  ///< row particle
  alignas(64) std::uint32_t o[kCap];  ///< partner's owner
  alignas(64) std::uint32_t fixed[kCap];  ///< 1: i is a fixed sphere, 2: the partner is (Fixed)
  /// each entry's row (the distance test's input), with room for 8 past the end: a row's
  /// first 8 are written unconditionally
  alignas(64) std::uint32_t entry_row[kCap + 8];
  alignas(64) double dx[kCap], dy[kCap], dz[kCap], d2[kCap];  ///< x_i - x_partner, its square
  alignas(64) double fx[kCap], fy[kCap], fz[kCap];  ///< force on i
  alignas(64) double tx[kCap], ty[kCap], tz[kCap];  ///< -n x F (times r_i: torque on i; r_o: on o)
  alignas(64) double delta[kCap];                   ///< overlap
  alignas(64) double sx[kCap], sy[kCap], sz[kCap], s_signed_delta_max[kCap];  ///< new history
};

struct Buffers {
  /// cross[t * nt + d]: loads that thread t found for particles in thread d's rows
  std::vector<std::vector<CrossLoad>> cross;
  std::vector<ContactEnergy> energy;
  std::vector<std::vector<WallAccum>> wall;
  std::vector<std::vector<WallContactRecord>> records;
  std::vector<Violation> violation;
  std::vector<std::unique_ptr<ContactBatch>> batch;
  std::vector<KickSums> kick;  ///< the fused kick's sums per thread
  KickPlan plan;
  void resize(int threads, std::size_t walls) {
    kick.assign(threads, KickSums{});
    cross.resize(std::size_t(threads) * threads);
    while (batch.size() < std::size_t(threads)) batch.push_back(std::make_unique<ContactBatch>());
    energy.assign(threads, ContactEnergy{});
    wall.resize(threads);
    records.resize(threads);
    violation.assign(threads, Violation{});
    for (int k = 0; k < threads; ++k) {
      records[k].clear();  // a loop may run on fewer threads than the buffers hold
      wall[k].assign(walls, WallAccum{});
    }
  }
};

/// The inputs of one force evaluation (the loops take them by const reference). The particles'
/// loads and the lists' contact marks and histories are written through them.
struct LoopInputs {
  ParticleStore& p;
  const GhostLayer& g;
  PairList& pl;
  WallList& wl;
  const WallSet& walls;
  const PairParams* table;
  int nmat;
  double dt;
  double max_overlap_fraction;       // particle-particle
  double max_wall_overlap_fraction;  // particle-wall
  bool thin_walls = false;  ///< an active thin wall exists: the wall rows check for crossings
  /// the particles' MotionState: null when every particle is kFree (no sleeping, none fixed)
  const std::uint8_t* motion = nullptr;
  // sleeping grains
  bool skip_sleeping_pairs = false;  ///< skip pairs of two sleepers (not on a full-check step)
  double sleep_speed2 = 0;           ///< squared relative speed that wakes a sleeper
  const std::int32_t* slow_steps = nullptr;  ///< consecutive slow steps before this one
  std::int32_t settled_steps = 0;    ///< an awake grain with this many falls asleep at this check
  bool loads_cleared = false;        ///< f and t are zero already (the fused kick pass did it)
  /// Set: the pair loop may also do the wall contacts and then both half kicks and the drift
  /// (kick_range<true, true>) of each particle as soon as its loads are complete. The batched
  /// loop does, over a list whose partners follow their rows (PairList::ascending), and says so
  /// in LoopResults::kicked; the caller then runs neither wall_forces nor a kick pass. Null:
  /// forces only.
  const KickArgs* kick = nullptr;
  /// Every particle of one material m: the index m * nmat + m of their pair in table; else -1.
  int uniform_pair = -1;
  long list_version = 0;  ///< changes with every list build (for the kick plan)
};

/// What one force evaluation hands back besides the loads.
struct LoopResults {
  Buffers& buf;                  ///< per-thread energy, wall loads, records, violations, kick sums
  std::uint8_t* wake = nullptr;  ///< set for a sleeper that must wake; null when sleeping is off
  bool kicked = false;           ///< the pair loop did the kicks and the wall contacts
};

}  // namespace dem::detail
