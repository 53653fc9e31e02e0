#pragma once
// Broad phase: a cell grid and Verlet lists with a skin, plus periodic ghosts.
//
// Pairs are kept once (half list), in the row of the particle with the smaller storage index
// (for a ghost: its owner's index), so every contact on particle i comes from rows <= i: its
// loads are complete once the pair loop has passed row i, and row i reads no particle before it.
// When a sort swaps two particles' order, the rebuild turns their stored tangential spring round
// (transfer). A pair enters the list when |x_i - x_j| < r_i + r_j + skin, unless both are fixed
// spheres (ParticleStore::motion == kFixed: nothing moves them). The lists stay valid while no
// pair can have closed by the skin since the build: with u_i the displacements since the build,
// while min(2 max |u_i|, |u_max - u_min|) < skin (u_min, u_max: the componentwise bounds of the
// u_i; the second, Galilean, bound is what keeps a translating flow's lists), and while no
// particle can have closed on a wall by the skin: its approach (on a plane, the displacement
// along the normal, bounded from u_min and u_max; on any other wall max |u_i|) plus the walls'
// own displacement (Simulation::after_first_kick).
//
// Periodic boundaries: at each build, particles within the cutoff of a periodic face get a ghost
// copy shifted by the box length (sequentially per axis, so edges and corners get theirs too).
// A ghost stores its position (refreshed every step from its owner: the forward exchange) and its
// owner's storage index; forces on a ghost go to its owner (the reverse exchange). An MPI domain
// decomposition would fill the same structure from its halo exchange.
#include <cstdint>
#include <vector>

#include "dem/big_array.h"
#include "dem/contact_laws.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace dem {

struct GhostLayer {
  BigArray<std::uint32_t> owner;  ///< storage index of the real particle copied
  BigArray<Vec3> shift;           ///< periodic image shift
  BigArray<Vec3> x;               ///< owner position + shift (refreshed each step)
  std::size_t size() const { return owner.size(); }
  void clear() { owner.clear(); shift.clear(); x.clear(); }
};

/// Half pair list in CSR form, with the contact histories of the entries that touch. Entry
/// partner j < N is a real particle, j >= N the ghost j - N; bit 31 of an entry (kHistory) marks
/// an entry that touched at the last force evaluation and so has a history.
///
/// The histories are stored compactly, in entry order, only for the marked entries (about 1.3 a row
/// in a dense flow, against about 3.8 entries a row; docs/performance.md): the pair loop reads them
/// as one sequential stream and writes the next step's as another (hist_next, swapped after the
/// loop), instead of reading a history slot for every entry. The store is laid out in parts, one
/// per thread of the pair loop: part s holds the histories of rows [parts[s], parts[s+1]) from
/// hist[start[parts[s]]] on (a part never holds more histories than it has entries, so the parts
/// never overlap).
struct PairList {
  static constexpr std::uint32_t kHistory = std::uint32_t(1) << 31;
  BigArray<std::size_t> start;  ///< row offsets, size N + 1
  BigArray<std::uint32_t> j;    ///< partner, | kHistory when the entry has a history
  RawArray<ContactState> hist;       ///< the histories, laid out in parts (above)
  RawArray<ContactState> hist_next;  ///< the pair loop writes the new histories here
  std::vector<std::size_t> parts{0, 0};  ///< row boundaries of the layout's parts
  /// every entry's partner (a ghost's owner) has a larger storage index than its row: true for a
  /// list of build_pair_list; a list read from a checkpoint of an older version may not be
  bool ascending = false;

  std::size_t rows() const { return start.empty() ? 0 : start.size() - 1; }
  std::size_t size() const { return j.size(); }
  std::uint32_t partner(std::size_t q) const { return j[q] & ~kHistory; }
  bool has_history(std::size_t q) const { return (j[q] & kHistory) != 0; }
  /// First row of part s of `count` row ranges of about equal work, counted as entries plus rows
  /// (a row's particle is also kicked): the pair loop's threads split the rows so. (Equal row
  /// counts left the thread with the periodic seam's pairs 10 % more to do.) The first row r with
  /// start[r] + r at or after s / count of the total; the last part ends at rows().
  std::size_t part_begin(int s, int count) const {
    if (s >= count) return rows();
    const std::size_t target = (size() + rows()) * std::size_t(s) / std::size_t(count);
    std::size_t a = 0, b = rows();  // start[r] + r grows with r: bisect
    while (a < b) {
      const std::size_t m = a + (b - a) / 2;
      if (start[m] + m < target) a = m + 1; else b = m;
    }
    return a;
  }
  /// The part of `parts` that holds row i.
  int part_of(std::size_t i) const {
    int s = 0;
    while (parts[s + 1] <= i) ++s;
    return s;
  }
  /// Re-lays the store out in `count` parts (nothing to do when it already is).
  void lay_out(int count);
  /// The histories per entry (zero where an entry has none): for checks and checkpoints.
  std::vector<ContactState> states() const;
  /// Marks the entries and fills the store from per-entry histories (active() ones are kept),
  /// laid out in `count` parts.
  void set_states(const std::vector<ContactState>& per_entry, int count);
  /// Calls f(row, entry, history) for every entry with a history in the rows of part s, in order.
  template <class F>
  void for_each_history_in_part(std::size_t s, F&& f) const {
    if (parts[s] >= parts[s + 1]) return;  // (an empty list has no start[0])
    const ContactState* h = hist.data() + start[parts[s]];
    for (std::size_t i = parts[s]; i < parts[s + 1]; ++i)
      for (std::size_t q = start[i]; q < start[i + 1]; ++q)
        if (has_history(q)) f(i, q, *h++);
  }
  /// Calls f(row, entry, history) for every entry with a history, rows in order.
  template <class F>
  void for_each_history(F&& f) const {
    for (std::size_t s = 0; s + 1 < parts.size(); ++s) for_each_history_in_part(s, f);
  }
  /// Sizes both stores for the current entries (their contents are lost when they grow), each
  /// with a zero history in its last slot, beyond every part (empty_slot()).
  void reserve_store() {
    hist.reserve_discard(j.size() + 1);  // the same requests: the same capacities
    hist_next.reserve_discard(j.size() + 1);
    hist.data()[hist.capacity() - 1] = ContactState{};
    hist_next.data()[hist_next.capacity() - 1] = ContactState{};
  }
  /// The store slot that holds a zero history, the same in both stores.
  std::size_t empty_slot() const { return hist.capacity() - 1; }
};

