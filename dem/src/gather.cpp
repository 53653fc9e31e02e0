// The whole scene on the root (dem/gather.h): every process packs its owned particles and its
// walls' recorded contacts into plain bytes, the root unpacks them in rank order.
#include "dem/gather.h"

#include <cstring>

#include "dem/simulation.h"

namespace dem {

namespace {

/// A particle with what the travelling form leaves behind (loads, contact count).
struct Gathered {
  Domain::Particle q;
  double f[3], t[3];
  std::int32_t contacts;
};

template <class T>
void put(std::vector<char>& out, const T& v) {
  const char* c = reinterpret_cast<const char*>(&v);
  out.insert(out.end(), c, c + sizeof(T));
}

template <class T>
T take(const std::vector<char>& in, std::size_t& at) {
  if (at + sizeof(T) > in.size()) throw Error("gather_state: a process's part is truncated");
  T v;
  std::memcpy(static_cast<void*>(&v), in.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

}  // namespace

void gather_state(Simulation& sim, Domain& domain, GatheredState& out) {
  sim.update_contact_counts();
  const ParticleStore& p = sim.particles();
  const std::size_t n = sim.owned_count();
  const auto& walls = sim.walls().walls;
  const std::size_t nw = walls.size();
  // sums: per wall force (3) and contacts, then removed, inserted and owned
  std::vector<double> sums(4 * nw + 3, 0.0);
  for (std::size_t k = 0; k < nw; ++k) {
    for (int c = 0; c < 3; ++c) sums[4 * k + c] = walls[k].force[c];
    sums[4 * k + 3] = walls[k].n_contacts;
  }
  sums[4 * nw] = double(sim.removed_count());
  sums[4 * nw + 1] = double(sim.inserted_count());
  sums[4 * nw + 2] = double(n);
  domain.sum_all(sums.data(), int(sums.size()));
  // before the first list build after set_domain or a checkpoint's loading nobody owns anything
  // yet and every process holds the whole scene: the root's store is it
  const bool split = sums[4 * nw + 2] > 0;
  const std::size_t n_part = split ? n : domain.rank() == 0 ? p.size() : 0;
  out.wall_force.assign(nw, Vec3::Zero());
  out.wall_contacts.assign(nw, 0);
  for (std::size_t k = 0; k < nw; ++k) {
    out.wall_force[k] = Vec3(sums[4 * k], sums[4 * k + 1], sums[4 * k + 2]);
    out.wall_contacts[k] = int(sums[4 * k + 3]);
  }
  out.removed = std::size_t(sums[4 * nw]);
  out.inserted = std::size_t(sums[4 * nw + 1]);
  // this process's part: its particles, then per wall its recorded contacts
  std::vector<char> mine, all;
  put(mine, std::uint64_t(n_part));
  for (std::size_t i = 0; i < n_part; ++i) {
    Gathered g{pack_particle(p, i), {}, {}, p.contacts[i]};
    for (int c = 0; c < 3; ++c) g.f[c] = p.f[i][c], g.t[c] = p.t[i][c];
    put(mine, g);
  }
  for (const Wall& w : walls) {
    const std::size_t nc = split || domain.rank() == 0 ? w.contacts.size() : 0;
    put(mine, std::uint64_t(nc));
    for (std::size_t c = 0; c < nc; ++c) put(mine, w.contacts[c]);
  }
  domain.gather(mine, all);
  out.particles.clear();
  out.contacts.assign(domain.rank() == 0 ? nw : 0, {});
  if (domain.rank() != 0) return;
  std::size_t at = 0;
  while (at < all.size()) {
    const auto np = take<std::uint64_t>(all, at);
    for (std::uint64_t i = 0; i < np; ++i) {
      const auto g = take<Gathered>(all, at);
      const std::size_t k = unpack_particle(g.q, out.particles);
      out.particles.f[k] = Vec3(g.f[0], g.f[1], g.f[2]);
      out.particles.t[k] = Vec3(g.t[0], g.t[1], g.t[2]);
      out.particles.contacts[k] = g.contacts;
    }
    for (std::size_t k = 0; k < nw; ++k) {
      const auto nc = take<std::uint64_t>(all, at);
      for (std::uint64_t c = 0; c < nc; ++c) out.contacts[k].push_back(take<WallContactRecord>(all, at));
    }
  }
}

MomentumLedger sum_momentum(const Simulation& sim, Domain& domain, Vec3& p_now) {
  const MomentumLedger& m = sim.momentum();
  const Vec3 mine = sim.total_momentum();
  const Vec3* terms[6] = {&m.initial, &m.inserted, &m.removed, &m.wall_impulse, &m.gravity_impulse, &mine};
  double v[18];
  for (int t = 0; t < 6; ++t)
    for (int c = 0; c < 3; ++c) v[3 * t + c] = (*terms[t])[c];
  domain.sum_all(v, 18);
  auto at = [&](int t) { return Vec3(v[3 * t], v[3 * t + 1], v[3 * t + 2]); };
  MomentumLedger s;
  s.initial = at(0), s.inserted = at(1), s.removed = at(2), s.wall_impulse = at(3),
  s.gravity_impulse = at(4);
  p_now = at(5);
  return s;
}

double sum_over(Domain& domain, double v) {
  domain.sum_all(&v, 1);
  return v;
}

}  // namespace dem
