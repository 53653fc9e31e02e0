#pragma once
// Internal: the contact loops, templated on the contact model and on energy tracking.
// Each is instantiated once per (normal law, friction, energy) combination and chosen at setup.
#include <omp.h>

#include <algorithm>
#include <cmath>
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
  alignas(64) std::uint32_t rid[kCap + 8];
  alignas(64) double dx[kCap], dy[kCap], dz[kCap], d2[kCap];  ///< x_i - x_partner, its square
  alignas(64) double fx[kCap], fy[kCap], fz[kCap];  ///< force on i
  alignas(64) double tx[kCap], ty[kCap], tz[kCap];  ///< -n x F (times r_i: torque on i; r_o: on o)
  alignas(64) double delta[kCap];                   ///< overlap
  alignas(64) double sx[kCap], sy[kCap], sz[kCap], sdmax[kCap];  ///< new history
};

/// Which particles a pair loop on several threads kicks only after every thread's rows are done:
/// those that another thread's rows read and load. Made again when the list or the team changes.
struct KickPlan {
  std::vector<std::uint8_t> deferred;  ///< per particle: 1 = kicked after the barrier
  long list_version = -1;
  int threads = 0;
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

struct Context {
  ParticleStore& p;
  const GhostLayer& g;
  PairList& pl;
  WallList& wl;
  WallSet& walls;
  const PairParams* table;
  int nmat;
  double dt;
  double max_overlap_fraction;       // particle-particle
  double max_wall_overlap_fraction;  // particle-wall
  Buffers& buf;
  bool thin_walls = false;  ///< an active thin wall exists: the wall rows check for crossings
  // sleeping grains: null when off
  const std::uint8_t* asleep = nullptr;
  bool skip_sleeping_pairs = false;  ///< skip pairs of two sleepers (not on a full-check step)
  std::uint8_t* wake = nullptr;      ///< set for a sleeper that must wake
  double sleep_speed2 = 0;           ///< squared relative speed that wakes a sleeper
  const std::int32_t* slow_steps = nullptr;  ///< consecutive slow steps before this one
  std::int32_t settled_steps = 0;    ///< an awake grain with this many falls asleep at this check
  bool loads_cleared = false;        ///< f and t are zero already (the fused kick pass did it)
  /// Set: the pair loop may also do the wall contacts and then both half kicks and the drift
  /// (kick_range<true, true>) of each particle as soon as its loads are complete. The batched
  /// loop does, over a list whose partners follow their rows (PairList::ascending), and says so
  /// in `kicked`; the caller then runs neither wall_forces nor a kick pass. Null: forces only.
  const KickArgs* kick = nullptr;
  bool kicked = false;    ///< set by the pair loop when it did the kicks and the wall contacts
  /// Every particle of one material m: the index m * nmat + m of their pair in table; else -1.
  int uniform_pair = -1;
  long list_version = 0;  ///< changes with every list build (for the kick plan)
};

/// Evaluates the contacts b.[0, nc): the same contact model as ContactModel::force<false> (see
/// contact_laws.h for the equations), written without branches over plain arrays so that the
/// compiler runs it over SIMD lanes (`-fopt-info-vec` reports the loop vectorised; AVX2: 4
/// contacts at once, AVX-512: 8). Selects replace the laws' ifs, with the same results: the
/// spring's rotation rescales only when its projection is not zero, the Coulomb cap only when the
/// trial force exceeds it. Reads the old histories from the store st (slot b.h[c]); writes the
/// contacts' forces, torque levers, overlaps and new histories to b (stored by the caller).
/// Returns the sum of F_n^2 / (2 k_n^1). Fixed: a scene with fixed spheres; b.fixed marks
/// the contacts with one, whose reduced mass is then the other sphere's (an infinite mass, as in
/// pair_forces). Uniform: every particle of one material, table[0] the pair of parameters of
/// every contact (read once rather than gathered per lane). Not inlined: in the pair loop's body
/// it cost that loop registers (measured: 15 % slower).
template <class Model, bool Fixed, bool Uniform>
[[gnu::noinline]] double evaluate_batch(ContactBatch& b, std::size_t nc, const ParticleStore& p,
                      const ContactState* __restrict st, const PairParams* __restrict table,
                      int nmat, double dt) {
  using Normal = typename Model::normal_law;
  constexpr bool hysteretic = Normal::hysteretic;
  constexpr bool friction = Model::friction;
  const std::uint32_t* __restrict bi = b.i;
  const std::uint32_t* __restrict bo = b.o;
  const double* __restrict bdx = b.dx;
  const double* __restrict bdy = b.dy;
  const double* __restrict bdz = b.dz;
  const double* __restrict bd2 = b.d2;
  const std::uint32_t* __restrict bh = b.h;
  const std::uint32_t* __restrict bfix = b.fixed;
  const double* __restrict hist = reinterpret_cast<const double*>(st);  // ft, dmax_branch
  constexpr std::size_t kHist = sizeof(ContactState) / sizeof(double);
  static_assert(sizeof(ContactState) % sizeof(double) == 0 && offsetof(ContactState, ft) == 0 &&
                    offsetof(ContactState, dmax_branch) == 3 * sizeof(double),
                "evaluate_batch reads ContactState as doubles");
  double* __restrict fx = b.fx;
  double* __restrict fy = b.fy;
  double* __restrict fz = b.fz;
  double* __restrict tx = b.tx;
  double* __restrict ty = b.ty;
  double* __restrict tz = b.tz;
  double* __restrict bdelta = b.delta;
  double* __restrict sx = b.sx;
  double* __restrict sy = b.sy;
  double* __restrict sz = b.sz;
  double* __restrict sdmax = b.sdmax;
  const double* __restrict v = p.v.data()->data();
  const double* __restrict w = p.w.data()->data();
  const double* __restrict r = p.r.data();
  const double* __restrict m = p.m.data();
  const int* __restrict mat = p.material.data();
  double bound = 0;
#pragma omp simd reduction(+ : bound)
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t i = bi[c], o = bo[c], h = std::size_t(bh[c]) * kHist;
    const PairParams& pp = Uniform ? table[0] : table[mat[i] * nmat + mat[o]];
    const double dist = std::sqrt(bd2[c]);
    const double inv = 1.0 / dist;
    const double nx = bdx[c] * inv, ny = bdy[c] * inv, nz = bdz[c] * inv;
    const double delta = r[i] + r[o] - dist;
    // relative velocity at the contact point
    double vx = v[3 * i] - v[3 * o], vy = v[3 * i + 1] - v[3 * o + 1], vz = v[3 * i + 2] - v[3 * o + 2];
    if constexpr (friction) {
      const double ax = r[i] * w[3 * i] + r[o] * w[3 * o];
      const double ay = r[i] * w[3 * i + 1] + r[o] * w[3 * o + 1];
      const double az = r[i] * w[3 * i + 2] + r[o] * w[3 * o + 2];
      vx -= ay * nz - az * ny;
      vy -= az * nx - ax * nz;
      vz -= ax * ny - ay * nx;
    }
    const double vn = vx * nx + vy * ny + vz * nz;
    // normal law
    const double dmax_old = std::abs(hist[h + 3]);
    double fn, dmax;
    bool unloading;
    if constexpr (hysteretic) {
      const bool loading = delta >= dmax_old;
      const double f2 = pp.kn2 * (delta - dmax_old * pp.plastic_ratio);
      fn = loading ? pp.kn1 * delta : (f2 > 0 ? f2 : 0.0);
      dmax = loading ? delta : dmax_old;
      unloading = !loading;
    } else {
      double meff = m[i] * m[o] / (m[i] + m[o]);
      if constexpr (Fixed) {  // (selects: the loop stays vectorised)
        meff = (bfix[c] & 2) != 0 ? m[i] : meff;
        meff = (bfix[c] & 1) != 0 ? m[o] : meff;
      }
      fn = pp.kn1 * delta - 2.0 * pp.damping_ratio * std::sqrt(meff * pp.kn1) * vn;
      dmax = delta > dmax_old ? delta : dmax_old;
      unloading = false;
    }
    bound += fn * fn / (2 * pp.kn1);
    double Fx = fn * nx, Fy = fn * ny, Fz = fn * nz;
    double ftx = 0, fty = 0, ftz = 0;
    if constexpr (friction) {
      const double ks = unloading ? pp.ks2 : pp.ks1;
      // the spring rotated into the tangent plane, magnitude kept
      ftx = hist[h];
      fty = hist[h + 1];
      ftz = hist[h + 2];
      const double mag2 = ftx * ftx + fty * fty + ftz * ftz;
      const double fdn = ftx * nx + fty * ny + ftz * nz;
      ftx -= fdn * nx;
      fty -= fdn * ny;
      ftz -= fdn * nz;
      const double m2 = ftx * ftx + fty * fty + ftz * ftz;
      const double rot = m2 > 0 ? std::sqrt(mag2 / (m2 > 0 ? m2 : 1.0)) : 1.0;
      const double kd = ks * dt;
      ftx = ftx * rot - kd * (vx - vn * nx);
      fty = fty * rot - kd * (vy - vn * ny);
      ftz = ftz * rot - kd * (vz - vn * nz);
      const double cap = pp.mu * (fn > 0 ? fn : 0.0);
      const double t2 = ftx * ftx + fty * fty + ftz * ftz;
      const double slip = t2 > cap * cap ? cap / std::sqrt(t2 > 0 ? t2 : 1.0) : 1.0;
      ftx *= slip;
      fty *= slip;
      ftz *= slip;
      Fx += ftx;
      Fy += fty;
      Fz += ftz;
      tx[c] = -(ny * Fz - nz * Fy);  // -n x F
      ty[c] = -(nz * Fx - nx * Fz);
      tz[c] = -(nx * Fy - ny * Fx);
    }
    fx[c] = Fx;
    fy[c] = Fy;
    fz[c] = Fz;
    bdelta[c] = delta;
    sx[c] = ftx;
    sy[c] = fty;
    sz[c] = ftz;
    sdmax[c] = unloading ? -dmax : dmax;  // ContactState::set_normal
  }
  return bound;
}

