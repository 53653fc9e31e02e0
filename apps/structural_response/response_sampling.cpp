// A structural-response case's samples: the grains' force on the obstacle (all contacts, and the
// normal parts as drag_study's load cell measures them), the plate's clamp reaction, tip
// displacement and peak von Mises stress, h_top at the flow window; and the VTK snapshots
// (particles, the plate's fields, the contact tractions on its deformed surface, same times).
#include <cmath>
#include <cstdio>

#include "response_case.h"
#include "vtk_output.h"

namespace structural_response {

using dem::Vec3;

namespace {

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

}  // namespace

void ResponseCase::sample() {
  dem::Simulation& sim = *scene_.sim;
  sim.update_contact_counts();
  mass_.check(sim);
  st_.mass_in_canal = mass_.mass_in_canal();
  Samples& S = st_.S;
  S.t.push_back(flow_t());
  const Vec3 f = obstacle_wall_ ? obstacle_wall_->force : Vec3::Zero();
  S.fx.push_back(f.x()), S.fy.push_back(f.y()), S.fz.push_back(f.z());
  S.fn.push_back(obstacle_wall_ ? normal_force_x(sim, *obstacle_wall_) : 0.0);
  S.contacts.push_back(obstacle_wall_ ? obstacle_wall_->n_contacts : 0);
  Vec3 R = Vec3::Zero(), u = Vec3::Zero(), M = Vec3::Zero();
  double vm = 0, nominal = 0, hot_spot = 0;
  if (plate_) {
    R = vec(plate_->clamp_reaction()), u = vec(plate_->tip_displacement());
    M = vec(plate_->clamp_moment());
    const auto pk = plate_->peak_von_mises();
    vm = pk.von_mises;
    if (vm > st_.peak_vm.von_mises) st_.peak_vm = pk, st_.peak_vm_t = flow_t();
    nominal = plate_->nominal_root_stress();
    hot_spot = plate_->clamp_stress().hot_spot;  // the current state's (every sample)
  }
  S.rx.push_back(R.x()), S.ry.push_back(R.y()), S.rz.push_back(R.z());
  S.ux.push_back(u.x()), S.uy.push_back(u.y()), S.uz.push_back(u.z());
  S.vm.push_back(vm);
  S.bending.push_back(std::hypot(M.x(), M.z())), S.torque.push_back(M.y());
  S.nominal_root.push_back(nominal), S.hot_spot.push_back(hot_spot);
  const auto h = dem::highest_grain_in_contact(sim.particles(), window_);
  S.h_top.push_back(h ? *h : CaseState::kNaN);
}

void ResponseCase::snapshot() {
  dem::Simulation& sim = *scene_.sim;
  flush_envelope();  // the VTU holds the envelope fields
  sim.update_contact_counts();
  const int k = int(st_.vtk_particles.size());
  char name[64];
  std::snprintf(name, sizeof name, "vtk/particles_%05d.vtp", k);
  apps_vtk::write_particles_vtp(out_ + "/" + name, sim.particles());
  st_.vtk_particles.emplace_back(sim.time(), name);
  apps_vtk::write_pvd(out_ + "/particles.pvd", st_.vtk_particles);
  if (plate_) plate_->output_results(unsigned(k), sim.time());  // same times: structure/obstacle.pvd
  if (coupler_) surface_snapshot(k);
}

// contact tractions on the plate's (deformed) surface: the last interval's and the mean since the
// previous snapshot; the grains' force on the wall points into it: pressure = -F.n / A
void ResponseCase::surface_snapshot(int k) {
  const auto& mesh = scene_.sim->walls().meshes[std::size_t(obstacle_wall_->index)];
  const auto& tris = coupler_->surface().triangles;
  apps_vtk::SurfaceTractions tr;
  const std::size_t nt = tris.size();
  tr.pressure.assign(nt, 0), tr.pressure_mean.assign(nt, 0);
  tr.shear.assign(nt, Vec3::Zero()), tr.shear_mean.assign(nt, Vec3::Zero());
  tr.normal.assign(nt, Vec3::Zero());
  std::vector<Vec3> J_now(nt, Vec3::Zero());
  coupler_->last_impulse().add_by_triangle(J_now);
  st_.surface_J.resize(nt, Vec3::Zero());
  for (std::size_t j = 0; j < nt; ++j) {
    const Vec3 a = mesh.vertices[std::size_t(tris[j][0])], b = mesh.vertices[std::size_t(tris[j][1])],
               c = mesh.vertices[std::size_t(tris[j][2])];
    const Vec3 cr = (b - a).cross(c - a);
    const double area = 0.5 * cr.norm();
    const Vec3 nrm = cr / cr.norm();
    tr.normal[j] = nrm;
    auto split = [&](const Vec3& F, double& pr, Vec3& sh) {
      pr = -F.dot(nrm) / area;
      sh = (F - F.dot(nrm) * nrm) / area;
    };
    split(J_now[j] / H_, tr.pressure[j], tr.shear[j]);
    if (st_.surface_T > 0) split(st_.surface_J[j] / st_.surface_T, tr.pressure_mean[j], tr.shear_mean[j]);
  }
  char sname[64];
  std::snprintf(sname, sizeof sname, "vtk/surface_%05d.vtp", k);
  apps_vtk::write_surface_vtp(out_ + "/" + sname, mesh.vertices, tris, tr);
  st_.vtk_surface.emplace_back(scene_.sim->time(), sname);
  apps_vtk::write_pvd(out_ + "/surface_tractions.pvd", st_.vtk_surface);
  std::fill(st_.surface_J.begin(), st_.surface_J.end(), Vec3::Zero());
  st_.surface_T = 0;
}

}  // namespace structural_response
