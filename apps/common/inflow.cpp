// The inflow record and its replay (inflow.h).
#include "inflow.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "checkpoint_file.h"
#include "dem/binary_io.h"

namespace inflow {

namespace {
constexpr char kMagic[8] = {'I', 'N', 'F', 'L', 'O', 'W', '0', '3'};
constexpr double kCrossed = std::numeric_limits<double>::infinity();  ///< recorded already
}

InflowRecorder::InflowRecorder(double section_x, double slab_length) {
  rec_.section_x = section_x;
  rec_.slab_length = slab_length;
}

void InflowRecorder::observe(const dem::Simulation& sim) {
  const auto& p = sim.particles();
  const double xs = rec_.section_x, slab_lo = xs - rec_.slab_length;
  if (rec_.slab_length > 0) rec_.frames.push_back({sim.time(), rec_.slab.size()});
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t id = p.id[i];
    if (id >= last_x_.size()) last_x_.resize(id + 1, std::numeric_limits<double>::quiet_NaN());
    const double x = p.x[i][0], before = last_x_[id];
    if (rec_.slab_length > 0 && x >= slab_lo && x < xs)
      rec_.slab.push_back({std::uint32_t(id), p.material[i], p.r[i], p.x[i], p.v[i], p.w[i]});
    if (before == kCrossed) continue;
    if (before < xs && x >= xs) {  // NaN (first sight) compares false
      rec_.grains.push_back({sim.time(), p.r[i], p.material[i], 0, p.x[i], p.v[i], p.w[i]});
      last_x_[id] = kCrossed;  // once: a grain that comes back and crosses again is the same grain
    } else {
      last_x_[id] = x;
    }
  }
}

namespace {
// the record's fields in the dem/binary_io.h format, both directions (IO: Writer or Reader)
template <class IO, class R>
void record_fields(IO& io, R& rec) {
  io.pod(rec.section_x), io.pod(rec.t_origin), io.pod(rec.dt);
  io.vec(rec.grains);
  io.pod(rec.slab_length);
  io.vec(rec.frames), io.vec(rec.slab);
}
}  // namespace

void write_record(dem::io::Writer& w, const Record& rec) { record_fields(w, rec); }

Record read_record(dem::io::Reader& r) {
  Record rec;
  record_fields(r, rec);
  if (!std::isfinite(rec.section_x) || !std::isfinite(rec.t_origin) || !(rec.dt >= 0) ||
      !(rec.slab_length >= 0) || !std::isfinite(rec.slab_length))
    r.corrupt();
  // a grain's radius, material and state, as a Grain and a SlabGrain hold them
  const auto bad = [](const auto& g) {
    return !(g.r > 0) || !std::isfinite(g.r) || g.material < 0 || !g.x.allFinite() ||
           !g.v.allFinite() || !g.w.allFinite();
  };
  double t = -std::numeric_limits<double>::infinity();
  for (const Grain& g : rec.grains) {
    if (!(g.t >= t) || bad(g)) r.corrupt();
    t = g.t;
  }
  if (rec.slab_length == 0 && (!rec.frames.empty() || !rec.slab.empty())) r.corrupt();
  t = -std::numeric_limits<double>::infinity();
  std::uint64_t begin = 0;
  for (const SlabFrame& f : rec.frames) {
    if (!(f.t > t) || f.begin < begin || f.begin > rec.slab.size()) r.corrupt();
    t = f.t, begin = f.begin;
  }
  for (const SlabGrain& g : rec.slab)
    if (bad(g)) r.corrupt();
  return rec;
}

void save(const std::string& path, const Record& rec) {
  apps_ckpt::atomic_write(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw dem::Error("cannot write inflow record '" + tmp + "'");
    out.write(kMagic, 8);
    dem::io::Writer w(out);
    write_record(w, rec);
    out.close();
    if (!out) throw dem::Error("writing inflow record '" + tmp + "' failed (disk full?)");
  });
}

Record load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw dem::Error("cannot open inflow record '" + path + "'");
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0)
    throw dem::Error("'" + path + "' is not an inflow record (INFLOW03)");
  dem::io::Reader r(in, path);
  return read_record(r);
}

