#include "dem/simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "kick.h"
#include "loop_context.h"
#include "messages.h"
#include "pair_forces.h"
#include "wall_forces.h"

namespace dem {

using detail::Buffers;
using detail::LoopInputs;
using detail::LoopResults;

struct Simulation::ThreadBuffers : Buffers {};

struct Simulation::Kernels {
  void (*pairs)(const LoopInputs&, LoopResults&) = nullptr;
  void (*walls)(const LoopInputs&, LoopResults&) = nullptr;
  bool friction = true;
};

namespace {
using PairLoop = void (*)(const LoopInputs&, LoopResults&);
using WallLoop = void (*)(const LoopInputs&, LoopResults&);

template <class Model, bool Energy>
void choose(PairLoop& pairs, WallLoop& walls) {
  pairs = &detail::pair_forces<Model, Energy>;
  walls = &detail::wall_forces<Model, Energy>;
}

template <class Normal>
void choose_friction(bool friction, bool energy, PairLoop& pairs, WallLoop& walls) {
  if (friction) {
    using M = ContactModel<Normal, RegularizedCoulomb>;
    energy ? choose<M, true>(pairs, walls) : choose<M, false>(pairs, walls);
  } else {
    using M = ContactModel<Normal, Frictionless>;
    energy ? choose<M, true>(pairs, walls) : choose<M, false>(pairs, walls);
  }
}

}  // namespace

using detail::vec_str;

Simulation::Simulation(const SimulationParams& params, const PairTable& pairs,
                       std::vector<Material> materials)
    : prm_(params), pairs_(pairs), materials_(std::move(materials)),
      kernels_(std::make_unique<Kernels>()), buf_(std::make_unique<ThreadBuffers>()) {
  if (int(materials_.size()) != pairs_.size()) {
    std::ostringstream s;
    s << "Simulation: " << materials_.size() << " materials but the pair table has "
      << pairs_.size();
    throw Error(s.str());
  }
  for (int k = 0; k < 3; ++k)
    if (!(prm_.domain_hi[k] > prm_.domain_lo[k])) {
      std::ostringstream s;
      s << "Simulation: domain_hi[" << k << "] = " << prm_.domain_hi[k]
        << " must exceed domain_lo[" << k << "] = " << prm_.domain_lo[k];
      throw Error(s.str());
    }
  if (!(prm_.dt > 0) || !std::isfinite(prm_.dt)) {
    std::ostringstream s;
    s << "Simulation: parameter 'dt' = " << prm_.dt << " s must be a finite value > 0";
    throw Error(s.str());
  }
  auto require_fraction = [](const char* name, double value, const char* note) {
    if (value > 0 && value <= 1) return;
    std::ostringstream s;
    s << "Simulation: parameter '" << name << "' = " << value << " must be in (0, 1]" << note;
    throw Error(s.str());
  };
  require_fraction("max_dt_fraction", prm_.max_dt_fraction, "");
  require_fraction("max_overlap_fraction", prm_.max_overlap_fraction, "");
  require_fraction("max_wall_overlap_fraction", prm_.max_wall_overlap_fraction,
                   " (1: the centre reaches the wall's surface)");
  if (!(prm_.sleep_speed >= 0) || !std::isfinite(prm_.sleep_speed)) {
    std::ostringstream s;
    s << "Simulation: parameter 'sleep_speed' = " << prm_.sleep_speed
      << " m/s must be finite and >= 0 (0: no sleeping)";
    throw Error(s.str());
  }
  if (prm_.sleep_speed > 0) {
    if (prm_.sleep_steps < 1) {
      std::ostringstream s;
      s << "Simulation: parameter 'sleep_steps' = " << prm_.sleep_steps << " must be >= 1";
      throw Error(s.str());
    }
    if (prm_.track_energy)
      throw Error("Simulation: 'sleep_speed' = " + std::to_string(prm_.sleep_speed) +
                  " m/s (sleeping on) cannot be combined with 'track_energy' = true: the energy "
                  "ledger sums every contact each step; set sleep_speed = 0 or track_energy = false");
  }
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

ParticleId Simulation::add_particle(const Vec3& x, const Vec3& v, double radius, int material) {
  std::ostringstream s;
  if (!(radius > 0) || !std::isfinite(radius)) {
    s << "add_particle: radius = " << radius << " m; allowed: a finite value > 0";
    throw Error(s.str());
  }
  if (material < 0 || material >= int(materials_.size())) {
    s << "add_particle: material = " << material << "; allowed: 0.." << materials_.size() - 1;
    throw Error(s.str());
  }
  if (!x.allFinite() || !v.allFinite()) {
    s << "add_particle: position " << vec_str(x) << " or velocity " << vec_str(v)
      << " is not finite";
    throw Error(s.str());
  }
  for (int k = 0; k < 3; ++k)
    if (x[k] < prm_.domain_lo[k] || x[k] > prm_.domain_hi[k]) {
      s << "add_particle: position " << vec_str(x) << " is outside the domain "
        << vec_str(prm_.domain_lo) << " - " << vec_str(prm_.domain_hi);
      throw Error(s.str());
    }
  const double rho = materials_[material].density;
  if (!(rho > 0)) {
    s << "add_particle: material '" << materials_[material].name << "' density = " << rho
      << " kg/m^3; allowed: > 0";
    throw Error(s.str());
  }
  const ParticleId pid = next_id_++;
  const std::size_t i = p_.add(pid, x, v, radius, rho, material);
  remove_mark_.push_back(0);
  outflow_mark_.push_back(0);
  x_at_build_.push_back(x);
  need_rebuild_ = true;
  if (setup_done_) kernels_stale_ = true, check_time_step();
  // over several processes, every one adds the particle; the one whose region holds it books
  // it at the next list build (drop_halo_and_foreign)
  if (distributed()) return pid;
  ++inserted_total_;
  if (setup_done_) {
    momentum_.inserted += p_.m[i] * v;
    free_mass_ += p_.m[i];
    // the kinetic energy brought in is not a jump (the guard's reference includes it)
    last_kinetic_ += 0.5 * p_.m[i] * v.squaredNorm();
  }
  if (prm_.track_energy && setup_done_)
    ledger_.inserted += 0.5 * p_.m[i] * v.squaredNorm() - p_.m[i] * prm_.gravity.dot(x);
  return pid;
}

ParticleId Simulation::add_fixed_particle(const Vec3& x, double radius, int material) {
  if (prm_.track_energy)
    throw Error("add_fixed_particle: fixed spheres cannot be combined with 'track_energy' = true "
                "(the ledger would miss the skipped contacts between them)");
  const ParticleId pid = add_particle(x, Vec3::Zero(), radius, material);
  p_.motion.back() = kFixed;
  if (setup_done_ && !distributed()) free_mass_ -= p_.m.back();
  any_fixed_ = true;
  return pid;
}

void Simulation::set_domain(std::shared_ptr<Domain> domain) {
  std::ostringstream s;
  if (setup_done_) s << "set_domain: the simulation is already set up; attach the domain before setup()";
  else if (prm_.sleep_speed > 0)
    s << "set_domain: sleep_speed = " << prm_.sleep_speed << " m/s (sleeping grains) cannot be "
      << "combined with a domain over several processes; allowed: sleep_speed = 0";
  else if (prm_.track_energy)
    s << "set_domain: track_energy = true cannot be combined with a domain over several "
      << "processes (a pair across a boundary is evaluated on both sides); allowed: false";
  else if (domain && (domain->axis() < 0 || domain->axis() > 2))
    s << "set_domain: axis = " << domain->axis() << "; allowed: 0, 1, 2";
  if (!s.str().empty()) throw Error(s.str());
  domain_ = std::move(domain);
  n_owned_ = n_halo_ = 0;  // every particle so far counts as added alike
  // the particles already added are booked by the process that keeps them
  if (distributed()) inserted_total_ = 0;
}

void Simulation::remove_particles(const std::vector<std::size_t>& indices) {
  for (std::size_t i : indices)
    if (i < p_.size()) remove_mark_[i] = 1;
  need_rebuild_ = true;
}

// The pair and wall loops for the particles and walls present: friction (and so rotation) only
// if a pair that can occur has it.
void Simulation::choose_kernels() {
  std::vector<char> used_by_particles(materials_.size(), 0), used(materials_.size(), 0);
  for (int m : p_.material) used_by_particles[m] = used[m] = 1;
  for (const auto& w : walls_.walls) used[w.material] = 1;
  bool friction = false;
  for (int a = 0; a < pairs_.size(); ++a)
    for (int b = 0; b < pairs_.size(); ++b)
      if (used_by_particles[a] && used[b] && pairs_.is_set(a, b) && pairs_(a, b).mu > 0 &&
          pairs_(a, b).ks1 > 0)
        friction = true;
  kernels_->friction = friction;
  if (prm_.normal_law == NormalLawKind::WaltonBraun)
    choose_friction<WaltonBraun>(friction, prm_.track_energy, kernels_->pairs, kernels_->walls);
  else
    choose_friction<LinearSpringDashpot>(friction, prm_.track_energy, kernels_->pairs,
                                         kernels_->walls);
}

void Simulation::update_uniform_pair() {
  uniform_pair_ = -1;
  if (!p_.empty() && std::all_of(p_.material.begin(), p_.material.end(),
                                 [&](int m) { return m == p_.material[0]; }))
    uniform_pair_ = p_.material[0] * int(pairs_.size()) + p_.material[0];
}

double Simulation::default_skin() const {
  double rs = 0;
  for (double r : p_.r) rs += r;
  return p_.empty() ? 0.0 : 0.2 * 2 * rs / double(p_.size());
}

void Simulation::setup() {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const int m = walls_.walls[w].material;
    if (m < 0 || m >= int(materials_.size())) {
      std::ostringstream s;
      s << "wall '" << walls_.walls[w].name << "': material = " << m << "; allowed: 0.."
        << materials_.size() - 1;
      throw Error(s.str());
    }
  }
  check_time_step();
  // the default skin, 0.2 x the mean diameter, is taken from the grains at setup; a scene set up
  // empty takes it from the grains of its first list build that holds any (rebuild)
  skin_ = prm_.skin > 0 ? prm_.skin : default_skin();
  choose_kernels();
  walls_.update_active(time_);
  need_rebuild_ = true;
  rebuild();
  compute_forces();
  if (prm_.track_energy) {
    double kt = 0, kr = 0, pg = 0;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      kt += 0.5 * p_.m[i] * p_.v[i].squaredNorm();
      kr += 0.5 / p_.inv_I[i] * p_.w[i].squaredNorm();
      pg -= p_.m[i] * prm_.gravity.dot(p_.x[i]);
    }
    ledger_.kinetic_translation = kt;
    ledger_.kinetic_rotation = kr;
    ledger_.gravity = pg;
    ledger_.inserted = ledger_.mechanical();  // the initial state counts as inserted energy
  }
  momentum_ = MomentumLedger{};
  momentum_.initial = total_momentum();
  free_mass_ = integrated_mass();
  last_kinetic_ = 0;
  for (std::size_t i = 0; i < owned_count(); ++i)
    last_kinetic_ += 0.5 * p_.m[i] * p_.v[i].squaredNorm();
  last_elastic_bound_ = elastic_bound_;
  setup_done_ = true;
}