/// The loads one thread of a pair loop writes. Thread tid of nt owns the rows of part tid of the
/// pair list's layout (PairList::parts, laid out for nt): it zeroes them (unless they are zero
/// already) and adds to them directly; a load on another thread's particle is queued, and each
/// owner adds the loads queued for it after one barrier, in thread order (apply_queued), so the
/// sums are bitwise reproducible at a fixed thread count.
template <bool Friction>
struct RowLoads {
  Vec3* F;
  Vec3* T;
  const double* r;
  std::vector<CrossLoad>* cross;  ///< this thread's queues, one per destination thread
  const PairList& pl;
  std::size_t lo, hi;
  int tid, nt;
  RowLoads(Context& c, int tid_, int nt_)
      : F(c.p.f.data()), T(c.p.t.data()), r(c.p.r.data()),
        cross(c.buf.cross.data() + std::size_t(tid_) * nt_), pl(c.pl),
        lo(c.pl.parts[tid_]), hi(c.pl.parts[tid_ + 1]), tid(tid_), nt(nt_) {
    if (!c.loads_cleared) {
      std::fill(F + lo, F + hi, Vec3::Zero());
      std::fill(T + lo, T + hi, Vec3::Zero());
    }
    for (int d = 0; d < nt; ++d) cross[d].clear();
  }
  /// The reaction on partner o of a force fc on a row's particle: -fc, and the torque r_o tq.
  void partner(std::size_t o, const Vec3& fc, const Vec3& tq) {
    if (o >= lo && o < hi) {
      F[o] -= fc;
      if constexpr (Friction) T[o] += r[o] * tq;
    } else {
      cross[pl.part_of(o)].push_back({std::uint32_t(o), -fc, r[o] * tq});
    }
  }
  /// Adds the loads the other threads queued for this thread's rows (every thread must call it).
  void apply_queued(const Buffers& buf) {
    if (nt == 1) return;
#pragma omp barrier
    for (int src = 0; src < nt; ++src)
      for (const CrossLoad& cl : buf.cross[std::size_t(src) * nt + tid]) {
        F[cl.o] += cl.f;
        if constexpr (Friction) T[cl.o] += cl.t;
      }
  }
};

