// Recursive coordinate bisection over MPI ranks (dem/mpi/rcb_domain.h), Zoltan's RCB.
#include "dem/mpi/rcb_domain.h"

#include <zoltan.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "exchange.h"

namespace dem::mpi {

namespace {

constexpr int kTagRefresh = 201;
using detail::check;

/// What Zoltan's callbacks see: the first n particles of a store.
struct Objects {
  const ParticleStore* p = nullptr;
  std::size_t n = 0;
};

int num_obj(void* data, int* ierr) {
  *ierr = ZOLTAN_OK;
  return int(static_cast<Objects*>(data)->n);
}
/// A particle's global id in kGid Zoltan ids (ZOLTAN_ID_TYPE may be 32 bits), its storage
/// index the local id.
constexpr int kGid = (sizeof(ParticleId) + sizeof(ZOLTAN_ID_TYPE) - 1) / sizeof(ZOLTAN_ID_TYPE);
void obj_list(void* data, int, int, ZOLTAN_ID_PTR gids, ZOLTAN_ID_PTR lids, int, float*, int* ierr) {
  const Objects& o = *static_cast<Objects*>(data);
  constexpr int bits = 8 * sizeof(ZOLTAN_ID_TYPE);
  for (std::size_t i = 0; i < o.n; ++i) {
    ParticleId id = o.p->id[i];
    for (int k = 0; k < kGid; ++k, id = bits < 64 ? id >> (bits % 64) : 0)
      gids[kGid * i + std::size_t(k)] = ZOLTAN_ID_TYPE(id);
    lids[i] = ZOLTAN_ID_TYPE(i);
  }
  *ierr = ZOLTAN_OK;
}
int num_geom(void*, int* ierr) {
  *ierr = ZOLTAN_OK;
  return 3;
}
void geom_multi(void* data, int, int, int n, ZOLTAN_ID_PTR, ZOLTAN_ID_PTR lids, int, double* x,
                int* ierr) {
  const Objects& o = *static_cast<Objects*>(data);
  for (int k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a) x[3 * k + a] = o.p->x[std::size_t(lids[k])][a];
  *ierr = ZOLTAN_OK;
}

/// Squared distance from x to the box {lo xyz, hi xyz}.
double distance2(const Vec3& x, const std::array<double, 6>& b) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({b[a] - x[a], 0.0, x[a] - b[3 + a]});
    d2 += d * d;
  }
  return d2;
}

}  // namespace

RcbDomain::RcbDomain(MPI_Comm comm, const SimulationParams& prm, Balance balance)
    : balance_(balance) {
  std::ostringstream s;
  for (int a = 0; a < 3; ++a)
    if (prm.periodic[a])
      s << "RcbDomain: periodic[" << a << "] = true; allowed: a domain without periodic axes "
        << "(slabs, dem/mpi/slab_domain.h, handle a periodic axis)";
  if (s.str().empty() && (!(balance.threshold >= 0) || balance.every < 1))
    s << "RcbDomain: balance threshold = " << balance.threshold << ", every = " << balance.every
      << "; allowed: threshold >= 0, every >= 1";
  if (!s.str().empty()) throw Error(s.str());
  check(MPI_Comm_dup(comm, &comm_), "Comm_dup");
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  extent_ = (prm.domain_hi - prm.domain_lo).maxCoeff();
  static bool initialized = false;
  if (!initialized) {
    float version = 0;
    if (Zoltan_Initialize(0, nullptr, &version) != ZOLTAN_OK) throw Error("Zoltan_Initialize failed");
    initialized = true;
  }
  zz_ = Zoltan_Create(comm_);
  if (!zz_) throw Error("Zoltan_Create failed");
  const std::string gid_entries = std::to_string(kGid);
  const char* params[][2] = {{"DEBUG_LEVEL", "0"},      {"LB_METHOD", "RCB"},
                             {"NUM_GID_ENTRIES", gid_entries.c_str()}, {"NUM_LID_ENTRIES", "1"},
                             {"OBJ_WEIGHT_DIM", "0"},   {"RETURN_LISTS", "NONE"},
                             {"KEEP_CUTS", "1"},        {"RCB_OUTPUT_LEVEL", "0"},
                             {"IMBALANCE_TOL", "1.01"}, {"RCB_RECTILINEAR_BLOCKS", "0"}};
  for (const auto& kv : params)
    if (Zoltan_Set_Param(zz_, kv[0], kv[1]) != ZOLTAN_OK)
      throw Error(std::string("Zoltan_Set_Param(") + kv[0] + ") failed");
  constexpr double inf = std::numeric_limits<double>::infinity();
  boxes_.assign(std::size_t(size_), {inf, inf, inf, -inf, -inf, -inf});
  boxes_[0] = {-inf, -inf, -inf, inf, inf, inf};  // rank 0 holds everything until the first cut
}