InflowSource::InflowSource(Record rec, double time_shift, double max_overlap, double max_shift,
                           ReplayMode mode)
    : rec_(std::move(rec)), shift_(time_shift), max_overlap_(max_overlap), max_shift_(max_shift),
      mode_(mode) {
  was_delayed_.assign(rec_.grains.size(), 0);
  total_ = rec_.grains.size();
  if (mode_ == ReplayMode::kSlab) {
    if (rec_.frames.empty())
      throw dem::Error("a slab replay needs a record with slab frames (recorded with a slab "
                       "length > 0); this one has none");
    std::uint32_t max_id = 0;
    for (const SlabGrain& g : rec_.slab) max_id = std::max(max_id, g.id);
    replay_id_.assign(std::size_t(max_id) + 1, -2);  // -2: not in the slab, -1: not added yet
    total_ = 0;
    for (const SlabGrain& g : rec_.slab)
      if (replay_id_[g.id] == -2) replay_id_[g.id] = -1, ++total_;
  }
}

std::size_t InflowSource::inject(dem::Simulation& sim) {
  return mode_ == ReplayMode::kSlab ? drive_slab(sim) : inject_crossings(sim);
}

std::size_t InflowSource::drive_slab(dem::Simulation& sim) {
  const double now = sim.time(), half = 0.5 * sim.params().dt;
  // frames whose time passed without a call at it are skipped
  while (frame_ < rec_.frames.size() && rec_.frames[frame_].t + shift_ < now - half)
    ++frame_, ++skipped_;
  if (frame_ == rec_.frames.size() || rec_.frames[frame_].t + shift_ > now + half) return 0;
  const auto [begin, end] = rec_.frame(frame_);
  ++frame_, ++applied_;
  // the replay's storage index of each id present
  auto& p = sim.particles_mutable();
  std::vector<std::int64_t> index;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] >= index.size()) index.resize(std::size_t(p.id[i]) + 1, -1);
    index[p.id[i]] = std::int64_t(i);
  }
  std::size_t n = 0;
  for (const SlabGrain* g = begin; g != end; ++g) {
    std::int64_t& rid = replay_id_[g->id];
    if (rid >= 0) {  // set to the frame's state
      const std::int64_t i = std::size_t(rid) < index.size() ? index[std::size_t(rid)] : -1;
      if (i < 0) {
        ++lost_;
        continue;
      }
      p.x[std::size_t(i)] = g->x;
      p.v[std::size_t(i)] = g->v;
      p.w[std::size_t(i)] = g->w;
      continue;
    }
    rid = std::int64_t(sim.add_particle(g->x, g->v, g->r, g->material));
    auto& w = sim.particles_mutable().w;  // the new grain is the last stored
    w[w.size() - 1] = g->w;
    entries_.emplace_back(std::size_t(g - rec_.slab.data()), now);
    ++n;
  }
  entered_ += n;
  if (sim.params().sleep_speed > 0) sim.wake_all();  // grains were moved by hand
  return n;
}

std::size_t InflowSource::inject_crossings(dem::Simulation& sim) {
  const double now = sim.time() + 0.5 * sim.params().dt;
  for (; next_ < rec_.grains.size() && rec_.grains[next_].t + shift_ <= now; ++next_)
    waiting_.push_back(next_);
  if (waiting_.empty()) return 0;
  // the grains of the replay near the places asked for (one scan of the particles)
  const auto& p = sim.particles();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, rmax = 0;
  for (std::size_t k : waiting_) {
    const Grain& g = rec_.grains[k];
    lo = std::min(lo, g.x[0] - g.r * (1 + max_shift_));
    hi = std::max(hi, g.x[0] + g.r);
  }
  for (std::size_t i = 0; i < p.size(); ++i) rmax = std::max(rmax, p.r[i]);
  std::vector<dem::Vec3> near_x;
  std::vector<double> near_r;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.x[i][0] > lo - rmax && p.x[i][0] < hi + rmax) {
      near_x.push_back(p.x[i]);
      near_r.push_back(p.r[i]);
    }
  // the least shift s >= 0 along -x that leaves g at x - s e_x overlapping no near grain by more
  // than the tolerance (each blocking grain passed to touching on its upstream side); negative
  // when it would exceed the allowed shift
  const auto place = [&](const Grain& g) {
    double s = 0;
    for (int pass = 0; pass < 64; ++pass) {
      double need = s;
      for (std::size_t q = 0; q < near_x.size(); ++q) {
        const dem::Vec3 d = g.x - s * dem::Vec3::UnitX() - near_x[q];
        const double R = near_r[q] + g.r;
        if (d.norm() - R > -max_overlap_ * std::min(near_r[q], g.r)) continue;
        const double rho2 = d[1] * d[1] + d[2] * d[2];
        need = std::max(need, s + d[0] + std::sqrt(std::max(0.0, R * R - rho2)));
      }
      if (need == s) return s;
      s = need;
      if (s > max_shift_ * g.r) return -1.0;
    }
    return -1.0;
  };
  std::size_t n = 0;
  std::vector<std::size_t> still;
  for (std::size_t k : waiting_) {
    const Grain& g = rec_.grains[k];
    const double s = place(g);
    // a grain waits while no place near its own is free; the others enter
    if (s < 0) {
      still.push_back(k);
      if (!was_delayed_[k]) {
        was_delayed_[k] = 1;
        ++delayed_;
      }
      continue;
    }
    const dem::Vec3 x = g.x - s * dem::Vec3::UnitX();
    sim.add_particle(x, g.v, g.r, g.material);
    auto& w = sim.particles_mutable().w;  // the new grain is the last stored
    w[w.size() - 1] = g.w;
    near_x.push_back(x);
    near_r.push_back(g.r);
    if (was_delayed_[k]) total_delay_ += now - (g.t + shift_);
    if (s > 0) ++shifted_, total_shift_ += s;
    entries_.emplace_back(k, sim.time());
    ++n;
  }
  waiting_ = std::move(still);
  entered_ += n;
  return n;
}