/// Prefetches the line `bytes` past p (to read, or with `write` to write). The address is made
/// as an integer: it may lie past the end of p's array, where pointer arithmetic is undefined.
inline void prefetch_at(const void* p, std::size_t bytes, bool write = false) {
  const void* a = reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(p) + bytes);
  if (write)
    __builtin_prefetch(a, 1);
  else
    __builtin_prefetch(a);
}

/// Records the first particle-particle overlap of a thread beyond the guard's limit.
inline void note_overlap(Violation& v, const ParticleStore& p, std::size_t i, std::size_t o,
                         double delta) {
  if (v.set) return;
  v.set = true;
  v.i = i;
  v.partner = "particle id " + std::to_string(p.id[o]);
  v.delta = delta;
}

/// The history of an entry without one (a contact that opens).
inline const ContactState kNoHistory{};

/// Lays the history store out for the threads the pair loop got (every thread must call it; a
/// no-op unless the team is not the size the store was laid out for).
inline void match_store_to_team(PairList& pl, int requested) {
  const int nt = omp_get_num_threads();
  if (nt == requested) return;
#pragma omp single
  pl.lay_out(nt);
}

struct WallCandidate;
template <class Model, bool Energy>
void wall_row(Context& c, std::size_t i, std::vector<WallAccum>& acc,
              std::vector<WallContactRecord>& rec, ContactEnergy& e, Violation& viol,
              std::vector<WallCandidate>& cand);

/// Marks, for a team of nt threads splitting the rows as RowLoads does (the list laid out for
/// nt), every particle that appears in the rows of a thread other than its own (with an ascending
/// list, only in the rows of earlier threads), and the short gaps between such particles. Every
/// thread of the team calls it; plan.deferred has one byte a particle.
inline void make_kick_plan(Context& c, int tid, int nt) {
  KickPlan& k = c.buf.plan;
  const std::size_t n = c.p.size(), lo = c.pl.parts[tid], hi = c.pl.parts[tid + 1];
  std::uint8_t* d = k.deferred.data();
  std::fill(d + lo, d + hi, std::uint8_t(0));
#pragma omp barrier
  const std::uint32_t* js = c.pl.j.data();
  const std::uint32_t* gowner = c.g.owner.data();
  for (std::size_t q = c.pl.start[lo]; q < c.pl.start[hi]; ++q) {
    const std::uint32_t e = js[q] & ~PairList::kHistory;
    const std::size_t o = e < n ? e : gowner[e - n];
    if (o < lo || o >= hi) {
#pragma omp atomic write
      d[o] = 1;
    }
  }
#pragma omp barrier
  // the deferred particles of this thread's rows in long runs: a gap of at most kGap particles
  // between two deferred ones is deferred too (those kicks wait, unchanged). The marks come in
  // clusters of runs a few particles long (the partners of the edge rows of the part before and,
  // across a periodic side, of its first rows), and every run, deferred or not, costs a kick
  // call. A 35 000-bead chute on 2 threads: 1 529 deferred beads in 404 runs, filled 1 994 in 3;
  // 3.7 % faster (same-run A/B, session 13)
  constexpr std::size_t kGap = 64;
  std::size_t last = hi;  // the last deferred particle seen
  for (std::size_t a = lo; a < hi; ++a)
    if (d[a]) {
      if (last != hi && a - last > 1 && a - last <= kGap) std::fill(d + last + 1, d + a, std::uint8_t(1));
      last = a;
    }
#pragma omp master
  {
    k.threads = nt;
    k.list_version = c.list_version;
  }
}

