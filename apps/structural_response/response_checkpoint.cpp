// A structural-response case's checkpoint, per case in <case out>/checkpoint/: engine-<step>.ckpt
// (dem::Simulation), structure-<step>.ckpt (the plate's ElasticObstacle::save_state, elastic case
// only), case.ckpt (parameter text, step, coupler flag, coupler state, load bins, the case's
// samples, peaks and schedules). case.ckpt is written last and names the step of the other two:
// a run killed at any moment leaves a case.ckpt whose files exist and belong to it (the files of
// earlier steps are removed only after it). With resume a case continues from them (same
// parameter text; bitwise identical to an uninterrupted run at the same thread count); a
// finished case goes straight to its reduction.
#include <deal.II/base/multithread_info.h>
#include <omp.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "checkpoint_file.h"
#include "dem/binary_io.h"
#include "prm_compare.h"
#include "response_case.h"
#include "text_format.h"

namespace structural_response {

namespace fs = std::filesystem;
using apps_text::num;

namespace {

// The case state in the dem/binary_io.h format, one function for both directions: IO is
// dem::io::Writer (St = const CaseState) or dem::io::Reader. wall_seconds is in the header.
template <class IO, class St>
void state_io(IO& io, St& st) {
  io.pod(st.phase), io.pod(st.gate_step), io.pod(st.gate_time), io.pod(st.coupling_time);
  io.pod(st.potential_scale);
  auto& S = st.S;
  for (auto* v : {&S.t, &S.fx, &S.fy, &S.fz, &S.fn, &S.contacts, &S.rx, &S.ry, &S.rz, &S.ux,
                  &S.uy, &S.uz, &S.vm, &S.h_top, &S.bending, &S.torque, &S.nominal_root, &S.hot_spot,
                  &S.profile_t})
    io.vec(*v);
  io.list(S.velocity, [&](auto& p) {
    io.pod(p.origin), io.pod(p.width), io.vec(p.mean), io.vec(p.count);
  });
  io.list(S.phi, [&](auto& p) { io.pod(p.dy), io.vec(p.phi); });
  io.pod(st.impulse), io.pod(st.peak_force), io.pod(st.peak_force_t);
  io.pod(st.max_defl), io.pod(st.max_defl_x), io.pod(st.max_defl_t), io.pod(st.max_reaction);
  io.pod(st.max_gap);
  io.pod(st.max_bending), io.pod(st.max_torque), io.pod(st.max_nominal_root);
  io.pod(st.recording_bytes);
  io.pod(st.peak_vm.von_mises);
  for (unsigned d = 0; d < 3; ++d) io.pod(st.peak_vm.location[d]);
  io.pod(st.peak_vm_t);
  io.list(st.vtk_particles, [&](auto& e) { io.pod(e.first), io.str(e.second); });
  io.list(st.vtk_surface, [&](auto& e) { io.pod(e.first), io.str(e.second); });
  io.vec(st.surface_J), io.pod(st.surface_T);
  io.pod(st.next_vtk), io.pod(st.next_sample), io.pod(st.next_profile);
  io.vec(st.mass_of_id), io.vec(st.present);
  io.pod(st.mb_inserted), io.pod(st.mb_removed), io.pod(st.mb_mass_inserted);
  io.pod(st.mb_mass_removed), io.pod(st.mass_in_canal);
}

constexpr char kCaseMagic[8] = {'S', 'R', 'C', 'A', 'S', 'E', '0', '5'};

}  // namespace

using apps_ckpt::atomic_write;
using apps_ckpt::remove_other_steps;
using apps_ckpt::step_file;

// The case's checkpoint in `dir`: engine-<step>.ckpt (dem), structure-<step>.ckpt (the plate,
// when there is one), case.ckpt (magic, parameter text, OpenMP and deal.II thread counts, step,
// plate time, coupler flag, wall seconds, coupler state (format 04: with the trial load of two
// intervals back), load bins, case state), each through a
// temporary file, case.ckpt last (it names the step of the other two), then the files of earlier
// steps removed.
void save_case(const std::string& dir, const std::string& prm_text, const dem::Simulation& sim,
               const structure::ElasticObstacle* plate, const coupling::CoupledSolver* coupler,
               const LoadBins& bins, const CaseState& st, double wall_total, bool rigid_mesh) {
  fs::create_directories(dir);
  const long step = sim.step_count();
  sim.save_checkpoint(step_file(dir, "engine", step));
  if (plate)
    atomic_write(step_file(dir, "structure", step), [&](const std::string& tmp) {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw dem::Error("cannot write structure checkpoint '" + tmp + "'");
      plate->save_state(out);
      out.close();
      if (!out) throw dem::Error("writing structure checkpoint '" + tmp + "' failed (disk full?)");
    });
  atomic_write(dir + "/case.ckpt", [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw dem::Error("cannot write case checkpoint '" + tmp + "'");
    out.write(kCaseMagic, 8);
    dem::io::Writer w(out);
    w.str(prm_text);
    w.pod(int(omp_get_max_threads()));
    w.pod(int(dealii::MultithreadInfo::n_threads()));
    w.pod(sim.step_count());
    w.pod(plate ? plate->time() : 0.0);
    w.pod(std::uint8_t(coupler ? 1 : 0));
    w.pod(std::uint8_t(rigid_mesh ? 1 : 0));
    w.pod(wall_total);
    if (coupler) coupler->save_state(w);
    bins.save_state(w);
    state_io(w, st);
    out.close();
    if (!out) throw dem::Error("writing case checkpoint '" + tmp + "' failed (disk full?)");
  });
  remove_other_steps(dir, "engine", step);
  remove_other_steps(dir, "structure", step);
}

// Continues a case from its checkpoint in `dir`, in the resume order of coupled_solver.h: the
// header of case.ckpt (the parameter text must match), make_coupler() when the coupler existed
// (it adds the mesh wall, so the engine's wall count matches), then the engine, the plate, the
// coupler, the load bins and the case state. The scene is built and the plate set up by the caller.
void load_case(const std::string& dir, const std::string& prm_text, const std::string& tag,
               dem::Simulation& sim, structure::ElasticObstacle* plate,
               const std::function<coupling::CoupledSolver&()>& make_coupler,
               const std::function<void()>& add_rigid_mesh, LoadBins& bins, CaseState& st) {
  const std::string path = dir + "/case.ckpt";
  std::ifstream in =
      apps_ckpt::open_checkpoint(path, kCaseMagic, "a structural_response case checkpoint");
  dem::io::Reader r(in, path);
  std::string text;
  r.str(text);
  apps_prm::check_resume_parameters(
      text, prm_text,
      "the checkpoint '" + path + "' (see the case folder's parameters.prm)", tag);
  int threads = 0, fe_threads = 0;  // OpenMP (engine), deal.II (plate)
  long step = 0;
  double plate_time = 0;
  std::uint8_t has_coupler = 0, has_rigid_mesh = 0;
  r.pod(threads), r.pod(fe_threads), r.pod(step), r.pod(plate_time), r.pod(has_coupler);
  r.pod(has_rigid_mesh);
  r.pod(st.wall_seconds);
  if (has_coupler > 1 || (has_coupler && !plate) || has_rigid_mesh > 1) r.corrupt();
  const int fe_now = int(dealii::MultithreadInfo::n_threads());
  if (threads != omp_get_max_threads() || fe_threads != fe_now)
    std::cout << tag << "warning: the checkpoint was written with " << threads << " threads ("
              << fe_threads << " deal.II threads), this run has " << omp_get_max_threads() << " ("
              << fe_now << "): the continuation is valid but not bitwise identical" << std::endl;
  coupling::CoupledSolver* coupler = has_coupler ? &make_coupler() : nullptr;
  if (has_rigid_mesh) add_rigid_mesh();
  const std::string ep = step_file(dir, "engine", step);
  if (!fs::exists(ep))
    throw dem::Error("--resume: case checkpoint '" + path + "' is at step " +
                     std::to_string(step) + " but its engine checkpoint '" + ep +
                     "' is missing");
  sim.load_checkpoint(ep);
  if (sim.step_count() != step)
    throw dem::Error("--resume: engine checkpoint '" + ep + "' at step " +
                     std::to_string(sim.step_count()) + " but case checkpoint '" + path +
                     "' at step " + std::to_string(step) + " (the file was replaced?)");
  if (plate) {
    const std::string sp = step_file(dir, "structure", step);
    std::ifstream sin(sp, std::ios::binary);
    if (!sin) throw dem::Error("--resume: no structure checkpoint '" + sp + "'");
    try {
      plate->load_state(sin);
    } catch (const std::exception& e) {
      throw dem::Error("--resume: structure checkpoint '" + sp + "': " + e.what());
    }
    if (plate->time() != plate_time)
      throw dem::Error("--resume: structure checkpoint '" + sp + "' at t = " +
                       num(plate->time(), 10) + " s but case checkpoint at t = " +
                       num(plate_time, 10) + " s (interrupted while writing?)");
  }
  if (coupler) coupler->load_state(r);
  bins.load_state(r);
  state_io(r, st);
}

void ResponseCase::save_checkpoint() {
  flush_envelope();  // the plate's state carries the envelope
  st_.mass_of_id = mass_.mass_of_id;
  st_.present = mass_.present;
  st_.mb_inserted = mass_.inserted(), st_.mb_removed = mass_.removed();
  st_.mb_mass_inserted = mass_.mass_inserted(), st_.mb_mass_removed = mass_.mass_removed();
  if (recorder_.is_open()) st_.recording_bytes = recorder_.bytes();
  save_case(ckpt_dir_, prm_text_, *scene_.sim, plate_.get(), coupler_.get(), bins_, st_,
            wall_total(), rigid_mesh_wall_ >= 0);
  last_checkpoint_ = std::chrono::steady_clock::now();
}

}  // namespace structural_response
