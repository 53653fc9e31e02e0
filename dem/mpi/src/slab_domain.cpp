// MPI slabs (dem/mpi/slab_domain.h).
#include "dem/mpi/slab_domain.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "dem/types.h"
#include "exchange.h"

namespace dem::mpi {

namespace {
constexpr int kTagUp = 101, kTagDown = 102, kTagRefreshUp = 103, kTagRefreshDown = 104;
using detail::check;
}  // namespace

SlabDomain::SlabDomain(MPI_Comm comm, int axis, double lo, double hi, bool periodic,
                       Balance balance)
    : axis_(axis), lo_(lo), hi_(hi), length_(hi - lo), periodic_(periodic), balance_(balance) {
  std::ostringstream s;
  if (axis < 0 || axis > 2) s << "SlabDomain: axis = " << axis << "; allowed: 0, 1, 2";
  else if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi))
    s << "SlabDomain: bounds [" << lo << ", " << hi << "] along axis " << axis
      << "; allowed: finite, lo < hi";
  else if (!(balance.threshold >= 0) || balance.every < 1)
    s << "SlabDomain: balance threshold = " << balance.threshold << ", every = " << balance.every
      << "; allowed: threshold >= 0, every >= 1";
  if (!s.str().empty()) throw Error(s.str());
  check(MPI_Comm_dup(comm, &comm_), "Comm_dup");
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  constexpr double inf = std::numeric_limits<double>::infinity();
  bounds_.resize(std::size_t(size_) + 1);
  for (int r = 0; r <= size_; ++r) bounds_[r] = lo + length_ * r / size_;
  if (!periodic_) bounds_.front() = -inf, bounds_.back() = inf;
  set_slab();
  call_end_ = MPI_Wtime();
  if (size_ > 1) {
    const bool ring = periodic_;
    if (ring || rank_ < size_ - 1) {
      up_.to = (rank_ + 1) % size_;
      up_.shift = rank_ == size_ - 1 ? -length_ : 0.0;
    }
    if (ring || rank_ > 0) up_.from = (rank_ - 1 + size_) % size_;
    if (ring || rank_ > 0) {
      down_.to = (rank_ - 1 + size_) % size_;
      down_.shift = rank_ == 0 ? length_ : 0.0;
    }
    if (ring || rank_ < size_ - 1) down_.from = (rank_ + 1) % size_;
    up_.tag = kTagUp;
    down_.tag = kTagDown;
  }
}

SlabDomain::~SlabDomain() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

void SlabDomain::set_slab() {
  slab_lo_ = bounds_[rank_];
  slab_hi_ = bounds_[rank_ + 1];
}

void SlabDomain::enter() {
  call_start_ = MPI_Wtime();
  compute_s_ += call_start_ - call_end_;
  compute_total_s_ += call_start_ - call_end_;
}
void SlabDomain::leave() {
  call_end_ = MPI_Wtime();
  mpi_s_ += call_end_ - call_start_;
}

double SlabDomain::wrap(double c) const {
  if (!periodic_) return c;
  c = lo_ + std::fmod(c - lo_, length_);
  return c < lo_ ? c + length_ : c;
}

int SlabDomain::owner_of(double c) const {
  c = wrap(c);
  if (!(c == c)) return 0;  // NaN: the guards report it
  // the inner bounds at or below c
  return int(std::upper_bound(bounds_.begin() + 1, bounds_.end() - 1, c) - (bounds_.begin() + 1));
}