[[noreturn]] void Simulation::fail(const std::string& what, std::size_t i) const {
  std::ostringstream s;
  s << "simulation stopped at step " << step_ << ", t = " << time_ << " s: " << what;
  if (i < p_.size())
    s << "; particle id " << p_.id[i] << " at x = " << vec_str(p_.x[i]) << " m, v = "
      << vec_str(p_.v[i]) << " m/s, radius " << p_.r[i] << " m";
  throw Error(s.str());
}

// What the kicks read and write: the particle arrays, the step, gravity and the domain.
detail::KickArgs Simulation::kick_args() {
  detail::KickArgs a;
  a.x = p_.x.data();
  a.v = p_.v.data();
  a.w = p_.w.data();
  a.f = p_.f.data();
  a.t = p_.t.data();
  a.inv_m = p_.inv_m.data();
  a.inv_I = p_.inv_I.data();
  a.m = p_.m.data();
  a.x0 = x_at_build_.data();
  a.motion = masks() ? p_.motion.data() : nullptr;  // sleeping or fixed spheres are left alone
  a.remove_mark = remove_mark_.data();
  a.outflow_mark = outflow_mark_.data();
  a.hdt = 0.5 * prm_.dt;
  a.dt = prm_.dt;
  a.g = prm_.gravity;
  // periodic axes never leave: open their bounds
  a.lo = prm_.domain_lo;
  a.hi = prm_.domain_hi;
  for (int k = 0; k < 3; ++k)
    if (prm_.periodic[k]) {
      a.lo[k] = -std::numeric_limits<double>::infinity();
      a.hi[k] = std::numeric_limits<double>::infinity();
    }
  a.rot = kernels_->friction;
  a.energy = prm_.track_energy;
  // the halo copies are not moved: past the end of the kicks, or (particles added after them
  // since the last build) masked
  if (distributed() && p_.size() == n_owned_ + n_halo_) a.end = n_owned_;
  return a;
}

