// Checkpoint and restart: the whole dynamic state (particles with their forces, contact
// histories, neighbour lists, ghosts, walls, the energy ledger and counters), so that a resumed
// run repeats the uninterrupted one bit for bit at the same thread count.
#include <cstring>
#include <fstream>
#include <type_traits>

#include "dem/simulation.h"

namespace dem {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'M', 'C', 'K', 'P', 'T', '1'};

struct Writer {
  std::ofstream out;
  template <class T>
  void pod(const T& v) {
    // plain data only (Eigen fixed-size types are plain arrays of doubles)
    out.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) out.write(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out.write(s.data(), std::streamsize(s.size()));
  }
};

struct Reader {
  std::ifstream in;
  std::string path;
  template <class T>
  void pod(T& v) {
    in.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!in) throw Error("checkpoint '" + path + "' is truncated or unreadable");
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (std::uint64_t(1) << 36)) throw Error("checkpoint '" + path + "' is corrupt");
    v.resize(n);
    if (n) in.read(reinterpret_cast<char*>(v.data()), std::streamsize(sizeof(T) * n));
    if (!in) throw Error("checkpoint '" + path + "' is truncated or unreadable");
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > 4096) throw Error("checkpoint '" + path + "' is corrupt");
    s.resize(n);
    in.read(s.data(), std::streamsize(n));
  }
};

template <class IO, class P>
void particles_io(IO& io, P& p) {
  io.vec(p.x); io.vec(p.v); io.vec(p.w); io.vec(p.f); io.vec(p.t); io.vec(p.r); io.vec(p.m);
  io.vec(p.inv_m); io.vec(p.inv_I); io.vec(p.material); io.vec(p.id); io.vec(p.contacts);
}
}  // namespace

void Simulation::save_checkpoint(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  Writer w;
  w.out.open(tmp, std::ios::binary | std::ios::trunc);
  if (!w.out) throw Error("cannot write checkpoint '" + tmp + "'");
  w.out.write(kMagic, 8);
  w.pod(time_); w.pod(step_); w.pod(builds_); w.pod(next_id_); w.pod(prm_.dt);
  w.pod(removed_total_); w.pod(inserted_total_); w.pod(removed_outflow_); w.pod(ledger_); w.pod(last_kinetic_); w.pod(reference_kinetic_); w.pod(elastic_bound_); w.pod(last_elastic_bound_);
  w.pod(energy_floor_); w.pod(skin_); w.pod(wall_disp_since_build_); w.pod(need_rebuild_);
  particles_io(w, const_cast<ParticleStore&>(p_));
  w.vec(remove_mark_); w.vec(outflow_mark_); w.vec(x_at_build_);
  w.vec(ghosts_.owner); w.vec(ghosts_.shift); w.vec(ghosts_.x);
  w.vec(pairs_list_.start); w.vec(pairs_list_.j); w.vec(pairs_list_.state);
  w.vec(wall_list_.start); w.vec(wall_list_.wall); w.vec(wall_list_.prim);
  w.vec(wall_list_.state); w.vec(wall_list_.rows_with_walls);
  w.pod<std::uint64_t>(walls_.size());
  for (const Wall& wl : walls_.walls) {
    w.str(wl.name);
    w.pod(wl.velocity); w.pod(wl.torque_ref); w.pod(wl.force); w.pod(wl.torque);
    w.pod(wl.n_contacts); w.pod(wl.work); w.pod(wl.active); w.pod(wl.remove_at);
  }
  w.vec(walls_.planes); w.vec(walls_.rectangles);
  std::vector<Box> boxes = walls_.boxes;
  w.vec(boxes);
  w.pod<std::uint64_t>(walls_.meshes.size());
  for (const auto& m : walls_.meshes) { w.vec(m.vertices); w.vec(m.vertex_velocity); }
  w.out.close();
  if (!w.out) throw Error("writing checkpoint '" + tmp + "' failed (disk full?)");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw Error("cannot rename checkpoint '" + tmp + "' to '" + path + "'");
}

void Simulation::load_checkpoint(const std::string& path) {
  Reader r;
  r.path = path;
  r.in.open(path, std::ios::binary);
  if (!r.in) throw Error("cannot open checkpoint '" + path + "'");
  char magic[8];
  r.in.read(magic, 8);
  if (!r.in || std::memcmp(magic, kMagic, 8) != 0)
    throw Error("'" + path + "' is not a DEM checkpoint of this version");
  if (!setup_done_) setup();  // chooses the kernels; the state is overwritten below
  double dt = 0;
  r.pod(time_); r.pod(step_); r.pod(builds_); r.pod(next_id_); r.pod(dt);
  r.pod(removed_total_); r.pod(inserted_total_); r.pod(removed_outflow_); r.pod(ledger_); r.pod(last_kinetic_); r.pod(reference_kinetic_); r.pod(elastic_bound_); r.pod(last_elastic_bound_);
  r.pod(energy_floor_); r.pod(skin_); r.pod(wall_disp_since_build_); r.pod(need_rebuild_);
  prm_.dt = dt;
  particles_io(r, p_);
  r.vec(remove_mark_); r.vec(outflow_mark_); r.vec(x_at_build_);
  r.vec(ghosts_.owner); r.vec(ghosts_.shift); r.vec(ghosts_.x);
  r.vec(pairs_list_.start); r.vec(pairs_list_.j); r.vec(pairs_list_.state);
  r.vec(wall_list_.start); r.vec(wall_list_.wall); r.vec(wall_list_.prim);
  r.vec(wall_list_.state); r.vec(wall_list_.rows_with_walls);
  std::uint64_t nw = 0;
  r.pod(nw);
  if (nw != walls_.size())
    throw Error("checkpoint '" + path + "' has " + std::to_string(nw) + " walls, the scene has " +
                std::to_string(walls_.size()) + ": build the same scene before loading");
  for (Wall& wl : walls_.walls) {
    std::string name;
    r.str(name);
    if (name != wl.name)
      throw Error("checkpoint '" + path + "' wall '" + name + "' does not match scene wall '" +
                  wl.name + "'");
    r.pod(wl.velocity); r.pod(wl.torque_ref); r.pod(wl.force); r.pod(wl.torque);
    r.pod(wl.n_contacts); r.pod(wl.work); r.pod(wl.active); r.pod(wl.remove_at);
  }
  r.vec(walls_.planes); r.vec(walls_.rectangles); r.vec(walls_.boxes);
  std::uint64_t nm = 0;
  r.pod(nm);
  if (nm != walls_.meshes.size()) throw Error("checkpoint '" + path + "': mesh count differs");
  for (auto& m : walls_.meshes) { r.vec(m.vertices); r.vec(m.vertex_velocity); }
}

}  // namespace dem
