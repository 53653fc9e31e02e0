#pragma once
// Internal: the kick plan of the batched pair loop on several threads. A particle is kicked once
// its loads are complete and before any later row reads its position; the particles that another
// thread's rows read or load are complete only after the loop's barrier: those are deferred.
#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/neighbour.h"

namespace dem::detail {

/// Which particles a pair loop on several threads kicks only after every thread's rows are done:
/// those that another thread's rows read and load. Made again when the list or the team changes.
struct KickPlan {
  std::vector<std::uint8_t> deferred;  ///< per particle: 1 = kicked after the barrier
  long list_version = -1;
  int threads = 0;
};

/// Marks, for a team of nt threads splitting the rows as RowLoads does (the list laid out for
/// nt), every particle that appears in the rows of a thread other than its own (with an ascending
/// list, only in the rows of earlier threads), and the short gaps between such particles. Every
/// thread of the team calls it; plan.deferred has one byte a particle.
inline void make_kick_plan(KickPlan& plan, const PairList& pl, const GhostLayer& g, std::size_t n,
                           long list_version, int tid, int nt) {
  const std::size_t lo = pl.parts[tid], hi = pl.parts[tid + 1];
  std::uint8_t* deferred = plan.deferred.data();
  std::fill(deferred + lo, deferred + hi, std::uint8_t(0));
#pragma omp barrier
  const std::uint32_t* entries = pl.j.data();
  const std::uint32_t* gowner = g.owner.data();
  for (std::size_t q = pl.start[lo]; q < pl.start[hi]; ++q) {
    const std::uint32_t e = entries[q] & ~PairList::kHistory;
    const std::size_t o = e < n ? e : gowner[e - n];
    if (o < lo || o >= hi) {
#pragma omp atomic write
      deferred[o] = 1;
    }
  }
#pragma omp barrier
  // the deferred particles of this thread's rows in long runs: a gap of at most kGap particles
  // between two deferred ones is deferred too (those kicks wait, unchanged). The marks come in
  // clusters of runs a few particles long (the partners of the edge rows of the part before and,
  // across a periodic side, of its first rows), and every run, deferred or not, costs a kick
  // call: filled, the hundreds of short runs of a part become a few long ones, for a few more
  // deferred kicks (whose results are the same)
  constexpr std::size_t kGap = 64;
  std::size_t last = hi;  // the last deferred particle seen
  for (std::size_t a = lo; a < hi; ++a)
    if (deferred[a]) {
      if (last != hi && a - last > 1 && a - last <= kGap)
        std::fill(deferred + last + 1, deferred + a, std::uint8_t(1));
      last = a;
    }
#pragma omp master
  {
    plan.threads = nt;
    plan.list_version = list_version;
  }
}

}  // namespace dem::detail
