#pragma once
// Recursive coordinate bisection over the ranks of a communicator (Zoltan's RCB, from Debian's
// Trilinos): the domain of dem/domain.h cut into one box per rank by planes normal to the axes,
// each cut halving the particles (or, at the deeper levels, splitting them in the ratio of the
// ranks on each side), so that every rank owns the particles of its box in any flow shape: a
// flow that gathers in one corner, a deposit of unlike height along a canal. Zoltan computes the
// cuts from the particles' positions and keeps them (KEEP_CUTS): the owner of any point is the
// box it falls in (Zoltan_LB_Point_Assign), and the boxes tile all space (the outer faces at
// -inf, +inf: a particle beyond the others stays owned).
//
// Before the first partition every particle belongs to rank 0. The first list build partitions
// (rank 0 holds every particle then); afterwards, at every `every`-th build, the ranks compare
// their particle counts and, when the largest exceeds the mean by more than `threshold`, Zoltan
// cuts again from the current positions. The decomposition depends on the state alone: a run
// repeats bit for bit.
//
// Halo: at each list build every rank sends each other rank copies of its particles within the
// halo width W = 2 r_max + skin of that rank's box (a box may touch many: along the cuts and at
// their corners), then 9 doubles per copy a step to exactly those ranks. Migration: every
// particle outside its rank's box travels, with its histories, straight to its owner
// (MPI_Alltoallv). Not for periodic domains (the slabs of slab_domain.h handle a seam): refused.
#include <mpi.h>

#include <array>
#include <memory>
#include <vector>

#include "dem/domain.h"
#include "dem/simulation.h"

struct Zoltan_Struct;

namespace dem::mpi {

class RcbDomain final : public Domain {
 public:
  struct Balance {
    double threshold = 0.05;  ///< cut again when max / mean particle count - 1 exceeds this (0: never after the first)
    int every = 10;           ///< look at every this many list builds
  };
  /// RCB boxes over the ranks of comm (duplicated) for a simulation with these parameters (its
  /// domain must not be periodic).
  RcbDomain(MPI_Comm comm, const SimulationParams& prm, Balance balance);
  RcbDomain(MPI_Comm comm, const SimulationParams& prm) : RcbDomain(comm, prm, Balance{}) {}
  ~RcbDomain() override;
  RcbDomain(const RcbDomain&) = delete;
  RcbDomain& operator=(const RcbDomain&) = delete;

  int size() const override { return size_; }
  int rank() const override { return rank_; }
  int axis() const override { return 0; }  ///< (no periodic axis to handle: any)
  bool owns(const Vec3& x) const override { return owner(x) == rank_; }
  /// The rank whose box holds x (rank 0 before the first partition).
  int owner(const Vec3& x) const;
  /// Rank r's box: {x_lo, y_lo, z_lo, x_hi, y_hi, z_hi} (infinite on the outside).
  const std::array<double, 6>& box(int r) const { return boxes_.at(std::size_t(r)); }
  bool partitioned() const { return partitioned_; }
  /// Partitions made (the first included); the imbalance (max / mean - 1) at the last look.
  int partitions() const { return partitions_; }
  double last_imbalance() const { return last_imbalance_; }
  /// The ranks this one exchanges halo copies with (at the last list build).
  int neighbours() const { return int(peers_.size()); }

  void balance(const ParticleStore& p, std::size_t n_owned) override;
  void max_all(double* v, int n) override;
  void sum_all(double* v, int n) override;
  void gather(const std::vector<char>& mine, std::vector<char>& on_root) override;
  void migrate(std::vector<Particle>& leaving, const std::vector<History>& pair_h,
               const std::vector<History>& wall_h, std::vector<Particle>& arrived,
               std::vector<History>& arrived_pairs, std::vector<History>& arrived_walls) override;
  void exchange_halo(const ParticleStore& p, std::size_t n_owned, double width,
                     std::vector<Particle>& halo) override;
  void refresh_halo(ParticleStore& p, std::size_t n_owned) override;

  /// Counters since construction: particles migrated away, halo copies received at the last
  /// exchange, the bytes this rank sent.
  long migrated() const { return migrated_; }
  std::size_t halo_count() const { return halo_count_; }
  double bytes_sent() const { return bytes_sent_; }

 private:
  /// One other rank of the halo: the storage indices of the copies sent there, and how many come
  /// from there (placed after those of the lower ranks).
  struct Peer {
    int rank = -1;
    std::vector<std::uint32_t> send;
    std::size_t recv = 0;
  };
  void partition(const ParticleStore& p, std::size_t n);
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  Zoltan_Struct* zz_ = nullptr;
  bool partitioned_ = false;
  std::vector<std::array<double, 6>> boxes_;
  Balance balance_;
  int builds_since_look_ = 0, partitions_ = 0;
  double last_imbalance_ = 0, extent_ = 1;
  std::vector<Peer> peers_;
  std::vector<double> send_buf_, recv_buf_;
  long migrated_ = 0;
  std::size_t halo_count_ = 0;
  double bytes_sent_ = 0;
};

}  // namespace dem::mpi