RcbDomain::~RcbDomain() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized) return;
  if (zz_) Zoltan_Destroy(&zz_);
  if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

int RcbDomain::owner(const Vec3& x) const {
  if (!partitioned_) return 0;
  double c[3] = {x[0], x[1], x[2]};
  int proc = 0;
  if (!(c[0] == c[0] && c[1] == c[1] && c[2] == c[2])) return rank_;  // NaN: the guards report it
  if (Zoltan_LB_Point_Assign(zz_, c, &proc) != ZOLTAN_OK) throw Error("Zoltan_LB_Point_Assign failed");
  return proc;
}

void RcbDomain::partition(const ParticleStore& p, std::size_t n) {
  Objects obj{&p, n};
  Zoltan_Set_Num_Obj_Fn(zz_, num_obj, &obj);
  Zoltan_Set_Obj_List_Fn(zz_, obj_list, &obj);
  Zoltan_Set_Num_Geom_Fn(zz_, num_geom, &obj);
  Zoltan_Set_Geom_Multi_Fn(zz_, geom_multi, &obj);
  int changes = 0, ngid = 0, nlid = 0, nimp = 0, nexp = 0;
  ZOLTAN_ID_PTR igid = nullptr, ilid = nullptr, egid = nullptr, elid = nullptr;
  int *iproc = nullptr, *ipart = nullptr, *eproc = nullptr, *epart = nullptr;
  const int rc = Zoltan_LB_Partition(zz_, &changes, &ngid, &nlid, &nimp, &igid, &ilid, &iproc,
                                     &ipart, &nexp, &egid, &elid, &eproc, &epart);
  Zoltan_LB_Free_Part(&igid, &ilid, &iproc, &ipart);
  Zoltan_LB_Free_Part(&egid, &elid, &eproc, &epart);
  if (rc != ZOLTAN_OK) throw Error("Zoltan_LB_Partition (RCB) failed");
  // every rank's box; the outermost faces to infinity (the cuts alone decide the owner)
  for (int r = 0; r < size_; ++r) {
    int ndim = 0;
    auto& b = boxes_[std::size_t(r)];
    if (Zoltan_RCB_Box(zz_, r, &ndim, &b[0], &b[1], &b[2], &b[3], &b[4], &b[5]) != ZOLTAN_OK)
      throw Error("Zoltan_RCB_Box failed");
  }
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    double lo = inf, hi = -inf;
    for (const auto& b : boxes_) lo = std::min(lo, b[a]), hi = std::max(hi, b[3 + a]);
    for (auto& b : boxes_) {
      if (b[a] <= lo) b[a] = -inf;
      if (b[3 + a] >= hi) b[3 + a] = inf;
    }
  }
  partitioned_ = true;
  ++partitions_;
}

void RcbDomain::balance(const ParticleStore& p, std::size_t n) {
  if (size_ == 1) return;
  if (partitioned_) {
    if (balance_.threshold <= 0 || ++builds_since_look_ < balance_.every) return;
    builds_since_look_ = 0;
    double most = double(n), total = double(n);
    check(MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_DOUBLE, MPI_MAX, comm_), "Allreduce(max)");
    check(MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_DOUBLE, MPI_SUM, comm_), "Allreduce(sum)");
    last_imbalance_ = total > 0 ? most / (total / size_) - 1 : 0;
    if (!(last_imbalance_ > balance_.threshold)) return;
  } else {
    double total = double(n);  // (rank 0 holds them all)
    check(MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_DOUBLE, MPI_SUM, comm_), "Allreduce(sum)");
    if (total == 0) return;  // nothing to cut yet
  }
  partition(p, n);
}

void RcbDomain::max_all(double* v, int n) {
  check(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_MAX, comm_), "Allreduce(max)");
}

void RcbDomain::sum_all(double* v, int n) {
  check(MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_SUM, comm_), "Allreduce(sum)");
}

