#include "checkpoint_file.h"
#include "prm_compare.h"
#include "study.h"

#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "dem/binary_io.h"
#include "results_io.h"
#include "text_format.h"

#ifndef DRAG_STUDY_PLOT_SCRIPT
#define DRAG_STUDY_PLOT_SCRIPT ""
#endif

namespace drag_study {

namespace fs = std::filesystem;
using dem::Vec3;
using apps_vtk::box_faces;
using apps_vtk::face_tractions;
using apps_vtk::FaceTraction;
using apps_vtk::write_obstacle_vtp;
using apps_vtk::write_particles_vtp;
using apps_vtk::write_pvd;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr char kMagic[8] = {'D', 'R', 'A', 'G', 'S', 'T', 'D', '1'};

// --- the profiles in the study checkpoint (dem/binary_io.h; IO is dem::io::Writer or Reader)
template <class IO, class P>
void prof(IO& io, P& p) {
  io.pod(p.origin), io.pod(p.width), io.vec(p.mean), io.vec(p.count);
}
template <class IO, class P>
void slice(IO& io, P& p) {
  io.pod(p.dy), io.vec(p.phi);
}

using apps_ckpt::atomic_write;
using apps_text::hms;
using apps_text::num;

// count-weighted mean downstream velocity of an averaged profile (mean over all grain visits)
double bulk_ux(const dem::BinnedProfile& p) {
  double s = 0, n = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.count[k] > 0) s += p.mean[k].x() * double(p.count[k]), n += double(p.count[k]);
  return n > 0 ? s / n : kNaN;
}

}  // namespace

DragStudy::DragStudy(const StudyParams& prm, const std::string& output_dir,
                     const std::string& prm_text)
    : prm_(prm), out_(output_dir), prm_text_(prm_text) {}

void DragStudy::setup_scene() {
  scene_ = canal::build_canal(prm_.scene);
  auto& sim = *scene_.sim;
  const auto& c = prm_.scene;
  const auto& g = scene_.geom;
  d_mean_ = 2 * c.radius;
  if (g.wall_obstacle >= 0) {
    box_ = sim.walls().boxes[sim.walls().walls[g.wall_obstacle].index];
    sim.walls().walls[g.wall_obstacle].record_contacts = true;  // reading them never changes forces
  }
  const double side = prm_.window_grains * d_mean_;
  paper_w_ = drag::measurement_windows(prm_.ds_over_lo, c.l_o, g.face_x, g.z_centre, side);
  std::vector<double> fine;
  for (double r = prm_.fine_ds_min; r <= prm_.fine_ds_max + 1e-9; r += prm_.fine_ds_step)
    fine.push_back(r);
  fine_w_ = drag::measurement_windows(fine, c.l_o, g.face_x, g.z_centre, side);
  const double dt = sim.params().dt;
  k_sample_ = std::max(1L, std::lround(prm_.sample_interval / dt));
  k_profile_ = std::max(1L, std::lround(prm_.profile_interval / dt / double(k_sample_))) * k_sample_;
  k_vtk_ = prm_.vtk_interval > 0 ? std::max(1L, std::lround(prm_.vtk_interval / dt)) : 0;
  double m = 0;
  for (double mi : sim.particles().m) m += mi;
  potential_scale_ = m * g.gravity.norm() * d_mean_;
  st_.h_paper.assign(paper_w_.size(), {});
  st_.h_fine.assign(fine_w_.size(), {});
}

double DragStudy::kinetic_energy() const {
  const auto& P = scene_.sim->particles();
  double ke = 0;
  for (std::size_t i = 0; i < P.size(); ++i) ke += 0.5 * P.m[i] * P.v[i].squaredNorm();
  return ke;
}

double DragStudy::flow_time_now() const {
  const auto& sim = *scene_.sim;
  return st_.phase >= 1 ? double(sim.step_count() - st_.gate_step) * sim.params().dt : 0.0;
}

void DragStudy::deposition_check() {
  const double t = scene_.sim->time();
  const double ke = kinetic_energy();
  const bool settled = t >= prm_.deposition_min_time && ke < prm_.deposition_ke_ratio * potential_scale_;
  if (settled || t >= prm_.deposition_max_time) {
    std::cout << "[drag_study] deposition over at t = " << num(t) << " s: kinetic energy "
              << num(ke) << " J = " << num(ke / potential_scale_) << " x the potential scale "
              << num(potential_scale_) << " J (criterion " << prm_.deposition_ke_ratio << ")"
              << (settled ? "" : "; maximum time reached") << "; the gate opens" << std::endl;
    open_gate();
  }
}