/// Pair forces of a scene without sleeping grains and without the energy ledger (Fixed: with
/// fixed spheres; the list holds no pair of two), in three passes over batches of whole rows (at
/// most ContactBatch::kCap list entries each; a longer row goes over several batches, and its
/// particle is kicked after the last): (1) the distance test of every entry, appending the
/// touching ones and their old histories to the batch without a branch (an entry's history mark
/// follows whether it touches); (2) evaluate_batch, the contact law over SIMD lanes; (3) the new
/// histories appended to the next store and the loads added to both particles, as in pair_forces.
/// The sums differ from pair_forces' only in rounding (the loads on i are added contact by
/// contact).
template <class Model, bool Fixed>
void pair_forces_batched(Context& c) {
  ParticleStore& p = c.p;
  const std::size_t n = p.size();
  const int nthreads = threads_for(n);
  const double frac = c.max_overlap_fraction;
  c.pl.lay_out(nthreads);
  const KickArgs* kick = c.pl.ascending ? c.kick : nullptr;
  c.kicked = kick != nullptr;
  const bool plan_stale = kick && nthreads > 1 &&
                          (c.buf.plan.list_version != c.list_version ||
                           c.buf.plan.threads != nthreads);
  if (kick && nthreads > 1) c.buf.plan.deferred.resize(n);
#pragma omp parallel num_threads(nthreads)
  {
    match_store_to_team(c.pl, nthreads);
    const int tid = omp_get_thread_num(), team = omp_get_num_threads();
    if (kick && team > 1 && (plan_stale || team != nthreads)) make_kick_plan(c, tid, team);
    // particles kicked after the barrier (several threads only)
    const std::uint8_t* deferred = kick && team > 1 ? c.buf.plan.deferred.data() : nullptr;
    KickSums ks;
    ContactEnergy we;  // of the wall contacts
    std::vector<WallCandidate> cand;
    const std::size_t* wstart = c.wl.start.data();
    // the wall contacts, then the kicks, of the particles [b, e) (each wall row reads only its
    // own particle, before its kick)
    auto walls_and_kick = [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        if (wstart[i] != wstart[i + 1])
          wall_row<Model, false>(c, i, c.buf.wall[tid], c.buf.records[tid], we,
                                 c.buf.violation[tid], cand);
      kick_range<true, true>(*kick, b, e, ks);
    };
    // the same for the particles of [b, e) that are (want = 1) or are not (0) deferred, in runs
    auto walls_and_kick_runs = [&](std::size_t b, std::size_t e, std::uint8_t want) {
      for (std::size_t i = b; i < e;) {
        while (i < e && deferred[i] != want) ++i;
        std::size_t j = i;
        while (j < e && deferred[j] == want) ++j;
        if (i < j) walls_and_kick(i, j);
        i = j;
      }
    };
    RowLoads<Model::friction> loads(c, tid, team);
    const std::size_t lo = loads.lo, hi = loads.hi;
    Vec3* F = loads.F;
    Vec3* T = loads.T;
    Violation& viol = c.buf.violation[tid];
    ContactBatch& b = *c.buf.batch[tid];
    // this thread's part of the history stores (see PairList): old ones read, new ones written,
    // both in entry order. slot: the store index of the next old history
    const ContactState* store = c.pl.hist.data();
    std::uint32_t slot = std::uint32_t(c.pl.start[lo]);
    ContactState* hout = c.pl.hist_next.data() + c.pl.start[lo];
    const std::uint32_t none = std::uint32_t(c.pl.empty_slot());  // a zero history
    const Vec3* x = p.x.data();
    const Vec3* gx = c.g.x.data();
    const std::uint32_t* gowner = c.g.owner.data();
    const double* r = p.r.data();
    const std::size_t* start = c.pl.start.data();
    std::uint32_t* js = c.pl.j.data();
    const std::uint8_t* marks = c.asleep;  // Fixed: kFixed or kAwake
    const Vec3* vp = p.v.data();
    const Vec3* wp = p.w.data();
    double bound = 0;
    // batches of at most kCap list entries: whole rows, or a part of a row longer than that
    std::size_t i = lo, q = start[lo];
    while (i < hi) {
      const std::size_t row = i;  // the batch's first row (it may have begun in the last batch)
      std::size_t qend = std::min(q + ContactBatch::kCap, start[hi]);
      if (q == start[i] && start[i + 1] <= qend) {  // end at the last whole row that fits
        std::size_t e = i + 1;
        while (e < hi && start[e + 1] <= qend) ++e;
        qend = start[e];
      }
      std::size_t nc = 0;
      // each entry's row first, then the distance test over all the batch's entries in one
      // loop: a loop per row ended in a mispredicted branch at every row (rows are 0 to 10
      // entries long), which cost more than the test itself
      const std::size_t q0 = q;
      while (i < hi && (q < qend || start[i + 1] == q)) {
        const std::size_t qrow = std::min(start[i + 1], qend);  // this batch's part of row i
        std::uint32_t* rid = b.rid + (q - q0);
        for (int l = 0; l < 8; ++l) rid[l] = std::uint32_t(i);  // (a row is rarely longer)
        for (std::size_t t = q + 8; t < qrow; ++t) b.rid[t - q0] = std::uint32_t(i);
        q = qrow;
        if (q == start[i + 1]) ++i;  // row i is done (else it goes on in the next batch)
      }
      // prefetches (they change no result): the machine waits on memory more than it computes
      // here. The old histories are read and the new ones written in entry order, ahead of
      // this batch's; a partner's loads and velocities are fetched at its distance test, for
      // the contact law and the loads that follow it (the lines of the row particles are
      // already near)
      for (std::size_t qq = q0; qq < q; ++qq) {
        prefetch_at(store + slot, 8 * sizeof(ContactState));
        prefetch_at(hout + nc, 8 * sizeof(ContactState), true);
        const std::size_t ii = b.rid[qq - q0];
        const Vec3& xi = x[ii];
        const double ri = r[ii];
        const std::uint32_t e = js[qq];
        const std::uint32_t k = e & ~PairList::kHistory;
        const bool had = (e & PairList::kHistory) != 0;
        const bool real = k < n;
        const std::uint32_t o = real ? k : gowner[k - n];
        const Vec3& xk = real ? x[k] : gx[k - n];
        const double dx = xi.x() - xk.x(), dy = xi.y() - xk.y(), dz = xi.z() - xk.z();
        const double d2 = dx * dx + dy * dy + dz * dz;
        const double rs = ri + r[o];
        bool touch = d2 < rs * rs;
        if constexpr (Fixed) {
          const std::uint32_t fixed =
              std::uint32_t(marks[ii] == kFixed) | (std::uint32_t(marks[o] == kFixed) << 1);
          b.fixed[nc] = fixed;
          touch = touch && fixed != 3;  // two fixed spheres (a list of an older checkpoint)
        }
        b.h[nc] = had ? slot : none;
        slot += had;
        b.i[nc] = std::uint32_t(ii);
        b.o[nc] = o;
        b.dx[nc] = dx;
        b.dy[nc] = dy;
        b.dz[nc] = dz;
        b.d2[nc] = d2;
        __builtin_prefetch(F + o, 1);
        __builtin_prefetch(vp + o);
        if constexpr (Model::friction) {
          __builtin_prefetch(T + o, 1);
          __builtin_prefetch(wp + o);
        }
        nc += touch;
        if (had != touch) js[qq] = e ^ PairList::kHistory;  // rare: a contact opens or ends
      }
      bound += c.uniform_pair >= 0
                   ? evaluate_batch<Model, Fixed, true>(b, nc, p, store, c.table + c.uniform_pair,
                                                        1, c.dt)
                   : evaluate_batch<Model, Fixed, false>(b, nc, p, store, c.table, c.nmat, c.dt);
      for (std::size_t k = 0; k < nc; ++k) {
        const std::size_t ci = b.i[k], o = b.o[k];
        ContactState& h = hout[k];
        h.ft = Vec3(b.sx[k], b.sy[k], b.sz[k]);
        h.dmax_branch = b.sdmax[k];
        const Vec3 fc(b.fx[k], b.fy[k], b.fz[k]);
        F[ci] += fc;
        Vec3 tq = Vec3::Zero();
        if constexpr (Model::friction) {
          tq = Vec3(b.tx[k], b.ty[k], b.tz[k]);
          T[ci] += r[ci] * tq;
        }
        loads.partner(o, fc, tq);
        if (b.delta[k] > frac * std::min(r[ci], r[o])) note_overlap(viol, p, ci, o, b.delta[k]);
      }
      hout += nc;
      // the rows done in this batch, [row, i), have all their pair loads now (an ascending list:
      // no later row loads or reads them), unless another thread's rows do
      if (deferred)
        walls_and_kick_runs(row, i, 0);
      else if (kick)
        walls_and_kick(row, i);
    }
    ContactEnergy en;
    en.elastic_bound = bound;
    loads.apply_queued(c.buf);
    if (deferred) walls_and_kick_runs(lo, hi, 1);
    en += we;
    c.buf.energy[tid] = en;
    if (kick) c.buf.kick[tid] = ks;
  }
  c.pl.hist.swap(c.pl.hist_next);
}