// One pass over the particles: the second half kick of a step (Second), the first half kick and
// drift of the next (First), or both. Both in one pass is what run() does between two steps
// when the pair loop cannot do it (nothing is observed in between): the same operations in the
// same order as two passes, so the state is bitwise the same, read and written once instead of
// twice. That pass also zeroes each particle's force and torque after their last use, for the
// force evaluation that follows to add to (instead of a separate pass that clears them).
template <bool Second, bool First>
void Simulation::kick_pass() {
  const std::size_t n = p_.size();
  const detail::KickArgs a = kick_args();
  std::vector<detail::KickSums> part(detail::threads_for(n));
#pragma omp parallel num_threads(int(part.size()))
  {
    const std::size_t t = omp_get_thread_num(), nt = omp_get_num_threads();
    detail::kick_range<Second, First>(a, n * t / nt, n * (t + 1) / nt, part[t]);
  }
  after_kicks<Second, First>(part);
}

template <bool Second, bool First>
void Simulation::after_kicks(const std::vector<detail::KickSums>& part) {
  detail::KickSums k;
  for (const auto& s : part) k.add(s);  // in thread order
  if constexpr (Second && First) loads_cleared_ = true;
  if constexpr (Second) book_half_kick();
  if constexpr (First) book_half_kick();
  if constexpr (Second) after_second_kick(k.kt, k.kr, k.pg, k.bad_v);
  if constexpr (First) after_first_kick(k);
}

