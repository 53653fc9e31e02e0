#pragma once
// What the MPI domains (slab_domain.cpp, rcb_domain.cpp) share: the MPI error check, the
// all-to-all of plain records, the gather of bytes on the root, and the routing of migrants with
// their histories to their owners.
#include <mpi.h>

#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "dem/domain.h"
#include "dem/types.h"

namespace dem::mpi::detail {

inline void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw Error(std::string("MPI: ") + what + " failed");
}

/// Alltoallv of POD records: send[d] goes to rank d; returns what every rank sent here, in rank
/// order (in `from`, if given, how many records each rank sent); adds the bytes sent to `bytes`.
template <class T>
std::vector<T> exchange_all(MPI_Comm comm, const std::vector<std::vector<T>>& send, double& bytes,
                            std::vector<std::size_t>* from = nullptr) {
  const int p = int(send.size());
  std::vector<int> scount(p), rcount(p), sdisp(p + 1, 0), rdisp(p + 1, 0);
  for (int d = 0; d < p; ++d) scount[d] = int(send[d].size() * sizeof(T));
  check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm), "Alltoall");
  for (int d = 0; d < p; ++d) sdisp[d + 1] = sdisp[d] + scount[d], rdisp[d + 1] = rdisp[d] + rcount[d];
  std::vector<char> sbuf(static_cast<std::size_t>(sdisp[p])), rbuf(static_cast<std::size_t>(rdisp[p]));
  for (int d = 0; d < p; ++d)
    if (scount[d]) std::memcpy(sbuf.data() + sdisp[d], send[d].data(), std::size_t(scount[d]));
  check(MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_BYTE, rbuf.data(),
                      rcount.data(), rdisp.data(), MPI_BYTE, comm),
        "Alltoallv");
  bytes += double(sdisp[p]);
  if (from) {
    from->resize(std::size_t(p));
    for (int d = 0; d < p; ++d) (*from)[std::size_t(d)] = std::size_t(rcount[d]) / sizeof(T);
  }
  std::vector<T> out(rbuf.size() / sizeof(T));
  if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), rbuf.data(), rbuf.size());
  return out;
}

/// Every rank's bytes, in rank order, on the root (empty elsewhere).
void gather_bytes(MPI_Comm comm, const std::vector<char>& mine, std::vector<char>& on_root);

/// Sends every particle of `leaving` to the rank `owner(particle)` returns (which may change the
/// particle, e.g. wrap it across a seam), with the histories of `pair_h` and `wall_h` whose id is
/// that particle's; returns in `arrived` (and its histories) what the others sent here.
template <class Owner>
void route_migrants(MPI_Comm comm, int size, std::vector<Domain::Particle>& leaving,
                    const std::vector<Domain::History>& pair_h,
                    const std::vector<Domain::History>& wall_h, const Owner& owner,
                    std::vector<Domain::Particle>& arrived,
                    std::vector<Domain::History>& arrived_pairs,
                    std::vector<Domain::History>& arrived_walls, double& bytes) {
  std::vector<std::vector<Domain::Particle>> sp(size);
  std::vector<std::vector<Domain::History>> sh(size), sw(size);
  std::unordered_map<ParticleId, int> dest;
  dest.reserve(leaving.size() * 2);
  for (Domain::Particle& q : leaving) {
    const int d = owner(q);
    dest[q.id] = d;
    sp[d].push_back(q);
  }
  for (const Domain::History& h : pair_h) sh[dest.at(h.id)].push_back(h);
  for (const Domain::History& h : wall_h) sw[dest.at(h.id)].push_back(h);
  arrived = exchange_all(comm, sp, bytes);
  arrived_pairs = exchange_all(comm, sh, bytes);
  arrived_walls = exchange_all(comm, sw, bytes);
}

}  // namespace dem::mpi::detail
