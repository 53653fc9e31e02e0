#include "dem/neighbour.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

namespace dem {

namespace {

/// A uniform grid over a bounding box with cells of at least `cell` (m).
struct Grid {
  Vec3 lo;
  double inv_h = 1;
  std::array<int, 3> n{1, 1, 1};
  std::array<int, 3> ax{0, 1, 2};          ///< axes from fastest to slowest in the cell index
  std::vector<std::uint32_t> cell_start;  ///< size ncells + 1
  std::vector<std::uint32_t> items;       ///< item indices sorted by cell

  int coord(double x, int k) const {
    int c = int((x - lo[k]) * inv_h);
    return std::clamp(c, 0, n[k] - 1);
  }
  std::size_t cell_of(const Vec3& x) const {
    return (std::size_t(coord(x[ax[2]], ax[2])) * n[ax[1]] + coord(x[ax[1]], ax[1])) * n[ax[0]] +
           coord(x[ax[0]], ax[0]);
  }

  /// Bins count items; x is the fastest axis of the cell index (the pair-list build reads three
  /// cells along x as one run), or, with fewest_cells_fastest, the axis with the fewest cells.
  template <class Pos>
  void build(std::size_t count, double cell, Pos&& pos, bool fewest_cells_fastest = false) {
    Vec3 blo = Vec3::Constant(std::numeric_limits<double>::infinity()), bhi = -blo;
    for (std::size_t i = 0; i < count; ++i) {
      blo = blo.cwiseMin(pos(i));
      bhi = bhi.cwiseMax(pos(i));
    }
    if (count == 0) blo = bhi = Vec3::Zero();
    lo = blo;
    inv_h = 1.0 / cell;
    std::size_t total = 1;
    for (int k = 0; k < 3; ++k) {
      n[k] = std::max(1, int((bhi[k] - blo[k]) * inv_h) + 1);
      total *= std::size_t(n[k]);
    }
    ax = {0, 1, 2};
    if (fewest_cells_fastest) std::sort(ax.begin(), ax.end(), [&](int a, int b) { return n[a] < n[b]; });
    if (total > (std::size_t(1) << 28)) {
      std::ostringstream s;
      s << "neighbour grid: " << total << " cells of " << cell
        << " m are too many; particles span " << (bhi - blo).transpose()
        << " m (a particle far from the others? check the domain and outflow settings)";
      throw Error(s.str());
    }
    cell_start.assign(total + 1, 0);
    std::vector<std::uint32_t> cid(count);
    for (std::size_t i = 0; i < count; ++i) {
      cid[i] = std::uint32_t(cell_of(pos(i)));
      ++cell_start[cid[i] + 1];
    }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    items.resize(count);
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < count; ++i) items[fill[cid[i]]++] = std::uint32_t(i);
  }
};

}  // namespace

std::vector<std::size_t> cell_order(const ParticleStore& p, double cell) {
  // Cells ordered with the axis of most cells slowest and the axis of fewest fastest: the
  // partners of a particle then lie within +-(cells of the other two axes) cells of it in storage,
  // the smallest such window (a wide, shallow chute of 180 x 180 x 17 cells: 3 060 cells, against
  // 32 400 with x fastest and z slowest).
  Grid g;
  g.build(p.size(), cell, [&](std::size_t i) -> const Vec3& { return p.x[i]; }, true);
  return std::vector<std::size_t>(g.items.begin(), g.items.end());
}

