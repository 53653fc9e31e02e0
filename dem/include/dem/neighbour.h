#pragma once
// Broad phase: a cell grid and Verlet lists with a skin, plus periodic ghosts.
//
// Pairs are kept once (half list), in the row of the particle with the smaller global id, so a
// pair's orientation (and the sign of its stored tangential spring) never depends on storage
// order. A pair enters the list when |x_i - x_j| < r_i + r_j + skin; the lists stay valid until
// the largest particle displacement since the build exceeds skin/2 (particle pairs) or the sum of
// particle and wall displacements exceeds the skin (wall candidates).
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

/// Half pair list in CSR form, with each entry's contact history. Entry partner j < N is a real
/// particle, j >= N the ghost j - N.
struct PairList {
  BigArray<std::size_t> start;  ///< row offsets, size N + 1
  BigArray<std::uint32_t> j;
  BigArray<ContactState> state;
  std::size_t rows() const { return start.empty() ? 0 : start.size() - 1; }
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

/// Builds the half pair list (history not transferred: see transfer_history).
void build_pair_list(const ParticleStore& p, const GhostLayer& g, double skin, PairList& list);

/// Builds the wall candidate lists.
void build_wall_list(const ParticleStore& p, const WallSet& walls, double skin, WallList& list);

/// Active contact histories of a list, keyed by global ids, for transfer across a rebuild.
struct HistorySnapshot {
  std::vector<std::int64_t> row_of_id;  ///< id -> row in `start` (-1: none)
  std::vector<std::size_t> start;
  std::vector<ParticleId> partner;      ///< pair lists: partner id; wall lists: wall*2^32+prim
  std::vector<ContactState> state;
};
/// Fills s (its storage is reused: a snapshot kept across rebuilds allocates nothing once grown).
void snapshot(const PairList& l, const ParticleStore& p, const GhostLayer& g, ParticleId id_bound,
              HistorySnapshot& s);
void snapshot(const WallList& l, const ParticleStore& p, ParticleId id_bound, HistorySnapshot& s);
/// Copies the snapshot's states into matching entries of the new list; returns how many.
std::size_t transfer(const HistorySnapshot& s, const ParticleStore& p, const GhostLayer& g,
                     PairList& l);
std::size_t transfer(const HistorySnapshot& s, const ParticleStore& p, WallList& l);

}  // namespace dem