void DragStudy::open_gate() {
  auto& sim = *scene_.sim;
  sim.walls().walls[scene_.geom.wall_gate].remove_at = sim.time();
  st_.phase = 1;
  st_.gate_step = sim.step_count();
  st_.gate_time = sim.time();
}

void DragStudy::sample_load_and_thickness() {
  auto& sim = *scene_.sim;
  sim.update_contact_counts();
  const auto& P = sim.particles();
  balance_.check(sim);
  st_.t.push_back(flow_time_now());
  Vec3 fn = Vec3::Zero(), ft = Vec3::Zero();
  int nc = 0;
  std::array<FaceTraction, 6> tr{};
  if (scene_.geom.wall_obstacle >= 0) {
    const auto& w = sim.walls().walls[scene_.geom.wall_obstacle];
    ft = w.force;
    nc = w.n_contacts;
    if (!w.contacts.empty()) {
      std::vector<long> index_of(sim.inserted_count(), -1);
      for (std::size_t i = 0; i < P.size(); ++i) index_of[P.id[i]] = long(i);
      for (const auto& c : w.contacts) {
        const long i = index_of[c.particle];
        if (i < 0) continue;
        // contact normal: from the closest point on the box to the sphere centre
        Vec3 n = P.x[i] - c.point;
        const double len = n.norm();
        n = len > 0 ? Vec3(n / len) : Vec3(-Vec3::UnitX());
        fn += c.force.dot(n) * n;
      }
      tr = face_tractions(box_, w.contacts);
    }
  }
  st_.f_normal.push_back(fn.x());
  st_.f_total.push_back(ft);
  st_.n_contacts.push_back(nc);
  for (const auto& f : tr) {
    st_.tractions.push_back(f.pressure);
    for (int k = 0; k < 3; ++k) st_.tractions.push_back(f.shear[k]);
  }
  for (std::size_t k = 0; k < paper_w_.size(); ++k) {
    const auto h = dem::highest_grain_in_contact(P, paper_w_[k].window);
    st_.h_paper[k].push_back(h ? *h : kNaN);
  }
  for (std::size_t k = 0; k < fine_w_.size(); ++k) {
    const auto h = dem::highest_grain_in_contact(P, fine_w_[k].window);
    st_.h_fine[k].push_back(h ? *h : kNaN);
  }
}

void DragStudy::sample_profiles() {
  const auto& P = scene_.sim->particles();
  const double dy = prm_.profile_dy_grains * d_mean_;
  const std::size_t nb = std::size_t(std::ceil(prm_.profile_height / dy));
  const double dyp = prm_.phi_dy_grains * d_mean_;
  const std::size_t nl = std::size_t(std::floor(prm_.profile_height / dyp)) + 1;
  const double dz = prm_.basal_dz_grains * d_mean_;
  const double W = prm_.scene.width;
  const std::size_t nz = std::size_t(std::ceil(W / dz - 1e-9));
  const double d_out = prm_.d_out_grains * d_mean_;
  ProfileSample s;
  s.t = flow_time_now();
  for (const auto& w : paper_w_) {
    const auto& win = w.window;
    s.wall.push_back(dem::wall_velocity_profile(P, win.x_min, win.x_max, 0.0, d_out, dy, nb));
    s.wall.push_back(dem::wall_velocity_profile(P, win.x_min, win.x_max, W, d_out, dy, nb));
    s.centre.push_back(dem::velocity_profile(P, win, dy, nb));
    s.basal.push_back(dem::basal_lateral_profile(P, win.x_min, win.x_max,
                                                 prm_.basal_layer_grains * d_mean_, 0.0, dz, nz));
    s.phi.push_back(dem::solid_fraction_profile(P, win, dyp, nl));
  }
  for (const auto& w : fine_w_) {
    s.fine_v.push_back(dem::velocity_profile(P, w.window, dy, nb));
    s.fine_phi.push_back(dem::solid_fraction_profile(P, w.window, dyp, nl));
  }
  st_.profiles.push_back(std::move(s));
}

