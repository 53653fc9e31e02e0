// A structural-response case's scene: the drag study's canal (without the obstacle wall in the
// elastic case: the plate's wall is the coupling's mesh), the plate and its sub-cycling n
// (coupling::choose_substeps from the grain-obstacle contact duration T_c), the sample, profile
// and VTK schedules in multiples of n, the flow window, and the coupler once the flow reaches
// Coupling/Start distance.
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "checkpoint_file.h"
#include "response_case.h"
#include "text_format.h"

namespace structural_response {

using apps_text::num;

ResponseCase::ResponseCase(const ResponseParams& p0, const std::string& out, bool elastic,
                           const std::string& prm_text, bool resume)
    : wall_start_(std::chrono::steady_clock::now()),
      p_(p0),
      out_(out),
      elastic_(elastic),
      prm_text_(prm_text),
      resume_(resume),
      tag_(elastic ? "[structural_response] " : "[structural_response rigid] "),
      ckpt_dir_(out + "/checkpoint"),
      bins_(p0.load_bin) {
  // The elastic plate's wall is the coupling's mesh; the rigid case's a dem::Box or the same
  // mesh. Every case settles its tank in drag_study's scene, obstacle wall included (inactive
  // where the plate or its mesh is the obstacle), so that a deposit of any case or of drag_study
  // fits every case; the mesh walls are added when the gate opens.
  p_.scene.obstacle = true;
  std::filesystem::create_directories(out_ + "/vtk");
  if (!resume_) apps_ckpt::write_text(out_ + "/parameters.prm", prm_text_);
  scene_ = canal::build_canal(p_.scene);
  if (elastic_ || p_.rigid_mesh) {
    dem::Wall& w = scene_.sim->walls().walls[std::size_t(scene_.geom.wall_obstacle)];
    w.active = false;
    w.remove_at = -std::numeric_limits<double>::infinity();
  }
  const auto& c = p_.scene;
  dt_ = scene_.sim->params().dt;
  d_mean_ = 2 * c.radius;

  // the structure and the sub-cycling
  sp_ = p_.structure;
  sp_.output_folder = out_ + "/structure";
  const double bead_mass = c.density * 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
  T_c_ = coupling::series_contact(c.grain_obstacle.kn1, c.grain_obstacle.en, bead_mass,
                                  std::numeric_limits<double>::infinity()).duration;
  if (elastic_) {
    plate_ = std::make_unique<structure::ElasticObstacle>(sp_);
    plate_->setup();
    for (const auto& m : plate_->natural_modes(6)) modes_hz_.push_back(m.frequency_hz);
    n_ = p_.substeps > 0 ? p_.substeps : coupling::choose_substeps(dt_, T_c_, p_.f_max);
  }
  H_ = n_ * dt_;

  // schedules (multiples of n, so coupled intervals hit them)
  k_sample_ = std::max(1L, std::lround(p_.sample_interval / H_)) * n_;
  k_profile_ = std::max(1L, std::lround(p_.profile_interval / double(k_sample_) / dt_)) * k_sample_;
  k_vtk_ = p_.vtk_interval > 0 && elastic_ ? std::max(1L, std::lround(p_.vtk_interval / H_)) * n_ : 0;
  const double side = p_.window_grains * d_mean_;
  const auto& g = scene_.geom;
  window_ = drag::window_at(p_.window_ds_over_lo * c.l_o, c.l_o, g.face_x, g.z_centre, side).window;
  dy_ = p_.profile_dy_grains * d_mean_;
  nb_ = std::size_t(std::ceil(p_.profile_height / dy_));
  dyp_ = p_.phi_dy_grains * d_mean_;
  nl_ = std::size_t(std::floor(p_.profile_height / dyp_)) + 1;
  print_setup();
}

void ResponseCase::print_setup() const {
  const auto& c = p_.scene;
  std::cout << tag_ << "preset " << p_.preset << ": " << scene_.sim->particles().size()
            << " beads, canal " << c.tank_length << " + " << c.flow_length << " m; dt = " << dt_
            << " s (" << scene_.dt_reason << "); " << omp_get_max_threads() << " threads\n";
  if (elastic_)
    std::cout << tag_ << "plate " << c.l_o << " x " << c.h_o << " m x " << c.thickness
              << " m (width x height x thickness), E = " << sp_.material.youngs_modulus
              << " Pa, nu = " << sp_.material.poisson_ratio << ", rho = " << sp_.material.density
              << " (" << p_.material_name << "), damping b = " << sp_.rayleigh_stiffness
              << " s (zeta_1 = " << p_.damping_ratio << "), Q" << sp_.fe_degree << ", "
              << plate_->n_cells() << " cells, " << plate_->n_dofs() << " DoFs, f_1 = "
              << num(modes_hz_[0]) << " Hz, f_2 = " << num(modes_hz_[1]) << " Hz; n = " << n_
              << " (H = " << H_ << " s, T_c = " << num(T_c_) << " s), wall motion "
              << coupling::wall_motion_name(p_.motion) << "\n";
  std::cout << std::flush;
}

// The plate's interface surface as a static wall (Response/Rigid obstacle = mesh; displaced by
// the twin's offset).
void ResponseCase::add_rigid_mesh() {
  structure::ElasticObstacle surface_of(sp_);
  surface_of.setup();
  const coupling::InterfaceSurface s = coupling::make_interface_surface(surface_of);
  std::vector<dem::Vec3> x = s.reference;
  for (auto& v : x) v.x() += p_.rigid_offset;
  rigid_mesh_wall_ = scene_.sim->walls().add(coupling::make_wall_mesh(s, x), 2, "rigid_mesh");
  scene_.sim->invalidate_lists();
  refresh_wall();
  if (!elastic_) scene_.sim->walls().walls[std::size_t(rigid_wall())].record_contacts = true;
}

// A fresh case (engine set up, mass balance, deposition scale; with Time/Deposit file the
// deposit loaded and the gate opened) or its checkpoint.
void ResponseCase::start() {
  dem::Simulation& sim = *scene_.sim;
  if (resume_) {
    loading_ = true;
    load_case(ckpt_dir_, prm_text_, tag_, sim, plate_.get(), [&]() -> coupling::CoupledSolver& {
      return make_coupler();
    }, [&] { add_rigid_mesh(); }, bins_, st_);
    loading_ = false;
    if (p_.record_loads && coupler_) recorder_.resume(recording_path(), st_.recording_bytes);
    mass_.mass_of_id = st_.mass_of_id;
    mass_.present = st_.present;
    mass_.restore(st_.mb_inserted, st_.mb_removed, st_.mb_mass_inserted, st_.mb_mass_removed);
    std::cout << tag_ << "resumed from " << ckpt_dir_ << " at t = " << sim.time() << " s, step "
              << sim.step_count() << (coupler_ ? " (coupled)" : "") << std::endl;
  } else {
    if (!p_.deposit_file.empty()) {
      // the deposit's beads and state, this case's obstacle wall in place of the deposit's
      // (refused, naming what differs, when the canal or the grains are not this case's)
      sim.load_checkpoint(p_.deposit_file, {"obstacle"});
      if (sim.params().dt != dt_)
        throw dem::Error("Time/Deposit file '" + p_.deposit_file + "' was settled with dt = " +
                         num(sim.params().dt, 10) + " s, this case steps " + num(dt_, 10) +
                         " s (Time/Time step fraction and the grains must be the deposit's)");
      std::cout << tag_ << "deposit " << p_.deposit_file << ": " << sim.particles().size()
                << " beads at t = " << num(sim.time()) << " s" << std::endl;
    } else {
      sim.setup();
    }
    mass_.init(sim);
    for (double m : sim.particles().m) st_.potential_scale += m;
    st_.potential_scale *= scene_.geom.gravity.norm() * d_mean_;
    st_.next_vtk = sim.step_count() + k_vtk_;
  }
  refresh_wall();
  if (!elastic_ && rigid_wall() >= 0)
    sim.walls().walls[std::size_t(rigid_wall())].record_contacts = true;
  if (!resume_ && !p_.deposit_file.empty()) open_gate(false);
}

// the coupler: its mesh wall, the step observer, the obstacle wall's pointer
coupling::CoupledSolver& ResponseCase::make_coupler() {
  coupling::CouplingParams cp;
  cp.substeps = n_;
  cp.motion = p_.motion;
  cp.trial_load_order = p_.trial_load_order;
  cp.wall_material = 2;
  coupler_ = std::make_unique<coupling::CoupledSolver>(*scene_.sim, *plate_, cp);
  coupler_->set_step_observer([&](const dem::Simulation&, const dem::Wall& w) { on_step(w); });
  refresh_wall();
  if (p_.record_loads && !loading_) recorder_.open(recording_path(), coupler_->surface(), H_);
  return *coupler_;
}

void ResponseCase::refresh_wall() {
  const int w = elastic_ ? (coupler_ ? coupler_->wall_index() : -1) : rigid_wall();
  obstacle_wall_ = w >= 0 ? &scene_.sim->walls().walls[std::size_t(w)] : nullptr;
}

int ResponseCase::rigid_wall() const {
  return p_.rigid_mesh ? rigid_mesh_wall_ : scene_.geom.wall_obstacle;  // -1 before the gate
}

std::string ResponseCase::recording_path() const { return out_ + "/interface_loads.bin"; }

double ResponseCase::flow_t() const {
  return st_.phase >= 1 ? double(scene_.sim->step_count() - st_.gate_step) * dt_ : 0.0;
}

double ResponseCase::wall_total() const {
  return st_.wall_seconds +
         std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
}

}  // namespace structural_response
