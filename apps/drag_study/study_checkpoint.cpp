// The drag study's checkpoint in <output>/checkpoint: engine-<step>.ckpt (dem::Simulation) and
// study.ckpt (magic, parameter text, thread count, step, the engine file's name, the StudyState,
// the mass balance), each written to a temporary file and renamed. The engine file comes first and
// is named by its step, and study.ckpt names it: a run killed between the two writes still finds
// the pair of its previous checkpoint (older engine files are removed once study.ckpt names a
// newer one). A resumed run continues bitwise identically to an uninterrupted one at the same
// thread count.
#include <omp.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "checkpoint_file.h"
#include "dem/binary_io.h"
#include "prm_compare.h"
#include "study.h"

namespace drag_study {

namespace {

constexpr char kMagic[8] = {'D', 'R', 'A', 'G', 'S', 'T', 'D', '5'};  // 5: the inflow's slab

// a profile in the dem/binary_io.h format, both directions (IO is dem::io::Writer or Reader)
template <class IO, class P>
void prof(IO& io, P& p) {
  io.pod(p.origin), io.pod(p.width), io.vec(p.mean), io.vec(p.count);
}
template <class IO, class P>
void slice(IO& io, P& p) {
  io.pod(p.dy), io.vec(p.phi);
}

}  // namespace

void DragStudy::save_checkpoint() {
  const std::string dir = out_ + "/checkpoint";
  if (root()) std::filesystem::create_directories(dir);
  const std::string engine = "engine-" + std::to_string(scene_.sim->step_count()) + ".ckpt";
  scene_.sim->save_checkpoint(dir + "/" + engine);  // (collective over several processes)
  last_checkpoint_ = std::chrono::steady_clock::now();
  if (!root()) return;  // the study's state is the root's
  st_.mass_of_id = balance_.mass_of_id;
  st_.present = balance_.present;
  st_.mb_inserted = balance_.inserted();
  st_.mb_removed = balance_.removed();
  st_.mb_mass_inserted = balance_.mass_inserted();
  st_.mb_mass_removed = balance_.mass_removed();
  const double wall_total =
      st_.wall_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  apps_ckpt::atomic_write(dir + "/study.ckpt", [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw dem::Error("cannot write study checkpoint '" + tmp + "'");
    out.write(kMagic, 8);
    dem::io::Writer w(out);
    w.str(prm_text_);
    w.pod(int(omp_get_max_threads()));
    w.pod(scene_.sim->step_count());
    w.str(engine);
    w.pod(st_.phase), w.pod(st_.gate_step), w.pod(st_.gate_time), w.pod(wall_total);
    w.pod(st_.deposit_bulk), w.pod(st_.deposit_solid);
    w.vec(st_.t), w.vec(st_.f_normal), w.vec(st_.f_total), w.vec(st_.n_contacts);
    w.vec(st_.tractions);
    w.list(st_.h_paper, [&](const std::vector<double>& v) { w.vec(v); });
    w.list(st_.h_fine, [&](const std::vector<double>& v) { w.vec(v); });
    w.list(st_.profiles, [&](const ProfileSample& s) {
      w.pod(s.t);
      for (auto* v : {&s.wall, &s.centre, &s.basal, &s.fine_v})
        w.list(*v, [&](const dem::BinnedProfile& p) { prof(w, p); });
      for (auto* v : {&s.phi, &s.fine_phi})
        w.list(*v, [&](const dem::SliceProfile& p) { slice(w, p); });
      w.list(s.dc_basal, [&](const std::vector<dem::BinnedProfile>& v) {
        w.list(v, [&](const dem::BinnedProfile& p) { prof(w, p); });
      });
    });
    for (auto* v : {&st_.vtk_particles, &st_.vtk_obstacle})
      w.list(*v, [&](const std::pair<double, std::string>& e) { w.pod(e.first), w.str(e.second); });
    w.vec(st_.mass_of_id), w.vec(st_.present);
    w.pod(st_.mb_inserted), w.pod(st_.mb_removed), w.pod(st_.mb_mass_inserted),
        w.pod(st_.mb_mass_removed);
    // the inflow: the recorder's grains and last positions, the source's progress
    w.pod(std::uint8_t(recorder_ ? 1 : 0));
    if (recorder_) {
      inflow::write_record(w, recorder_->record());
      w.vec(recorder_->last_positions());
    }
    w.pod(std::uint8_t(source_ ? 1 : 0));
    if (source_) source_->save_state(w);
    out.close();
    if (!out) throw dem::Error("writing study checkpoint '" + tmp + "' failed (disk full?)");
  });
  // study.ckpt names the new engine file now: the older ones are no longer needed
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != engine && name.rfind("engine-", 0) == 0 && e.path().extension() == ".ckpt")
      std::filesystem::remove(e.path());
  }
}