void DragStudy::write_snapshot() {
  auto& sim = *scene_.sim;
  sim.update_contact_counts();
  const int k = int(st_.vtk_particles.size());
  char name[64];
  std::snprintf(name, sizeof name, "vtk/particles_%05d.vtp", k);
  write_particles_vtp(out_ + "/" + name, sim.particles());
  st_.vtk_particles.emplace_back(sim.time(), name);
  write_pvd(out_ + "/particles.pvd", st_.vtk_particles);
  if (scene_.geom.wall_obstacle >= 0) {
    const auto& w = sim.walls().walls[scene_.geom.wall_obstacle];
    const auto now = face_tractions(box_, w.contacts);
    // running mean over the load samples so far (the steady-phase mean is written at the end)
    std::array<FaceTraction, 6> mean{};
    const std::size_t ns = st_.t.size();
    for (std::size_t j = 0; j < ns; ++j)
      for (int f = 0; f < 6; ++f) {
        const double* q = &st_.tractions[(j * 6 + f) * 4];
        mean[f].pressure += q[0] / double(ns);
        mean[f].shear += Vec3(q[1], q[2], q[3]) / double(ns);
      }
    std::snprintf(name, sizeof name, "vtk/obstacle_%05d.vtp", k);
    write_obstacle_vtp(out_ + "/" + name, box_, now, mean);
    st_.vtk_obstacle.emplace_back(sim.time(), name);
    write_pvd(out_ + "/obstacle.pvd", st_.vtk_obstacle);
  }
}

long DragStudy::steps_to_next_event() const {
  const auto& sim = *scene_.sim;
  const long s = sim.step_count();
  long k = k_sample_ - s % k_sample_;
  if (st_.phase == 1) {
    const long sf = s - st_.gate_step;
    k = std::min(k_sample_ - sf % k_sample_, k_profile_ - sf % k_profile_);
    // the flow phase ends once flow_time_now() >= flow_time - dt/2; floor never passes that step
    // (rounding may stop one step short, and the next call then runs one step)
    const double dt = sim.params().dt;
    k = std::min(k, std::max(1L, long(std::floor((prm_.flow_time - 0.5 * dt) / dt)) - sf));
  }
  if (k_vtk_ > 0) k = std::min(k, k_vtk_ - s % k_vtk_);
  return std::max(1L, k);
}

void DragStudy::progress(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_progress_).count();
  if (!force && since < prm_.progress_seconds) return;
  const auto& sim = *scene_.sim;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double rate = wall > 0 ? double(sim.step_count() - steps_at_start_) / wall : 0;
  const double dt = sim.params().dt;
  double remaining;  // simulated seconds left (deposition: up to its maximum time)
  if (st_.phase == 0)
    remaining = std::max(0.0, prm_.deposition_max_time - sim.time()) + prm_.flow_time;
  else
    remaining = std::max(0.0, prm_.flow_time - flow_time_now());
  const double eta = rate > 0 ? remaining / dt / rate : kNaN;
  std::cout << "[drag_study] t = " << std::fixed << std::setprecision(4) << sim.time() << " s  "
            << (st_.phase == 0 ? "deposition" : "flow t_gate+" + num(flow_time_now(), 3) + " s")
            << std::defaultfloat << "  in canal " << sim.particles().size() << " (removed "
            << sim.removed_count() << ")  " << std::lround(rate) << " steps/s  "
            << "ETA " << (st_.phase == 0 ? "<= " : "") << hms(eta) << std::endl;
  last_progress_ = now;
}

