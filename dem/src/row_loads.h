#pragma once
// Internal: what both pair loops share: how a thread adds a contact's loads, F_i += F_c,
// F_o -= F_c, T_i += r_i (-n x F_c), T_o += r_o (-n x F_c), to rows it owns directly and to other
// threads' rows through queues; the overlap guard's note; the history store's layout per team.
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "loop_context.h"

namespace dem::detail {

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
  RowLoads(const LoopInputs& in, Buffers& buf, int tid_, int nt_)
      : F(in.p.f.data()), T(in.p.t.data()), r(in.p.r.data()),
        cross(buf.cross.data() + std::size_t(tid_) * nt_), pl(in.pl),
        lo(in.pl.parts[tid_]), hi(in.pl.parts[tid_ + 1]), tid(tid_), nt(nt_) {
    if (!in.loads_cleared) {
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

}  // namespace dem::detail