void InflowSource::save_state(dem::io::Writer& w) const {
  w.pod(std::uint64_t(next_));
  std::vector<std::uint64_t> waiting(waiting_.begin(), waiting_.end());
  w.vec(waiting);
  w.vec(was_delayed_);
  std::vector<std::uint64_t> ek;
  std::vector<double> et;
  for (const auto& [k, t] : entries_) ek.push_back(k), et.push_back(t);
  w.vec(ek);
  w.vec(et);
  w.pod(std::uint64_t(entered_)), w.pod(std::uint64_t(delayed_)), w.pod(total_delay_);
  w.pod(std::uint64_t(shifted_)), w.pod(total_shift_);
  w.pod(std::uint64_t(frame_)), w.pod(std::uint64_t(applied_)), w.pod(std::uint64_t(skipped_));
  w.pod(std::uint64_t(lost_));
  w.vec(replay_id_);
}

void InflowSource::load_state(dem::io::Reader& r) {
  std::uint64_t next = 0, entered = 0, delayed = 0;
  std::vector<std::uint64_t> waiting, ek;
  std::vector<double> et;
  r.pod(next);
  r.vec(waiting);
  r.vec(was_delayed_);
  r.vec(ek);
  r.vec(et);
  r.pod(entered), r.pod(delayed), r.pod(total_delay_);
  std::uint64_t shifted = 0;
  r.pod(shifted), r.pod(total_shift_);
  std::uint64_t frame = 0, applied = 0, skipped = 0, lost = 0;
  r.pod(frame), r.pod(applied), r.pod(skipped), r.pod(lost);
  std::vector<std::int64_t> replay_id;
  r.vec(replay_id);
  const std::size_t n = rec_.grains.size();
  if (next > n || was_delayed_.size() != n || ek.size() != et.size() || entered != ek.size() ||
      (mode_ == ReplayMode::kCrossings ? entered + waiting.size() > next : entered > total_))
    r.corrupt();
  const std::size_t bound = mode_ == ReplayMode::kSlab ? rec_.slab.size() : next;
  for (auto k : waiting)
    if (k >= next) r.corrupt();
  for (auto k : ek)
    if (k >= bound) r.corrupt();
  if (shifted > entered) r.corrupt();
  if (frame > rec_.frames.size() || applied + skipped != frame ||
      replay_id.size() != replay_id_.size())
    r.corrupt();
  frame_ = std::size_t(frame), applied_ = std::size_t(applied), skipped_ = std::size_t(skipped);
  lost_ = std::size_t(lost);
  replay_id_ = std::move(replay_id);
  next_ = std::size_t(next), entered_ = std::size_t(entered), delayed_ = std::size_t(delayed);
  shifted_ = std::size_t(shifted);
  waiting_.assign(waiting.begin(), waiting.end());
  entries_.clear();
  for (std::size_t q = 0; q < ek.size(); ++q) entries_.emplace_back(std::size_t(ek[q]), et[q]);
}

}  // namespace inflow