void DragStudy::save_checkpoint() {
  const std::string dir = out_ + "/checkpoint";
  fs::create_directories(dir);
  scene_.sim->save_checkpoint(dir + "/engine.ckpt");
  st_.mass_of_id = balance_.mass_of_id;
  st_.present = balance_.present;
  st_.mb_inserted = balance_.inserted();
  st_.mb_removed = balance_.removed();
  st_.mb_mass_inserted = balance_.mass_inserted();
  st_.mb_mass_removed = balance_.mass_removed();
  const double wall_total =
      st_.wall_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  atomic_write(dir + "/study.ckpt", [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw dem::Error("cannot write study checkpoint '" + tmp + "'");
    out.write(kMagic, 8);
    dem::io::Writer w(out);
    w.str(prm_text_);
    w.pod(int(omp_get_max_threads()));
    w.pod(scene_.sim->step_count());
    w.pod(st_.phase), w.pod(st_.gate_step), w.pod(st_.gate_time), w.pod(wall_total);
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
    });
    for (auto* v : {&st_.vtk_particles, &st_.vtk_obstacle})
      w.list(*v, [&](const std::pair<double, std::string>& e) { w.pod(e.first), w.str(e.second); });
    w.vec(st_.mass_of_id), w.vec(st_.present);
    w.pod(st_.mb_inserted), w.pod(st_.mb_removed), w.pod(st_.mb_mass_inserted),
        w.pod(st_.mb_mass_removed);
    out.close();
    if (!out) throw dem::Error("writing study checkpoint '" + tmp + "' failed (disk full?)");
  });
  last_checkpoint_ = std::chrono::steady_clock::now();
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
          "the checkpoint in '" + dir + "' (see " + out_ + "/parameters.prm)", "[drag_study] "))
    apps_ckpt::write_text(out_ + "/parameters.prm", prm_text_);
  int threads = 0;
  long step = 0;
  r.pod(threads), r.pod(step);
  if (threads != omp_get_max_threads())
    std::cout << "[drag_study] warning: the checkpoint was written with " << threads
              << " threads, this run has " << omp_get_max_threads()
              << ": the continuation is valid but not bitwise identical" << std::endl;
  r.pod(st_.phase), r.pod(st_.gate_step), r.pod(st_.gate_time), r.pod(st_.wall_seconds);
  r.vec(st_.t), r.vec(st_.f_normal), r.vec(st_.f_total), r.vec(st_.n_contacts);
  r.vec(st_.tractions);
  r.list(st_.h_paper, [&](std::vector<double>& v) { r.vec(v); });
  r.list(st_.h_fine, [&](std::vector<double>& v) { r.vec(v); });
  r.list(st_.profiles, [&](ProfileSample& s) {
    r.pod(s.t);
    for (auto* v : {&s.wall, &s.centre, &s.basal, &s.fine_v})
      r.list(*v, [&](dem::BinnedProfile& p) { prof(r, p); });
    for (auto* v : {&s.phi, &s.fine_phi}) r.list(*v, [&](dem::SliceProfile& p) { slice(r, p); });
  });
  for (auto* v : {&st_.vtk_particles, &st_.vtk_obstacle})
    r.list(*v, [&](std::pair<double, std::string>& e) { r.pod(e.first), r.str(e.second); });
  r.vec(st_.mass_of_id), r.vec(st_.present);
  r.pod(st_.mb_inserted), r.pod(st_.mb_removed), r.pod(st_.mb_mass_inserted),
      r.pod(st_.mb_mass_removed);
  scene_.sim->load_checkpoint(dir + "/engine.ckpt");
  if (scene_.sim->step_count() != step)
    throw dem::Error("--resume: engine checkpoint at step " +
                     std::to_string(scene_.sim->step_count()) + " but study checkpoint at step " +
                     std::to_string(step) + " (interrupted while writing?)");
  balance_.mass_of_id = st_.mass_of_id;
  balance_.present = st_.present;
  balance_.restore(st_.mb_inserted, st_.mb_removed, st_.mb_mass_inserted, st_.mb_mass_removed);
  balance_.check(*scene_.sim);  // the mass in the canal (restore() does not hold it)
  std::cout << "[drag_study] resumed at t = " << scene_.sim->time() << " s, step " << step
            << std::endl;
}