/// Wall candidates per particle in CSR form, with each entry's contact history.
struct WallList {
  std::vector<std::size_t> start;  ///< size N + 1
  std::vector<std::int32_t> wall;
  std::vector<std::int32_t> prim;
  std::vector<ContactState> state;
  std::vector<std::uint32_t> rows_with_walls;  ///< particles whose row is not empty
};

struct NeighbourSettings {
  double skin = 0;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< domain (periodic length = hi - lo)
  std::array<bool, 3> periodic{false, false, false};
};

/// Builds the cell-order permutation of the real particles (for spatial sorting): cells of size
/// `cell` over the particles' bounding box, the axis with the most cells slowest and the one with
/// the fewest fastest, so that a particle's partners are as few storage places away as possible.
std::vector<std::size_t> cell_order(const ParticleStore& p, double cell);

/// Wraps periodic coordinates into [lo, hi) and builds the ghost layer for the cutoff.
void build_ghosts(ParticleStore& p, const NeighbourSettings& s, double cutoff, GhostLayer& g);

/// Builds the half pair list, no entry with a history (they are moved over by transfer). Rows
/// from rows_end on (a domain's halo copies, dem/domain.h) hold no entry: a pair of two of them
/// is their owners' to evaluate.
void build_pair_list(const ParticleStore& p, const GhostLayer& g, double skin, PairList& list,
                     std::size_t rows_end = std::size_t(-1));

/// Whether every entry's partner (a ghost's owner) has a larger storage index than its row.
bool is_ascending(const PairList& l, const GhostLayer& g);

/// Builds the wall candidate lists; rows from rows_end on (halo copies) hold none.
void build_wall_list(const ParticleStore& p, const WallSet& walls, double skin, WallList& list,
                     std::size_t rows_end = std::size_t(-1));

/// Active contact histories of a list, keyed by global ids, for transfer across a rebuild.
struct HistorySnapshot {
  std::vector<std::uint32_t> index_of_id;  ///< id -> storage index then, the row in `start` (-1: none)
  std::vector<std::size_t> start;          ///< the histories of row i: [start[i], start[i + 1])
  std::vector<ParticleId> partner;      ///< pair lists: partner id; wall lists: wall*2^32+prim
  std::vector<ContactState> state;
  /// pair lists: the list kept each pair in the row of the smaller storage index (an ascending
  /// list), so transfer looks a pair up in the one row it can be in
  bool by_index = false;
};
/// Fills s (its storage is reused: a snapshot kept across rebuilds allocates nothing once grown).
void snapshot(const PairList& l, const ParticleStore& p, const GhostLayer& g, ParticleId id_bound,
              HistorySnapshot& s);
void snapshot(const WallList& l, const ParticleStore& p, ParticleId id_bound, HistorySnapshot& s);
/// Copies the snapshot's states into matching entries of the new list (the pair list's store laid
/// out in `parts` parts; a pair kept the other way round in the snapshot gets its tangential
/// spring turned round); returns how many. An entry not in s is looked up in `more` (the
/// histories of particles that arrived from other processes, dem/domain.h), when given.
std::size_t transfer(const HistorySnapshot& s, const ParticleStore& p, const GhostLayer& g,
                     PairList& l, int parts, const HistorySnapshot* more = nullptr);
std::size_t transfer(const HistorySnapshot& s, const ParticleStore& p, WallList& l,
                     const HistorySnapshot* more = nullptr);
/// A snapshot of histories given as (particle id, partner key, history), keyed by the particle
/// id (by_index false: a pair may be under either particle).
void snapshot_of(const std::vector<ParticleId>& id, const std::vector<ParticleId>& partner,
                 const std::vector<ContactState>& state, ParticleId id_bound, HistorySnapshot& s);

}  // namespace dem