void Simulation::book_half_kick() {
  // the walls hold the loads of the evaluation this half kick integrates
  Vec3 on_walls = Vec3::Zero();
  for (const Wall& w : walls_.walls) on_walls += w.force;
  momentum_.wall_impulse -= 0.5 * prm_.dt * on_walls;
  momentum_.gravity_impulse += 0.5 * prm_.dt * free_mass_ * prm_.gravity;
}

double Simulation::integrated_mass() const {
  double m = 0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.motion[i] != kFixed && p_.motion[i] != kHalo) m += p_.m[i];
  return m;
}

Vec3 Simulation::total_momentum() const {
  Vec3 s = Vec3::Zero();
  for (std::size_t i = 0; i < owned_count(); ++i) s += p_.m[i] * p_.v[i];
  return s;
}

namespace {
template <class T>
void compact_marks(std::vector<T>& a, const std::vector<char>& keep) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (keep[i]) a[k++] = a[i];
  a.resize(k);
}
}  // namespace

void Simulation::drop_halo_and_foreign() {
  const std::size_t n = p_.size(), added = n_owned_ + n_halo_;
  std::vector<char> keep(n, 1);
  for (std::size_t i = n_owned_; i < n; ++i) {
    keep[i] = i >= added && domain_->owns(p_.x[i]);
    if (!keep[i] || adopting_) continue;
    ++inserted_total_;  // added alike on every process: booked here, where it stays
    if (setup_done_) {
      momentum_.inserted += p_.m[i] * p_.v[i];
      last_kinetic_ += 0.5 * p_.m[i] * p_.v[i].squaredNorm();
    }
  }
  p_.compact(keep);
  compact_marks(remove_mark_, keep);
  compact_marks(outflow_mark_, keep);
  n_owned_ = p_.size();
  n_halo_ = 0;
  if (adopting_) {  // the energy guard's reference: this process's part of the loaded state
    last_kinetic_ = 0;
    for (std::size_t i = 0; i < n_owned_; ++i) last_kinetic_ += 0.5 * p_.m[i] * p_.v[i].squaredNorm();
  }
  adopting_ = false;
}