void SlabDomain::balance(const ParticleStore& p, std::size_t n_owned) {
  if (size_ == 1 || balance_.threshold <= 0 || ++builds_since_look_ < balance_.every) return;
  builds_since_look_ = 0;
  enter();
  // every rank's compute time and particles since the last look
  // (by particle count: every rank's cost is its particles, its speed one particle a second)
  const bool by_count = balance_.cost == Balance::Cost::Particles;
  const double mine[2] = {by_count ? double(n_owned) : compute_s_, double(n_owned)};
  std::vector<double> all(2 * std::size_t(size_));
  check(MPI_Allgather(mine, 2, MPI_DOUBLE, all.data(), 2, MPI_DOUBLE, comm_), "Allgather");
  compute_s_ = 0;
  double t_max = 0, t_sum = 0, n_sum = 0;
  for (int r = 0; r < size_; ++r) t_max = std::max(t_max, all[2 * r]), t_sum += all[2 * r], n_sum += all[2 * r + 1];
  last_imbalance_ = t_sum > 0 ? t_max / (t_sum / size_) - 1 : 0;
  // the speeds (particles per compute second); a rank without particles takes the others' mean
  std::vector<double> speed(size_, 0.0);
  double known = 0;
  int n_known = 0;
  for (int r = 0; r < size_; ++r)
    if (all[2 * r] > 0 && all[2 * r + 1] > 0) known += speed[r] = all[2 * r + 1] / all[2 * r], ++n_known;
  for (int r = 0; r < size_; ++r)
    if (!(speed[r] > 0) && n_known > 0) speed[r] = known / n_known;
  if (last_imbalance_ > balance_.threshold && n_sum > 0 && n_known > 0) {
    // a histogram of all positions along the axis (over the domain; beyond it: the end bins)
    constexpr int kBins = 1024;
    std::vector<double> h(kBins, 0.0);
    for (std::size_t i = 0; i < n_owned; ++i) {
      const double c = wrap(p.x[i][axis_]);
      const double b = std::floor((c - lo_) / length_ * kBins);
      h[std::size_t(std::clamp(b, 0.0, double(kBins - 1)))] += 1;
    }
    check(MPI_Allreduce(MPI_IN_PLACE, h.data(), kBins, MPI_DOUBLE, MPI_SUM, comm_), "Allreduce(sum)");
    // shares of the particles proportional to the speeds (particles per compute second)
    std::vector<double> nb = bounds_;
    double s_sum = 0;
    for (int r = 0; r < size_; ++r) s_sum += speed[r];
    double target = 0, cum = 0;
    int bin = 0;
    for (int r = 1; r < size_; ++r) {
      target += n_sum * speed[r - 1] / s_sum;
      while (bin < kBins && cum + h[bin] < target) cum += h[bin++];
      const double frac = bin < kBins && h[bin] > 0 ? (target - cum) / h[bin] : 0;
      nb[r] = lo_ + length_ * (bin + std::clamp(frac, 0.0, 1.0)) / kBins;
    }
    // a slab narrower than the halo width would make a copy skip a rank: keep the old bounds
    bool ok = true;
    for (int r = 0; r < size_; ++r)
      if (std::isfinite(nb[r]) && std::isfinite(nb[r + 1]))
        ok = ok && nb[r + 1] - nb[r] > 1.01 * last_width_;
    if (ok) {
      bounds_ = nb;
      set_slab();
      ++rebalances_;
    }
  }
  leave();
}

void SlabDomain::max_all(double* v, int n) {
  enter();
  check(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_MAX, comm_), "Allreduce(max)");
  leave();
}

void SlabDomain::sum_all(double* v, int n) {
  enter();
  check(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_SUM, comm_), "Allreduce(sum)");
  leave();
}

void SlabDomain::gather(const std::vector<char>& mine, std::vector<char>& on_root) {
  enter();
  detail::gather_bytes(comm_, mine, on_root);
  leave();
}

void SlabDomain::migrate(std::vector<Particle>& leaving, const std::vector<History>& pair_h,
                         const std::vector<History>& wall_h, std::vector<Particle>& arrived,
                         std::vector<History>& arrived_pairs, std::vector<History>& arrived_walls) {
  enter();
  auto owner = [&](Particle& q) {
    double& c = q.x[axis_];
    c = wrap(c);  // into [lo, hi): the owner's slab
    return owner_of(c);
  };
  detail::route_migrants(comm_, size_, leaving, pair_h, wall_h, owner, arrived, arrived_pairs,
                         arrived_walls, bytes_sent_);
  migrated_ += long(leaving.size());
  migrated_histories_ += long(pair_h.size());
  leave();
}

