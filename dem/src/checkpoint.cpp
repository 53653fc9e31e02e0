// Checkpoint and restart: the whole dynamic state (particles with their forces, contact
// histories, neighbour lists, ghosts, walls, the energy ledger and counters), so that a resumed
// run repeats the uninterrupted one bit for bit at the same thread count. Format: dem/binary_io.h
// after an 8-byte magic.
#include <cstring>
#include <fstream>

#include "dem/binary_io.h"
#include "dem/simulation.h"

namespace dem {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'M', 'C', 'K', 'P', 'T', '3'};  // 3: 32-byte histories

template <class IO, class P>
void particles_io(IO& io, P& p) {
  io.vec(p.x); io.vec(p.v); io.vec(p.w); io.vec(p.f); io.vec(p.t); io.vec(p.r); io.vec(p.m);
  io.vec(p.inv_m); io.vec(p.inv_I); io.vec(p.material); io.vec(p.id); io.vec(p.contacts);
  io.vec(p.asleep); io.vec(p.slow_steps);
}
}  // namespace

void Simulation::save_checkpoint(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error("cannot write checkpoint '" + tmp + "'");
  out.write(kMagic, 8);
  io::Writer w(out);
  w.pod(time_); w.pod(step_); w.pod(builds_); w.pod(next_id_); w.pod(prm_.dt);
  w.pod(removed_total_); w.pod(inserted_total_); w.pod(removed_outflow_); w.pod(ledger_); w.pod(last_kinetic_); w.pod(reference_kinetic_); w.pod(elastic_bound_); w.pod(last_elastic_bound_);
  w.pod(energy_floor_); w.pod(skin_); w.pod(wall_disp_since_build_); w.pod(need_rebuild_);
  particles_io(w, p_);
  w.vec(remove_mark_); w.vec(outflow_mark_); w.vec(x_at_build_);
  w.vec(ghosts_.owner); w.vec(ghosts_.shift); w.vec(ghosts_.x);
  // the pair histories as one per entry (format 3 as before the compact store)
  BigArray<std::uint32_t> partners(pairs_list_.j);
  for (auto& e : partners) e &= ~PairList::kHistory;
  w.vec(pairs_list_.start); w.vec(partners); w.vec(pairs_list_.states());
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
  out.close();
  if (!out) throw Error("writing checkpoint '" + tmp + "' failed (disk full?)");
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw Error("cannot rename checkpoint '" + tmp + "' to '" + path + "'");
}

void Simulation::load_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open checkpoint '" + path + "'");
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0)
    throw Error("'" + path + "' is not a DEM checkpoint of this version");
  io::Reader r(in, path);
  if (!setup_done_) setup();  // chooses the kernels; the state is overwritten below
  double dt = 0;
  r.pod(time_); r.pod(step_); r.pod(builds_); r.pod(next_id_); r.pod(dt);
  r.pod(removed_total_); r.pod(inserted_total_); r.pod(removed_outflow_); r.pod(ledger_); r.pod(last_kinetic_); r.pod(reference_kinetic_); r.pod(elastic_bound_); r.pod(last_elastic_bound_);
  r.pod(energy_floor_); r.pod(skin_); r.pod(wall_disp_since_build_); r.pod(need_rebuild_);
  prm_.dt = dt;
  loads_cleared_ = false;  // the loads come from the file (a run stopped mid-step had zeroed them)
  ++list_version_;  // a list of its own
  particles_io(r, p_);
  any_fixed_ = p_.any_fixed();
  r.vec(remove_mark_); r.vec(outflow_mark_); r.vec(x_at_build_);
  r.vec(ghosts_.owner); r.vec(ghosts_.shift); r.vec(ghosts_.x);
  std::vector<ContactState> pair_states;
  r.vec(pairs_list_.start); r.vec(pairs_list_.j); r.vec(pair_states);
  pairs_list_.set_states(pair_states, 1);
  pairs_list_.ascending = is_ascending(pairs_list_, ghosts_);  // older versions kept pairs by id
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