void Simulation::migrate(const HistorySnapshot& sp, const HistorySnapshot& sw,
                         const std::vector<ParticleId>& id_at_snapshot,
                         HistorySnapshot& arrived_pairs, HistorySnapshot& arrived_walls) {
  const ParticleId bound = next_id_;
  const std::size_t n = p_.size();
  domain_->balance(p_, n);
  std::vector<char> keep(n, 1), leaves(bound, 0);
  std::vector<Domain::Particle> leaving;
  for (std::size_t i = 0; i < n; ++i)
    if (!domain_->owns(p_.x[i])) {
      keep[i] = 0;
      leaves[p_.id[i]] = 1;
      leaving.push_back(pack_particle(p_, i));
      momentum_.removed += p_.m[i] * p_.v[i];  // (inserted where it arrives)
      last_kinetic_ -= 0.5 * p_.m[i] * p_.v[i].squaredNorm();  // (the energy guard's reference)
    }
  // the leaving particles' histories, each as seen from the particle (its spring force on it)
  std::vector<Domain::History> ph, wh;
  for (std::size_t r = 0; r + 1 < sp.start.size(); ++r) {
    const ParticleId a = id_at_snapshot[r];
    for (std::size_t e = sp.start[r]; e < sp.start[r + 1]; ++e) {
      const ParticleId b = sp.partner[e];
      if (leaves[a]) ph.push_back({a, b, sp.state[e]});
      if (leaves[b]) {
        ContactState h = sp.state[e];
        h.ft = -h.ft;
        ph.push_back({b, a, h});
      }
    }
  }
  for (std::size_t r = 0; r + 1 < sw.start.size(); ++r)
    if (leaves[id_at_snapshot[r]])
      for (std::size_t e = sw.start[r]; e < sw.start[r + 1]; ++e)
        wh.push_back({id_at_snapshot[r], sw.partner[e], sw.state[e]});
  p_.compact(keep);
  compact_marks(remove_mark_, keep);
  compact_marks(outflow_mark_, keep);
  std::vector<Domain::Particle> arrived;
  std::vector<Domain::History> aph, awh;
  domain_->migrate(leaving, ph, wh, arrived, aph, awh);
  for (const Domain::Particle& q : arrived) {
    const std::size_t i = unpack_particle(q, p_);
    momentum_.inserted += p_.m[i] * p_.v[i];
    last_kinetic_ += 0.5 * p_.m[i] * p_.v[i].squaredNorm();  // an arrival is not a jump
    remove_mark_.push_back(0);
    outflow_mark_.push_back(0);
  }
  n_owned_ = p_.size();
  auto to_snapshot = [&](const std::vector<Domain::History>& h, HistorySnapshot& s) {
    std::vector<ParticleId> id(h.size()), partner(h.size());
    std::vector<ContactState> state(h.size());
    for (std::size_t e = 0; e < h.size(); ++e) id[e] = h[e].id, partner[e] = h[e].partner, state[e] = h[e].state;
    snapshot_of(id, partner, state, bound, s);
  };
  to_snapshot(aph, arrived_pairs);
  to_snapshot(awh, arrived_walls);
}

void Simulation::append_halo(double cutoff) {
  std::vector<Domain::Particle> halo;
  domain_->exchange_halo(p_, n_owned_, cutoff, halo);
  for (const Domain::Particle& q : halo) {
    const std::size_t i = unpack_particle(q, p_);
    if (p_.motion[i] != kFixed) p_.motion[i] = kHalo;
  }
  n_halo_ = halo.size();
  remove_mark_.assign(p_.size(), 0);
  outflow_mark_.assign(p_.size(), 0);
  any_fixed_ = p_.any_fixed();
  free_mass_ = integrated_mass();
  halo_fresh_ = true;
}

