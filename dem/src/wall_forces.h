#pragma once
// Internal: the particle-wall contact loop, templated on the contact model and on energy
// tracking: for each selected contact (wall_contacts.h) the contact law of contact_laws.h with
// the wall's velocity at the contact point, F on the particle, -F and (p - torque_ref) x (-F) on
// the wall; a thin wall's crossing is caught from the centre's path over the step.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "loop_context.h"
#include "wall_contacts.h"

namespace dem::detail {

/// The wall contacts of particle i (a row of the wall list): its loads, the walls' reactions in
/// acc, recorded contacts in rec, the first overlap beyond the guard in viol.
template <class Model, bool Energy>
void wall_row(const LoopInputs& in, std::size_t i, std::vector<WallAccum>& acc,
              std::vector<WallContactRecord>& rec, ContactEnergy& e, Violation& viol,
              std::vector<WallCandidate>& cand) {
  ParticleStore& p = in.p;
  WallList& wl = in.wl;
  const double frac = in.max_wall_overlap_fraction;
  const double dt = in.dt;
  const std::size_t b = wl.start[i], en = wl.start[i + 1];
  const Vec3 xi = p.x[i];
  const double ri = p.r[i];
  select_wall_contacts(in.walls, wl, xi, ri, b, en, cand);
  // a thin wall is never crossed silently: the centre's path over this step, in the wall's frame
  if (in.thin_walls && !viol.set)
    for (const auto& cd : cand) {
      const int w = wl.wall[cd.entry];
      if (!is_thin(in.walls, w)) continue;
      const Vec3 vw = wall_velocity_at(in.walls, w, wl.prim[cd.entry], cd.hit);
      const Vec3 from = xi - dt * (p.v[i] - vw);
      const Wall& wall = in.walls.walls[w];
      bool crossed;
      if (wall.kind == WallKind::Mesh) {
        const TriangleMesh& m = in.walls.meshes[wall.index];
        const auto& t = m.triangles[wl.prim[cd.entry]];
        crossed = segment_crosses_triangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]],
                                           from, xi);
      } else {
        crossed = segment_crosses_rectangle(in.walls.rectangles[wall.index], from, xi);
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
      const PairParams& pp = in.table[p.material[i] * in.nmat + wall.material];
      viol.safe_speed = std::min(frac, 1.0) * ri * std::sqrt(pp.kn1 / p.m[i]);
      break;
    }
  // history hand-off between triangles of one patch of a mesh
  for (auto& cd : cand) {
    if (!cd.accepted || wl.state[cd.entry].active()) continue;
    const int w = wl.wall[cd.entry];
    if (in.walls.walls[w].kind != WallKind::Mesh) continue;
    const auto& patch = in.walls.meshes[in.walls.walls[w].index].patch;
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
  // history hand-off between flat walls (planes, rectangles, boxes) that continue each other: a
  // new contact takes over the history of one that selection dropped as its duplicate (a grain
  // rolling over the seam of two coplanar tiles)
  for (auto& cd : cand) {
    if (!cd.accepted || wl.state[cd.entry].active()) continue;
    const int w = wl.wall[cd.entry];
    if (in.walls.walls[w].kind == WallKind::Mesh) continue;
    for (const auto& o : cand) {
      if (o.accepted || !wl.state[o.entry].active()) continue;
      if (in.walls.walls[wl.wall[o.entry]].kind == WallKind::Mesh) continue;
      const WallHit on = closest_on_wall(in.walls, w, wl.prim[cd.entry], o.hit.point);
      if (!(std::abs(on.distance) < 1e-9 * ri + 1e-12)) continue;
      wl.state[cd.entry] = wl.state[o.entry];
      wl.state[o.entry].reset();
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
    const Wall& wall = in.walls.walls[w];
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
    const Vec3 vw = wall_velocity_at(in.walls, w, wl.prim[cd.entry], cd.hit);
    Vec3 vrel = p.v[i] - vw;
    if constexpr (Model::friction) vrel -= ri * p.w[i].cross(geo.n);
    geo.vn = vrel.dot(geo.n);
    geo.vt = vrel - geo.vn * geo.n;
    double fn;
    const Vec3 fc = Model::template force<Energy>(
        in.table[p.material[i] * in.nmat + wall.material], geo, s, dt, e, fn);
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
void wall_forces(const LoopInputs& in, LoopResults& out) {
  const WallList& wl = in.wl;
  const std::size_t nrows = wl.rows_with_walls.size();
#pragma omp parallel num_threads(threads_for(nrows))
  {
    const int tid = omp_get_thread_num();
    auto& acc = out.buf.wall[tid];
    std::fill(acc.begin(), acc.end(), WallAccum{});
    auto& rec = out.buf.records[tid];
    rec.clear();
    ContactEnergy e;
    Violation& viol = out.buf.violation[tid];
    std::vector<WallCandidate> cand;
#pragma omp for schedule(static)
    for (std::size_t rr = 0; rr < nrows; ++rr)
      wall_row<Model, Energy>(in, wl.rows_with_walls[rr], acc, rec, e, viol, cand);
    out.buf.energy[tid] += e;
  }
}

}  // namespace dem::detail