/// Pair forces: the batched loop where it applies, else the per-pair loop (sleeping or the energy
/// ledger on), one list entry after the other. In both, each thread owns a range of
/// rows (particles are stored in cell order, so a row's partners are mostly in the same range) and
/// writes its loads through RowLoads: no per-thread copy of the force arrays is filled or reduced.
template <class Model, bool Energy>
void pair_forces(Context& c) {
  if constexpr (!Energy)
    if (!c.wake)
      return c.asleep ? pair_forces_batched<Model, true>(c) : pair_forces_batched<Model, false>(c);
  ParticleStore& p = c.p;
  const std::size_t n = p.size();
  const int nthreads = threads_for(n);
  const double frac = c.max_overlap_fraction;
  c.pl.lay_out(nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    match_store_to_team(c.pl, nthreads);
    const int tid = omp_get_thread_num();
    RowLoads<Model::friction> loads(c, tid, omp_get_num_threads());
    const std::size_t lo = loads.lo, hi = loads.hi;
    Vec3* F = loads.F;
    Vec3* T = loads.T;
    // this thread's part of the history stores, as in pair_forces_batched
    const ContactState* hin = c.pl.hist.data() + c.pl.start[lo];
    ContactState* hout = c.pl.hist_next.data() + c.pl.start[lo];
    ContactEnergy e;
    Violation& viol = c.buf.violation[tid];
    const Vec3* x = p.x.data();
    const Vec3* v = p.v.data();
    const Vec3* w = p.w.data();
    const double* r = p.r.data();
    const double* m = p.m.data();
    const int* mat = p.material.data();
    std::uint32_t* js = c.pl.j.data();
    const std::uint8_t* sl = c.asleep;
    for (std::size_t i = lo; i < hi; ++i) {
      const Vec3 xi = x[i];
      const double ri = r[i], mi = m[i];
      const PairParams* row = c.table + mat[i] * c.nmat;
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (std::size_t q = c.pl.start[i]; q < c.pl.start[i + 1]; ++q) {
        const std::uint32_t ek = js[q];
        const std::size_t k = ek & ~PairList::kHistory;
        const bool had = (ek & PairList::kHistory) != 0;
        const bool real = k < n;
        const std::size_t o = real ? k : c.g.owner[k - n];
        // frozen, as it was: two sleepers (between full checks) or two fixed spheres (always)
        if (sl && sl[i] && sl[o] && (c.skip_sleeping_pairs || (sl[i] == kFixed && sl[o] == kFixed))) {
          *hout = had ? *hin : kNoHistory;  // without a branch: `had` follows no pattern
          hout += had;
          hin += had;
          continue;
        }
        const Vec3 d = xi - (real ? x[k] : c.g.x[k - n]);
        const double d2 = d.squaredNorm();
        const double rs = ri + r[o];
        ContactState s = had ? *hin : kNoHistory;
        hin += had;
        if (d2 >= rs * rs) {
          if (had) js[q] = ek ^ PairList::kHistory;  // the contact ended: its history goes
          continue;
        }
        if (!had) js[q] = ek | PairList::kHistory;
        const double dist = std::sqrt(d2);
        ContactGeometry geo;
        geo.n = d * (1.0 / dist);
        geo.delta = rs - dist;
        if (geo.delta > frac * std::min(ri, r[o])) note_overlap(viol, p, i, o, geo.delta);
        if constexpr (Model::needs_mass) {
          geo.m_eff = mi * m[o] / (mi + m[o]);
          if (sl && (sl[i] == kFixed || sl[o] == kFixed))
            geo.m_eff = sl[o] == kFixed ? mi : m[o];  // fixed: an infinite mass, as a wall
        }
        Vec3 vrel = v[i] - v[o];
        if constexpr (Model::friction) vrel -= (ri * w[i] + r[o] * w[o]).cross(geo.n);
        geo.vn = vrel.dot(geo.n);
        geo.vt = vrel - geo.vn * geo.n;
        // a sleeper touched by a grain moving relative to it wakes; at a full check so does every
        // sleeper touching an awake grain that is not about to fall asleep itself (the edge of a
        // sleeping region is examined again)
        if (c.wake && ((sl[i] == kAwake) != (sl[o] == kAwake)) &&
            (vrel.squaredNorm() > c.sleep_speed2 ||
             (!c.skip_sleeping_pairs && c.slow_steps[sl[i] ? o : i] < c.settled_steps))) {
          const std::size_t sleeper = sl[i] ? i : o;  // (a fixed one ignores it)
#pragma omp atomic write
          c.wake[sleeper] = 1;
        }
        double fn;
        const Vec3 fc = Model::template force<Energy>(row[mat[o]], geo, s, c.dt, e, fn);
        *hout++ = s;
        fi += fc;
        Vec3 tq = Vec3::Zero();
        if constexpr (Model::friction) {
          tq = -geo.n.cross(fc);  // n x (F_n n) = 0: only the tangential part turns
          ti += ri * tq;
        }
        loads.partner(o, fc, tq);
      }
      F[i] += fi;
      if constexpr (Model::friction) T[i] += ti;
    }
    c.buf.energy[tid] = e;
    loads.apply_queued(c.buf);
  }
  c.pl.hist.swap(c.pl.hist_next);
}