void Simulation::rebuild() {
  const ParticleId bound = next_id_;
  HistorySnapshot& sp = snapshot_pairs_;
  HistorySnapshot& sw = snapshot_walls_;
  snapshot(pairs_list_, p_, ghosts_, bound, sp);
  snapshot(wall_list_, p_, bound, sw);
  std::vector<ParticleId> id_at_snapshot;
  if (distributed()) {
    id_at_snapshot.assign(p_.id.begin(), p_.id.end());
    drop_halo_and_foreign();
  }
  // removal (outflow or requested)
  bool any = false;
  for (char c : remove_mark_) any = any || c;
  if (any && prm_.sleep_speed > 0) {
    // a removed grain may have carried sleepers: its partners wake
    const std::size_t n = p_.size();
    for (std::size_t i = 0; i < pairs_list_.rows() && i < n; ++i)
      for (std::size_t q = pairs_list_.start[i]; q < pairs_list_.start[i + 1]; ++q) {
        const std::size_t k = pairs_list_.partner(q);
        const std::size_t o = k < n ? k : ghosts_.owner[k - n];
        if (remove_mark_[i] || remove_mark_[o])
          for (std::size_t a : {i, o})
            if (p_.motion[a] == kAsleep) p_.motion[a] = kFree;
      }
  }
  if (any) {
    std::vector<char> keep(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) {
      keep[i] = !remove_mark_[i];
      if (remove_mark_[i]) {
        ++removed_total_;
        if (outflow_mark_[i]) ++removed_outflow_;
        momentum_.removed += p_.m[i] * p_.v[i];
        if (prm_.track_energy)
          ledger_.removed += 0.5 * p_.m[i] * p_.v[i].squaredNorm() +
                             0.5 / p_.inv_I[i] * p_.w[i].squaredNorm() -
                             p_.m[i] * prm_.gravity.dot(p_.x[i]);
        if (removal_log_.size() < 1000) {
          std::ostringstream s;
          s << "t = " << time_ << " s: particle id " << p_.id[i] << " removed at "
            << vec_str(p_.x[i]) << " with v = " << vec_str(p_.v[i]) << " m/s ("
            << (outflow_mark_[i] ? "left the domain" : "removed by the scene") << ")";
          removal_log_.push_back(s.str());
        }
      }
    }
    p_.compact(keep);
    any_fixed_ = p_.any_fixed();
    free_mass_ = integrated_mass();
    remove_mark_.assign(p_.size(), 0);
    outflow_mark_.assign(p_.size(), 0);
  }
  HistorySnapshot arrived_pairs, arrived_walls;  // histories that came with migrants
  if (distributed()) migrate(sp, sw, id_at_snapshot, arrived_pairs, arrived_walls);
  if (skin_ <= 0 && distributed()) {  // set up empty: the first grains fix it, once, for all
    double sum[2] = {0, double(p_.size())};
    for (double r : p_.r) sum[0] += r;
    domain_->sum_all(sum, 2);
    skin_ = sum[1] > 0 ? 0.2 * 2 * sum[0] / sum[1] : 0.0;
  } else if (skin_ <= 0) {
    skin_ = default_skin();  // set up empty: the first grains fix it, once
  }
  double rmax = 0;
  for (double r : p_.r) rmax = std::max(rmax, r);
  if (distributed()) domain_->max_all(&rmax, 1);  // one halo width and cutoff for all
  const double cutoff = 2 * rmax + skin_;
  update_uniform_pair();
  if (kernels_stale_) choose_kernels(), kernels_stale_ = false;
  if (prm_.sort_every > 0 && builds_ % prm_.sort_every == 0 && !p_.empty())
    p_.permute(cell_order(p_, cutoff));
  NeighbourSettings ns;
  ns.skin = skin_;
  ns.lo = prm_.domain_lo;
  ns.hi = prm_.domain_hi;
  ns.periodic = prm_.periodic;
  const HistorySnapshot* more_pairs = nullptr;
  const HistorySnapshot* more_walls = nullptr;
  if (distributed()) {
    append_halo(cutoff);
    ns.periodic[domain_->axis()] = false;  // the domain's halo holds the images across its seam
    more_pairs = &arrived_pairs;
    more_walls = &arrived_walls;
  }
  build_ghosts(p_, ns, cutoff, ghosts_);
  build_pair_list(p_, ghosts_, skin_, pairs_list_, owned_count());
  build_wall_list(p_, walls_, skin_, wall_list_, owned_count());
  transfer(sp, p_, ghosts_, pairs_list_, detail::threads_for(p_.size()), more_pairs);
  transfer(sw, p_, wall_list_, more_walls);
  x_at_build_ = p_.x;
  energy_floor_ = 0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    energy_floor_ += p_.m[i] * std::max(prm_.gravity.norm(), 1.0) * p_.r[i];
  wall_disp_since_build_ = 0;
  min_radius_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p_.size(); ++i) min_radius_ = std::min(min_radius_, p_.r[i]);
  need_rebuild_ = false;
  ++builds_;
  ++list_version_;
}

