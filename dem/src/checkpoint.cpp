// Checkpoint and restart: the whole dynamic state (particles with their forces, contact
// histories, neighbour lists, ghosts, walls, the energy ledger and counters), so that a resumed
// run repeats the uninterrupted one bit for bit at the same thread count, and the scene it
// belongs to (materials, pair table, normal law, the walls' kinds, materials and geometry), so
// that loading refuses another scene. Format: dem/binary_io.h after an 8-byte magic.
#include <cmath>
#include <cstddef>
#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

#include "dem/binary_io.h"
#include "dem/simulation.h"

namespace dem {

namespace {
// 5: walls' move_until; 6: the impulse audit (a format-5 file is read, its audit starting at the
// load)
constexpr char kMagic[8] = {'D', 'E', 'M', 'C', 'K', 'P', 'T', '6'};
constexpr char kMagic5[8] = {'D', 'E', 'M', 'C', 'K', 'P', 'T', '5'};

template <class IO, class P>
void particles_io(IO& io, P& p) {
  io.vec(p.x); io.vec(p.v); io.vec(p.w); io.vec(p.f); io.vec(p.t); io.vec(p.r); io.vec(p.m);
  io.vec(p.inv_m); io.vec(p.inv_I); io.vec(p.material); io.vec(p.id); io.vec(p.contacts);
  io.vec(p.motion); io.vec(p.slow_steps);
}

/// One wall as the file holds it: what the scene must match, and its state.
struct FileWall {
  std::string name;
  int kind = 0, material = 0, index = 0;
  Vec3 velocity, torque_ref, force, torque;
  int n_contacts = 0;
  double work = 0;
  bool active = true;
  double remove_at = 0;
  double move_until = 0;
};

struct FileMesh {
  std::vector<Vec3> vertices, vertex_velocity;
  std::vector<std::array<int, 3>> triangles;
  double patch_angle_deg = 0;
};

const char* kind_name(WallKind k) {
  switch (k) {
    case WallKind::Plane: return "plane";
    case WallKind::Rectangle: return "rectangle";
    case WallKind::Box: return "box";
    case WallKind::Mesh: return "triangle mesh";
  }
  return "?";
}

std::string str3(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return s.str();
}

/// Positions of static walls must agree to this (m): a wall built twice from the same input
/// lands on the same bits, so the margin only absorbs a scene built by other arithmetic.
constexpr double kPositionTolerance = 1e-9;
constexpr double kShapeTolerance = 1e-12;

bool near(const Vec3& a, const Vec3& b, double tol) { return (a - b).norm() <= tol; }

/// A bool as the file holds it (one byte): anything but 0 or 1 is corrupt (a bool object of
/// another value is undefined behaviour).
void read_bool(io::Reader& r, bool& b) {
  static_assert(sizeof(bool) == 1, "a stored bool is one byte");
  std::uint8_t c = 0;
  r.pod(c);
  if (c > 1) r.corrupt();
  b = c != 0;
}

/// A CSR row index read from the file: empty (never built), or start[0] = 0, ascending, ending
/// at `entries`, with at most `max_rows` rows. Otherwise the file is corrupt.
template <class V>
void check_rows(const io::Reader& r, const V& start, std::size_t entries, std::size_t max_rows) {
  if (start.empty()) {
    if (entries != 0) r.corrupt();
    return;
  }
  if (start.size() - 1 > max_rows || start.front() != 0 || start.back() != entries) r.corrupt();
  for (std::size_t i = 0; i + 1 < start.size(); ++i)
    if (start[i] > start[i + 1]) r.corrupt();
}
}  // namespace

void Simulation::save_checkpoint(const std::string& path) const {
  if (distributed()) return save_distributed(path);
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error("cannot write checkpoint '" + tmp + "'");
  out.write(kMagic, 8);
  io::Writer w(out);
  w.pod(time_); w.pod(step_); w.pod(builds_); w.pod(next_id_); w.pod(prm_.dt);
  w.pod(removed_total_); w.pod(inserted_total_); w.pod(removed_outflow_); w.pod(ledger_);
  w.pod(momentum_);
  w.pod(last_kinetic_); w.pod(reference_kinetic_); w.pod(elastic_bound_);
  w.pod(last_elastic_bound_);
  w.pod(energy_floor_); w.pod(skin_); w.pod(wall_disp_since_build_); w.pod(need_rebuild_);
  particles_io(w, p_);
  w.vec(remove_mark_); w.vec(outflow_mark_); w.vec(x_at_build_);
  w.vec(ghosts_.owner); w.vec(ghosts_.shift); w.vec(ghosts_.x);
  // the pair histories as one per entry
  BigArray<std::uint32_t> partners(pairs_list_.j);
  for (auto& e : partners) e &= ~PairList::kHistory;
  w.vec(pairs_list_.start); w.vec(partners); w.vec(pairs_list_.states());
  w.vec(wall_list_.start); w.vec(wall_list_.wall); w.vec(wall_list_.prim);
  w.vec(wall_list_.state); w.vec(wall_list_.rows_with_walls);
  // the scene: walls, materials, pairs, law
  w.pod<std::uint64_t>(walls_.size());
  for (const Wall& wl : walls_.walls) {
    w.str(wl.name);
    w.pod(int(wl.kind)); w.pod(wl.material); w.pod(wl.index);
    w.pod(wl.velocity); w.pod(wl.torque_ref); w.pod(wl.force); w.pod(wl.torque);
    w.pod(wl.n_contacts); w.pod(wl.work); w.pod(wl.active); w.pod(wl.remove_at);
    w.pod(wl.move_until);
  }
  w.vec(walls_.planes); w.vec(walls_.rectangles);
  std::vector<Box> boxes = walls_.boxes;
  w.vec(boxes);
  w.pod<std::uint64_t>(walls_.meshes.size());
  for (const auto& m : walls_.meshes) {
    w.vec(m.vertices); w.vec(m.vertex_velocity); w.vec(m.triangles); w.pod(m.patch_angle_deg);
  }
  w.pod<std::uint64_t>(materials_.size());
  for (const Material& m : materials_) {
    w.str(m.name); w.pod(m.density); w.pod(m.E); w.pod(m.nu);
  }
  for (int a = 0; a < pairs_.size(); ++a)
    for (int b = 0; b < pairs_.size(); ++b) {
      const PairParams& q = pairs_(a, b);
      w.pod(char(pairs_.is_set(a, b))); w.pod(q.kn1); w.pod(q.en); w.pod(q.ks1); w.pod(q.mu);
    }
  w.pod(int(prm_.normal_law));
  out.close();
  if (!out) throw Error("writing checkpoint '" + tmp + "' failed (disk full?)");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw Error("cannot rename checkpoint '" + tmp + "' to '" + path + "'");
}

void Simulation::load_checkpoint(const std::string& path,
                                 const std::vector<std::string>& replace_walls) {
  std::shared_ptr<Domain> domain = domain_;  // (the state below is the file's)
  for (const std::string& name : replace_walls)
    if (walls_.find(name) < 0)
      throw Error("load_checkpoint: replace_walls names '" + name +
                  "', which is not a wall of the scene");
  // everything is read into a fresh simulation of this scene: a file that is refused, truncated
  // or corrupt leaves this one as it was
  Simulation s(prm_, pairs_, materials_);
  s.walls_ = walls_;
  s.read_checkpoint(path, replace_walls);
  // the walls' storage stays this simulation's (a coupling may hold references into it)
  for (std::size_t w = 0; w < walls_.size(); ++w) walls_.walls[w] = s.walls_.walls[w];
  std::copy(s.walls_.planes.begin(), s.walls_.planes.end(), walls_.planes.begin());
  std::copy(s.walls_.rectangles.begin(), s.walls_.rectangles.end(), walls_.rectangles.begin());
  std::copy(s.walls_.boxes.begin(), s.walls_.boxes.end(), walls_.boxes.begin());
  for (std::size_t m = 0; m < walls_.meshes.size(); ++m) {
    std::copy(s.walls_.meshes[m].vertices.begin(), s.walls_.meshes[m].vertices.end(),
              walls_.meshes[m].vertices.begin());
    std::copy(s.walls_.meshes[m].vertex_velocity.begin(), s.walls_.meshes[m].vertex_velocity.end(),
              walls_.meshes[m].vertex_velocity.begin());
  }
  s.walls_ = std::move(walls_);
  *this = std::move(s);
  domain_ = std::move(domain);
  if (distributed()) adopt_loaded();
}

void Simulation::read_checkpoint(const std::string& path,
                                 const std::vector<std::string>& replace_walls) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open checkpoint '" + path + "'");
  char magic[8];
  in.read(magic, 8);
  const bool format5 = in && std::memcmp(magic, kMagic5, 8) == 0;
  if (!in || (std::memcmp(magic, kMagic, 8) != 0 && !format5))
    throw Error("'" + path + "' is not a DEM checkpoint of this version");
  io::Reader r(in, path);
  const std::string where = "checkpoint '" + path + "'";
  double dt = 0;
  r.pod(time_); r.pod(step_); r.pod(builds_); r.pod(next_id_); r.pod(dt);
  r.pod(removed_total_); r.pod(inserted_total_); r.pod(removed_outflow_); r.pod(ledger_);
  if (!format5) r.pod(momentum_);
  r.pod(last_kinetic_); r.pod(reference_kinetic_); r.pod(elastic_bound_);
  r.pod(last_elastic_bound_);
  r.pod(energy_floor_); r.pod(skin_); r.pod(wall_disp_since_build_); read_bool(r, need_rebuild_);
  prm_.dt = dt;
  particles_io(r, p_);
  r.vec(remove_mark_); r.vec(outflow_mark_); r.vec(x_at_build_);
  r.vec(ghosts_.owner); r.vec(ghosts_.shift); r.vec(ghosts_.x);
  std::vector<ContactState> pair_states;
  r.vec(pairs_list_.start); r.vec(pairs_list_.j); r.vec(pair_states);
  // the arrays must fit together before anything indexes them: one size per particle, ghosts of
  // existing particles, lists whose rows and entries stay inside the particles and the ghosts
  const std::size_t n = p_.size();
  for (std::size_t size :
       {p_.v.size(), p_.w.size(), p_.f.size(), p_.t.size(), p_.r.size(), p_.m.size(),
        p_.inv_m.size(), p_.inv_I.size(), p_.material.size(), p_.id.size(), p_.contacts.size(),
        p_.motion.size(), p_.slow_steps.size(), remove_mark_.size(), outflow_mark_.size(),
        x_at_build_.size()})
    if (size != n) r.corrupt();
  if (ghosts_.shift.size() != ghosts_.size() || ghosts_.x.size() != ghosts_.size()) r.corrupt();
  for (std::uint32_t o : ghosts_.owner)
    if (o >= n) r.corrupt();
  check_rows(r, pairs_list_.start, pairs_list_.j.size(), n);
  for (std::size_t q = 0; q < pairs_list_.size(); ++q)
    if (pairs_list_.partner(q) >= pairs_list_.rows() + ghosts_.size()) r.corrupt();
  if (pair_states.size() != pairs_list_.size()) r.corrupt();
  if (pairs_list_.start.empty()) pairs_list_.start.assign(1, 0);  // never built: no rows
  pairs_list_.set_states(pair_states, 1);
  pairs_list_.ascending = is_ascending(pairs_list_, ghosts_);
  r.vec(wall_list_.start); r.vec(wall_list_.wall); r.vec(wall_list_.prim);
  r.vec(wall_list_.state); r.vec(wall_list_.rows_with_walls);
  check_rows(r, wall_list_.start, wall_list_.wall.size(), n);
  if (wall_list_.prim.size() != wall_list_.wall.size() ||
      wall_list_.state.size() != wall_list_.wall.size())
    r.corrupt();
  for (std::uint32_t i : wall_list_.rows_with_walls)
    if (std::size_t(i) + 1 >= wall_list_.start.size()) r.corrupt();
  // lists that do not cover every particle (particles added since, or never built) are built
  // again before the next step
  if (pairs_list_.rows() != n || wall_list_.start.size() != n + 1) need_rebuild_ = true;
  // the scene as the file holds it
  std::vector<FileWall> fw;
  r.list(fw, [&](FileWall& x) {
    r.str(x.name);
    r.pod(x.kind); r.pod(x.material); r.pod(x.index);
    r.pod(x.velocity); r.pod(x.torque_ref); r.pod(x.force); r.pod(x.torque);
    r.pod(x.n_contacts); r.pod(x.work); read_bool(r, x.active); r.pod(x.remove_at);
    r.pod(x.move_until);
  });
  std::vector<Plane> planes;
  std::vector<Rectangle> rectangles;
  std::vector<Box> boxes;
  r.vec(planes); r.vec(rectangles); r.vec(boxes);
  for (const Rectangle& g : rectangles) {  // the bool inside, as read_bool
    std::uint8_t c = 0;
    std::memcpy(&c, reinterpret_cast<const char*>(&g) + offsetof(Rectangle, two_sided), 1);
    if (c > 1) r.corrupt();
  }
  std::vector<FileMesh> fm;
  r.list(fm, [&](FileMesh& m) {
    r.vec(m.vertices); r.vec(m.vertex_velocity); r.vec(m.triangles); r.pod(m.patch_angle_deg);
  });
  std::vector<Material> mats;
  r.list(mats, [&](Material& m) { r.str(m.name); r.pod(m.density); r.pod(m.E); r.pod(m.nu); });
  if (mats.size() != materials_.size())
    throw Error(where + " has " + std::to_string(mats.size()) + " materials, the scene " +
                std::to_string(materials_.size()));
  for (std::size_t k = 0; k < mats.size(); ++k) {
    const Material &a = mats[k], &b = materials_[k];
    if (a.name != b.name || a.density != b.density || a.E != b.E || a.nu != b.nu) {
      std::ostringstream e;
      e << where << ": material " << k << " is '" << a.name << "' (density " << a.density
        << ", E " << a.E << ", nu " << a.nu << ") in the file, '" << b.name << "' (density "
        << b.density << ", E " << b.E << ", nu " << b.nu << ") in the scene";
      throw Error(e.str());
    }
  }
  for (int a = 0; a < pairs_.size(); ++a)
    for (int b = 0; b < pairs_.size(); ++b) {
      char set = 0;
      PairParams q;
      r.pod(set); r.pod(q.kn1); r.pod(q.en); r.pod(q.ks1); r.pod(q.mu);
      const PairParams& o = pairs_(a, b);
      if (bool(set) != pairs_.is_set(a, b) ||
          (set && (q.kn1 != o.kn1 || q.en != o.en || q.ks1 != o.ks1 || q.mu != o.mu))) {
        std::ostringstream e;
        e << where << ": the pair of materials " << a << " and " << b << " differs: k_n1 "
          << q.kn1 << ", e_n " << q.en << ", k_s1 " << q.ks1 << ", mu " << q.mu
          << " in the file, " << o.kn1 << ", " << o.en << ", " << o.ks1 << ", " << o.mu
          << " in the scene";
        throw Error(e.str());
      }
    }
  int law = 0;
  r.pod(law);
  if (law != int(prm_.normal_law))
    throw Error(where + ": written with another normal law than the scene's");
  // the walls: the scene's, with the file's state unless replaced
  if (fw.size() != walls_.size())
    throw Error(where + " has " + std::to_string(fw.size()) + " walls, the scene has " +
                std::to_string(walls_.size()) + ": build the same scene before loading");
  std::vector<char> replaced(walls_.size(), 0);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& sw = walls_.walls[w];
    const FileWall& f = fw[w];
    if (f.name != sw.name)
      throw Error(where + ": wall " + std::to_string(w) + " is '" + f.name +
                  "' in the file, '" + sw.name + "' in the scene");
    replaced[w] = std::find(replace_walls.begin(), replace_walls.end(), sw.name) !=
                  replace_walls.end();
    if (replaced[w]) continue;  // the scene's kind, geometry and a fresh state
    auto differs = [&](const std::string& what, const std::string& file,
                       const std::string& scene) {
      throw Error(where + ": wall '" + sw.name + "' differs from the scene's: " + what + " " +
                  file + " in the file, " + scene + " in the scene (to place another wall in a "
                  "loaded state, name it in load_checkpoint's replace_walls)");
    };
    if (f.kind != int(sw.kind))
      differs("kind", kind_name(WallKind(f.kind)), kind_name(sw.kind));
    if (f.material != sw.material)
      differs("material", std::to_string(f.material), std::to_string(sw.material));
    // a wall that moves (its own velocity, or a mesh's vertices) or has moved and stopped (a
    // finite move_until) keeps the file's position; a static one must stand where the scene
    // puts it
    const bool moves = f.velocity.norm() > 0 || sw.velocity.norm() > 0 ||
                       std::isfinite(f.move_until) || std::isfinite(sw.move_until);
    const double tp = moves ? std::numeric_limits<double>::infinity() : kPositionTolerance;
    const auto ok_index = [&](std::size_t n) {
      if (f.index < 0 || std::size_t(f.index) >= n) throw Error(where + " is corrupt: wall '" +
                                                                 sw.name + "' has no geometry");
    };
    switch (sw.kind) {
      case WallKind::Plane: {
        ok_index(planes.size());
        const Plane &a = planes[f.index], &b = walls_.planes[sw.index];
        if (!near(a.normal, b.normal, kShapeTolerance)) differs("normal", str3(a.normal), str3(b.normal));
        if (std::abs((a.point - b.point).dot(b.normal)) > tp)
          differs("position", str3(a.point), str3(b.point));
        walls_.planes[sw.index] = a;
        break;
      }
      case WallKind::Rectangle: {
        ok_index(rectangles.size());
        const Rectangle &a = rectangles[f.index], &b = walls_.rectangles[sw.index];
        if (!near(a.u, b.u, kShapeTolerance) || !near(a.v, b.v, kShapeTolerance))
          differs("axes", str3(a.u) + " " + str3(a.v), str3(b.u) + " " + str3(b.v));
        if (std::abs(a.half_u - b.half_u) > kShapeTolerance ||
            std::abs(a.half_v - b.half_v) > kShapeTolerance)
          differs("half lengths", std::to_string(a.half_u) + " x " + std::to_string(a.half_v),
                  std::to_string(b.half_u) + " x " + std::to_string(b.half_v));
        if (a.two_sided != b.two_sided)
          differs("two_sided", a.two_sided ? "true" : "false", b.two_sided ? "true" : "false");
        if (!near(a.centre, b.centre, tp)) differs("centre", str3(a.centre), str3(b.centre));
        walls_.rectangles[sw.index] = a;
        break;
      }
      case WallKind::Box: {
        ok_index(boxes.size());
        const Box &a = boxes[f.index], &b = walls_.boxes[sw.index];
        if (!near(a.half, b.half, kShapeTolerance))
          differs("half extents", str3(a.half), str3(b.half));
        if ((a.rot - b.rot).norm() > kShapeTolerance) differs("orientation", "", "another");
        if (!near(a.centre, b.centre, tp)) differs("centre", str3(a.centre), str3(b.centre));
        walls_.boxes[sw.index] = a;
        break;
      }
      case WallKind::Mesh: {
        ok_index(fm.size());
        const FileMesh& a = fm[f.index];
        TriangleMesh& b = walls_.meshes[sw.index];
        if (a.triangles != b.triangles || a.vertices.size() != b.vertices.size() ||
            a.vertex_velocity.size() != b.vertices.size())
          differs("triangulation", std::to_string(a.triangles.size()) + " triangles over " +
                                       std::to_string(a.vertices.size()) + " vertices",
                  std::to_string(b.triangles.size()) + " over " +
                      std::to_string(b.vertices.size()) + " (or another connectivity)");
        if (a.patch_angle_deg != b.patch_angle_deg)
          differs("patch_angle_deg", std::to_string(a.patch_angle_deg),
                  std::to_string(b.patch_angle_deg));
        bool still = !moves;
        for (std::size_t k = 0; k < b.vertices.size() && still; ++k)
          still = a.vertex_velocity[k].norm() == 0 && b.vertex_velocity[k].norm() == 0;
        for (std::size_t k = 0; k < b.vertices.size() && still; ++k)
          if (!near(a.vertices[k], b.vertices[k], kPositionTolerance))
            differs("vertex " + std::to_string(k), str3(a.vertices[k]), str3(b.vertices[k]));
        b.vertices = a.vertices;
        b.vertex_velocity = a.vertex_velocity;
        break;
      }
    }
    sw.velocity = f.velocity; sw.torque_ref = f.torque_ref; sw.force = f.force;
    sw.torque = f.torque; sw.n_contacts = f.n_contacts; sw.work = f.work; sw.active = f.active;
    sw.remove_at = f.remove_at; sw.move_until = f.move_until;
  }
  // replaced walls: no contact carries over, and the lists are built again for their geometry
  bool any_replaced = false;
  for (std::size_t q = 0; q < wall_list_.wall.size(); ++q) {
    const int w = wall_list_.wall[q];
    if (w < 0 || std::size_t(w) >= walls_.size())
      throw Error(where + " is corrupt: a wall-list entry names wall " + std::to_string(w));
    const Wall& wl = walls_.walls[std::size_t(w)];
    if (!replaced[std::size_t(w)] && wl.kind == WallKind::Mesh &&  // (a replaced one: rebuilt)
        (wall_list_.prim[q] < 0 ||
         std::size_t(wall_list_.prim[q]) >= walls_.meshes[wl.index].triangles.size()))
      throw Error(where + " is corrupt: a wall-list entry names triangle " +
                  std::to_string(wall_list_.prim[q]) + " of wall '" + wl.name + "'");
    if (replaced[std::size_t(w)]) wall_list_.state[q].reset();
  }
  for (char c : replaced) any_replaced = any_replaced || c;
  if (any_replaced) {
    walls_.update_active(time_);
    need_rebuild_ = true;
  }
  // what setup() derives from the particles, now from the file's
  for (int m : p_.material)
    if (m < 0 || m >= int(materials_.size()))
      throw Error(where + " is corrupt: a particle of material " + std::to_string(m));
  for (ParticleId id : p_.id)  // ids index tables of next_id_ entries
    if (id >= next_id_) throw Error(where + " is corrupt: a particle of id " + std::to_string(id));
  any_fixed_ = p_.any_fixed();
  free_mass_ = integrated_mass();
  if (format5) {  // no audit in the file: it starts here
    momentum_ = MomentumLedger{};
    momentum_.initial = total_momentum();
  }
  loads_cleared_ = false;  // the loads come from the file (a run stopped mid-step had zeroed them)
  ++list_version_;         // a list of its own
  choose_kernels();
  update_uniform_pair();
  min_radius_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p_.size(); ++i) min_radius_ = std::min(min_radius_, p_.r[i]);
  check_time_step();
  setup_done_ = true;
}

}  // namespace dem