void DragStudy::load_checkpoint() {
  const std::string dir = out_ + "/checkpoint";
  const std::string path = dir + "/study.ckpt";
  std::ifstream in = apps_ckpt::open_checkpoint(path, kMagic, "a drag_study checkpoint");
  dem::io::Reader r(in, path);
  std::string text;
  r.str(text);
  if (apps_prm::check_resume_parameters(
          text, prm_text_,
          "the checkpoint in '" + dir + "' (see " + out_ + "/parameters.prm)", "[drag_study] ") &&
      root())
    apps_ckpt::write_text(out_ + "/parameters.prm", prm_text_);
  int threads = 0;
  long step = 0;
  std::string engine;
  r.pod(threads), r.pod(step), r.str(engine);
  if (threads != omp_get_max_threads() && root())
    std::cout << "[drag_study] warning: the checkpoint was written with " << threads
              << " threads, this run has " << omp_get_max_threads()
              << ": the continuation is valid but not bitwise identical" << std::endl;
  r.pod(st_.phase), r.pod(st_.gate_step), r.pod(st_.gate_time), r.pod(st_.wall_seconds);
  r.pod(st_.deposit_bulk), r.pod(st_.deposit_solid);
  r.vec(st_.t), r.vec(st_.f_normal), r.vec(st_.f_total), r.vec(st_.n_contacts);
  r.vec(st_.tractions);
  r.list(st_.h_paper, [&](std::vector<double>& v) { r.vec(v); });
  r.list(st_.h_fine, [&](std::vector<double>& v) { r.vec(v); });
  r.list(st_.profiles, [&](ProfileSample& s) {
    r.pod(s.t);
    for (auto* v : {&s.wall, &s.centre, &s.basal, &s.fine_v})
      r.list(*v, [&](dem::BinnedProfile& p) { prof(r, p); });
    for (auto* v : {&s.phi, &s.fine_phi}) r.list(*v, [&](dem::SliceProfile& p) { slice(r, p); });
    r.list(s.dc_basal, [&](std::vector<dem::BinnedProfile>& v) {
      r.list(v, [&](dem::BinnedProfile& p) { prof(r, p); });
    });
  });
  for (auto* v : {&st_.vtk_particles, &st_.vtk_obstacle})
    r.list(*v, [&](std::pair<double, std::string>& e) { r.pod(e.first), r.str(e.second); });
  r.vec(st_.mass_of_id), r.vec(st_.present);
  r.pod(st_.mb_inserted), r.pod(st_.mb_removed), r.pod(st_.mb_mass_inserted),
      r.pod(st_.mb_mass_removed);
  std::uint8_t has_recorder = 0, has_source = 0;
  r.pod(has_recorder);
  if (bool(has_recorder) != bool(recorder_) || has_recorder > 1) r.corrupt();  // (parameters checked)
  if (recorder_) {
    inflow::Record rec = inflow::read_record(r);
    std::vector<double> last;
    r.vec(last);
    if (rec.section_x != recorder_->record().section_x ||
        rec.slab_length != recorder_->record().slab_length)
      r.corrupt();
    recorder_->restore(std::move(rec), std::move(last));
  }
  r.pod(has_source);
  if (bool(has_source) != bool(source_) || has_source > 1) r.corrupt();
  if (source_) source_->load_state(r);
  scene_.sim->load_checkpoint(dir + "/" + engine);
  if (scene_.sim->step_count() != step)
    throw dem::Error("--resume: engine checkpoint at step " +
                     std::to_string(scene_.sim->step_count()) + " but study checkpoint at step " +
                     std::to_string(step) + " (interrupted while writing?)");
  balance_.mass_of_id = st_.mass_of_id;
  balance_.present = st_.present;
  balance_.restore(st_.mb_inserted, st_.mb_removed, st_.mb_mass_inserted, st_.mb_mass_removed);
  // the mass in the canal (restore() does not hold it)
  const auto& P = observe();
  if (root()) {
    balance_.check(P, scene_.sim->time(), removed_seen(), inserted_seen());
    std::cout << "[drag_study] resumed at t = " << scene_.sim->time() << " s, step " << step
              << std::endl;
  }
}

}  // namespace drag_study