void build_ghosts(ParticleStore& p, const NeighbourSettings& s, double cutoff, GhostLayer& g) {
  g.clear();
  const std::size_t n = p.size();
  for (int k = 0; k < 3; ++k) {
    if (!s.periodic[k]) continue;
    const double L = s.hi[k] - s.lo[k];
    if (L < 2.0 * cutoff) {
      std::ostringstream m;
      m << "periodic axis " << k << ": box length " << L
        << " m is shorter than twice the neighbour cutoff " << cutoff << " m";
      throw Error(m.str());
    }
    for (std::size_t i = 0; i < n; ++i) {
      double& xk = p.x[i][k];
      if (xk >= s.hi[k] || xk < s.lo[k]) xk -= L * std::floor((xk - s.lo[k]) / L);
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (!s.periodic[k]) continue;
    const double L = s.hi[k] - s.lo[k];
    const std::size_t existing = g.size();
    // by value: push_back into g.x may reallocate while a ghost of a ghost is made
    auto consider = [&](const Vec3 x, std::uint32_t owner, const Vec3 shift) {
      if (x[k] < s.lo[k] + cutoff) {
        Vec3 sh = shift;
        sh[k] += L;
        g.owner.push_back(owner);
        g.shift.push_back(sh);
        g.x.push_back(x + Vec3::Unit(k) * L);
      }
      if (x[k] >= s.hi[k] - cutoff) {
        Vec3 sh = shift;
        sh[k] -= L;
        g.owner.push_back(owner);
        g.shift.push_back(sh);
        g.x.push_back(x - Vec3::Unit(k) * L);
      }
    };
    for (std::size_t i = 0; i < n; ++i) consider(p.x[i], std::uint32_t(i), Vec3::Zero());
    for (std::size_t q = 0; q < existing; ++q) consider(g.x[q], g.owner[q], g.shift[q]);
  }
}

namespace {
/// The pair-list build's candidates (particles and ghosts) in the grid's item order, as plain
/// arrays: the distance tests of a run of three cells read them contiguously.
struct Candidates {
  std::vector<double> x, y, z, r;   ///< position; radius (of the owner)
  std::vector<std::uint32_t> owner;  ///< storage index of the particle (a ghost's owner)
  std::vector<std::uint32_t> item;   ///< list entry: particle index, or n + ghost index
  std::vector<std::uint8_t> fixed;   ///< 1 for a fixed sphere
  void resize(std::size_t m) {
    for (auto* a : {&x, &y, &z, &r}) a->resize(m);
    owner.resize(m);
    item.resize(m);
    fixed.resize(m);
  }
};
/// Scratch of build_pair_list kept across builds, one per thread (the grid and candidates of the
/// calling thread, each thread's entries of its rows): once grown, a build allocates nothing and
/// touches no fresh page (fresh pages cost page faults, serialised between threads).
thread_local Grid tl_grid;
thread_local Candidates tl_candidates;
thread_local std::vector<std::uint32_t> tl_entries;
}  // namespace

void build_pair_list(const ParticleStore& p, const GhostLayer& gh, double skin, PairList& list,
                     std::size_t rows_end) {
  const std::size_t n = p.size(), total = n + gh.size();
  if (total >= PairList::kHistory) {
    std::ostringstream m;
    m << "pair list: " << n << " particles and " << gh.size()
      << " periodic ghosts exceed the list's limit of " << PairList::kHistory << " in all";
    throw Error(m.str());
  }
  double rmax = 0;
  for (double r : p.r) rmax = std::max(rmax, r);
  const double cell = 2 * rmax + skin;
  auto pos = [&](std::size_t k) -> const Vec3& { return k < n ? p.x[k] : gh.x[k - n]; };
  Grid& g = tl_grid;
  g.build(total, cell > 0 ? cell : 1.0, pos);
  const int nt = n >= 2000 ? omp_get_max_threads() : 1;
  Candidates& cd = tl_candidates;
  cd.resize(total);
#pragma omp parallel for num_threads(nt)
  for (std::size_t q = 0; q < total; ++q) {
    const std::size_t k = g.items[q];
    const std::size_t o = k < n ? k : gh.owner[k - n];
    const Vec3& xk = pos(k);
    cd.x[q] = xk.x();
    cd.y[q] = xk.y();
    cd.z[q] = xk.z();
    cd.r[q] = p.r[o];
    cd.owner[q] = std::uint32_t(o);
    cd.item[q] = std::uint32_t(k);
    cd.fixed[q] = p.motion[o] == kFixed;
  }
  const double* __restrict cx = cd.x.data();
  const double* __restrict cy = cd.y.data();
  const double* __restrict cz = cd.z.data();
  const double* __restrict cr = cd.r.data();
  const std::uint32_t* __restrict cowner = cd.owner.data();
  const std::uint32_t* __restrict citem = cd.item.data();
  const std::uint8_t* __restrict cfixed = cd.fixed.data();

  // the batched loop addresses history slots (up to 9/8 of the entries) with 32 bits
  constexpr std::size_t kMaxEntries = 3'000'000'000;
  std::vector<std::size_t> piece(std::size_t(nt) + 1, 0);  // entries before each thread's rows
  bool too_many = false;
  list.start.assign(n + 1, 0);
  // one pass: each thread fills its own contiguous rows into its scratch, then, after a barrier,
  // copies them to their place in the list
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const std::size_t b = n * t / nt, e = n * (t + 1) / nt;
    std::vector<std::uint32_t>& out = tl_entries;  // this thread's
    std::size_t len = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (i >= rows_end) {  // a halo copy's row: empty
        list.start[i + 1] = len;
        continue;
      }
      const Vec3& xi = p.x[i];
      const double ri = p.r[i] + skin;
      const std::uint8_t fixed_i = p.motion[i] == kFixed;
      const int gx = g.coord(xi[0], 0), gy = g.coord(xi[1], 1), gz = g.coord(xi[2], 2);
      for (int z = std::max(gz - 1, 0); z <= std::min(gz + 1, g.n[2] - 1); ++z)
        for (int y = std::max(gy - 1, 0); y <= std::min(gy + 1, g.n[1] - 1); ++y) {
          // the three cells along x are contiguous in the sorted item array
          const std::size_t row = (std::size_t(z) * g.n[1] + y) * g.n[0];
          const std::uint32_t qb = g.cell_start[row + std::max(gx - 1, 0)];
          const std::uint32_t qe = g.cell_start[row + std::min(gx + 1, g.n[0] - 1) + 1];
          if (out.size() < len + (qe - qb)) out.resize(2 * (len + (qe - qb)));
          std::uint32_t* __restrict o = out.data() + len;
          std::size_t m = 0;
          // kept in the row of the smaller storage index (no self-images), and not at all for
          // two fixed spheres (nothing moves them): without a branch
          for (std::uint32_t q = qb; q < qe; ++q) {
            const double dx = cx[q] - xi.x(), dy = cy[q] - xi.y(), dz = cz[q] - xi.z();
            const double rc = ri + cr[q];
            const bool keep = (cowner[q] > i) & !(fixed_i & cfixed[q]) &
                              (dx * dx + dy * dy + dz * dz < rc * rc);
            o[m] = citem[q];
            m += keep;
          }
          len += m;
        }
      list.start[i + 1] = len;  // offset within the piece, fixed below
    }
    piece[t + 1] = len;
#pragma omp barrier
#pragma omp single
    {
      for (int s = 0; s < nt; ++s) piece[s + 1] += piece[s];
      too_many = piece[nt] > kMaxEntries;
      // grown with headroom: a list a little longer than the last one reuses its storage (a
      // new block costs a page fault on every page: 5 % of a 100-step profile at 1e6 beads)
      if (!too_many) {
        if (piece[nt] > list.j.capacity()) list.j.reserve(piece[nt] + piece[nt] / 8);
        list.j.resize(piece[nt]);
      }
    }
    if (!too_many) {
      for (std::size_t i = b; i < e; ++i) list.start[i + 1] += piece[t];
      std::copy(out.begin(), out.begin() + std::ptrdiff_t(len), list.j.begin() + std::ptrdiff_t(piece[t]));
    }
  }
  if (too_many) {
    std::ostringstream m;
    m << "pair list: " << piece[nt] << " entries exceed the list's limit of " << kMaxEntries;
    throw Error(m.str());
  }
  list.reserve_store();
  list.parts = {0, n};
  list.ascending = true;
}

