// The drag study's scene: the canal from the parameters (apps/common/canal_scene.h), the paper's
// and the fine measurement windows, and the schedules in steps of the sample, profile and VTK
// intervals.
#include <algorithm>
#include <cmath>

#include "processes.h"
#include "study.h"

namespace drag_study {

DragStudy::DragStudy(const StudyParams& prm, const std::string& output_dir,
                     const std::string& prm_text)
    : prm_(prm), out_(output_dir), prm_text_(prm_text) {}

void DragStudy::setup_scene() {
  inflow::Record rec;
  const inflow::ReplayMode mode =
      prm_.inflow_mode == "slab" ? inflow::ReplayMode::kSlab : inflow::ReplayMode::kCrossings;
  if (!prm_.inflow_file.empty()) {
    // the short canal from the recorded section, at the recorded run's step
    rec = inflow::load(prm_.inflow_file);
    if (!(rec.dt > 0))
      throw dem::Error("Time/Inflow file '" + prm_.inflow_file + "' gives no time step");
    // the walls start upstream of the section by the slab's length (slab) or the largest shift
    // of a blocked grain (crossings), and two radii more (InflowSource)
    double r_max = 0;
    for (const auto& gr : rec.grains) r_max = std::max(r_max, gr.r);
    for (const auto& gr : rec.slab) r_max = std::max(r_max, gr.r);
    section_x_ = rec.section_x;
    const bool slab = mode == inflow::ReplayMode::kSlab;
    if (slab && rec.frames.empty())
      throw dem::Error("Time/Inflow mode = slab, but Time/Inflow file '" + prm_.inflow_file +
                       "' holds no slab frames (recorded with Measurements/Inflow slab length = "
                       "0); allowed: crossings, or a record with slab frames");
    const double upstream = slab ? rec.slab_length : prm_.inflow_shift * r_max;
    prm_.scene.domain_start = std::max(1e-9, rec.section_x - upstream - 2 * r_max);
  }
  if (apps_procs::size() > 1 && (!prm_.inflow_file.empty() || prm_.inflow_record_distance > 0))
    apps_procs::refuse_distributed(
        "the inflow's recording or replay (Measurements/Inflow record distance, Time/Inflow file)");
  scene_ = canal::build_canal(prm_.scene);
  auto& sim = *scene_.sim;
  // over several processes the slabs, before anything is set up
  domain_ = apps_procs::slabs(sim.params());
  if (domain_) sim.set_domain(domain_);
  const auto& c = prm_.scene;
  const auto& g = scene_.geom;
  if (!prm_.inflow_file.empty()) {
    sim.set_dt(rec.dt);
    // the replay's time 0 is the recorded run's gate opening (its flow time 0)
    const double shift = -rec.t_origin;
    source_ = std::make_unique<inflow::InflowSource>(std::move(rec), shift, 0.05,
                                                     prm_.inflow_shift, mode);
  }
  if (prm_.inflow_record_distance > 0)
    recorder_ = std::make_unique<inflow::InflowRecorder>(g.face_x - prm_.inflow_record_distance,
                                                         prm_.inflow_slab_grains * 2 * c.radius);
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
  std::vector<double> dc_ds = prm_.influence_ds;
  dc_ds.insert(dc_ds.end(), prm_.influence_ref_ds.begin(), prm_.influence_ref_ds.end());
  dc_w_.clear();
  for (double len : prm_.influence_lengths)  // only x_min, x_max matter (basal profiles span W)
    dc_w_.push_back(drag::measurement_windows(dc_ds, c.l_o, g.face_x, g.z_centre, len * d_mean_));
  if (source_) {  // a replay's windows must lie downstream of its section
    double lo = g.face_x;
    for (const auto* ws : {&paper_w_, &fine_w_})
      for (const auto& w : *ws) lo = std::min(lo, w.window.x_min);
    for (const auto& ws : dc_w_)
      for (const auto& w : ws) lo = std::min(lo, w.window.x_min);
    if (lo < section_x_)
      throw dem::Error("Time/Inflow file: the farthest measurement window starts at x = " +
                       std::to_string(lo) + " m, upstream of the replayed section x = " +
                       std::to_string(section_x_) + " m; record the inflow farther upstream "
                       "(Measurements/Inflow record distance) or bring the windows nearer");
  }
  const double dt = sim.params().dt;
  k_sample_ = std::max(1L, std::lround(prm_.sample_interval / dt));
  k_inflow_ = std::max(1L, std::lround(prm_.inflow_interval / dt));
  k_profile_ = std::max(1L, std::lround(prm_.profile_interval / dt / double(k_sample_))) * k_sample_;
  k_vtk_ = prm_.vtk_interval > 0 ? std::max(1L, std::lround(prm_.vtk_interval / dt)) : 0;
  double m = 0;  // (every process holds every bead until the first list build)
  for (double mi : sim.particles().m) m += mi;
  potential_scale_ = m * g.gravity.norm() * d_mean_;
  st_.h_paper.assign(paper_w_.size(), {});
  st_.h_fine.assign(fine_w_.size(), {});
}

double DragStudy::kinetic_energy() const {
  const auto& sim = *scene_.sim;
  const auto& P = sim.particles();
  double ke = 0;
  for (std::size_t i = 0; i < sim.owned_count(); ++i) ke += 0.5 * P.m[i] * P.v[i].squaredNorm();
  return domain_ ? dem::sum_over(*domain_, ke) : ke;
}

const dem::ParticleStore& DragStudy::observe() {
  auto& sim = *scene_.sim;
  if (seen_step_ != sim.step_count()) {  // (once a step: a sample and a profile may coincide)
    if (domain_) dem::gather_state(sim, *domain_, seen_);
    else sim.update_contact_counts();
    seen_step_ = sim.step_count();
  }
  return domain_ ? seen_.particles : sim.particles();
}

const std::vector<dem::WallContactRecord>& DragStudy::obstacle_contacts() const {
  const int k = scene_.geom.wall_obstacle;
  return domain_ ? seen_.contacts.at(std::size_t(k)) : scene_.sim->walls().walls[k].contacts;
}

dem::Vec3 DragStudy::obstacle_force() const {
  const int k = scene_.geom.wall_obstacle;
  return domain_ ? seen_.wall_force.at(std::size_t(k)) : scene_.sim->walls().walls[k].force;
}

int DragStudy::obstacle_contacts_count() const {
  const int k = scene_.geom.wall_obstacle;
  return domain_ ? seen_.wall_contacts.at(std::size_t(k)) : scene_.sim->walls().walls[k].n_contacts;
}

std::size_t DragStudy::removed_seen() const {
  return domain_ ? seen_.removed : scene_.sim->removed_count();
}

std::size_t DragStudy::inserted_seen() const {
  return domain_ ? seen_.inserted : scene_.sim->inserted_count();
}

double DragStudy::flow_time_now() const {
  const auto& sim = *scene_.sim;
  return st_.phase >= 1 ? double(sim.step_count() - st_.gate_step) * sim.params().dt : 0.0;
}

}  // namespace drag_study