void RcbDomain::gather(const std::vector<char>& mine, std::vector<char>& on_root) {
  detail::gather_bytes(comm_, mine, on_root);
}

void RcbDomain::migrate(std::vector<Particle>& leaving, const std::vector<History>& pair_h,
                        const std::vector<History>& wall_h, std::vector<Particle>& arrived,
                        std::vector<History>& arrived_pairs, std::vector<History>& arrived_walls) {
  auto to = [&](Particle& q) { return owner(Vec3(q.x[0], q.x[1], q.x[2])); };
  detail::route_migrants(comm_, size_, leaving, pair_h, wall_h, to, arrived, arrived_pairs,
                         arrived_walls, bytes_sent_);
  migrated_ += long(leaving.size());
}

void RcbDomain::exchange_halo(const ParticleStore& p, std::size_t n_owned, double width,
                              std::vector<Particle>& halo) {
  halo.clear();
  peers_.clear();
  halo_count_ = 0;
  if (size_ == 1 || !partitioned_) return;  // (before the first cut rank 0 holds everything)
  // each owned particle to every rank whose box is within the width (boxes and owner() may
  // round apart by a margin)
  const double reach = width + 1e-9 * extent_, reach2 = reach * reach;
  std::vector<std::vector<std::uint32_t>> send(static_cast<std::size_t>(size_));
  std::vector<std::vector<Particle>> out(static_cast<std::size_t>(size_));
  for (std::size_t i = 0; i < n_owned; ++i)
    for (int r = 0; r < size_; ++r)
      if (r != rank_ && distance2(p.x[i], boxes_[std::size_t(r)]) < reach2) {
        send[std::size_t(r)].push_back(std::uint32_t(i));
        out[std::size_t(r)].push_back(pack_particle(p, i));
      }
  std::vector<std::size_t> from;
  halo = detail::exchange_all(comm_, out, bytes_sent_, &from);
  for (int r = 0; r < size_; ++r)  // in rank order: the order of the copies in `halo`
    if (!send[std::size_t(r)].empty() || from[std::size_t(r)] > 0)
      peers_.push_back({r, std::move(send[std::size_t(r)]), from[std::size_t(r)]});
  halo_count_ = halo.size();
}

void RcbDomain::refresh_halo(ParticleStore& p, std::size_t n_owned) {
  if (peers_.empty()) return;
  std::size_t n_send = 0, n_recv = 0;
  for (const Peer& q : peers_) n_send += q.send.size(), n_recv += q.recv;
  send_buf_.resize(9 * n_send);
  recv_buf_.resize(9 * n_recv);
  std::vector<MPI_Request> rq;
  rq.reserve(2 * peers_.size());
  std::size_t s = 0, r = 0;
  for (const Peer& q : peers_) {
    if (q.recv) {
      rq.emplace_back();
      check(MPI_Irecv(recv_buf_.data() + 9 * r, int(9 * q.recv), MPI_DOUBLE, q.rank, kTagRefresh,
                      comm_, &rq.back()),
            "Irecv");
      r += q.recv;
    }
    if (!q.send.empty()) {
      double* b = send_buf_.data() + 9 * s;
      for (std::size_t k = 0; k < q.send.size(); ++k) {
        const std::size_t i = q.send[k];
        for (int a = 0; a < 3; ++a)
          b[9 * k + a] = p.x[i][a], b[9 * k + 3 + a] = p.v[i][a], b[9 * k + 6 + a] = p.w[i][a];
      }
      rq.emplace_back();
      check(MPI_Isend(b, int(9 * q.send.size()), MPI_DOUBLE, q.rank, kTagRefresh, comm_, &rq.back()),
            "Isend");
      s += q.send.size();
    }
  }
  check(MPI_Waitall(int(rq.size()), rq.data(), MPI_STATUSES_IGNORE), "Waitall");
  bytes_sent_ += 8.0 * double(send_buf_.size());
  for (std::size_t k = 0; k < n_recv; ++k) {
    const double* b = recv_buf_.data() + 9 * k;
    const std::size_t i = n_owned + k;
    p.x[i] = Vec3(b[0], b[1], b[2]);
    p.v[i] = Vec3(b[3], b[4], b[5]);
    p.w[i] = Vec3(b[6], b[7], b[8]);
  }
}

}  // namespace dem::mpi
