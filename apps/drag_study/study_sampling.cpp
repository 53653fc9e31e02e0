// The drag study's samples during the flow: the obstacle's load (normal parts of the contact
// forces, each along the contact normal from the box to the bead's centre; the resultant; the
// face tractions), h_top in every window, the velocity and solid-fraction profiles, and the VTK
// snapshots. Reading the DEM state never changes it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "study.h"

namespace drag_study {

using apps_vtk::FaceTraction;
using dem::Vec3;

void DragStudy::sample_load_and_thickness() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  auto& sim = *scene_.sim;
  const auto& P = observe();
  if (!root()) return;
  balance_.check(P, sim.time(), removed_seen(), inserted_seen());
  st_.t.push_back(flow_time_now());
  Vec3 fn = Vec3::Zero(), ft = Vec3::Zero();
  int nc = 0;
  std::array<FaceTraction, 6> tr{};
  if (scene_.geom.wall_obstacle >= 0) {
    const auto& contacts = obstacle_contacts();
    ft = obstacle_force();
    nc = obstacle_contacts_count();
    if (!contacts.empty()) {
      dem::ParticleId n_ids = 0;
      for (std::size_t i = 0; i < P.size(); ++i) n_ids = std::max(n_ids, P.id[i] + 1);
      std::vector<long> index_of(n_ids, -1);
      for (std::size_t i = 0; i < P.size(); ++i) index_of[P.id[i]] = long(i);
      for (const auto& c : contacts) {
        const long i = c.particle < n_ids ? index_of[c.particle] : -1;
        if (i < 0) continue;
        // contact normal: from the closest point on the box to the sphere centre
        Vec3 n = P.x[i] - c.point;
        const double len = n.norm();
        n = len > 0 ? Vec3(n / len) : Vec3(-Vec3::UnitX());
        fn += c.force.dot(n) * n;
      }
      tr = apps_vtk::face_tractions(box_, contacts);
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
  const auto& P = observe();
  if (!root()) return;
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
  for (const auto& ws : dc_w_) {
    s.dc_basal.emplace_back();
    for (const auto& w : ws)
      s.dc_basal.back().push_back(dem::basal_lateral_profile(
          P, w.window.x_min, w.window.x_max, prm_.basal_layer_grains * d_mean_, 0.0, dz, nz));
  }
  st_.profiles.push_back(std::move(s));
}

void DragStudy::write_snapshot() {
  auto& sim = *scene_.sim;
  const auto& P = observe();
  if (!root()) return;
  const int k = int(st_.vtk_particles.size());
  char name[64];
  std::snprintf(name, sizeof name, "vtk/particles_%05d.vtp", k);
  apps_vtk::write_particles_vtp(out_ + "/" + name, P);
  st_.vtk_particles.emplace_back(sim.time(), name);
  apps_vtk::write_pvd(out_ + "/particles.pvd", st_.vtk_particles);
  if (scene_.geom.wall_obstacle >= 0) {
    const auto now = apps_vtk::face_tractions(box_, obstacle_contacts());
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
    apps_vtk::write_obstacle_vtp(out_ + "/" + name, box_, now, mean);
    st_.vtk_obstacle.emplace_back(sim.time(), name);
    apps_vtk::write_pvd(out_ + "/obstacle.pvd", st_.vtk_obstacle);
  }
}

}  // namespace drag_study