/// One candidate wall contact of a particle's row.
struct WallCandidate {
  std::size_t entry;
  WallHit hit;
  double delta;
  bool accepted;
};

inline bool point_on_triangle(const TriangleMesh& m, int tri, const Vec3& x, double eps) {
  const auto& t = m.triangles[tri];
  const WallHit h = closest_on_triangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], x);
  return h.distance < eps;
}

/// True when x lies on the inner side of edge k of triangle t's neighbour across that edge, i.e.
/// over the neighbour rather than in the edge's outer region: then the neighbour's face contact,
/// not this edge contact, is the right one.
inline bool over_neighbour(const TriangleMesh& m, int t, int k, const Vec3& x, const Vec3& q,
                           double eps) {
  const int nb = m.neighbour.empty() ? -1 : m.neighbour[t][k];
  if (nb < 0) return false;
  const auto& tri = m.triangles[t];
  const Vec3& a = m.vertices[tri[k]];
  const Vec3& b = m.vertices[tri[(k + 1) % 3]];
  const auto& nt = m.triangles[nb];
  int third = 0;
  while (nt[third] == tri[k] || nt[third] == tri[(k + 1) % 3]) ++third;
  const Vec3& c = m.vertices[nt[third]];
  const Vec3 e = (b - a).normalized();
  Vec3 inward = (c - a) - (c - a).dot(e) * e;  // in the neighbour's plane, towards its interior
  const double len = inward.norm();
  if (!(len > 0)) return false;
  return (x - q).dot(inward / len) > eps;
}