std::string DragStudy::run(bool resume) {
  fs::create_directories(out_ + "/vtk");
  setup_scene();
  auto& sim = *scene_.sim;
  std::cout << "[drag_study] preset " << prm_.preset << ": " << sim.particles().size()
            << " beads, canal " << prm_.scene.tank_length << " + " << prm_.scene.flow_length
            << " m x " << prm_.scene.width << " m at " << prm_.scene.slope_deg << " deg, obstacle "
            << (prm_.scene.obstacle ? prm_.scene.obstacle_shape : std::string("none"))
            << " h_o = " << prm_.scene.h_o << " m, l_o = " << prm_.scene.l_o << " m\n"
            << "[drag_study] dt = " << sim.params().dt << " s = " << prm_.scene.dt_fraction
            << " x critical " << scene_.dt_critical << " s (" << scene_.dt_reason << "); "
            << omp_get_max_threads() << " threads" << std::endl;
  if (resume) {
    load_checkpoint();
  } else {
    apps_ckpt::write_text(out_ + "/parameters.prm", prm_text_);
    sim.setup();
    balance_.init(sim);
    if (k_vtk_ > 0) write_snapshot();
  }
  start_ = last_progress_ = last_checkpoint_ = std::chrono::steady_clock::now();
  steps_at_start_ = sim.step_count();
  progress(true);
  while (st_.phase < 2) {
    sim.run(steps_to_next_event());
    const long s = sim.step_count();
    if (st_.phase == 0 && s % k_sample_ == 0) deposition_check();
    if (st_.phase == 1) {
      const long sf = s - st_.gate_step;
      if (sf % k_sample_ == 0) sample_load_and_thickness();
      if (sf % k_profile_ == 0) sample_profiles();
      if (flow_time_now() >= prm_.flow_time - 0.5 * sim.params().dt) st_.phase = 2;
    }
    if (k_vtk_ > 0 && s % k_vtk_ == 0) write_snapshot();
    progress(false);
    if (prm_.checkpoint_minutes > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count() >=
            60 * prm_.checkpoint_minutes)
      save_checkpoint();
  }
  progress(true);
  save_checkpoint();
  finish();
  return out_ + "/summary.json";
}

