#include "checkpoint_file.h"
#include "prm_compare.h"
#include "response_run.h"

#include <deal.II/base/multithread_info.h>
#include <omp.h>
#include <structure/elastic_obstacle.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <regex>
#include <sstream>

#include "coupling/balances.h"
#include "paper_rules.h"
#include "response_analysis.h"
#include "vtk_output.h"
#include "text_format.h"

#ifndef STRUCTURAL_RESPONSE_PLOT_SCRIPT
#define STRUCTURAL_RESPONSE_PLOT_SCRIPT ""
#endif

namespace structural_response {

namespace fs = std::filesystem;
using dem::Vec3;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using apps_text::hms;
using apps_text::num;

Vec3 vec(const dealii::Tensor<1, 3>& t) { return {t[0], t[1], t[2]}; }

// x component of the normal parts of the contact forces (drag_study's load-cell measure): each
// normal from the contact point to the bead's centre.
double normal_force_x(const dem::Simulation& sim, const dem::Wall& w) {
  if (w.contacts.empty()) return 0;
  const auto& P = sim.particles();
  std::vector<long> index_of(sim.inserted_count(), -1);
  for (std::size_t i = 0; i < P.size(); ++i) index_of[P.id[i]] = long(i);
  Vec3 fn = Vec3::Zero();
  for (const auto& c : w.contacts) {
    const long i = index_of[c.particle];
    if (i < 0) continue;
    Vec3 n = P.x[std::size_t(i)] - c.point;
    const double len = n.norm();
    n = len > 0 ? Vec3(n / len) : Vec3(-Vec3::UnitX());
    fn += c.force.dot(n) * n;
  }
  return fn.x();
}

struct Samples {
  std::vector<double> t, fx, fy, fz, fn, contacts, rx, ry, rz, ux, uy, uz, vm, h_top;
  std::vector<double> profile_t;
  std::vector<dem::BinnedProfile> velocity;
  std::vector<dem::SliceProfile> phi;
};

// Everything a case accumulates besides what the engine, the plate, the coupler and the load bins
// hold (they save their own state): the contents of <case>/checkpoint/case.ckpt.
struct CaseState {
  int phase = 0;                ///< 0 deposition, 1 flow
  long gate_step = -1;          ///< step at which the gate opened
  double gate_time = 0;         ///< s
  double coupling_time = kNaN;  ///< s after the gate when the coupling started
  double potential_scale = 0;   ///< sum m |g| d_mean of the beads at the start (deposition rule)
  Samples S;
  Vec3 impulse = Vec3::Zero();  ///< sum of F dt over the flow's DEM steps (N s)
  double peak_force = 0, peak_force_t = kNaN;
  double max_defl = 0, max_defl_x = 0, max_defl_t = kNaN, max_reaction = 0, max_gap = 0;
  structure::StressPeak peak_vm;
  double peak_vm_t = kNaN;
  std::vector<std::pair<double, std::string>> vtk_particles;
  std::vector<std::pair<double, std::string>> vtk_surface;  ///< contact tractions on the plate
  std::vector<Vec3> surface_J;   ///< per interface triangle: impulse since the last snapshot (N s)
  double surface_T = 0;          ///< time those impulses cover (s)
  long next_vtk = 0, next_sample = 0, next_profile = 0;  ///< steps of the next events
  double wall_seconds = 0;      ///< wall time of the previous sessions (s)
  // canal::MassBalance's checkpoint fields (as drag_study saves them)
  std::vector<double> mass_of_id;
  std::vector<char> present;
  std::size_t mb_inserted = 0, mb_removed = 0;
  double mb_mass_inserted = 0, mb_mass_removed = 0;
  double mass_in_canal = 0;     ///< at the last MassBalance::check (restore() does not take it)
};

// The case state in the dem/binary_io.h format, one function for both directions: IO is
// dem::io::Writer (St = const CaseState) or dem::io::Reader. wall_seconds is in the header.
template <class IO, class St>
void state_io(IO& io, St& st) {
  io.pod(st.phase), io.pod(st.gate_step), io.pod(st.gate_time), io.pod(st.coupling_time);
  io.pod(st.potential_scale);
  auto& S = st.S;
  for (auto* v : {&S.t, &S.fx, &S.fy, &S.fz, &S.fn, &S.contacts, &S.rx, &S.ry, &S.rz, &S.ux,
                  &S.uy, &S.uz, &S.vm, &S.h_top, &S.profile_t})
    io.vec(*v);
  io.list(S.velocity, [&](auto& p) {
    io.pod(p.origin), io.pod(p.width), io.vec(p.mean), io.vec(p.count);
  });
  io.list(S.phi, [&](auto& p) { io.pod(p.dy), io.vec(p.phi); });
  io.pod(st.impulse), io.pod(st.peak_force), io.pod(st.peak_force_t);
  io.pod(st.max_defl), io.pod(st.max_defl_x), io.pod(st.max_defl_t), io.pod(st.max_reaction);
  io.pod(st.max_gap);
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

constexpr char kCaseMagic[8] = {'S', 'R', 'C', 'A', 'S', 'E', '0', '1'};

using apps_ckpt::atomic_write;

// The case's checkpoint in `dir`: engine.ckpt (dem), structure.ckpt (the plate, when there is
// one), case.ckpt (magic, parameter text, OpenMP and deal.II thread counts, step, plate time,
// coupler flag, wall seconds, coupler state, load bins, case state), each through a temporary
// file, case.ckpt last: its step and plate time tell load_case whether the other two belong to it.
void save_case(const std::string& dir, const std::string& prm_text, const dem::Simulation& sim,
               const structure::ElasticObstacle* plate, const coupling::CoupledSolver* coupler,
               const LoadBins& bins, const CaseState& st, double wall_total) {
  fs::create_directories(dir);
  sim.save_checkpoint(dir + "/engine.ckpt");
  if (plate)
    atomic_write(dir + "/structure.ckpt", [&](const std::string& tmp) {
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
    w.pod(wall_total);
    if (coupler) coupler->save_state(w);
    bins.save_state(w);
    state_io(w, st);
    out.close();
    if (!out) throw dem::Error("writing case checkpoint '" + tmp + "' failed (disk full?)");
  });
}

// Continues a case from its checkpoint in `dir`, in the resume order of coupled_solver.h: the
// header of case.ckpt (the parameter text must match), make_coupler() when the coupler existed
// (it adds the mesh wall, so the engine's wall count matches), then the engine, the plate, the
// coupler, the load bins and the case state. The scene is built and the plate set up by the caller.
void load_case(const std::string& dir, const std::string& prm_text, const std::string& tag,
               dem::Simulation& sim, structure::ElasticObstacle* plate,
               const std::function<coupling::CoupledSolver&()>& make_coupler, LoadBins& bins,
               CaseState& st) {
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
  std::uint8_t has_coupler = 0;
  r.pod(threads), r.pod(fe_threads), r.pod(step), r.pod(plate_time), r.pod(has_coupler);
  r.pod(st.wall_seconds);
  if (has_coupler > 1 || (has_coupler && !plate)) r.corrupt();
  const int fe_now = int(dealii::MultithreadInfo::n_threads());
  if (threads != omp_get_max_threads() || fe_threads != fe_now)
    std::cout << tag << "warning: the checkpoint was written with " << threads << " threads ("
              << fe_threads << " deal.II threads), this run has " << omp_get_max_threads() << " ("
              << fe_now << "): the continuation is valid but not bitwise identical" << std::endl;
  coupling::CoupledSolver* coupler = has_coupler ? &make_coupler() : nullptr;
  sim.load_checkpoint(dir + "/engine.ckpt");
  if (sim.step_count() != step)
    throw dem::Error("--resume: engine checkpoint at step " + std::to_string(sim.step_count()) +
                     " but case checkpoint '" + path + "' at step " + std::to_string(step) +
                     " (interrupted while writing?)");
  if (plate) {
    const std::string sp = dir + "/structure.ckpt";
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

}  // namespace

double read_summary_number(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  if (!in) throw dem::Error("cannot read summary '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::regex re("\"" + key + "\"\\s*:\\s*([-+0-9.eE]+|null)");
  std::smatch m;
  const std::string text = ss.str();
  if (!std::regex_search(text, m, re))
    throw dem::Error("summary '" + path + "' has no number '" + key + "'");
  return m[1] == "null" ? kNaN : std::stod(m[1]);
}

CaseResult run_case(const ResponseParams& p0, const std::string& out, bool elastic,
                    const std::string& prm_text, bool resume) {
  const auto wall_start = std::chrono::steady_clock::now();
  ResponseParams p = p0;
  p.scene.obstacle = !elastic;  // the elastic plate's wall is the coupling's mesh
  const std::string tag = elastic ? "[structural_response] " : "[structural_response rigid] ";
  const std::string ckpt_dir = out + "/checkpoint";
  fs::create_directories(out + "/vtk");
  if (!resume) apps_ckpt::write_text(out + "/parameters.prm", prm_text);
  canal::CanalScene scene = canal::build_canal(p.scene);
  dem::Simulation& sim = *scene.sim;
  const auto& c = p.scene;
  const auto& g = scene.geom;
  const double dt = sim.params().dt;
  const double d_mean = 2 * c.radius;

  // --- the structure and the sub-cycling
  structure::Parameters sp = p.structure;
  sp.output_folder = out + "/structure";
  std::unique_ptr<structure::ElasticObstacle> plate;
  const double bead_mass = c.density * 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
  const double T_c =
      coupling::series_contact(c.grain_obstacle.kn1, c.grain_obstacle.en, bead_mass,
                               std::numeric_limits<double>::infinity()).duration;
  int n = 1;
  if (elastic) {
    plate = std::make_unique<structure::ElasticObstacle>(sp);
    plate->setup();
    n = p.substeps > 0 ? p.substeps : coupling::choose_substeps(dt, T_c, p.f_max);
  }
  const double H = n * dt;
  std::unique_ptr<coupling::CoupledSolver> coupler;
  LoadBins bins(p.load_bin);

  // --- schedules (multiples of n, so coupled intervals hit them)
  const long k_sample = std::max(1L, std::lround(p.sample_interval / H)) * n;
  const long k_profile = std::max(1L, std::lround(p.profile_interval / double(k_sample) / dt)) * k_sample;
  const long k_vtk = p.vtk_interval > 0 && elastic ? std::max(1L, std::lround(p.vtk_interval / H)) * n : 0;
  const double side = p.window_grains * d_mean;
  const dem::Window window =
      drag::window_at(p.window_ds_over_lo * c.l_o, c.l_o, g.face_x, g.z_centre, side).window;
  const double dy = p.profile_dy_grains * d_mean;
  const std::size_t nb = std::size_t(std::ceil(p.profile_height / dy));
  const double dyp = p.phi_dy_grains * d_mean;
  const std::size_t nl = std::size_t(std::floor(p.profile_height / dyp)) + 1;

  std::cout << tag << "preset " << p.preset << ": " << sim.particles().size() << " beads, canal "
            << c.tank_length << " + " << c.flow_length << " m; dt = " << dt << " s ("
            << scene.dt_reason << "); " << omp_get_max_threads() << " threads\n";
  if (elastic)
    std::cout << tag << "plate " << c.l_o << " x " << c.h_o << " m x " << c.thickness
              << " m (width x height x thickness), E = " << sp.material.youngs_modulus
              << " Pa, nu = " << sp.material.poisson_ratio << ", rho = " << sp.material.density
              << " (" << p.material_name << "), damping b = " << sp.rayleigh_stiffness
              << " s (zeta_1 = " << p.damping_ratio << "), Q" << sp.fe_degree << ", " << plate->n_cells()
              << " cells, " << plate->n_dofs() << " DoFs; n = " << n << " (H = " << H
              << " s, T_c = " << num(T_c) << " s), wall motion "
              << coupling::wall_motion_name(p.motion) << "\n";
  std::cout << std::flush;

  // --- state of the run (saved in the checkpoint with the engine's, the plate's, the coupler's)
  CaseState st;
  auto wall_total = [&] {  // s, all sessions
    return st.wall_seconds +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  canal::MassBalance mass;
  auto flow_t = [&] { return st.phase >= 1 ? double(sim.step_count() - st.gate_step) * dt : 0.0; };
  const dem::Wall* obstacle_wall = nullptr;
  auto refresh_wall = [&] {
    const int w = elastic ? (coupler ? coupler->wall_index() : -1) : g.wall_obstacle;
    obstacle_wall = w >= 0 ? &sim.walls().walls[std::size_t(w)] : nullptr;
  };

  // every DEM step of the flow: impulse and peak of the grains' force on the obstacle
  auto on_step = [&](const dem::Wall& w) {
    st.impulse += w.force * dt;
    if (w.force.x() > st.peak_force) st.peak_force = w.force.x(), st.peak_force_t = flow_t();
  };

  // the coupler: its mesh wall, the step observer, the obstacle wall's pointer
  auto make_coupler = [&]() -> coupling::CoupledSolver& {
    coupling::CouplingParams cp;
    cp.substeps = n;
    cp.motion = p.motion;
    cp.wall_material = 2;
    coupler = std::make_unique<coupling::CoupledSolver>(sim, *plate, cp);
    coupler->set_step_observer([&](const dem::Simulation&, const dem::Wall& w) { on_step(w); });
    refresh_wall();
    return *coupler;
  };

  auto last_checkpoint = std::chrono::steady_clock::now();
  auto save_checkpoint = [&] {
    st.mass_of_id = mass.mass_of_id;
    st.present = mass.present;
    st.mb_inserted = mass.inserted(), st.mb_removed = mass.removed();
    st.mb_mass_inserted = mass.mass_inserted(), st.mb_mass_removed = mass.mass_removed();
    save_case(ckpt_dir, prm_text, sim, plate.get(), coupler.get(), bins, st, wall_total());
    last_checkpoint = std::chrono::steady_clock::now();
  };

  if (resume) {
    load_case(ckpt_dir, prm_text, tag, sim, plate.get(), make_coupler, bins, st);
    mass.mass_of_id = st.mass_of_id;
    mass.present = st.present;
    mass.restore(st.mb_inserted, st.mb_removed, st.mb_mass_inserted, st.mb_mass_removed);
    std::cout << tag << "resumed from " << ckpt_dir << " at t = " << sim.time() << " s, step "
              << sim.step_count() << (coupler ? " (coupled)" : "") << std::endl;
  } else {
    sim.setup();
    mass.init(sim);
    for (double m : sim.particles().m) st.potential_scale += m;
    st.potential_scale *= g.gravity.norm() * d_mean;
    st.next_vtk = k_vtk;
  }
  refresh_wall();
  if (!elastic) sim.walls().walls[std::size_t(g.wall_obstacle)].record_contacts = true;

  auto snapshot = [&] {
    sim.update_contact_counts();
    const int k = int(st.vtk_particles.size());
    char name[64];
    std::snprintf(name, sizeof name, "vtk/particles_%05d.vtp", k);
    apps_vtk::write_particles_vtp(out + "/" + name, sim.particles());
    st.vtk_particles.emplace_back(sim.time(), name);
    apps_vtk::write_pvd(out + "/particles.pvd", st.vtk_particles);
    if (plate) plate->output_results(unsigned(k), sim.time());  // same times: structure/obstacle.pvd
    if (coupler) {  // contact tractions on the plate's (deformed) surface, same times
      const auto& mesh = sim.walls().meshes[std::size_t(obstacle_wall->index)];
      const auto& tris = coupler->surface().triangles;
      apps_vtk::SurfaceTractions tr;
      const std::size_t nt = tris.size();
      tr.pressure.assign(nt, 0), tr.pressure_mean.assign(nt, 0);
      tr.shear.assign(nt, Vec3::Zero()), tr.shear_mean.assign(nt, Vec3::Zero());
      tr.normal.assign(nt, Vec3::Zero());
      std::vector<Vec3> J_now(nt, Vec3::Zero());
      coupler->last_impulse().add_by_triangle(J_now);
      st.surface_J.resize(nt, Vec3::Zero());
      for (std::size_t k = 0; k < nt; ++k) {
        const Vec3 a = mesh.vertices[std::size_t(tris[k][0])], b = mesh.vertices[std::size_t(tris[k][1])],
                   c2 = mesh.vertices[std::size_t(tris[k][2])];
        const Vec3 cr = (b - a).cross(c2 - a);
        const double area = 0.5 * cr.norm();
        const Vec3 nrm = cr / cr.norm();
        tr.normal[k] = nrm;
        // the grains' force on the wall points into it: pressure = -F.n / A
        auto split = [&](const Vec3& F, double& pr, Vec3& sh) {
          pr = -F.dot(nrm) / area;
          sh = (F - F.dot(nrm) * nrm) / area;
        };
        split(J_now[k] / H, tr.pressure[k], tr.shear[k]);
        if (st.surface_T > 0) split(st.surface_J[k] / st.surface_T, tr.pressure_mean[k], tr.shear_mean[k]);
      }
      char sname[64];
      std::snprintf(sname, sizeof sname, "vtk/surface_%05d.vtp", k);
      apps_vtk::write_surface_vtp(out + "/" + sname, mesh.vertices, tris, tr);
      st.vtk_surface.emplace_back(sim.time(), sname);
      apps_vtk::write_pvd(out + "/surface_tractions.pvd", st.vtk_surface);
      std::fill(st.surface_J.begin(), st.surface_J.end(), Vec3::Zero());
      st.surface_T = 0;
    }
  };

  auto sample = [&] {
    sim.update_contact_counts();
    mass.check(sim);
    st.mass_in_canal = mass.mass_in_canal();
    Samples& S = st.S;
    S.t.push_back(flow_t());
    const Vec3 f = obstacle_wall ? obstacle_wall->force : Vec3::Zero();
    S.fx.push_back(f.x()), S.fy.push_back(f.y()), S.fz.push_back(f.z());
    S.fn.push_back(obstacle_wall ? normal_force_x(sim, *obstacle_wall) : 0.0);
    S.contacts.push_back(obstacle_wall ? obstacle_wall->n_contacts : 0);
    Vec3 R = Vec3::Zero(), u = Vec3::Zero();
    double vm = 0;
    if (plate) {
      R = vec(plate->clamp_reaction()), u = vec(plate->tip_displacement());
      const auto pk = plate->peak_von_mises();
      vm = pk.von_mises;
      if (vm > st.peak_vm.von_mises) st.peak_vm = pk, st.peak_vm_t = flow_t();
    }
    S.rx.push_back(R.x()), S.ry.push_back(R.y()), S.rz.push_back(R.z());
    S.ux.push_back(u.x()), S.uy.push_back(u.y()), S.uz.push_back(u.z());
    S.vm.push_back(vm);
    const auto h = dem::highest_grain_in_contact(sim.particles(), window);
    S.h_top.push_back(h ? *h : kNaN);
  };

  auto last_progress = std::chrono::steady_clock::now();
  const long steps_at_start = sim.step_count();
  auto progress = [&](bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && std::chrono::duration<double>(now - last_progress).count() < p.progress_seconds)
      return;
    last_progress = now;
    const double wall = std::chrono::duration<double>(now - wall_start).count();
    const double rate = wall > 0 ? double(sim.step_count() - steps_at_start) / wall : 0;
    const double remaining = st.phase == 0
        ? std::max(0.0, p.deposition_max_time - sim.time()) + p.flow_time
        : std::max(0.0, p.flow_time - flow_t());
    std::cout << tag << "t = " << std::fixed << std::setprecision(4) << sim.time() << " s  "
              << (st.phase == 0 ? std::string("deposition") : "flow t_gate+" + num(flow_t(), 3) + " s")
              << std::defaultfloat << (coupler ? "  coupled" : "") << "  in canal "
              << sim.particles().size() << "  F_x " << num(obstacle_wall ? obstacle_wall->force.x() : 0.0)
              << " N";
    if (plate) std::cout << "  tip u_x " << num(plate->tip_displacement()[0]) << " m";
    std::cout << "  " << std::lround(rate) << " steps/s  ETA " << (st.phase == 0 ? "<= " : "")
              << hms(rate > 0 ? remaining / dt / rate : kNaN) << std::endl;
  };

  if (!resume && k_vtk > 0) snapshot();
  progress(true);
  while (true) {
    if (st.phase == 1 && flow_t() >= p.flow_time - 0.5 * dt) break;
    if (coupler) {
      const coupling::IntervalResult r = coupler->advance();
      bins.add(coupler->last_impulse(), H, flow_t());
      // for the surface traction series (mean since the last snapshot)
      coupler->last_impulse().add_by_triangle(st.surface_J);
      st.surface_T += H;
      const Vec3 u = vec(plate->tip_displacement());
      if (u.norm() > st.max_defl) st.max_defl = u.norm(), st.max_defl_t = flow_t();
      st.max_defl_x = std::max(st.max_defl_x, std::abs(u.x()));
      st.max_reaction = std::max(st.max_reaction, vec(plate->clamp_reaction()).norm());
      st.max_gap = std::max(st.max_gap, r.interface_gap);
    } else if (st.phase == 0) {
      // deposition: nothing looks at the grains between the checks below, so one run() to the
      // next of them (its fused kicks, bitwise the same as step by step)
      const long now = sim.step_count();
      long k = k_sample - now % k_sample;
      if (k_vtk > 0) k = std::min(k, std::max(1L, st.next_vtk - now));
      if (p.stop_at_step > 0) k = std::min(k, std::max(1L, p.stop_at_step - now));
      sim.run(k);
    } else {
      sim.step();
      if (obstacle_wall) on_step(*obstacle_wall);
    }
    const long s = sim.step_count();
    if (st.phase == 0) {
      if (s % k_sample == 0) {
        double ke = 0;
        const auto& P = sim.particles();
        for (std::size_t i = 0; i < P.size(); ++i) ke += 0.5 * P.m[i] * P.v[i].squaredNorm();
        const bool settled = sim.time() >= p.deposition_min_time &&
                             ke < p.deposition_ke_ratio * st.potential_scale;
        if (settled || sim.time() >= p.deposition_max_time) {
          std::cout << tag << "deposition over at t = " << num(sim.time()) << " s (KE " << num(ke)
                    << " J = " << num(ke / st.potential_scale) << " x the potential scale"
                    << (settled ? "" : "; maximum time reached") << "); the gate opens"
                    << std::endl;
          sim.walls().walls[std::size_t(g.wall_gate)].remove_at = sim.time();
          st.phase = 1, st.gate_step = s, st.gate_time = sim.time();
          st.next_sample = s + k_sample, st.next_profile = s + k_profile;
        }
      }
    } else {
      if (elastic && !coupler && (s - st.gate_step) % k_sample == 0) {
        const auto& P = sim.particles();
        bool near = false;
        for (std::size_t i = 0; i < P.size() && !near; ++i)
          near = P.x[i].x() > g.face_x - p.start_distance;
        if (near) {
          make_coupler();
          st.coupling_time = flow_t();
          std::cout << tag << "coupling on at t_gate+" << num(st.coupling_time)
                    << " s (a bead within " << p.start_distance << " m of the plate)" << std::endl;
        }
      }
      while (s >= st.next_sample) sample(), st.next_sample += k_sample;
      if (s >= st.next_profile) {
        const auto& P = sim.particles();
        st.S.profile_t.push_back(flow_t());
        st.S.velocity.push_back(dem::velocity_profile(P, window, dy, nb));
        st.S.phi.push_back(dem::solid_fraction_profile(P, window, dyp, nl));
        while (s >= st.next_profile) st.next_profile += k_profile;
      }
    }
    if (k_vtk > 0 && s >= st.next_vtk) {
      snapshot();
      while (s >= st.next_vtk) st.next_vtk += k_vtk;
    }
    progress(false);
    if (p.checkpoint_minutes > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >=
            60 * p.checkpoint_minutes)
      save_checkpoint();
    if (p.stop_at_step > 0 && s >= p.stop_at_step) {  // test hook: an interruption
      save_checkpoint();
      std::cout << tag << "stopped at step " << s << " (stop_at_step); checkpoint in " << ckpt_dir
                << std::endl;
      CaseResult stopped;
      stopped.stopped = true;
      return stopped;
    }
  }
  progress(true);
  save_checkpoint();  // a finished case resumes straight into this reduction

  // --- reduction
  CaseResult res;
  drag::Summary& sum = res.summary;
  const Samples& S = st.S;
  const auto& t = S.t;
  if (t.size() < 3)
    throw dem::Error("the flow phase has " + std::to_string(t.size()) +
                     " samples: raise Time/Flow time or lower Measurements/Sample interval");
  const auto avg = dem::moving_average(t, S.fx, p.moving_average);
  drag::SteadyPhase steady;
  std::string steady_source = "contact force";
  try {
    drag::SteadyPhaseOptions opt;
    opt.smoothing_window = p.moving_average;
    opt.tolerance = p.steady_tolerance;
    steady = drag::detect_steady_phase(t, S.fx, opt);
  } catch (const dem::Error& e) {
    steady.t0 = t.front() + 0.2 * (t.back() - t.front());
    steady.t1 = t.back() - 0.2 * (t.back() - t.front());
    steady.fallback = true;
    steady_source = std::string("central 3/5 of the flow (") + e.what() + ")";
  }
  const double t0 = steady.t0, t1 = steady.t1;
  const auto Fs = dem::stats_over(t, S.fx, t0, t1);
  const auto Fns = dem::stats_over(t, S.fn, t0, t1);
  res.steady_force = Fs.mean, res.steady_normal_force = Fns.mean;

  // approaching flow at the window: h_top, <U_x>, <Phi>, alpha (drag::pressure_coefficient), Fr
  dem::RunningStats hs;
  for (std::size_t j = 0; j < t.size(); ++j)
    if (t[j] >= t0 && t[j] <= t1 && std::isfinite(S.h_top[j])) hs.add(S.h_top[j]);
  dem::ProfileAverage va;
  dem::SliceProfileAverage pa;
  for (std::size_t j = 0; j < S.profile_t.size(); ++j)
    if (S.profile_t[j] >= t0 && S.profile_t[j] <= t1) va.add(S.velocity[j]), pa.add(S.phi[j]);
  double h_top = hs.n ? hs.mean : kNaN, h_ref = kNaN, ux = kNaN, uf = kNaN, phim = kNaN;
  double alpha = kNaN, alpha_full = kNaN, Fr = kNaN;
  std::string flow_note = "ok";
  try {
    if (!va.samples()) throw dem::Error("no profile sample in the steady phase");
    if (!std::isfinite(h_top)) throw dem::Error("no grain in contact in the flow window");
    h_ref = drag::reference_height(h_top, c.h_o);
    const auto vp = va.mean();
    const auto spf = pa.mean();
    ux = dem::height_average(vp, h_ref).x();
    uf = dem::height_average(vp, h_top).x();
    phim = dem::height_average(spf, std::min(h_ref, double(spf.size() - 1) * spf.dy));
    alpha = drag::pressure_coefficient(Fns.mean, c.density * phim, ux, h_ref, c.l_o);
    alpha_full = drag::pressure_coefficient(Fs.mean, c.density * phim, ux, h_ref, c.l_o);
    Fr = drag::froude_number(uf, h_top, 9.81, c.slope_deg);
  } catch (const dem::Error& e) {
    flow_note = e.what();
  }

  // quasi-static reference and dynamic amplification
  StaticResponse qs;
  double daf = kNaN, daf_stress = kNaN, daf_steady = kNaN, max_steady = 0;
  std::vector<LoadPoint> loads;
  coupling::CouplingBalance bal;
  if (plate) {
    loads = bins.mean_loads(t0, t1);
    if (!loads.empty()) {
      qs = quasi_static_response(sp, loads);
      for (std::size_t j = 0; j < t.size(); ++j)
        if (t[j] >= t0 && t[j] <= t1)
          max_steady = std::max(max_steady, Vec3(S.ux[j], S.uy[j], S.uz[j]).norm());
      daf = dynamic_amplification(st.max_defl, qs.tip_displacement.norm());
      daf_steady = dynamic_amplification(max_steady, qs.tip_displacement.norm());
      daf_stress = dynamic_amplification(st.peak_vm.von_mises, qs.peak_von_mises);
    }
    if (coupler) bal = coupler->balance();
  }
  res.peak_von_mises = st.peak_vm.von_mises;
  res.peak_location = vec(st.peak_vm.location);
  res.max_deflection = st.max_defl;
  res.dynamic_amplification = daf;
  res.peak_force = st.peak_force;
  res.impulse = st.impulse.x();

  // --- files
  const std::string o = out + "/";
  drag::write_force_history_csv(o + "force_history.csv", t, S.fx, avg);
  drag::write_columns_csv(
      o + "response_history.csv",
      {"t_s", "F_x_N", "F_y_N", "F_z_N", "Fn_x_N", "F_avg_N", "contacts", "reaction_x_N",
       "reaction_y_N", "reaction_z_N", "tip_ux_m", "tip_uy_m", "tip_uz_m", "von_mises_peak_Pa",
       "h_top_window_m"},
      {t, S.fx, S.fy, S.fz, S.fn, avg, S.contacts, S.rx, S.ry, S.rz, S.ux, S.uy, S.uz, S.vm,
       S.h_top});
  if (plate) {
    std::vector<std::vector<double>> col(6);
    for (const auto& l : loads)
      for (int k = 0; k < 3; ++k) col[k].push_back(l.point[k]), col[3 + k].push_back(l.force[k]);
    drag::write_columns_csv(o + "steady_load.csv",
                            {"x_m", "y_m", "z_m", "F_x_N", "F_y_N", "F_z_N"}, col);
  }

  const auto& P = sim.particles();
  const double wall_s = wall_total();
  sum.set("preset", p.preset);
  sum.set("case", elastic ? "elastic" : "rigid");
  sum.set("peak_von_mises_Pa", elastic ? st.peak_vm.von_mises : kNaN);
  sum.set("peak_von_mises_x_m", elastic ? res.peak_location.x() : kNaN);
  sum.set("peak_von_mises_y_m", elastic ? res.peak_location.y() : kNaN);
  sum.set("peak_von_mises_z_m", elastic ? res.peak_location.z() : kNaN);
  sum.set("peak_von_mises_t_s", st.peak_vm_t);
  sum.set("max_deflection_m", elastic ? st.max_defl : kNaN);
  sum.set("max_deflection_x_m", elastic ? st.max_defl_x : kNaN);
  sum.set("max_deflection_t_s", st.max_defl_t);
  sum.set("dynamic_amplification", daf);
  sum.set("dynamic_amplification_steady", daf_steady);
  sum.set("dynamic_amplification_stress", daf_stress);
  sum.set("static_tip_deflection_m", elastic ? qs.tip_displacement.norm() : kNaN);
  sum.set("static_tip_deflection_x_m", elastic ? qs.tip_displacement.x() : kNaN);
  sum.set("static_peak_von_mises_Pa", elastic ? qs.peak_von_mises : kNaN);
  sum.set("static_load_x_N", elastic ? qs.load.x() : kNaN);
  sum.set("static_load_duration_s", elastic ? bins.duration(t0, t1) : kNaN);
  sum.set("max_clamp_reaction_N", elastic ? st.max_reaction : kNaN);
  sum.set("steady_force_N", Fs.mean);
  sum.set("steady_force_std_N", Fs.stddev);
  sum.set("steady_normal_force_N", Fns.mean);
  sum.set("steady_t0_s", t0);
  sum.set("steady_t1_s", t1);
  sum.set("steady_fallback", steady.fallback ? 1 : 0);
  sum.set("steady_source", steady_source);
  sum.set("peak_force_N", st.peak_force);
  sum.set("peak_force_t_s", st.peak_force_t);
  sum.set("peak_over_steady_force", Fs.mean > 0 ? st.peak_force / Fs.mean : kNaN);
  sum.set("impulse_x_N_s", st.impulse.x());
  sum.set("impulse_y_N_s", st.impulse.y());
  sum.set("impulse_z_N_s", st.impulse.z());
  if (elastic) {
    const double J = bal.contact_impulse.norm();
    sum.set("impulse_balance_residual_rel", J > 0 ? bal.impulse_residual().norm() / J : kNaN);
    sum.set("impulse_contacts_vs_steps_rel",
            J > 0 ? (bal.contact_impulse - st.impulse).norm() / J : kNaN);
    sum.set("clamp_impulse_x_N_s", bal.clamp_impulse.x());
    sum.set("structure_work_J", bal.structure_work);
    sum.set("structure_energy_residual_J", bal.structure_residual());
    sum.set("staggering_mismatch_J", bal.staggering_mismatch());
    sum.set("staggering_mismatch_rel",
            bal.structure_work != 0 ? bal.staggering_mismatch() / std::abs(bal.structure_work) : kNaN);
    sum.set("interface_gap_max_m", st.max_gap);
    sum.set("coupling_start_t_s", st.coupling_time);
    sum.set("coupled_intervals", coupler ? double(coupler->intervals()) : 0.0);
  }
  sum.set("pressure_coefficient_alpha", alpha);
  sum.set("pressure_coefficient_alpha_full_force", alpha_full);
  sum.set("Fr", Fr);
  sum.set("flow_note", flow_note);
  sum.set("flow_window_ds_over_lo", p.window_ds_over_lo);
  sum.set("h_top_m", h_top);
  sum.set("h_ref_m", h_ref);
  sum.set("U_mean_m_s", ux);
  sum.set("U_flow_m_s", uf);
  sum.set("phi_mean", phim);
  sum.set("substeps", n);
  sum.set("structure_dt_s", H);
  sum.set("contact_duration_s", T_c);
  sum.set("wall_motion", coupling::wall_motion_name(p.motion));
  sum.set("material", p.material_name);
  sum.set("damping_ratio", p.damping_ratio);
  sum.set("rayleigh_stiffness_s", sp.rayleigh_stiffness);
  sum.set("rayleigh_mass_per_s", sp.rayleigh_mass);
  sum.set("E_Pa", sp.material.youngs_modulus);
  sum.set("nu", sp.material.poisson_ratio);
  sum.set("rho_structure_kg_m3", sp.material.density);
  sum.set("thickness_m", c.thickness);
  sum.set("l_o_m", c.l_o);
  sum.set("h_o_m", c.h_o);
  sum.set("fe_degree", sp.fe_degree);
  sum.set("refinement", sp.refinement);
  sum.set("dofs", plate ? double(plate->n_dofs()) : 0.0);
  sum.set("cells", plate ? double(plate->n_cells()) : 0.0);
  sum.set("n_particles", double(mass.inserted()));
  sum.set("n_removed", double(sim.removed_count()));
  sum.set("mass_balance_error_kg", st.mass_in_canal + mass.mass_removed() - mass.mass_inserted());
  sum.set("gate_time_s", st.gate_time);
  sum.set("simulated_time_s", sim.time());
  sum.set("steps", double(sim.step_count()));
  sum.set("dt_s", dt);
  sum.set("wall_time_s", wall_s);
  sum.set("threads", omp_get_max_threads());
  (void)P;

  std::cout << tag << "steady [" << num(t0) << ", " << num(t1) << "] s after the gate ("
            << steady_source << "): F_x = " << num(Fs.mean) << " N (normal part " << num(Fns.mean)
            << " N), peak " << num(st.peak_force) << " N at " << num(st.peak_force_t) << " s, impulse "
            << num(st.impulse.x()) << " N s; alpha = " << num(alpha) << ", Fr = " << num(Fr)
            << (flow_note == "ok" ? "" : " (" + flow_note + ")") << "\n";
  if (elastic)
    std::cout << tag << "peak von Mises " << num(st.peak_vm.von_mises) << " Pa at ("
              << num(res.peak_location.x()) << ", " << num(res.peak_location.y()) << ", "
              << num(res.peak_location.z()) << ") m, max tip deflection " << num(st.max_defl)
              << " m; static " << num(qs.tip_displacement.norm()) << " m, "
              << num(qs.peak_von_mises) << " Pa: dynamic amplification " << num(daf)
              << " (stress " << num(daf_stress) << ")\n";
  if (elastic) {
    // the structure must receive what the grains exert: interface impulse (the engine's contact
    // records) against sum of Wall::force dt of the same steps
    const double J = bal.contact_impulse.norm();
    const double mis = J > 0 ? (bal.contact_impulse - st.impulse).norm() / J : 0.0;
    if (mis > 1e-6) {
      const std::string w = "the interface impulse (contact records) differs from sum Wall::force "
                            "dt by " + num(100 * mis, 3) + " %: the engine recorded stale "
                            "contacts (dem/ issue: per-thread records not cleared when the wall "
                            "kernel runs on fewer threads); the structure's loads are wrong. "
                            "Run with OMP_NUM_THREADS=1 until dem/ is fixed";
      sum.set("warning", w);
      std::cout << tag << "WARNING: " << w << std::endl;
    }
  }
  std::cout << tag << sim.step_count() << " steps, wall time " << hms(wall_s) << std::endl;
  return res;
}

namespace {

void set_rigid(drag::Summary& sum, const CaseResult& r, double rigid_normal, double rigid_full,
               const std::string& source) {
  sum.set("rigid_reference", source);
  sum.set("rigid_steady_normal_force_N", rigid_normal);
  sum.set("rigid_steady_force_N", rigid_full);
  sum.set("rigid_limit_force_rel_diff",
          rigid_normal != 0 ? (r.steady_normal_force - rigid_normal) / rigid_normal : kNaN);
  sum.set("rigid_limit_full_force_rel_diff",
          std::isfinite(rigid_full) && rigid_full != 0 ? (r.steady_force - rigid_full) / rigid_full
                                                       : kNaN);
}

// Under --resume every case continues from its checkpoint. The first case of a study or sweep
// must have one (run_case names the missing file); a later case without one was not reached
// before the interruption and starts from the beginning.
bool resume_case(bool resume, bool first, const std::string& dir) {
  if (!resume || first) return resume;
  if (fs::exists(dir + "/checkpoint/case.ckpt")) return true;
  std::cout << "[structural_response] --resume: no checkpoint in " << dir
            << " (not reached before the interruption): this case starts from the beginning"
            << std::endl;
  return false;
}

struct RigidRef {
  double normal = kNaN, full = kNaN;  ///< steady normal and full forces (N), NaN when none
  std::string source = "none";
  bool stopped = false;               ///< the rigid case stopped (ResponseParams::stop_at_step)
};

// The rigid reference; its run (Rigid reference = run) is the first case of a study or sweep.
RigidRef rigid_reference(const ResponseParams& p, const std::string& out,
                         const std::string& prm_text, bool resume) {
  RigidRef rr;
  if (p.rigid == RigidReference::run) {
    const std::string dir = out + "/rigid_reference";
    const CaseResult r = run_case(p, dir, false, prm_text, resume);
    rr.source = "run (" + dir + ")";
    rr.stopped = r.stopped;
    if (r.stopped) return rr;
    drag::write_summary_json(dir + "/summary.json", r.summary);
    rr.normal = r.steady_normal_force, rr.full = r.steady_force;
  } else if (p.rigid == RigidReference::file) {
    rr.source = "file " + p.rigid_summary;
    rr.normal = read_summary_number(p.rigid_summary, "steady_force_N");
  }
  return rr;
}

void plots(const ResponseParams& p, const std::string& out) {
  if (!p.plots) return;
  const std::string script = STRUCTURAL_RESPONSE_PLOT_SCRIPT;
  if (script.empty() || !fs::exists(script)) {
    std::cout << "[structural_response] plot script not found ('" << script << "'): no PNG\n";
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out + "'";
  if (std::system(cmd.c_str()) != 0)
    std::cout << "[structural_response] warning: '" << cmd << "' failed; the CSV files are complete"
              << std::endl;
}

}  // namespace

std::string run_study(const ResponseParams& p, const std::string& out, const std::string& prm_text,
                      bool resume) {
  const RigidRef rr = rigid_reference(p, out, prm_text, resume);
  if (rr.stopped) return "";
  CaseResult r =
      run_case(p, out, true, prm_text, resume_case(resume, p.rigid != RigidReference::run, out));
  if (r.stopped) return "";
  set_rigid(r.summary, r, rr.normal, rr.full, rr.source);
  drag::write_summary_json(out + "/summary.json", r.summary);
  plots(p, out);
  return out + "/summary.json";
}

void run_sweep(const ResponseParams& p, const std::string& out, const std::string& prm_text,
               const std::string& what, const std::vector<double>& values, bool resume) {
  if (what != "thickness" && what != "E")
    throw dem::Error("--sweep '" + what + "' is unknown; allowed: thickness | E");
  if (values.empty()) throw dem::Error("--sweep needs --values v1,v2,...");
  std::vector<ResponseParams> cases;
  for (double v : values) {
    ResponseParams q = p;
    if (what == "thickness") {
      if (!(v > 0) || v >= q.scene.face_from_end)
        throw dem::Error("--values: thickness " + num(v) + " m must be in (0, Obstacle/Distance "
                         "from canal end = " + num(q.scene.face_from_end) + " m)");
      q.scene.thickness = v;
      set_plate_geometry(q);
    } else {
      q.structure.material.youngs_modulus = v;
      q.material_name = "custom";
      set_plate_geometry(q);  // the damping follows omega_1
    }
    try {
      structure::validate(q.structure);
    } catch (const std::invalid_argument& e) {
      throw dem::Error("--values " + num(v) + ": " + e.what());
    }
    cases.push_back(q);
  }
  fs::create_directories(out);
  const RigidRef rr = rigid_reference(p, out, prm_text, resume);
  if (rr.stopped) return;
  const double rn = rr.normal;
  std::vector<std::vector<double>> col(12);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string dir = out + "/sweep/" + what + "_" + num(values[k], 6);
    const std::string text = prm_text + "\n# sweep: " + what + " = " + num(values[k], 10) + "\n";
    const bool first = k == 0 && p.rigid != RigidReference::run;
    CaseResult r = run_case(cases[k], dir, true, text, resume_case(resume, first, dir));
    if (r.stopped) return;
    set_rigid(r.summary, r, rn, rr.full, rr.source);
    drag::write_summary_json(dir + "/summary.json", r.summary);
    const double v[12] = {values[k], r.peak_von_mises, r.peak_location.x(), r.peak_location.y(),
                          r.peak_location.z(), r.max_deflection, r.dynamic_amplification,
                          r.steady_force, r.steady_normal_force, r.peak_force, r.impulse,
                          std::isfinite(rn) && rn != 0 ? (r.steady_normal_force - rn) / rn : kNaN};
    for (int q = 0; q < 12; ++q) col[q].push_back(v[q]);
    drag::write_columns_csv(out + "/sweep.csv",  // rewritten after every case
                            {what == "E" ? "E_Pa" : "thickness_m", "peak_von_mises_Pa",
                             "peak_x_m", "peak_y_m", "peak_z_m", "max_deflection_m",
                             "dynamic_amplification", "steady_force_N", "steady_normal_force_N",
                             "peak_force_N", "impulse_x_N_s", "rigid_limit_force_rel_diff"},
                            col);
  }
  std::cout << "[structural_response] sweep over " << what << ": " << out << "/sweep.csv"
            << std::endl;
}

}  // namespace structural_response