/// Selects the contacts of particle i with its candidate walls. Every contact of a plane,
/// rectangle or box counts. On a triangle mesh the candidates are taken nearest first (ties:
/// face before edge before vertex, then list order), and one counts unless
/// - an accepted one lies on the same smooth patch with a face normal within the patch angle
///   (TriangleMesh::patch: a grain touches a smooth surface once, however it is triangulated;
///   the two sides of a thin plate, or a pipe's opposite walls, are not alike and both count),
/// - its point lies on a triangle already in contact (a convex edge or vertex between patches:
///   the point is the same on both, as on the analytic box), or
/// - it is an edge point while the centre lies over the triangle across that edge.
/// So a point within rounding of a shared edge, classified "face" in both triangles, still gives
/// one contact, and which triangle carries it changes only the history's slot (handed over in
/// wall_row), not the force.
inline void select_wall_contacts(const WallSet& walls, const WallList& wl, const Vec3& x,
                                 double r, std::size_t b, std::size_t e,
                                 std::vector<WallCandidate>& cand) {
  cand.clear();
  bool any_mesh = false;
  for (std::size_t q = b; q < e; ++q) {
    const int w = wl.wall[q];
    if (!walls.walls[w].active) continue;
    const WallHit h = closest_on_wall(walls, w, wl.prim[q], x);
    const double delta = r - h.distance;
    if (delta > 0) {
      const bool mesh = walls.walls[w].kind == WallKind::Mesh;
      cand.push_back({q, h, delta, !mesh});
      any_mesh = any_mesh || mesh;
    }
  }
  if (!any_mesh) return;
  thread_local std::vector<std::size_t> order;
  thread_local std::vector<Vec3> face_n;  // oriented towards x, per candidate
  order.clear();
  face_n.assign(cand.size(), Vec3::Zero());
  for (std::size_t k = 0; k < cand.size(); ++k) {
    if (cand[k].accepted) continue;  // not a mesh
    order.push_back(k);
    const int w = wl.wall[cand[k].entry];
    const TriangleMesh& m = walls.meshes[walls.walls[w].index];
    const int t = wl.prim[cand[k].entry];
    Vec3 n = triangle_normal(m, t);
    if ((x - m.vertices[m.triangles[t][0]]).dot(n) < 0) n = -n;
    face_n[k] = n;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c2) {
    const WallHit &ha = cand[a].hit, &hc = cand[c2].hit;
    if (ha.distance != hc.distance) return ha.distance < hc.distance;
    if (ha.region != hc.region) return ha.region < hc.region;
    return cand[a].entry < cand[c2].entry;
  });
  const double eps = 1e-9 * std::max(r, 1e-12) + 1e-12;
  for (std::size_t k : order) {
    WallCandidate& cd = cand[k];
    const int w = wl.wall[cd.entry];
    const TriangleMesh& m = walls.meshes[walls.walls[w].index];
    const int t = wl.prim[cd.entry];
    const double cos_patch = std::cos(m.patch_angle_deg * M_PI / 180);
    bool dup = cd.hit.region == 1 && over_neighbour(m, t, edge_of_bary(cd.hit.bary), x,
                                                    cd.hit.point, eps);
    for (std::size_t o = 0; o < cand.size() && !dup; ++o) {
      const WallCandidate& other = cand[o];
      if (!other.accepted || wl.wall[other.entry] != w) continue;
      const int ot = wl.prim[other.entry];
      dup = (m.patch[ot] == m.patch[t] && face_n[o].dot(face_n[k]) >= cos_patch) ||
            point_on_triangle(m, ot, cd.hit.point, eps);
    }
    cd.accepted = !dup;
  }
}