void SlabDomain::exchange_halo(const ParticleStore& p, std::size_t n_owned, double width,
                               std::vector<Particle>& halo) {
  halo.clear();
  halo_count_ = 0;
  if (size_ == 1) return;
  last_width_ = width;
  double narrowest = std::numeric_limits<double>::infinity();
  for (int r = 0; r < size_; ++r)
    if (std::isfinite(bounds_[r]) && std::isfinite(bounds_[r + 1]))
      narrowest = std::min(narrowest, bounds_[r + 1] - bounds_[r]);
  if (narrowest < width) {
    std::ostringstream s;
    s << "SlabDomain: slabs of " << narrowest << " m along axis " << axis_ << " over "
      << size_ << " ranks are narrower than the halo width " << width
      << " m (2 x the largest radius + the skin); allowed: at most " << int(length_ / width)
      << " ranks for this domain";
    throw Error(s.str());
  }
  enter();
  const double margin = 1e-9 * length_;  // slab bounds and owner_of may round apart
  up_.send.clear();
  down_.send.clear();
  for (std::size_t i = 0; i < n_owned; ++i) {
    const double c = p.x[i][axis_];
    if (up_.to >= 0 && c >= slab_hi_ - width - margin) up_.send.push_back(std::uint32_t(i));
    if (down_.to >= 0 && c < slab_lo_ + width + margin) down_.send.push_back(std::uint32_t(i));
  }
  auto pack = [&](const Channel& ch) {
    std::vector<Particle> out(ch.send.size());
    for (std::size_t k = 0; k < ch.send.size(); ++k) {
      out[k] = pack_particle(p, ch.send[k]);
      out[k].x[axis_] += ch.shift;
    }
    return out;
  };
  const std::vector<Particle> to_up = pack(up_), to_down = pack(down_);
  // counts, then the copies: from below (its upward message) first, then from above
  long n_up = long(to_up.size()), n_down = long(to_down.size()), from_below = 0, from_above = 0;
  std::vector<MPI_Request> rq;
  auto post = [&](void* buf, int bytes, int peer, int tag, bool send) {
    rq.emplace_back();
    if (send) check(MPI_Isend(buf, bytes, MPI_BYTE, peer, tag, comm_, &rq.back()), "Isend");
    else check(MPI_Irecv(buf, bytes, MPI_BYTE, peer, tag, comm_, &rq.back()), "Irecv");
  };
  if (up_.from >= 0) post(&from_below, sizeof(long), up_.from, up_.tag, false);
  if (down_.from >= 0) post(&from_above, sizeof(long), down_.from, down_.tag, false);
  if (up_.to >= 0) post(&n_up, sizeof(long), up_.to, up_.tag, true);
  if (down_.to >= 0) post(&n_down, sizeof(long), down_.to, down_.tag, true);
  check(MPI_Waitall(int(rq.size()), rq.data(), MPI_STATUSES_IGNORE), "Waitall");
  rq.clear();
  up_.recv = std::size_t(from_below);
  down_.recv = std::size_t(from_above);
  halo.resize(up_.recv + down_.recv);
  auto bytes = [](std::size_t n) { return int(n * sizeof(Particle)); };
  if (up_.recv) post(halo.data(), bytes(up_.recv), up_.from, up_.tag, false);
  if (down_.recv) post(halo.data() + up_.recv, bytes(down_.recv), down_.from, down_.tag, false);
  if (!to_up.empty())
    post(const_cast<Particle*>(to_up.data()), bytes(to_up.size()), up_.to, up_.tag, true);
  if (!to_down.empty())
    post(const_cast<Particle*>(to_down.data()), bytes(to_down.size()), down_.to, down_.tag, true);
  check(MPI_Waitall(int(rq.size()), rq.data(), MPI_STATUSES_IGNORE), "Waitall");
  bytes_sent_ += double(bytes(to_up.size()) + bytes(to_down.size()) + 2 * sizeof(long));
  halo_count_ = halo.size();
  leave();
}

void SlabDomain::refresh_halo(ParticleStore& p, std::size_t n_owned) {
  if (size_ == 1) return;
  enter();
  auto pack = [&](const Channel& ch, std::vector<double>& buf) {
    buf.resize(9 * ch.send.size());
    for (std::size_t k = 0; k < ch.send.size(); ++k) {
      const std::size_t i = ch.send[k];
      double* b = buf.data() + 9 * k;
      for (int a = 0; a < 3; ++a) b[a] = p.x[i][a], b[3 + a] = p.v[i][a], b[6 + a] = p.w[i][a];
      b[axis_] += ch.shift;
    }
  };
  pack(up_, send_up_);
  pack(down_, send_down_);
  recv_buf_.resize(9 * (up_.recv + down_.recv));
  std::vector<MPI_Request> rq;
  rq.reserve(4);
  auto post = [&](double* buf, std::size_t n, int peer, int tag, bool send) {
    rq.emplace_back();
    if (send) check(MPI_Isend(buf, int(9 * n), MPI_DOUBLE, peer, tag, comm_, &rq.back()), "Isend");
    else check(MPI_Irecv(buf, int(9 * n), MPI_DOUBLE, peer, tag, comm_, &rq.back()), "Irecv");
  };
  if (up_.recv) post(recv_buf_.data(), up_.recv, up_.from, kTagRefreshUp, false);
  if (down_.recv) post(recv_buf_.data() + 9 * up_.recv, down_.recv, down_.from, kTagRefreshDown, false);
  if (!up_.send.empty()) post(send_up_.data(), up_.send.size(), up_.to, kTagRefreshUp, true);
  if (!down_.send.empty()) post(send_down_.data(), down_.send.size(), down_.to, kTagRefreshDown, true);
  check(MPI_Waitall(int(rq.size()), rq.data(), MPI_STATUSES_IGNORE), "Waitall");
  bytes_sent_ += 8.0 * double(send_up_.size() + send_down_.size());
  const std::size_t n = up_.recv + down_.recv;
  for (std::size_t k = 0; k < n; ++k) {
    const double* b = recv_buf_.data() + 9 * k;
    const std::size_t i = n_owned + k;
    p.x[i] = Vec3(b[0], b[1], b[2]);
    p.v[i] = Vec3(b[3], b[4], b[5]);
    p.w[i] = Vec3(b[6], b[7], b[8]);
  }
  leave();
}

std::shared_ptr<SlabDomain> make_slabs(MPI_Comm comm, const SimulationParams& prm, int axis,
                                       SlabDomain::Balance balance) {
  if (axis < 0 || axis > 2)
    throw Error("make_slabs: axis = " + std::to_string(axis) + "; allowed: 0, 1, 2");
  return std::make_shared<SlabDomain>(comm, axis, prm.domain_lo[axis], prm.domain_hi[axis],
                                      prm.periodic[axis], balance);
}

}  // namespace dem::mpi