bool is_ascending(const PairList& l, const GhostLayer& g) {
  const std::size_t n = l.rows();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t q = l.start[i]; q < l.start[i + 1]; ++q) {
      const std::size_t k = l.partner(q);
      if ((k < n ? k : g.owner[k - n]) <= i) return false;
    }
  return true;
}

// The candidates of a grain are the primitives whose bounds, grown by the reach rmax + skin,
// hold its centre, closer than r + skin. The primitives are binned on a coarse grid over the
// grains' bounding box (about one cell per eight grains, cells no smaller than twice the reach),
// each in the cells its grown bounds cover; unbounded ones (planes) and those covering more than
// kSpanCells cells (the canal's long walls) are candidates of every grain. A grain tests its
// cell's primitives and those, merged in primitive order: each row lists its walls in the order
// of the full scan, so the list is the same as testing every primitive.
void build_wall_list(const ParticleStore& p, const WallSet& walls, double skin, WallList& list,
                     std::size_t rows_end) {
  const std::size_t n = p.size();
  list.start.assign(n + 1, 0);
  list.wall.clear();
  list.prim.clear();
  list.rows_with_walls.clear();
  double rmax = 0;
  for (double r : p.r) rmax = std::max(rmax, r);
  const double reach = rmax + skin;
  // per wall primitive bounds, expanded by the reach
  struct Prim { int w, k; Vec3 lo, hi; };
  std::vector<Prim> prims;
  for (int w = 0; w < int(walls.size()); ++w) {
    if (!walls.walls[w].active) continue;
    for (int k = 0; k < walls.primitives(w); ++k) {
      Prim q{w, k, Vec3::Zero(), Vec3::Zero()};
      walls.bounds(w, k, q.lo, q.hi);
      q.lo.array() -= reach;
      q.hi.array() += reach;
      prims.push_back(q);
    }
  }
  if (n == 0) {
    list.state.clear();
    return;
  }

  // the grid over the grains
  Vec3 glo = p.x[0], ghi = p.x[0];
  for (const Vec3& x : p.x) glo = glo.cwiseMin(x), ghi = ghi.cwiseMax(x);
  const Vec3 extent = (ghi - glo).cwiseMax(Vec3::Constant(1e-300));
  const double volume = extent.x() * extent.y() * extent.z();
  double h = std::max(2 * reach, std::cbrt(volume * 8.0 / double(n)));
  std::array<int, 3> dims{};
  for (;;) {  // at most 2^22 cells
    for (int d = 0; d < 3; ++d) dims[d] = std::max(1, int(std::min(extent[d] / h, 4096.0)) + 1);
    if (double(dims[0]) * dims[1] * dims[2] <= double(1 << 22)) break;
    h *= 2;
  }
  const std::size_t n_cells = std::size_t(dims[0]) * dims[1] * dims[2];
  auto coord = [&](double v, int d) {  // clamped before the conversion: bounds may lie far out
    return int(std::clamp(std::floor((v - glo[d]) / h), 0.0, double(dims[d] - 1)));
  };
  constexpr std::size_t kSpanCells = 64;
  std::vector<std::uint32_t> global;                  // primitive indices, ascending
  std::vector<std::uint32_t> cell_start(n_cells + 1, 0), cell_prims;
  std::vector<std::array<int, 6>> span(prims.size());  // covered cells, or lo > hi: none
  for (std::size_t q = 0; q < prims.size(); ++q) {
    const Prim& pr = prims[q];
    bool outside = false, bounded = true;
    for (int d = 0; d < 3; ++d) {
      if (pr.hi[d] < glo[d] || pr.lo[d] > ghi[d]) outside = true;
      if (!std::isfinite(pr.lo[d]) || !std::isfinite(pr.hi[d])) bounded = false;
    }
    span[q] = {1, 0, 1, 0, 1, 0};  // no cell
    if (outside) continue;  // no grain can be inside its bounds
    std::size_t cells = 1;
    if (bounded) {
      for (int d = 0; d < 3; ++d) {
        span[q][2 * d] = coord(pr.lo[d], d), span[q][2 * d + 1] = coord(pr.hi[d], d);
        cells *= std::size_t(span[q][2 * d + 1] - span[q][2 * d] + 1);
      }
    }
    if (!bounded || cells > kSpanCells) {
      global.push_back(std::uint32_t(q));
      span[q] = {1, 0, 1, 0, 1, 0};
      continue;
    }
    for (int z = span[q][4]; z <= span[q][5]; ++z)
      for (int y = span[q][2]; y <= span[q][3]; ++y)
        for (int x = span[q][0]; x <= span[q][1]; ++x)
          ++cell_start[(std::size_t(z) * dims[1] + y) * dims[0] + x + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start[c + 1] += cell_start[c];
  cell_prims.resize(cell_start[n_cells]);
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t q = 0; q < prims.size(); ++q)  // in primitive order: each cell ascending
      for (int z = span[q][4]; z <= span[q][5]; ++z)
        for (int y = span[q][2]; y <= span[q][3]; ++y)
          for (int x = span[q][0]; x <= span[q][1]; ++x)
            cell_prims[fill[(std::size_t(z) * dims[1] + y) * dims[0] + x]++] = std::uint32_t(q);
  }

  const int nt = n >= 2000 ? omp_get_max_threads() : 1;
  std::vector<std::vector<std::pair<int, int>>> part(nt);
  std::vector<std::uint32_t> count(n, 0);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const std::size_t b = n * t / nt, e = n * (t + 1) / nt;
    auto& out = part[t];
    out.clear();
    auto test = [&](std::size_t i, const Prim& q) {
      const Vec3& x = p.x[i];
      if ((x.array() < q.lo.array()).any() || (x.array() > q.hi.array()).any()) return;
      const WallHit hit = closest_on_wall(walls, q.w, q.k, x);
      if (hit.distance < p.r[i] + skin) {
        out.push_back({q.w, q.k});
        ++count[i];
      }
    };
    for (std::size_t i = b; i < std::min(e, rows_end); ++i) {
      const Vec3& x = p.x[i];
      const std::size_t c =
          (std::size_t(coord(x[2], 2)) * dims[1] + coord(x[1], 1)) * dims[0] + coord(x[0], 0);
      const std::uint32_t* a = cell_prims.data() + cell_start[c];
      const std::uint32_t* a_end = cell_prims.data() + cell_start[c + 1];
      const std::uint32_t* g = global.data();
      const std::uint32_t* g_end = global.data() + global.size();
      while (a != a_end || g != g_end) {  // the two ascending lists merged
        const bool from_cell = g == g_end || (a != a_end && *a < *g);
        test(i, prims[from_cell ? *a++ : *g++]);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    list.start[i + 1] = list.start[i] + count[i];
    if (count[i]) list.rows_with_walls.push_back(std::uint32_t(i));
  }
  for (const auto& pt : part)
    for (const auto& e : pt) {
      list.wall.push_back(e.first);
      list.prim.push_back(e.second);
    }
  list.state.assign(list.wall.size(), ContactState{});
}

namespace {
/// Rewrites l's marks and store from get(row, entry, history), which fills the entry's history
/// and returns true, or returns false for none; laid out in `count` parts, filled in parallel
/// (get must be safe to call from several threads); returns how many entries got one.
template <class Get>
std::size_t fill_store(PairList& l, int count, Get&& get) {
  l.reserve_store();
  l.parts.resize(std::size_t(count) + 1);
  for (int s = 0; s <= count; ++s) l.parts[s] = l.part_begin(s, count);
  std::size_t filled = 0;
#pragma omp parallel for schedule(static, 1) reduction(+ : filled) if (count > 1)
  for (int s = 0; s < count; ++s) {
    ContactState* out = l.hist.data() + l.start[l.parts[s]];
    const ContactState* first = out;
    for (std::size_t i = l.parts[s]; i < l.parts[s + 1]; ++i)
      for (std::size_t q = l.start[i]; q < l.start[i + 1]; ++q) {
        l.j[q] &= ~PairList::kHistory;
        if (get(i, q, *out)) {
          l.j[q] |= PairList::kHistory;
          ++out;
        }
      }
    filled += std::size_t(out - first);
  }
  return filled;
}
}  // namespace

void PairList::lay_out(int count) {
  bool same = parts.size() == std::size_t(count) + 1;
  for (int s = 0; same && s <= count; ++s) same = parts[s] == part_begin(s, count);
  if (same) return;
  std::vector<std::size_t> np(std::size_t(count) + 1);
  for (int s = 0; s <= count; ++s) np[s] = part_begin(s, count);
  ContactState* out = nullptr;
  std::size_t t = 0;
  // a part's first history is written only once the walk reached the part's rows
  for_each_history([&](std::size_t i, std::size_t, const ContactState& h) {
    while (t < np.size() && np[t] <= i) out = hist_next.data() + start[np[t++]];
    *out++ = h;
  });
  hist.swap(hist_next);
  parts = std::move(np);
}

std::vector<ContactState> PairList::states() const {
  std::vector<ContactState> v(size());
  for_each_history([&](std::size_t, std::size_t q, const ContactState& h) { v[q] = h; });
  return v;
}

void PairList::set_states(const std::vector<ContactState>& per_entry, int count) {
  if (per_entry.size() != size())
    throw Error("pair list: " + std::to_string(per_entry.size()) + " histories for " +
                std::to_string(size()) + " entries");
  fill_store(*this, count, [&](std::size_t, std::size_t q, ContactState& h) {
    h = per_entry[q];
    return h.active();
  });
}

namespace {
/// Fills s from visit(part, emit), which calls emit(row, partner key, history) for every history
/// in the rows [rows(part).first, rows(part).second) of part `part` of `parts`, rows in order (the
/// parts cover the list's rows in order); count(part) is how many histories that makes. Each pass
/// over the parts runs in parallel.
template <class Rows, class Count, class Visit>
void make_snapshot(const ParticleStore& p, ParticleId id_bound, int parts, Rows&& rows,
                   Count&& count, Visit&& visit, HistorySnapshot& s) {
  const std::size_t n = p.size();
  s.index_of_id.assign(id_bound, std::uint32_t(-1));
#pragma omp parallel for if (n >= 2000)
  for (std::size_t i = 0; i < n; ++i) s.index_of_id[p.id[i]] = std::uint32_t(i);
  std::vector<std::size_t> before(std::size_t(parts) + 1, 0);  // histories before each part
#pragma omp parallel for schedule(static, 1) if (parts > 1)
  for (int t = 0; t < parts; ++t) before[t + 1] = count(t);
  for (int t = 0; t < parts; ++t) before[t + 1] += before[t];
  s.start.assign(n + 1, before[parts]);  // rows the list does not have (particles added since)
  s.partner.resize(before[parts]);
  s.state.resize(before[parts]);
#pragma omp parallel for schedule(static, 1) if (parts > 1)
  for (int t = 0; t < parts; ++t) {
    const auto [b, e] = rows(t);
    std::size_t next = b, k = before[t];  // the next row to start; the next history's place
    visit(t, [&](std::size_t i, ParticleId key, const ContactState& h) {
      if (i >= n) return;  // (a row of no particle: none)
      while (next <= i) s.start[next++] = k;
      s.partner[k] = key;
      s.state[k] = h;
      ++k;
    });
    while (next < std::min(e, n)) s.start[next++] = k;
  }
}

/// The snapshot's history of the contact of particle `id` with partner `key`, or null.
const ContactState* find_history(const HistorySnapshot& s, ParticleId id, ParticleId key) {
  if (id >= s.index_of_id.size() || s.index_of_id[id] == std::uint32_t(-1)) return nullptr;
  const std::size_t r = s.index_of_id[id];
  for (std::size_t e = s.start[r]; e < s.start[r + 1]; ++e)
    if (s.partner[e] == key) return &s.state[e];
  return nullptr;
}

/// Partner keys that survive a rebuild: a particle's id; a wall primitive's wall * 2^32 + prim.
ParticleId pair_key(const PairList& l, const ParticleStore& p, const GhostLayer& g,
                    std::size_t q) {
  const std::size_t n = p.size(), k = l.partner(q);
  return p.id[k < n ? k : g.owner[k - n]];
}
ParticleId wall_key(const WallList& l, std::size_t e) {
  return (ParticleId(l.wall[e]) << 32) | ParticleId(std::uint32_t(l.prim[e]));
}
}  // namespace

void snapshot(const PairList& l, const ParticleStore& p, const GhostLayer& g, ParticleId id_bound,
              HistorySnapshot& s) {
  const int parts = l.rows() == 0 ? 0 : int(l.parts.size()) - 1;
  make_snapshot(
      p, id_bound, parts,
      [&](int t) { return std::pair(l.parts[t], l.parts[t + 1]); },
      [&](int t) {
        std::size_t c = 0;
        for (std::size_t q = l.start[l.parts[t]]; q < l.start[l.parts[t + 1]]; ++q)
          c += l.has_history(q);
        return c;
      },
      [&](int t, auto&& emit) {
        l.for_each_history_in_part(std::size_t(t), [&](std::size_t i, std::size_t q,
                                                       const ContactState& h) {
          emit(i, pair_key(l, p, g, q), h);
        });
      },
      s);
  s.by_index = l.ascending && l.rows() == p.size();
}

void snapshot(const WallList& l, const ParticleStore& p, ParticleId id_bound, HistorySnapshot& s) {
  const std::size_t rows = l.start.empty() ? 0 : std::min(l.start.size() - 1, p.size());
  make_snapshot(
      p, id_bound, rows == 0 ? 0 : 1, [&](int) { return std::pair(std::size_t(0), rows); },
      [&](int) {
        std::size_t c = 0;
        for (std::size_t e = 0; e < l.start[rows]; ++e) c += l.state[e].active();
        return c;
      },
      [&](int, auto&& emit) {
        for (std::size_t i = 0; i < rows; ++i)
          for (std::size_t e = l.start[i]; e < l.start[i + 1]; ++e)
            if (l.state[e].active()) emit(i, wall_key(l, e), l.state[e]);
      },
      s);
}

std::size_t transfer(const HistorySnapshot& s, const ParticleStore& p, const GhostLayer& g,
                     PairList& l, int parts, const HistorySnapshot* more) {
  return fill_store(l, parts, [&](std::size_t i, std::size_t q, ContactState& h) {
    const ParticleId a = p.id[i], b = pair_key(l, p, g, q);
    // The old list kept the pair in the row of the particle stored first then (by_index), or, a
    // list of unknown orientation read from an older checkpoint, in either row. Found in the
    // partner's row (a sort swapped the two), the spring force on the new row's particle is the
    // reaction of the one stored.
    bool swapped = false;
    const ContactState* old = nullptr;
    if (s.by_index) {
      swapped = a < s.index_of_id.size() && b < s.index_of_id.size() &&
                s.index_of_id[b] < s.index_of_id[a];
      old = swapped ? find_history(s, b, a) : find_history(s, a, b);
    } else if (!(old = find_history(s, a, b))) {
      old = find_history(s, b, a);
      swapped = true;
    }
    if (!old && more) {
      swapped = false;
      if (!(old = find_history(*more, a, b))) {
        old = find_history(*more, b, a);
        swapped = true;
      }
    }
    if (!old) return false;
    h = *old;
    if (swapped) h.ft = -h.ft;
    return true;
  });
}

std::size_t transfer(const HistorySnapshot& s, const ParticleStore& p, WallList& l,
                     const HistorySnapshot* more) {
  std::size_t moved = 0;
  for (std::size_t i = 0; i + 1 < l.start.size(); ++i)
    for (std::size_t e = l.start[i]; e < l.start[i + 1]; ++e) {
      const ContactState* h = find_history(s, p.id[i], wall_key(l, e));
      if (!h && more) h = find_history(*more, p.id[i], wall_key(l, e));
      if (h) {
        l.state[e] = *h;
        ++moved;
      }
    }
  return moved;
}

void snapshot_of(const std::vector<ParticleId>& id, const std::vector<ParticleId>& partner,
                 const std::vector<ContactState>& state, ParticleId id_bound, HistorySnapshot& s) {
  // rows: the distinct ids in order of first appearance; entries grouped by row (stable)
  s.index_of_id.assign(id_bound, std::uint32_t(-1));
  std::vector<std::size_t> count;
  for (ParticleId a : id)
    if (s.index_of_id[a] == std::uint32_t(-1)) {
      s.index_of_id[a] = std::uint32_t(count.size());
      count.push_back(0);
    }
  for (ParticleId a : id) ++count[s.index_of_id[a]];
  s.start.assign(count.size() + 1, 0);
  for (std::size_t r = 0; r < count.size(); ++r) s.start[r + 1] = s.start[r] + count[r];
  s.partner.resize(id.size());
  s.state.resize(id.size());
  std::vector<std::size_t> next(s.start.begin(), s.start.end() - 1);
  for (std::size_t e = 0; e < id.size(); ++e) {
    const std::size_t k = next[s.index_of_id[id[e]]]++;
    s.partner[k] = partner[e];
    s.state[k] = state[e];
  }
  s.by_index = false;
}

}  // namespace dem