bool Simulation::compute_forces(bool kick) {
  if (distributed() && !halo_fresh_) domain_->refresh_halo(p_, n_owned_);
  halo_fresh_ = false;
  for (std::size_t i = n_owned_; distributed() && i < n_owned_ + n_halo_; ++i)
    p_.f[i] = p_.t[i] = Vec3::Zero();  // (a halo copy's loads are its owner's; never read)
  for (std::size_t q = 0; q < ghosts_.size(); ++q)
    ghosts_.x[q] = p_.x[ghosts_.owner[q]] + ghosts_.shift[q];
  buf_->resize(omp_get_max_threads(), walls_.size());  // sized for the most threads
  LoopInputs in{p_, ghosts_, pairs_list_, wall_list_, walls_, pairs_.data(), pairs_.size(),
                prm_.dt, prm_.max_overlap_fraction, prm_.max_wall_overlap_fraction};
  LoopResults out{*buf_};
  if (masks()) in.motion = p_.motion.data();
  for (int w = 0; w < int(walls_.size()); ++w)
    in.thin_walls = in.thin_walls || (walls_.walls[w].active && is_thin(walls_, w));
  in.uniform_pair = uniform_pair_;
  in.loads_cleared = loads_cleared_;
  loads_cleared_ = false;
  // the kicks in the pair loop where it can do them (LoopInputs::kick)
  const detail::KickArgs args = kick ? kick_args() : detail::KickArgs{};
  if (kick) {
    in.kick = &args;
    in.list_version = list_version_;
  }
  if (prm_.sleep_speed > 0) {
    wake_.assign(p_.size(), 0);
    in.skip_sleeping_pairs = !full_sleep_check();
    out.wake = wake_.data();
    in.sleep_speed2 = prm_.sleep_speed * prm_.sleep_speed;
    in.slow_steps = p_.slow_steps.data();
    in.settled_steps = prm_.sleep_steps - 1;
  }
  kernels_->pairs(in, out);
  kick = out.kicked;
  if (!kick) kernels_->walls(in, out);
  for (auto& w : walls_.walls) {
    w.force = w.torque = Vec3::Zero();
    w.n_contacts = 0;
    if (w.record_contacts) w.contacts.clear();
  }
  ContactEnergy e;
  for (std::size_t t = 0; t < buf_->wall.size(); ++t) {
    e += buf_->energy[t];
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const auto& a = buf_->wall[t][w];
      Wall& wall = walls_.walls[w];
      wall.force += a.force;
      wall.torque += a.torque;
      wall.n_contacts += a.n;
      wall.work += a.work;
      if (prm_.track_energy) ledger_.wall_work += a.work;
    }
  }
  // recorded contacts, in thread order (deterministic at a fixed thread count)
  for (std::size_t t = 0; t < buf_->records.size(); ++t)
    for (const auto& r : buf_->records[t]) walls_.walls[r.wall].contacts.push_back(r);
  for (const auto& v : buf_->violation)
    if (v.set && v.crossed) {
      std::ostringstream s;
      s << "the centre passed through thin " << v.partner << " at " << v.speed
        << " m/s relative to it in one step (overlap " << v.delta << " m): a mesh or two-sided "
        << "rectangle stops a grain only while its centre stays on one side; the largest safe "
        << "normal speed is max_wall_overlap_fraction x r x sqrt(k_n1 / m) = " << v.safe_speed
        << " m/s (lower the grain's speed, or use a wall with an inside: a box or a one-sided "
        << "rectangle)";
      fail(s.str(), v.i);
    } else if (v.set) {
      std::ostringstream s;
      const bool wall = v.partner.rfind("wall", 0) == 0;
      s << "overlap " << v.delta << " m with " << v.partner << " exceeds "
        << (wall ? "max_wall_overlap_fraction " : "max_overlap_fraction ")
        << (wall ? prm_.max_wall_overlap_fraction : prm_.max_overlap_fraction)
        << " of the radius (time step too large, a contact too soft for its load, or a wall "
        << "passed through?)";
      fail(s.str(), v.i);
    }
  elastic_bound_ = e.elastic_bound;
  if (prm_.track_energy) {
    ledger_.stored = e.stored;
    ledger_.dissipated_normal += e.normal_loss;
    ledger_.dissipated_friction += e.friction_loss;
    ledger_.stiffness_switch += e.switch_loss;
  }
  if (kick) after_kicks<true, true>(buf_->kick);  // the guards of kick_pass<true, true>
  return kick;
}

