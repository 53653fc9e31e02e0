#pragma once
// Internal: the velocity Verlet update of the particles (simulation.h, steps 1 and 5),
//   Second (step 5 of a step):  v += dt/2 (F/m + g),  w += dt/2 T/I
//   First  (step 1 of the next): v += dt/2 (F/m + g),  w += dt/2 T/I,  x += dt v
// with the guards' per-particle tests. Simulation::kick_pass runs it over all particles; the pair
// loop runs it (both halves) on each particle as soon as its loads are complete (pair_batched.h).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "dem/particles.h"
#include "dem/types.h"

namespace dem::detail {

/// What the update reads and writes (raw pointers: stores through them cannot alias the
/// vectors' own fields, so the loops vectorise).
struct KickArgs {
  Vec3* __restrict x;
  Vec3* __restrict v;
  Vec3* __restrict w;
  Vec3* __restrict f;
  Vec3* __restrict t;
  const double* __restrict inv_m;
  const double* __restrict inv_I;
  const double* __restrict m;
  const Vec3* __restrict x0;        ///< positions at the last list build
  const std::uint8_t* __restrict motion;  ///< MotionState; null when every particle is kFree
  char* remove_mark;
  char* outflow_mark;
  double hdt, dt;
  Vec3 g;
  Vec3 lo, hi;  ///< the domain, open along periodic axes
  bool rot;     ///< angular velocities are integrated
  bool energy;  ///< rotational and gravitational energy summed
  /// particles from here on are not moved and not summed (a domain's halo copies, dem/domain.h)
  std::size_t end = std::size_t(-1);
};

/// What the guards need from a pass: the largest squared displacement since the build and the
/// bounds of the displacements' components (the list's validity tests, Simulation::
/// after_first_kick), the kinetic and potential energies, and a particle that left the domain
/// or went non-finite.
struct KickSums {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double disp2 = 0, kt = 0, kr = 0, pg = 0;
  /// smallest and largest x - x0 along each axis over the particles updated (empty: inf, -inf)
  double dmin[3] = {kInf, kInf, kInf}, dmax[3] = {-kInf, -kInf, -kInf};
  long out = -1, bad_x = -1, bad_v = -1;
  void add(const KickSums& o) {
    disp2 = disp2 < o.disp2 ? o.disp2 : disp2;
    for (int k = 0; k < 3; ++k) {
      dmin[k] = dmin[k] < o.dmin[k] ? dmin[k] : o.dmin[k];
      dmax[k] = dmax[k] > o.dmax[k] ? dmax[k] : o.dmax[k];
    }
    kt += o.kt;
    kr += o.kr;
    pg += o.pg;
    out = out > o.out ? out : o.out;
    bad_x = bad_x > o.bad_x ? bad_x : o.bad_x;
    bad_v = bad_v > o.bad_v ? bad_v : o.bad_v;
  }
};

/// a b + c, rounded once where the target has FMA (-march=native), so that every copy of a kick
/// rounds alike, whatever the compiler contracts (the fused and the split passes, SIMD lanes and
/// the loop's scalar remainder); plain a b + c on a target without it (nothing to contract).
[[gnu::always_inline]] inline double madd(double a, double b, double c) {
#ifdef __FMA__
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

/// The update of the particles [b, e), the sums added to s, written over the components so that
/// the loop runs over SIMD lanes (the per-particle guard tests reduce to one flag; a flagged
/// range is examined again particle by particle).
template <bool Second, bool First, bool Rot, bool Masked, bool Energy>
void kick_lanes(const KickArgs& a, std::size_t b, std::size_t e, KickSums& s) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  double* __restrict x = a.x->data();
  double* __restrict v = a.v->data();
  double* __restrict w = a.w->data();
  double* __restrict f = a.f->data();
  double* __restrict t = a.t->data();
  const double* __restrict x0 = a.x0->data();
  const double* __restrict inv_m = a.inv_m;
  const double* __restrict inv_I = a.inv_I;
  const double* __restrict m = a.m;
  const std::uint8_t* __restrict motion = a.motion;
  const double hdt = a.hdt, dt = a.dt, g0 = a.g[0], g1 = a.g[1], g2 = a.g[2];
  const double lo0 = a.lo[0], lo1 = a.lo[1], lo2 = a.lo[2];
  const double hi0 = a.hi[0], hi1 = a.hi[1], hi2 = a.hi[2];
  // one test catches both a non-finite value and a particle outside the domain
  auto inside = [&](double y0, double y1, double y2, double d2) {
    return d2 < inf && y0 >= lo0 && y0 <= hi0 && y1 >= lo1 && y1 <= hi1 && y2 >= lo2 && y2 <= hi2;
  };
  double disp2 = s.disp2, kt = 0, kr = 0, pg = 0;
  double mn0 = s.dmin[0], mn1 = s.dmin[1], mn2 = s.dmin[2];
  double mx0 = s.dmax[0], mx1 = s.dmax[1], mx2 = s.dmax[2];
  long flag_v = -1, flag_x = -1;
#pragma omp simd reduction(max : disp2, flag_v, flag_x, mx0, mx1, mx2) \
    reduction(min : mn0, mn1, mn2) reduction(+ : kt, kr, pg)
  for (std::size_t i = b; i < e; ++i) {
    const std::size_t k = 3 * i;
    double h = hdt;
    if constexpr (Masked) h = hdt * double(motion[i] == kFree);  // a sleeper stays where it is
    double v0 = v[k], v1 = v[k + 1], v2 = v[k + 2];
    double w0 = 0, w1 = 0, w2 = 0;
    if constexpr (Rot || Energy) {
      w0 = w[k];
      w1 = w[k + 1];
      w2 = w[k + 2];
    }
    const double im = inv_m[i];
    const double hI = h * inv_I[i];
    // v += dt/2 (F/m + g), w += dt/2 T/I: the same in both half kicks
    const double a0 = madd(f[k], im, g0), a1 = madd(f[k + 1], im, g1), a2 = madd(f[k + 2], im, g2);
    auto half_kick = [&] {
      v0 = madd(h, a0, v0);
      v1 = madd(h, a1, v1);
      v2 = madd(h, a2, v2);
      if constexpr (Rot) {
        w0 = madd(hI, t[k], w0);
        w1 = madd(hI, t[k + 1], w1);
        w2 = madd(hI, t[k + 2], w2);
      }
    };
    if constexpr (Second) {
      half_kick();
      const double vv = v0 * v0 + v1 * v1 + v2 * v2;
      flag_v = vv < inf ? flag_v : long(i);
      if constexpr (Masked)  // a halo copy's energy is its owner's (dem/domain.h)
        kt += 0.5 * m[i] * vv * double(motion[i] != kHalo);
      else
        kt += 0.5 * m[i] * vv;
      if constexpr (Energy) {
        kr += 0.5 / inv_I[i] * (w0 * w0 + w1 * w1 + w2 * w2);
        pg -= m[i] * (g0 * x[k] + g1 * x[k + 1] + g2 * x[k + 2]);
      }
    }
    if constexpr (First) {
      half_kick();
      const double y0 = madd(dt, v0, x[k]), y1 = madd(dt, v1, x[k + 1]),
                   y2 = madd(dt, v2, x[k + 2]);
      x[k] = y0;
      x[k + 1] = y1;
      x[k + 2] = y2;
      const double d0 = y0 - x0[k], d1 = y1 - x0[k + 1], dd = y2 - x0[k + 2];
      const double d2 = d0 * d0 + d1 * d1 + dd * dd;
      disp2 = disp2 < d2 ? d2 : disp2;
      mn0 = mn0 < d0 ? mn0 : d0;
      mn1 = mn1 < d1 ? mn1 : d1;
      mn2 = mn2 < dd ? mn2 : dd;
      mx0 = mx0 > d0 ? mx0 : d0;
      mx1 = mx1 > d1 ? mx1 : d1;
      mx2 = mx2 > dd ? mx2 : dd;
      flag_x = inside(y0, y1, y2, d2) ? flag_x : long(i);
    }
    v[k] = v0;
    v[k + 1] = v1;
    v[k + 2] = v2;
    if constexpr (Rot) {
      w[k] = w0;
      w[k + 1] = w1;
      w[k + 2] = w2;
    }
    if constexpr (Second && First) {
      f[k] = f[k + 1] = f[k + 2] = 0;
      t[k] = t[k + 1] = t[k + 2] = 0;
    }
  }
  s.disp2 = disp2;
  s.dmin[0] = mn0;
  s.dmin[1] = mn1;
  s.dmin[2] = mn2;
  s.dmax[0] = mx0;
  s.dmax[1] = mx1;
  s.dmax[2] = mx2;
  s.kt += kt;
  s.kr += kr;
  s.pg += pg;
  if (flag_v > s.bad_v) s.bad_v = flag_v;
  if (flag_x >= 0)  // rare: a particle left the domain or went non-finite
    for (std::size_t i = b; i < e; ++i) {
      const Vec3 xi = a.x[i];
      if (inside(xi[0], xi[1], xi[2], (xi - a.x0[i]).squaredNorm())) continue;
      if (!xi.allFinite() || !a.v[i].allFinite()) {
        s.bad_x = s.bad_x > long(i) ? s.bad_x : long(i);
      } else {
        a.remove_mark[i] = 1;
        a.outflow_mark[i] = 1;
        s.out = s.out > long(i) ? s.out : long(i);
      }
    }
}

/// The update of the particles [b, e), the sums added to s (kick_lanes for the flags of a).
/// With Second and First, f and t are zeroed after their last use, for the next force
/// evaluation to add to.
template <bool Second, bool First>
void kick_range(const KickArgs& a, std::size_t b, std::size_t e, KickSums& s) {
  if (e > a.end) e = a.end;
  if (b >= e) return;  // nothing to move (and an empty store has no arrays to point into)
  const int key = (a.rot ? 4 : 0) + (a.motion ? 2 : 0) + (a.energy ? 1 : 0);  // per range
  switch (key) {
    case 0: return kick_lanes<Second, First, false, false, false>(a, b, e, s);
    case 1: return kick_lanes<Second, First, false, false, true>(a, b, e, s);
    case 2: return kick_lanes<Second, First, false, true, false>(a, b, e, s);
    case 3: return kick_lanes<Second, First, false, true, true>(a, b, e, s);
    case 4: return kick_lanes<Second, First, true, false, false>(a, b, e, s);
    case 5: return kick_lanes<Second, First, true, false, true>(a, b, e, s);
    case 6: return kick_lanes<Second, First, true, true, false>(a, b, e, s);
    default: return kick_lanes<Second, First, true, true, true>(a, b, e, s);
  }
}

}  // namespace dem::detail