void DragStudy::finish() {
  const auto& sim = *scene_.sim;
  const auto& c = prm_.scene;
  const auto& g = scene_.geom;
  const double wall_total =
      st_.wall_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const auto& t = st_.t;
  const auto& F = st_.f_normal;
  drag::Summary sum;
  sum.set("preset", prm_.preset);
  if (t.size() < 3)
    throw dem::Error("the flow phase has " + std::to_string(t.size()) +
                     " load samples: raise Time/Flow time or lower Measurements/Sample interval");
  // --- load history and steady phase
  const auto avg = dem::moving_average(t, F, prm_.moving_average);
  drag::SteadyPhase steady;
  std::string steady_source = "obstacle load";
  try {
    drag::SteadyPhaseOptions opt;
    opt.smoothing_window = prm_.moving_average;
    opt.tolerance = prm_.steady_tolerance;
    steady = drag::detect_steady_phase(t, F, opt);
  } catch (const dem::Error& e) {
    steady.t0 = t.front() + 0.2 * (t.back() - t.front());
    steady.t1 = t.back() - 0.2 * (t.back() - t.front());
    steady.fallback = true;
    steady_source = std::string("central 3/5 of the flow (") + e.what() + ")";
  }
  const double t0 = steady.t0, t1 = steady.t1;
  const auto in_steady = [&](double tt) { return tt >= t0 && tt <= t1; };
  const auto Fs = dem::stats_over(t, F, t0, t1);
  const auto As = dem::stats_over(t, avg, t0, t1);
  const double scatter = dem::relative_scatter(t, F, avg, t0, t1);

  // --- thickness
  auto thick = [&](const std::vector<double>& h) {
    dem::RunningStats rs;
    for (std::size_t j = 0; j < h.size(); ++j)
      if (in_steady(t[j]) && std::isfinite(h[j])) rs.add(h[j]);
    return rs;
  };
  std::vector<drag::ThicknessRow> trows;
  for (std::size_t k = 0; k < paper_w_.size(); ++k) {
    const auto rs = thick(st_.h_paper[k]);
    trows.push_back({paper_w_[k].ds_over_lo, paper_w_[k].ds, rs.n ? rs.mean : kNaN,
                     rs.n ? rs.stddev() : kNaN});
  }

  // --- time-averaged profiles over the steady phase
  const std::size_t np = paper_w_.size(), nf = fine_w_.size();
  std::vector<dem::ProfileAverage> wall(np), centre(np), basal(np), fine_v(nf);
  std::vector<dem::SliceProfileAverage> phi(np), fine_phi(nf);
  std::size_t n_prof = 0;
  for (const auto& s : st_.profiles) {
    if (!in_steady(s.t)) continue;
    ++n_prof;
    for (std::size_t k = 0; k < np; ++k) {
      wall[k].add(s.wall[2 * k]);
      wall[k].add(s.wall[2 * k + 1]);
      centre[k].add(s.centre[k]);
      basal[k].add(s.basal[k]);
      phi[k].add(s.phi[k]);
    }
    for (std::size_t k = 0; k < nf; ++k) fine_v[k].add(s.fine_v[k]), fine_phi[k].add(s.fine_phi[k]);
  }

  // --- influence zone from the centre-line velocity at the fine windows
  std::vector<double> dist, ucl, hcl, hcl_std;
  for (std::size_t k = 0; k < nf; ++k) {
    const auto rs = thick(st_.h_fine[k]);
    hcl.push_back(rs.n ? rs.mean : kNaN);
    hcl_std.push_back(rs.n ? rs.stddev() : kNaN);
    ucl.push_back(n_prof ? bulk_ux(fine_v[k].mean()) : kNaN);
    dist.push_back(fine_w_[k].ds);
  }
  std::vector<double> dd, uu;
  for (std::size_t k = 0; k < nf; ++k)
    if (std::isfinite(ucl[k])) dd.push_back(dist[k]), uu.push_back(ucl[k]);
  std::optional<double> dc;
  std::string dc_note = "detected";
  try {
    drag::InfluenceZoneOptions io;
    io.drop = prm_.influence_drop;
    dc = drag::detect_influence_zone(dd, uu, io);
    if (!dc) dc_note = "not detected (no slowing or no plateau): the paper's 3.75 l_o is used";
  } catch (const dem::Error& e) {
    dc_note = std::string("not detected (") + e.what() + "): the paper's 3.75 l_o is used";
  }
  const double Dc = dc ? *dc : 3.75 * c.l_o;
  std::size_t kdc = 0;
  for (std::size_t k = 1; k < nf; ++k)
    if (std::abs(dist[k] - Dc) < std::abs(dist[kdc] - Dc)) kdc = k;

  // --- eq. (8) and eq. (2) at D_c
  double h_top = hcl[kdc], h_ref = kNaN, ux = kNaN, uf = kNaN, phim = kNaN, Cd = kNaN, Fr = kNaN;
  std::string cd_note = "ok";
  try {
    if (!n_prof) throw dem::Error("no profile sample in the steady phase");
    if (!std::isfinite(h_top)) throw dem::Error("no grain in contact in the window at D_c");
    h_ref = drag::reference_height(h_top, c.h_o);
    const auto vp = fine_v[kdc].mean();
    const auto sp = fine_phi[kdc].mean();
    ux = dem::height_average(vp, h_ref).x();
    uf = dem::height_average(vp, h_top).x();
    phim = dem::height_average(sp, std::min(h_ref, double(sp.size() - 1) * sp.dy));
    Cd = drag::drag_coefficient(Fs.mean, c.density, phim, ux, c.l_o, h_ref);
    Fr = drag::froude_number(uf, h_top, 9.81, c.slope_deg);
  } catch (const dem::Error& e) {
    cd_note = e.what();
  }

  // --- files
  const std::string o = out_ + "/";
  atomic_write(o + "force_history.csv",
               [&](const std::string& p) { drag::write_force_history_csv(p, t, F, avg); });
  atomic_write(o + "obstacle_force.csv", [&](const std::string& p) {
    std::vector<double> fx, fy, fz, nc;
    for (std::size_t j = 0; j < t.size(); ++j)
      fx.push_back(st_.f_total[j].x()), fy.push_back(st_.f_total[j].y()),
          fz.push_back(st_.f_total[j].z()), nc.push_back(st_.n_contacts[j]);
    drag::write_columns_csv(p, {"t_s", "Fn_x_N", "F_x_N", "F_y_N", "F_z_N", "contacts"},
                            {t, F, fx, fy, fz, nc});
  });
  atomic_write(o + "thickness.csv", [&](const std::string& p) { drag::write_thickness_csv(p, trows); });
  atomic_write(o + "thickness_history.csv", [&](const std::string& p) {
    std::vector<double> r;
    for (const auto& w : paper_w_) r.push_back(w.ds_over_lo);
    drag::write_thickness_history_csv(p, t, r, st_.h_paper);
  });
  atomic_write(o + "centreline.csv", [&](const std::string& p) {
    std::vector<double> r;
    for (const auto& w : fine_w_) r.push_back(w.ds_over_lo);
    drag::write_columns_csv(p, {"ds_over_lo", "ds_m", "ux_bulk_m_s", "h_top_m", "h_top_std_m"},
                            {r, dist, ucl, hcl, hcl_std});
  });
  std::vector<drag::VelocityProfileRecord> vrec, brec;
  std::vector<drag::SolidFractionRecord> srec;
  if (n_prof) {
    for (std::size_t k = 0; k < np; ++k) {
      const double r = paper_w_[k].ds_over_lo;
      vrec.push_back({"wall", r, wall[k].mean(), wall[k].stddev()});
      vrec.push_back({"centre", r, centre[k].mean(), centre[k].stddev()});
      brec.push_back({"basal", r, basal[k].mean(), basal[k].stddev()});
      srec.push_back({r, phi[k].mean(), phi[k].stddev()});
    }
    const double rdc = fine_w_[kdc].ds_over_lo;
    bool dup = false;
    for (const auto& w : paper_w_) dup = dup || std::abs(w.ds_over_lo - rdc) < 1e-9;
    if (!dup) {
      vrec.push_back({"centre", rdc, fine_v[kdc].mean(), fine_v[kdc].stddev()});
      srec.push_back({rdc, fine_phi[kdc].mean(), fine_phi[kdc].stddev()});
    }
    atomic_write(o + "velocity_profiles.csv",
                 [&](const std::string& p) { drag::write_velocity_profiles_csv(p, vrec); });
    atomic_write(o + "basal_profiles.csv",
                 [&](const std::string& p) { drag::write_basal_profiles_csv(p, c.l_o, brec); });
    atomic_write(o + "solid_fraction.csv",
                 [&](const std::string& p) { drag::write_solid_fraction_csv(p, srec); });
  }
  // steady-phase mean tractions on the obstacle's faces
  std::array<FaceTraction, 6> tmean{}, tlast{};
  if (g.wall_obstacle >= 0) {
    std::size_t ns = 0;
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (!in_steady(t[j])) continue;
      ++ns;
      for (int f = 0; f < 6; ++f) {
        const double* q = &st_.tractions[(j * 6 + f) * 4];
        tmean[f].pressure += q[0];
        tmean[f].shear += Vec3(q[1], q[2], q[3]);
      }
    }
    for (auto& f : tmean) f.pressure /= double(std::max<std::size_t>(ns, 1)), f.shear /= double(std::max<std::size_t>(ns, 1));
    tlast = face_tractions(box_, sim.walls().walls[g.wall_obstacle].contacts);
    write_obstacle_vtp(o + "obstacle_steady_mean.vtp", box_, tlast, tmean);
    atomic_write(o + "obstacle_faces.csv", [&](const std::string& p) {
      const auto faces = box_faces(box_);
      std::vector<std::vector<double>> col(9);
      for (int f = 0; f < 6; ++f) {
        const double v[9] = {double(f), faces[f].normal.x(), faces[f].normal.y(), faces[f].normal.z(),
                             faces[f].area, tmean[f].pressure, tmean[f].shear.x(),
                             tmean[f].shear.y(), tmean[f].shear.z()};
        for (int q = 0; q < 9; ++q) col[q].push_back(v[q]);
      }
      drag::write_columns_csv(p, {"face", "nx", "ny", "nz", "area_m2", "pressure_Pa",
                                  "shear_x_Pa", "shear_y_Pa", "shear_z_Pa"}, col);
    });
  }

  const double steps = double(sim.step_count());
  sum.set("steady_force_N", Fs.mean);
  sum.set("steady_force_std_N", As.stddev);
  sum.set("steady_force_raw_std_N", Fs.stddev);
  sum.set("F_steady_N", Fs.mean);
  sum.set("force_scatter", scatter);
  sum.set("steady_t0_s", t0);
  sum.set("steady_t1_s", t1);
  sum.set("steady_fallback", steady.fallback ? 1 : 0);
  sum.set("steady_source", steady_source);
  sum.set("moving_average_window_s", prm_.moving_average);
  sum.set("h_top_m", h_top);
  sum.set("h_ref_m", h_ref);
  sum.set("U_mean_m_s", ux);
  sum.set("ux_mean_m_s", ux);
  sum.set("U_flow_m_s", uf);
  sum.set("phi_mean", phim);
  sum.set("D_c_m", Dc);
  sum.set("D_c_over_lo", Dc / c.l_o);
  sum.set("D_c_detected", dc ? 1 : 0);
  sum.set("D_c_note", dc_note);
  sum.set("D_c_window_over_lo", fine_w_[kdc].ds_over_lo);
  sum.set("Cd", Cd);
  sum.set("Cd_note", cd_note);
  sum.set("Fr", Fr);
  sum.set("Fr_gravity", "g cos(slope), with U_flow_m_s (depth average over h_top) and h_top");
  sum.set("Cd_thibert_at_Fr", std::isfinite(Fr) && Fr > 0 ? drag::thibert_drag_coefficient(Fr) : kNaN);
  sum.set("pressure_coefficient_alpha",
          std::isfinite(Cd) ? drag::pressure_coefficient(Fs.mean, c.density * phim, ux, h_ref, c.l_o)
                            : kNaN);
  for (const auto& r : trows)
    sum.set("h_top_ds" + num(r.ds_over_lo) + "_m", r.h_top);
  sum.set("n_particles", double(balance_.inserted()));
  sum.set("n_in_canal_end", double(sim.particles().size()));
  sum.set("n_removed", double(sim.removed_count()));
  sum.set("mass_inserted_kg", balance_.mass_inserted());
  sum.set("mass_in_canal_kg", balance_.mass_in_canal());
  sum.set("mass_removed_kg", balance_.mass_removed());
  sum.set("mass_balance_error_kg",
          balance_.mass_in_canal() + balance_.mass_removed() - balance_.mass_inserted());
  sum.set("simulated_time_s", sim.time());
  sum.set("gate_time_s", st_.gate_time);
  sum.set("flow_time_s", t.back());
  sum.set("wall_time_s", wall_total);
  sum.set("steps", steps);
  sum.set("dt_s", sim.params().dt);
  sum.set("dt_critical_s", scene_.dt_critical);
  sum.set("threads", omp_get_max_threads());
  // the lists' cost (docs/performance.md: fewer builds against longer lists, "Verlet skin")
  const double steps_per_build = sim.list_builds() > 0 ? steps / double(sim.list_builds()) : kNaN;
  sum.set("list_builds", double(sim.list_builds()));
  sum.set("steps_per_list_build", steps_per_build);
  sum.set("skin_m", sim.skin());
  sum.set("l_o_m", c.l_o);
  sum.set("h_o_m", c.h_o);
  sum.set("obstacle_shape", c.obstacle_shape);
  sum.set("canal_width_m", c.width);
  sum.set("slope_deg", c.slope_deg);
  sum.set("rho_glass_kg_m3", c.density);
  sum.set("profile_samples_steady", double(n_prof));
  atomic_write(o + "summary.json", [&](const std::string& p) { drag::write_summary_json(p, sum); });

  std::cout << "[drag_study] steady phase [" << num(t0) << ", " << num(t1) << "] s after the gate ("
            << steady_source << (steady.fallback ? ", fallback 3/5" : "") << ")\n"
            << "[drag_study] F = " << num(Fs.mean) << " N (moving-average std " << num(As.stddev)
            << " N, raw scatter " << num(100 * scatter, 3) << " %), h_top(D_c) = " << num(h_top)
            << " m, <U_x> = " << num(ux) << " m/s, <Phi> = " << num(phim) << ", D_c = "
            << num(Dc / c.l_o) << " l_o (" << dc_note << "), Cd = " << num(Cd) << ", Fr = "
            << num(Fr) << (cd_note == "ok" ? "" : " (" + cd_note + ")") << "\n"
            << "[drag_study] " << std::lround(steps) << " steps, wall time " << hms(wall_total)
            << "; mass balance: " << sim.particles().size() << " in canal + "
            << sim.removed_count() << " removed = " << balance_.inserted() << " inserted"
            << "\n[drag_study] neighbour lists: " << sim.list_builds() << " builds, one every "
            << num(steps_per_build, 3)
            << " steps (skin " << num(sim.skin()) << " m)" << std::endl;

  if (prm_.plots) {
    const std::string script = DRAG_STUDY_PLOT_SCRIPT;
    if (script.empty() || !fs::exists(script)) {
      std::cout << "[drag_study] plot script not found ('" << script << "'): no PNG" << std::endl;
    } else {
      const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out_ + "'";
      if (std::system(cmd.c_str()) != 0)
        std::cout << "[drag_study] warning: '" << cmd << "' failed; the CSV files are complete"
                  << std::endl;
    }
  }
}

}  // namespace drag_study
