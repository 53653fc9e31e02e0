#pragma once
// Internal: the batched pair loop (no sleeping, no energy ledger): the contact law of
// contact_laws.h (F = F_n n + F_t, F_n = k_n1 delta - 2 zeta sqrt(m_eff k_n1) v_n or the
// hysteretic branches, F_t the Coulomb-capped spring) evaluated over SIMD lanes in batches of
// list entries, with the walls and the kicks of each particle once its loads are complete.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kick.h"
#include "kick_plan.h"
#include "loop_context.h"
#include "row_loads.h"
#include "wall_forces.h"

namespace dem::detail {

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
  const double* __restrict hist = reinterpret_cast<const double*>(st);  // ft, signed_delta_max
  constexpr std::size_t kHist = sizeof(ContactState) / sizeof(double);
  static_assert(sizeof(ContactState) % sizeof(double) == 0 && offsetof(ContactState, ft) == 0 &&
                    offsetof(ContactState, signed_delta_max) == 3 * sizeof(double),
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
  double* __restrict s_signed_delta_max = b.s_signed_delta_max;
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
    s_signed_delta_max[c] = unloading ? -dmax : dmax;  // ContactState::set_normal
  }
  return bound;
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
void pair_forces_batched(const LoopInputs& in, LoopResults& out) {
  ParticleStore& p = in.p;
  const std::size_t n = p.size();
  const int nthreads = threads_for(n);
  const double frac = in.max_overlap_fraction;
  in.pl.lay_out(nthreads);
  const KickArgs* kick = in.pl.ascending ? in.kick : nullptr;
  out.kicked = kick != nullptr;
  const bool plan_stale = kick && nthreads > 1 &&
                          (out.buf.plan.list_version != in.list_version ||
                           out.buf.plan.threads != nthreads);
  if (kick && nthreads > 1) out.buf.plan.deferred.resize(n);
#pragma omp parallel num_threads(nthreads)
  {
    match_store_to_team(in.pl, nthreads);
    const int tid = omp_get_thread_num(), team = omp_get_num_threads();
    if (kick && team > 1 && (plan_stale || team != nthreads))
      make_kick_plan(out.buf.plan, in.pl, in.g, n, in.list_version, tid, team);
    // particles kicked after the barrier (several threads only)
    const std::uint8_t* deferred = kick && team > 1 ? out.buf.plan.deferred.data() : nullptr;
    KickSums ks;
    ContactEnergy we;  // of the wall contacts
    std::vector<WallCandidate> cand;
    const std::size_t* wstart = in.wl.start.data();
    // the wall contacts, then the kicks, of the particles [b, e) (each wall row reads only its
    // own particle, before its kick)
    auto walls_and_kick = [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        if (wstart[i] != wstart[i + 1])
          wall_row<Model, false>(in, i, out.buf.wall[tid], out.buf.records[tid], we,
                                 out.buf.violation[tid], cand);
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
    RowLoads<Model::friction> loads(in, out.buf, tid, team);
    const std::size_t lo = loads.lo, hi = loads.hi;
    Vec3* F = loads.F;
    Vec3* T = loads.T;
    Violation& viol = out.buf.violation[tid];
    ContactBatch& b = *out.buf.batch[tid];
    // this thread's part of the history stores (see PairList): old ones read, new ones written,
    // both in entry order. slot: the store index of the next old history
    const ContactState* store = in.pl.hist.data();
    std::uint32_t slot = std::uint32_t(in.pl.start[lo]);
    ContactState* hout = in.pl.hist_next.data() + in.pl.start[lo];
    const std::uint32_t none = std::uint32_t(in.pl.empty_slot());  // a zero history
    const Vec3* x = p.x.data();
    const Vec3* gx = in.g.x.data();
    const std::uint32_t* gowner = in.g.owner.data();
    const double* r = p.r.data();
    const std::size_t* start = in.pl.start.data();
    std::uint32_t* entries = in.pl.j.data();
    const std::uint8_t* motion = in.motion;  // Fixed: kFixed or kFree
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
        std::uint32_t* entry_row = b.entry_row + (q - q0);
        for (int l = 0; l < 8; ++l) entry_row[l] = std::uint32_t(i);  // (a row is rarely longer)
        for (std::size_t t = q + 8; t < qrow; ++t) b.entry_row[t - q0] = std::uint32_t(i);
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
        const std::size_t ii = b.entry_row[qq - q0];
        const Vec3& xi = x[ii];
        const double ri = r[ii];
        const std::uint32_t e = entries[qq];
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
              std::uint32_t(motion[ii] == kFixed) | (std::uint32_t(motion[o] == kFixed) << 1);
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
        if (had != touch) entries[qq] = e ^ PairList::kHistory;  // rare: a contact opens or ends
      }
      bound += in.uniform_pair >= 0
                   ? evaluate_batch<Model, Fixed, true>(b, nc, p, store, in.table + in.uniform_pair,
                                                        1, in.dt)
                   : evaluate_batch<Model, Fixed, false>(b, nc, p, store, in.table, in.nmat, in.dt);
      for (std::size_t k = 0; k < nc; ++k) {
        const std::size_t ci = b.i[k], o = b.o[k];
        ContactState& h = hout[k];
        h.ft = Vec3(b.sx[k], b.sy[k], b.sz[k]);
        h.signed_delta_max = b.s_signed_delta_max[k];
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
    loads.apply_queued(out.buf);
    if (deferred) walls_and_kick_runs(lo, hi, 1);
    en += we;
    out.buf.energy[tid] = en;
    if (kick) out.buf.kick[tid] = ks;
  }
  in.pl.hist.swap(in.pl.hist_next);
}

}  // namespace dem::detail
