// The staggered, sub-cycled DEM-FEM loop (coupled_solver.h).
#include "coupling/coupled_solver.h"

#include <structure/elastic_obstacle.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "coupling/balances.h"
#include "coupling/surface_wall.h"

#include <deal.II/lac/vector.h>

namespace coupling {

namespace {
dem::Vec3 to_vec3(const dealii::Tensor<1, 3>& t) { return {t[0], t[1], t[2]}; }
}  // namespace

CoupledSolver::CoupledSolver(dem::Simulation& sim, structure::ElasticObstacle& obstacle,
                             const CouplingParams& prm)
    : sim_(sim), obstacle_(obstacle), prm_(prm) {
  if (prm_.substeps < 1)
    throw std::invalid_argument("coupling: substeps = " + std::to_string(prm_.substeps) +
                                " is not allowed; it must be >= 1");
  if (prm_.wall_material < 0 || prm_.wall_material >= int(sim_.materials().size()))
    throw std::invalid_argument("coupling: wall_material = " + std::to_string(prm_.wall_material) +
                                " is not a material of the DEM scene (0.." +
                                std::to_string(sim_.materials().size() - 1) + ")");
  if (obstacle_.n_dofs() == 0)
    throw std::invalid_argument("coupling: the obstacle is not set up (call setup() first)");
  surface_ = make_interface_surface(obstacle_, prm_.surface_subdivisions);
  surface_.evaluate(obstacle_.get_displacement().begin(), x_);
  wall_ = sim_.walls().add(make_wall_mesh(surface_, x_), prm_.wall_material, prm_.wall_name);
  sim_.walls().walls[std::size_t(wall_)].record_contacts = true;
  sim_.invalidate_lists();
  balance_.momentum_initial = balance_.momentum = structure_momentum(obstacle_);
  balance_.energy_initial = obstacle_.kinetic_energy() + obstacle_.strain_energy();
  // the wall starts where the structure is; in the first interval it moves toward the target
  IntervalResult unused;
  hand_back_surface_motion(unused);
}

double CoupledSolver::interval() const { return prm_.substeps * sim_.params().dt; }

IntervalResult CoupledSolver::advance() {
  const double dt = sim_.params().dt, H = interval();
  impulse_.clear();
  for (int k = 0; k < prm_.substeps; ++k) {
    sim_.step();
    const dem::Wall& w = sim_.walls().walls[std::size_t(wall_)];
    impulse_.add_step(w.contacts, surface_, sim_.walls().meshes[std::size_t(w.index)],
                      dt);
    if (observer_) observer_(sim_, w);
  }
  impulse_.apply_to(obstacle_, H);
  obstacle_.do_timestep(H);
  ++intervals_;
  IntervalResult r;
  r.time = sim_.time();
  r.mean_force = impulse_.impulse() / H;
  r.max_contacts = impulse_.max_contacts();
  balance_.contact_impulse += impulse_.impulse();
  balance_.clamp_impulse += H * to_vec3(obstacle_.clamp_reaction());
  balance_.dem_work += impulse_.dem_work();
  update_balance();
  hand_back_surface_motion(r);
  return r;
}

void CoupledSolver::run_until(double t) {
  const double eps = 1e-9 * sim_.params().dt;
  while (sim_.time() + interval() <= t + eps) advance();
}

void CoupledSolver::hand_back_surface_motion(IntervalResult& r) {
  const double H = interval();
  surface_.evaluate(obstacle_.get_displacement().begin(), x_);
  dem::TriangleMesh& mesh =
      sim_.walls().meshes[std::size_t(sim_.walls().walls[std::size_t(wall_)].index)];
  // interface error estimate: where the wall is now against where the structure is
  double gap = 0;
  for (std::size_t k = 0; k < x_.size(); ++k) gap = std::max(gap, (x_[k] - mesh.vertices[k]).norm());
  r.interface_gap = gap;
  if (prm_.motion == WallMotion::predicted) {
    surface_.evaluate(obstacle_.get_velocity().begin(), v_);  // X + v: subtract X below
    for (std::size_t k = 0; k < x_.size(); ++k) x_[k] += H * (v_[k] - surface_.reference[k]);
  }
  set_wall_motion(mesh, x_, H);
}

CouplingBalance CoupledSolver::balance() const {
  CouplingBalance b = balance_;
  b.momentum = structure_momentum(obstacle_);
  return b;
}

void CoupledSolver::update_balance() {
  balance_.structure_work = obstacle_.external_work();
  balance_.kinetic = obstacle_.kinetic_energy();
  balance_.strain = obstacle_.strain_energy();
  balance_.damping = obstacle_.damping_dissipation();
  balance_.engine_wall_work = -sim_.walls().walls[std::size_t(wall_)].work;
}

int choose_substeps(double dt, double contact_duration, double f_max, int points_per_contact,
                    int points_per_period) {
  if (!(dt > 0) || !(contact_duration > 0))
    throw std::invalid_argument("coupling: choose_substeps needs dt > 0 and a contact duration "
                                "> 0 (got dt = " + std::to_string(dt) + ", T_c = " +
                                std::to_string(contact_duration) + ")");
  double H = contact_duration / points_per_contact;
  if (f_max > 0) H = std::min(H, 1.0 / (f_max * points_per_period));
  return std::max(1, int(std::floor(H / dt * (1 + 1e-12))));
}

SeriesContact series_contact(double k1, double e_n, double mass, double k_structure) {
  const double k2 = k1 / (e_n * e_n);
  const double k1e = std::isfinite(k_structure) ? 1.0 / (1.0 / k1 + 1.0 / k_structure) : k1;
  const double k2e = std::isfinite(k_structure) ? 1.0 / (1.0 / k2 + 1.0 / k_structure) : k2;
  SeriesContact c;
  c.duration = M_PI / 2 * (std::sqrt(mass / k1e) + std::sqrt(mass / k2e));
  c.restitution = std::sqrt(k1e / k2e);
  return c;
}

}  // namespace coupling
