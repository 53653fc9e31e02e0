#pragma once
// Internal: the pair loop, templated on the contact model (contact_laws.h) and on energy
// tracking, one list entry after the other where the batched loop (pair_batched.h) does not
// apply: the energy ledger on, or sleeping grains (pairs of two sleepers skipped, sleepers woken
// by a grain moving relative to them).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "loop_context.h"
#include "pair_batched.h"
#include "row_loads.h"

namespace dem::detail {

/// Pair forces: the batched loop where it applies, else the per-pair loop (sleeping or the energy
/// ledger on), one list entry after the other. In both, each thread owns a range of
/// rows (particles are stored in cell order, so a row's partners are mostly in the same range) and
/// writes its loads through RowLoads: no per-thread copy of the force arrays is filled or reduced.
template <class Model, bool Energy>
void pair_forces(const LoopInputs& in, LoopResults& out) {
  if constexpr (!Energy)
    if (!out.wake)
      return in.motion ? pair_forces_batched<Model, true>(in, out)
                     : pair_forces_batched<Model, false>(in, out);
  ParticleStore& p = in.p;
  const std::size_t n = p.size();
  const int nthreads = threads_for(n);
  const double frac = in.max_overlap_fraction;
  in.pl.lay_out(nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    match_store_to_team(in.pl, nthreads);
    const int tid = omp_get_thread_num();
    RowLoads<Model::friction> loads(in, out.buf, tid, omp_get_num_threads());
    const std::size_t lo = loads.lo, hi = loads.hi;
    Vec3* F = loads.F;
    Vec3* T = loads.T;
    // this thread's part of the history stores, as in pair_forces_batched
    const ContactState* hin = in.pl.hist.data() + in.pl.start[lo];
    ContactState* hout = in.pl.hist_next.data() + in.pl.start[lo];
    ContactEnergy e;
    Violation& viol = out.buf.violation[tid];
    const Vec3* x = p.x.data();
    const Vec3* v = p.v.data();
    const Vec3* w = p.w.data();
    const double* r = p.r.data();
    const double* m = p.m.data();
    const int* mat = p.material.data();
    std::uint32_t* entries = in.pl.j.data();
    const std::uint8_t* motion = in.motion;
    for (std::size_t i = lo; i < hi; ++i) {
      const Vec3 xi = x[i];
      const double ri = r[i], mi = m[i];
      const PairParams* row = in.table + mat[i] * in.nmat;
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (std::size_t q = in.pl.start[i]; q < in.pl.start[i + 1]; ++q) {
        const std::uint32_t ek = entries[q];
        const std::size_t k = ek & ~PairList::kHistory;
        const bool had = (ek & PairList::kHistory) != 0;
        const bool real = k < n;
        const std::size_t o = real ? k : in.g.owner[k - n];
        // frozen, as it was: two sleepers (between full checks) or two fixed spheres (always)
        if (motion && motion[i] && motion[o] && (in.skip_sleeping_pairs || (motion[i] == kFixed && motion[o] == kFixed))) {
          *hout = had ? *hin : kNoHistory;  // without a branch: `had` follows no pattern
          hout += had;
          hin += had;
          continue;
        }
        const Vec3 d = xi - (real ? x[k] : in.g.x[k - n]);
        const double d2 = d.squaredNorm();
        const double rs = ri + r[o];
        ContactState s = had ? *hin : kNoHistory;
        hin += had;
        if (d2 >= rs * rs) {
          if (had) entries[q] = ek ^ PairList::kHistory;  // the contact ended: its history goes
          continue;
        }
        if (!had) entries[q] = ek | PairList::kHistory;
        const double dist = std::sqrt(d2);
        ContactGeometry geo;
        geo.n = d * (1.0 / dist);
        geo.delta = rs - dist;
        if (geo.delta > frac * std::min(ri, r[o])) note_overlap(viol, p, i, o, geo.delta);
        if constexpr (Model::needs_mass) {
          geo.m_eff = mi * m[o] / (mi + m[o]);
          if (motion && (motion[i] == kFixed || motion[o] == kFixed))
            geo.m_eff = motion[o] == kFixed ? mi : m[o];  // fixed: an infinite mass, as a wall
        }
        Vec3 vrel = v[i] - v[o];
        if constexpr (Model::friction) vrel -= (ri * w[i] + r[o] * w[o]).cross(geo.n);
        geo.vn = vrel.dot(geo.n);
        geo.vt = vrel - geo.vn * geo.n;
        // a sleeper touched by a grain moving relative to it wakes; at a full check so does every
        // sleeper touching an awake grain that is not about to fall asleep itself (the edge of a
        // sleeping region is examined again)
        if (out.wake && ((motion[i] == kFree) != (motion[o] == kFree)) &&
            (vrel.squaredNorm() > in.sleep_speed2 ||
             (!in.skip_sleeping_pairs && in.slow_steps[motion[i] ? o : i] < in.settled_steps))) {
          const std::size_t sleeper = motion[i] ? i : o;  // (a fixed one ignores it)
#pragma omp atomic write
          out.wake[sleeper] = 1;
        }
        double fn;
        const Vec3 fc = Model::template force<Energy>(row[mat[o]], geo, s, in.dt, e, fn);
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
    out.buf.energy[tid] = e;
    loads.apply_queued(out.buf);
  }
  in.pl.hist.swap(in.pl.hist_next);
}

}  // namespace dem::detail
