#pragma once
// MPI slabs: the domain of dem/domain.h split along one axis into equal slabs, one per rank of
// a communicator, rank r holding [lo + L r / P, lo + L (r + 1) / P) (L = hi - lo; along a
// non-periodic axis the first and last slabs extend to -inf and +inf, so a particle leaving the
// domain stays owned until its removal). Along a periodic axis the ranks form a ring: the halo
// copies sent across the seam are shifted by the period, and a migrant's coordinate is wrapped
// into [lo, hi).
//
// Load balance: the slabs start equal; at every rebalance_every-th list build the ranks compare
// the time each spent computing since the last look (the time outside this domain's MPI calls,
// so not the waiting) for its particles. When the slowest took more than 1 + threshold times the
// mean, the inner bounds move so that each rank's share of the particles is proportional to its
// measured speed (particles per compute second; from a histogram of the positions along the axis
// over all ranks): a flow that gathers in one part of the domain, or CPUs of unlike speed, keep
// their ranks equally busy. Every rank moves the bounds alike (the same gathered figures); a
// bound never comes closer than the halo width to the next. The decomposition then depends on
// the timings, so a run repeats its physics to rounding, not bit for bit (Balance::cost =
// Particles balances the particle counts instead, from the state alone; threshold 0: equal slabs
// for good).
//
// Halo: each rank sends to its lower and upper neighbours its particles within the halo width
// of their slabs (one message each way, then 9 doubles per copy a step); a slab narrower than the
// width is refused (a copy would have to skip a rank). Migration: at each list build, every
// particle outside its rank's slab travels, with its histories, straight to the rank that owns
// it (MPI_Alltoallv: a flow that translates far between builds may skip slabs).
#include <mpi.h>

#include <memory>
#include <vector>

#include "dem/domain.h"
#include "dem/simulation.h"

namespace dem::mpi {

class SlabDomain final : public Domain {
 public:
  struct Balance {
    double threshold = 0.02;  ///< rebalance when max / mean cost - 1 exceeds this (0: never)
    int every = 10;           ///< look at every this many list builds
    /// the cost of a rank: its measured compute time (CPUs of unlike speed balanced too), or its
    /// particle count (a decomposition that depends on nothing but the state: runs repeat bit
    /// for bit)
    enum class Cost { ComputeTime, Particles } cost = Cost::ComputeTime;
  };
  /// Slabs along `axis` of [lo, hi] over the ranks of comm (duplicated: its messages are its own).
  SlabDomain(MPI_Comm comm, int axis, double lo, double hi, bool periodic, Balance balance);
  SlabDomain(MPI_Comm comm, int axis, double lo, double hi, bool periodic)
      : SlabDomain(comm, axis, lo, hi, periodic, Balance{}) {}
  ~SlabDomain() override;
  SlabDomain(const SlabDomain&) = delete;
  SlabDomain& operator=(const SlabDomain&) = delete;

  int size() const override { return size_; }
  int rank() const override { return rank_; }
  int axis() const override { return axis_; }
  bool owns(const Vec3& x) const override { return owner_of(x[axis_]) == rank_; }
  /// The rank whose slab holds coordinate c along the axis (wrapped when periodic).
  int owner_of(double c) const;
  double slab_lo() const { return slab_lo_; }
  double slab_hi() const { return slab_hi_; }
  MPI_Comm comm() const { return comm_; }

  /// The bounds of every rank's slab: rank r holds [bounds()[r], bounds()[r + 1]).
  const std::vector<double>& bounds() const { return bounds_; }
  /// Times the bounds moved; the imbalance (max / mean - 1) at the last look.
  int rebalances() const { return rebalances_; }
  double last_imbalance() const { return last_imbalance_; }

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

  /// Counters since construction: particles migrated away (and their pair histories), halo copies received at the last
  /// exchange, and the bytes this rank sent (halo exchanges and refreshes, migrations).
  long migrated() const { return migrated_; }
  long migrated_histories() const { return migrated_histories_; }  ///< pair histories sent
  std::size_t halo_count() const { return halo_count_; }
  double bytes_sent() const { return bytes_sent_; }
  /// Seconds spent inside this domain's MPI calls (exchanges and waiting for the other ranks)
  /// and outside them, since construction.
  double mpi_seconds() const { return mpi_s_; }
  double compute_seconds() const { return compute_total_s_; }

 private:
  /// One direction of the halo: copies of the particles `send` (storage indices, shifted by
  /// `shift` along the axis) go to `to`; `from` sends this rank `recv` copies.
  struct Channel {
    int to = -1, from = -1, tag = 0;
    double shift = 0;
    std::vector<std::uint32_t> send;
    std::size_t recv = 0;
  };
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1, axis_ = 0;
  double lo_ = 0, hi_ = 0, length_ = 0;
  bool periodic_ = false;
  double slab_lo_ = 0, slab_hi_ = 0;
  std::vector<double> bounds_;
  Balance balance_;
  int builds_since_look_ = 0, rebalances_ = 0;
  double last_imbalance_ = 0, last_width_ = 0;
  /// time outside this domain's MPI calls since the last look (s); when the last call ended
  double compute_s_ = 0, call_end_ = 0, call_start_ = 0, mpi_s_ = 0, compute_total_s_ = 0;
  void enter();  ///< at the start of every MPI call: books the compute time since the last
  void leave();  ///< at its end
  void set_slab();
  /// c along the axis into [lo, hi) across a periodic seam (unchanged otherwise).
  double wrap(double c) const;
  Channel up_, down_;
  long migrated_ = 0, migrated_histories_ = 0;
  std::size_t halo_count_ = 0;
  double bytes_sent_ = 0;
  std::vector<double> send_up_, send_down_, recv_buf_;
};

/// Slabs along `axis` of a simulation's domain (its bounds and periodicity along that axis).
std::shared_ptr<SlabDomain> make_slabs(MPI_Comm comm, const SimulationParams& prm, int axis,
                                       SlabDomain::Balance balance = {});

}  // namespace dem::mpi