void Simulation::step() {
  if (!setup_done_) setup();
  kick_pass<false, true>();
  advance_and_forces();
  kick_pass<true, false>();
  if (prm_.sleep_speed > 0) update_sleep(full_sleep_check());
}

void Simulation::run(long steps) {
  if (steps <= 0) return;
  if (!setup_done_) setup();
  // sleeping grains are updated between steps: one step at a time
  if (prm_.sleep_speed > 0) {
    for (long s = 0; s < steps; ++s) step();
    return;
  }
  kick_pass<false, true>();
  for (long s = 1; s <= steps; ++s) {
    // this step's second half kick and the next one's first: in the pair loop where it can
    if (s < steps) {
      if (!advance_and_forces(true)) kick_pass<true, true>();
    } else {
      advance_and_forces(false);
      kick_pass<true, false>();
    }
  }
}

bool Simulation::advance_and_forces(bool kick) {
  const double wall_disp = walls_.advance(time_, prm_.dt);
  wall_disp_since_build_ += wall_disp;
  time_ += prm_.dt;
  ++step_;
  const bool walls_changed = walls_.update_active(time_);
  if (walls_changed) need_rebuild_ = true;
  if (prm_.sleep_speed > 0 && (walls_changed || wall_disp > 0)) wake_all();
  if (need_rebuild_) rebuild();
  return compute_forces(kick);
}

void Simulation::update_sleep(bool full) {
  // A grain woken here between full checks starts its next step with the forces of this one,
  // which lack its contacts with sleepers (skipped): one half kick of error dt/2 |F_missing| / m,
  // F_missing about its weight, far below the speed that woke it.
  const std::size_t n = p_.size();
  const double vs2 = prm_.sleep_speed * prm_.sleep_speed;
  auto& motion = p_.motion;
  auto& slow = p_.slow_steps;
  for (std::size_t i = 0; i < n; ++i) {
    if (motion[i]) {
      if (motion[i] == kAsleep && wake_[i]) {  // fixed spheres never wake
        motion[i] = kFree;
        slow[i] = 0;
      }
      continue;
    }
    const bool slow_now = p_.v[i].squaredNorm() < vs2 && p_.r[i] * p_.r[i] * p_.w[i].squaredNorm() < vs2;
    slow[i] = slow_now ? slow[i] + 1 : 0;
    if (full && slow[i] >= prm_.sleep_steps) {
      motion[i] = kAsleep;
      p_.v[i] = p_.w[i] = Vec3::Zero();
    }
  }
}

std::size_t Simulation::sleeping_count() const {
  std::size_t k = 0;
  for (auto a : p_.motion) k += a == kAsleep;
  return k;
}

void Simulation::wake_all() {
  for (auto& a : p_.motion)
    if (a == kAsleep) a = kFree;
  std::fill(p_.slow_steps.begin(), p_.slow_steps.end(), 0);
}

void Simulation::update_contact_counts() {
  std::fill(p_.contacts.begin(), p_.contacts.end(), 0);
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t q = pairs_list_.start[i]; q < pairs_list_.start[i + 1]; ++q)
      if (pairs_list_.has_history(q)) {
        const std::size_t k = pairs_list_.partner(q);
        ++p_.contacts[i];
        ++p_.contacts[k < n ? k : ghosts_.owner[k - n]];
      }
}

}  // namespace dem