/// The wall contacts of particle i (a row of the wall list): its loads, the walls' reactions in
/// acc, recorded contacts in rec, the first overlap beyond the guard in viol.
template <class Model, bool Energy>
void wall_row(Context& c, std::size_t i, std::vector<WallAccum>& acc,
              std::vector<WallContactRecord>& rec, ContactEnergy& e, Violation& viol,
              std::vector<WallCandidate>& cand) {
  ParticleStore& p = c.p;
  WallList& wl = c.wl;
  const double frac = c.max_wall_overlap_fraction;
  const double dt = c.dt;
  const std::size_t b = wl.start[i], en = wl.start[i + 1];
  const Vec3 xi = p.x[i];
  const double ri = p.r[i];
  select_wall_contacts(c.walls, wl, xi, ri, b, en, cand);
  // a thin wall is never crossed silently: the centre's path over this step, in the wall's frame
  if (c.thin_walls && !viol.set)
    for (const auto& cd : cand) {
      const int w = wl.wall[cd.entry];
      if (!is_thin(c.walls, w)) continue;
      const Vec3 vw = wall_velocity_at(c.walls, w, wl.prim[cd.entry], cd.hit);
      const Vec3 from = xi - dt * (p.v[i] - vw);
      const Wall& wall = c.walls.walls[w];
      bool crossed;
      if (wall.kind == WallKind::Mesh) {
        const TriangleMesh& m = c.walls.meshes[wall.index];
        const auto& t = m.triangles[wl.prim[cd.entry]];
        crossed = segment_crosses_triangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]],
                                           from, xi);
      } else {
        crossed = segment_crosses_rectangle(c.walls.rectangles[wall.index], from, xi);
      }
      if (!crossed) continue;
      viol.set = true;
      viol.crossed = true;
      viol.i = i;
      viol.partner = "wall '" + wall.name + "'";
      viol.delta = cd.delta;
      viol.speed = (p.v[i] - vw).norm();
      // head-on on the loading branch the largest overlap is v / omega_1 (omega_1^2 = k1 / m):
      // below f r omega_1 the grain stops before the overlap guard, and its centre before the
      // surface
      const PairParams& pp = c.table[p.material[i] * c.nmat + wall.material];
      viol.safe_speed = std::min(frac, 1.0) * ri * std::sqrt(pp.kn1 / p.m[i]);
      break;
    }
  // history hand-off between triangles of one patch of a mesh
  for (auto& cd : cand) {
    if (!cd.accepted || wl.state[cd.entry].active()) continue;
    const int w = wl.wall[cd.entry];
    if (c.walls.walls[w].kind != WallKind::Mesh) continue;
    const auto& patch = c.walls.meshes[c.walls.walls[w].index].patch;
    for (std::size_t q = b; q < en; ++q) {
      if (q == cd.entry || wl.wall[q] != w || !wl.state[q].active()) continue;
      if (patch[wl.prim[q]] != patch[wl.prim[cd.entry]]) continue;
      bool now = false;
      for (const auto& o : cand)
        if (o.entry == q && o.accepted) now = true;
      if (now) continue;
      wl.state[cd.entry] = wl.state[q];
      wl.state[q].reset();
      break;
    }
  }
  // contacts that ended
  {
    std::size_t k = 0;
    for (std::size_t q = b; q < en; ++q) {
      bool touching = false;
      for (; k < cand.size() && cand[k].entry < q; ++k) {}
      if (k < cand.size() && cand[k].entry == q && cand[k].accepted) touching = true;
      if (!touching && wl.state[q].active()) wl.state[q].reset();
    }
  }
  Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
  for (const auto& cd : cand) {
    if (!cd.accepted) continue;
    const int w = wl.wall[cd.entry];
    const Wall& wall = c.walls.walls[w];
    ContactState& s = wl.state[cd.entry];
    ContactGeometry geo;
    geo.n = cd.hit.normal;
    geo.delta = cd.delta;
    if (geo.delta > frac * ri && !viol.set) {
      viol.set = true;
      viol.i = i;
      viol.partner = "wall '" + wall.name + "'";
      viol.delta = geo.delta;
    }
    geo.m_eff = p.m[i];
    const Vec3 vw = wall_velocity_at(c.walls, w, wl.prim[cd.entry], cd.hit);
    Vec3 vrel = p.v[i] - vw;
    if constexpr (Model::friction) vrel -= ri * p.w[i].cross(geo.n);
    geo.vn = vrel.dot(geo.n);
    geo.vt = vrel - geo.vn * geo.n;
    double fn;
    const Vec3 fc = Model::template force<Energy>(
        c.table[p.material[i] * c.nmat + wall.material], geo, s, dt, e, fn);
    fi += fc;
    if constexpr (Model::friction) ti -= ri * geo.n.cross(fc);
    WallAccum& a = acc[w];
    a.force -= fc;
    a.torque += (cd.hit.point - wall.torque_ref).cross(-fc);
    ++a.n;
    if constexpr (Energy) a.work += fc.dot(vw) * dt;
    if (wall.record_contacts)
      rec.push_back({w, p.id[i], wl.prim[cd.entry], cd.hit.point, -fc, cd.hit.bary});
  }
  p.f[i] += fi;
  if constexpr (Model::friction) p.t[i] += ti;
}

/// Wall forces of every particle with candidate walls (when the pair loop has not done them).
template <class Model, bool Energy>
void wall_forces(Context& c) {
  const WallList& wl = c.wl;
  const std::size_t nrows = wl.rows_with_walls.size();
#pragma omp parallel num_threads(threads_for(nrows))
  {
    const int tid = omp_get_thread_num();
    auto& acc = c.buf.wall[tid];
    std::fill(acc.begin(), acc.end(), WallAccum{});
    auto& rec = c.buf.records[tid];
    rec.clear();
    ContactEnergy e;
    Violation& viol = c.buf.violation[tid];
    std::vector<WallCandidate> cand;
#pragma omp for schedule(static)
    for (std::size_t rr = 0; rr < nrows; ++rr)
      wall_row<Model, Energy>(c, wl.rows_with_walls[rr], acc, rec, e, viol, cand);
    c.buf.energy[tid] += e;
  }
}

}  // namespace dem::detail
