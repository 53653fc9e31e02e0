// Checkpoints over several processes (dem/domain.h): every process's part gathered on the root,
// which writes one file of the one-process format (Simulation::save_checkpoint); loading it on
// several processes (Simulation::load_checkpoint, then adopt_loaded).
#include <algorithm>
#include <array>
#include <cstring>

#include "dem/simulation.h"

namespace dem {

namespace {

/// A process's part as it travels to the root: counts and sums, then its particles with their
/// loads, then the pair and wall histories of its own particles (all plain bytes).
struct PartHeader {
  std::uint64_t particles = 0, pair_histories = 0, wall_histories = 0;
  /// what sums over the processes: removed, inserted, removed by outflow; the impulse audit's
  /// five terms; the energy guard's kinetic, reference, elastic bound and last elastic bound
  std::size_t counts[3] = {0, 0, 0};
  MomentumLedger momentum;
  double energies[4] = {0, 0, 0, 0};
  void add_sums(const PartHeader& o) {
    for (int k = 0; k < 3; ++k) counts[k] += o.counts[k];
    momentum.initial += o.momentum.initial;
    momentum.inserted += o.momentum.inserted;
    momentum.removed += o.momentum.removed;
    momentum.wall_impulse += o.momentum.wall_impulse;
    momentum.gravity_impulse += o.momentum.gravity_impulse;
    for (int k = 0; k < 4; ++k) energies[k] += o.energies[k];
  }
};
/// A wall's load on one process's particles.
struct PartWall {
  double force[3], torque[3];
  int n_contacts;
  double work;
};
struct PartParticle {
  Domain::Particle q;
  double f[3], t[3];
};

template <class T>
void put(std::vector<char>& out, const T* p, std::size_t n) {
  const char* c = reinterpret_cast<const char*>(p);
  out.insert(out.end(), c, c + n * sizeof(T));
}

/// Reads the parts one after the other.
struct PartReader {
  const std::vector<char>& bytes;
  std::size_t at = 0;
  template <class T>
  void get(T* p, std::size_t n) {
    if (at + n * sizeof(T) > bytes.size()) throw Error("save_checkpoint: a process's part is truncated");
    std::memcpy(static_cast<void*>(p), bytes.data() + at, n * sizeof(T));
    at += n * sizeof(T);
  }
  bool done() const { return at >= bytes.size(); }
};

}  // namespace

void Simulation::adopt_loaded() {
  // every process holds the whole file: the next build keeps each one's region (drop_halo_
  // and_foreign); what was booked up to the checkpoint stays the root's alone, so that the sums
  // over the processes are the file's
  n_owned_ = n_halo_ = 0;
  adopting_ = true;
  need_rebuild_ = true;
  if (domain_->rank() != 0) {
    momentum_ = MomentumLedger{};
    removed_total_ = inserted_total_ = removed_outflow_ = 0;
    free_mass_ = 0;  // (the first half kick, on every process alike, is booked on the root)
    for (Wall& w : walls_.walls) {
      w.force = w.torque = Vec3::Zero();
      w.n_contacts = 0;
      w.work = 0;
    }
  }
}

void Simulation::save_distributed(const std::string& path) const {
  // this process's part
  const std::size_t n = owned_count();
  std::vector<Domain::History> ph, wh;
  const std::vector<ContactState> st = pairs_list_.states();
  for (std::size_t i = 0; i < std::min(n, pairs_list_.rows()); ++i)
    for (std::size_t q = pairs_list_.start[i]; q < pairs_list_.start[i + 1]; ++q)
      if (pairs_list_.has_history(q)) {
        const std::size_t k = pairs_list_.partner(q);
        ph.push_back({p_.id[i], p_.id[k < p_.size() ? k : ghosts_.owner[k - p_.size()]], st[q]});
      }
  for (std::size_t i = 0; i + 1 < wall_list_.start.size() && i < n; ++i)
    for (std::size_t e = wall_list_.start[i]; e < wall_list_.start[i + 1]; ++e)
      if (wall_list_.state[e].active())
        wh.push_back({p_.id[i],
                      (ParticleId(wall_list_.wall[e]) << 32) | ParticleId(std::uint32_t(wall_list_.prim[e])),
                      wall_list_.state[e]});
  const PartHeader h{n, ph.size(), wh.size(), {removed_total_, inserted_total_, removed_outflow_},
                     momentum_, {last_kinetic_, reference_kinetic_, elastic_bound_, last_elastic_bound_}};
  std::vector<char> mine;
  put(mine, &h, 1);
  for (const Wall& w : walls_.walls) {
    PartWall pw{{w.force[0], w.force[1], w.force[2]}, {w.torque[0], w.torque[1], w.torque[2]}, w.n_contacts, w.work};
    put(mine, &pw, 1);
  }
  for (std::size_t i = 0; i < n; ++i) {
    PartParticle pp{pack_particle(p_, i), {p_.f[i][0], p_.f[i][1], p_.f[i][2]}, {p_.t[i][0], p_.t[i][1], p_.t[i][2]}};
    put(mine, &pp, 1);
  }
  put(mine, ph.data(), ph.size());
  put(mine, wh.data(), wh.size());
  std::vector<char> all;
  domain_->gather(mine, all);
  if (domain_->rank() == 0) write_gathered(all, path);
  double done = 0;
  domain_->max_all(&done, 1);  // no process reads the file before the root wrote it
}

void Simulation::write_gathered(const std::vector<char>& all, const std::string& path) const {
  // one simulation of everything, its lists holding only the histories (rebuilt at the next
  // step, which moves the histories over), written as one process writes it
  Simulation one(prm_, pairs_, materials_);
  one.walls_ = walls_;
  for (Wall& w : one.walls_.walls) {
    w.force = w.torque = Vec3::Zero();
    w.n_contacts = 0;
    w.work = 0;
  }
  one.time_ = time_;
  one.step_ = step_;
  one.builds_ = builds_;
  one.next_id_ = next_id_;
  one.skin_ = skin_;
  one.wall_disp_since_build_ = wall_disp_since_build_;
  one.ledger_ = ledger_;
  std::vector<Domain::History> pairs_all, walls_all;
  std::vector<PartParticle> parts;
  PartHeader sum;
  PartReader r{all};
  while (!r.done()) {
    PartHeader h;
    r.get(&h, 1);
    sum.add_sums(h);
    for (Wall& w : one.walls_.walls) {
      PartWall pw;
      r.get(&pw, 1);
      w.force += Vec3(pw.force[0], pw.force[1], pw.force[2]);
      w.torque += Vec3(pw.torque[0], pw.torque[1], pw.torque[2]);
      w.n_contacts += pw.n_contacts;
      w.work += pw.work;
    }
    const std::size_t p0 = parts.size(), h0 = pairs_all.size(), w0 = walls_all.size();
    parts.resize(p0 + h.particles);
    pairs_all.resize(h0 + h.pair_histories);
    walls_all.resize(w0 + h.wall_histories);
    r.get(parts.data() + p0, h.particles);
    r.get(pairs_all.data() + h0, h.pair_histories);
    r.get(walls_all.data() + w0, h.wall_histories);
  }
  one.removed_total_ = sum.counts[0];
  one.inserted_total_ = sum.counts[1];
  one.removed_outflow_ = sum.counts[2];
  one.momentum_ = sum.momentum;
  one.last_kinetic_ = sum.energies[0];
  one.reference_kinetic_ = sum.energies[1];
  one.elastic_bound_ = sum.energies[2];
  one.last_elastic_bound_ = sum.energies[3];
  // the particles in id order (a file independent of the decomposition)
  std::sort(parts.begin(), parts.end(), [](const PartParticle& a, const PartParticle& b) { return a.q.id < b.q.id; });
  std::vector<std::uint32_t> index_of(next_id_, std::uint32_t(-1));
  for (const PartParticle& pp : parts) {
    const std::size_t i = unpack_particle(pp.q, one.p_);
    one.p_.f[i] = Vec3(pp.f[0], pp.f[1], pp.f[2]);
    one.p_.t[i] = Vec3(pp.t[0], pp.t[1], pp.t[2]);
    index_of[pp.q.id] = std::uint32_t(i);
  }
  const std::size_t total = one.p_.size();
  one.remove_mark_.assign(total, 0);
  one.outflow_mark_.assign(total, 0);
  one.x_at_build_ = one.p_.x;
  one.any_fixed_ = one.p_.any_fixed();
  // a pair across a boundary came from both sides: kept once, in the row of the smaller id
  auto key = [](const Domain::History& h) { return std::minmax(h.id, h.partner); };
  std::sort(pairs_all.begin(), pairs_all.end(),
            [&](const Domain::History& a, const Domain::History& b) { return key(a) < key(b); });
  std::vector<std::vector<std::pair<std::uint32_t, ContactState>>> rows(total);
  for (std::size_t k = 0; k < pairs_all.size(); ++k) {
    const Domain::History& h = pairs_all[k];
    if (k > 0 && key(h) == key(pairs_all[k - 1])) continue;
    ContactState c = h.state;
    if (h.partner < h.id) c.ft = -c.ft;  // (the spring as the smaller id sees it)
    rows[index_of[key(h).first]].push_back({index_of[key(h).second], c});
  }
  std::vector<ContactState> per_entry;
  one.pairs_list_.start.assign(total + 1, 0);
  one.pairs_list_.j.clear();
  for (std::size_t i = 0; i < total; ++i) {
    for (const auto& [k, c] : rows[i]) {
      one.pairs_list_.j.push_back(k);
      per_entry.push_back(c);
    }
    one.pairs_list_.start[i + 1] = one.pairs_list_.j.size();
  }
  one.pairs_list_.set_states(per_entry, 1);
  one.pairs_list_.ascending = false;
  std::vector<std::vector<const Domain::History*>> wrows(total);
  for (const Domain::History& h : walls_all) wrows[index_of[h.id]].push_back(&h);
  one.wall_list_ = WallList{};
  one.wall_list_.start.assign(total + 1, 0);
  for (std::size_t i = 0; i < total; ++i) {
    for (const Domain::History* h : wrows[i]) {
      one.wall_list_.wall.push_back(std::int32_t(h->partner >> 32));
      one.wall_list_.prim.push_back(std::int32_t(std::uint32_t(h->partner & 0xffffffffu)));
      one.wall_list_.state.push_back(h->state);
    }
    one.wall_list_.start[i + 1] = one.wall_list_.wall.size();
    if (!wrows[i].empty()) one.wall_list_.rows_with_walls.push_back(std::uint32_t(i));
  }
  one.need_rebuild_ = true;
  one.setup_done_ = true;
  one.save_checkpoint(path);
}

}  // namespace dem
