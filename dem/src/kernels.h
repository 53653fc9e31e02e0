#pragma once
// Internal: the contact loops, templated on the contact model and on energy tracking.
// Each is instantiated once per (normal law, friction, energy) combination and chosen at setup.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dem/contact_laws.h"
#include "dem/neighbour.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace dem::detail {

/// Below this many particles a loop runs on one thread: waking threads costs more than it saves
/// (and on a loaded machine a descheduled thread stalls every barrier).
constexpr std::size_t kParallelMin = 2000;
inline int threads_for(std::size_t n) { return n >= kParallelMin ? omp_get_max_threads() : 1; }

/// The first contact that broke the overlap guard in a force evaluation.
struct Violation {
  bool set = false;
  std::size_t i = 0;
  std::string partner;
  double delta = 0;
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

struct Buffers {
  /// cross[t * nt + d]: loads that thread t found for particles in thread d's rows
  std::vector<std::vector<CrossLoad>> cross;
  std::vector<ContactEnergy> energy;
  std::vector<std::vector<WallAccum>> wall;
  std::vector<std::vector<WallContactRecord>> records;
  std::vector<Violation> violation;
  void resize(int threads, std::size_t walls) {
    cross.resize(std::size_t(threads) * threads);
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
  // sleeping grains: null when off
  const std::uint8_t* asleep = nullptr;
  bool skip_sleeping_pairs = false;  ///< skip pairs of two sleepers (not on a full-check step)
  std::uint8_t* wake = nullptr;      ///< set for a sleeper that must wake
  double sleep_speed2 = 0;           ///< squared relative speed that wakes a sleeper
  const std::int32_t* slow_steps = nullptr;  ///< consecutive slow steps before this one
  std::int32_t settled_steps = 0;    ///< an awake grain with this many falls asleep at this check
};

/// Pair forces. Thread t owns the rows [n t / nt, n (t+1) / nt) (particles are stored in cell
/// order, so a row's partners are mostly in the same range): it zeroes and writes the loads of its
/// own particles directly, and queues the loads on other threads' particles, which their owners add
/// after one barrier in thread order. No per-thread copy of the force arrays is filled or reduced,
/// and the sums are bitwise reproducible at a fixed thread count.
template <class Model, bool Energy>
void pair_forces(Context& c) {
  ParticleStore& p = c.p;
  const std::size_t n = p.size();
  const int nthreads = threads_for(n);
  const double frac = c.max_overlap_fraction;
#pragma omp parallel num_threads(nthreads)
  {
    const int tid = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::size_t lo = n * tid / nt, hi = n * (tid + 1) / nt;
    auto owner_thread = [&](std::size_t o) {
      int d = int(o * nt / n);
      while (d + 1 < nt && n * (d + 1) / nt <= o) ++d;
      while (d > 0 && n * d / nt > o) --d;
      return d;
    };
    Vec3* F = p.f.data();
    Vec3* T = p.t.data();
    std::fill(F + lo, F + hi, Vec3::Zero());
    std::fill(T + lo, T + hi, Vec3::Zero());
    std::vector<CrossLoad>* cross = c.buf.cross.data() + std::size_t(tid) * nt;
    for (int d = 0; d < nt; ++d) cross[d].clear();
    ContactEnergy e;
    Violation& viol = c.buf.violation[tid];
    const Vec3* x = p.x.data();
    const Vec3* v = p.v.data();
    const Vec3* w = p.w.data();
    const double* r = p.r.data();
    const double* m = p.m.data();
    const int* mat = p.material.data();
    const std::uint32_t* js = c.pl.j.data();
    ContactState* st = c.pl.state.data();
    const std::uint8_t* sl = c.asleep;
    for (std::size_t i = lo; i < hi; ++i) {
      const Vec3 xi = x[i];
      const double ri = r[i], mi = m[i];
      const PairParams* row = c.table + mat[i] * c.nmat;
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (std::size_t q = c.pl.start[i]; q < c.pl.start[i + 1]; ++q) {
        const std::size_t k = js[q];
        const bool real = k < n;
        const std::size_t o = real ? k : c.g.owner[k - n];
        // frozen, as it was: two sleepers (between full checks) or two fixed spheres (always)
        if (sl && sl[i] && sl[o] && (c.skip_sleeping_pairs || (sl[i] == kFixed && sl[o] == kFixed)))
          continue;
        const Vec3 d = xi - (real ? x[k] : c.g.x[k - n]);
        const double d2 = d.squaredNorm();
        const double rs = ri + r[o];
        ContactState& s = st[q];
        if (d2 >= rs * rs) {
          if (s.active()) s.reset();
          continue;
        }
        const double dist = std::sqrt(d2);
        ContactGeometry geo;
        geo.n = d * (1.0 / dist);
        geo.delta = rs - dist;
        if (geo.delta > frac * std::min(ri, r[o]) && !viol.set) {
          viol.set = true;
          viol.i = i;
          viol.partner = "particle id " + std::to_string(p.id[o]);
          viol.delta = geo.delta;
        }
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
        fi += fc;
        Vec3 tq = Vec3::Zero();
        if constexpr (Model::friction) {
          tq = -geo.n.cross(fc);  // n x (F_n n) = 0: only the tangential part turns
          ti += ri * tq;
        }
        if (o >= lo && o < hi) {
          F[o] -= fc;
          if constexpr (Model::friction) T[o] += r[o] * tq;
        } else {
          cross[owner_thread(o)].push_back({std::uint32_t(o), -fc, r[o] * tq});
        }
      }
      F[i] += fi;
      if constexpr (Model::friction) T[i] += ti;
    }
    c.buf.energy[tid] = e;
    if (nt > 1) {
#pragma omp barrier
      for (int src = 0; src < nt; ++src)
        for (const CrossLoad& cl : c.buf.cross[std::size_t(src) * nt + tid]) {
          F[cl.o] += cl.f;
          if constexpr (Model::friction) T[cl.o] += cl.t;
        }
    }
  }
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

/// Selects the contacts of particle i with its candidate walls. On a triangle mesh, face
/// contacts come first; an edge contact counts only when the centre lies in the edge's outer
/// region (not over the triangle across it), and an edge or vertex contact only when its point
/// does not lie on a triangle already in contact. So a shared edge or vertex, or a coplanar
/// neighbour touching only at a vertex, never doubles a contact. A new contact of a mesh inherits
/// the history of a contact of the same mesh that just ended (a grain rolling from one triangle to
/// the next keeps its spring).
inline void select_wall_contacts(const WallSet& walls, const WallList& wl, const Vec3& x,
                                 double r, std::size_t b, std::size_t e,
                                 std::vector<WallCandidate>& cand) {
  cand.clear();
  for (std::size_t q = b; q < e; ++q) {
    const int w = wl.wall[q];
    if (!walls.walls[w].active) continue;
    const WallHit h = closest_on_wall(walls, w, wl.prim[q], x);
    const double delta = r - h.distance;
    if (delta > 0) cand.push_back({q, h, delta, walls.walls[w].kind != WallKind::Mesh});
  }
  bool any_mesh = false;
  for (auto& cd : cand)
    if (!cd.accepted) {
      any_mesh = true;
      if (cd.hit.region == 0) cd.accepted = true;  // face contacts always count
    }
  if (!any_mesh) return;
  // edges then vertices, nearest first
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < cand.size(); ++k)
    if (!cand[k].accepted) order.push_back(k);  // mesh edge and vertex contacts
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c2) {
    if (cand[a].hit.region != cand[c2].hit.region) return cand[a].hit.region < cand[c2].hit.region;
    return cand[a].hit.distance < cand[c2].hit.distance;
  });
  const double eps = 1e-9 * std::max(r, 1e-12) + 1e-12;
  for (std::size_t k : order) {
    WallCandidate& cd = cand[k];
    const int w = wl.wall[cd.entry];
    const TriangleMesh& m = walls.meshes[walls.walls[w].index];
    bool dup = cd.hit.region == 1 &&
               over_neighbour(m, wl.prim[cd.entry], edge_of_bary(cd.hit.bary), x, cd.hit.point, eps);
    for (const auto& other : cand)
      if (!dup && other.accepted && wl.wall[other.entry] == w &&
          point_on_triangle(m, wl.prim[other.entry], cd.hit.point, eps)) {
        dup = true;
        break;
      }
    cd.accepted = !dup;
  }
}

template <class Model, bool Energy>
void wall_forces(Context& c) {
  ParticleStore& p = c.p;
  WallList& wl = c.wl;
  const std::size_t nrows = wl.rows_with_walls.size();
  const std::size_t nwalls = c.walls.size();
  const double frac = c.max_wall_overlap_fraction;
  const double dt = c.dt;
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
    for (std::size_t rr = 0; rr < nrows; ++rr) {
      const std::size_t i = wl.rows_with_walls[rr];
      const std::size_t b = wl.start[i], en = wl.start[i + 1];
      const Vec3 xi = p.x[i];
      const double ri = p.r[i];
      select_wall_contacts(c.walls, wl, xi, ri, b, en, cand);
      // history hand-off between triangles of one mesh
      for (auto& cd : cand) {
        if (!cd.accepted || wl.state[cd.entry].active()) continue;
        const int w = wl.wall[cd.entry];
        if (c.walls.walls[w].kind != WallKind::Mesh) continue;
        for (std::size_t q = b; q < en; ++q) {
          if (q == cd.entry || wl.wall[q] != w || !wl.state[q].active()) continue;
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
    c.buf.energy[tid] += e;
  }
  (void)nwalls;
}

}  // namespace dem::detail
