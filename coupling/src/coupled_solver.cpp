// The staggered, sub-cycled DEM-FEM loop (coupled_solver.h).
#include "coupling/coupled_solver.h"

#include <structure/elastic_obstacle.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

#include "coupling/balances.h"
#include "dem/gather.h"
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
  if (prm_.trial_load_order < 0 || prm_.trial_load_order > 2)
    throw std::invalid_argument("coupling: trial_load_order = " +
                                std::to_string(prm_.trial_load_order) +
                                " is not allowed; it must be 0 (held), 1 (linear) or 2 (quadratic)");
  if (prm_.wall_material < 0 || prm_.wall_material >= int(sim_.materials().size()))
    throw std::invalid_argument("coupling: wall_material = " + std::to_string(prm_.wall_material) +
                                " is not a material of the DEM scene (0.." +
                                std::to_string(sim_.materials().size() - 1) + ")");
  if (obstacle_.n_dofs() == 0)
    throw std::invalid_argument("coupling: the obstacle is not set up (call setup() first)");
  if (prm_.motion == WallMotion::synchronous && obstacle_.time_integrator().rho_infinity != 1.0)
    throw std::invalid_argument(
        "coupling: wall motion 'synchronous' needs the structure's trapezoidal rule (its split "
        "step), but rho_infinity = " + std::to_string(obstacle_.time_integrator().rho_infinity) +
        "; set rho_infinity = 1 or use the trial-step, lagged or predicted scheme");
  surface_ = make_interface_surface(obstacle_, prm_.surface_subdivisions);
  surface_.evaluate(obstacle_.displacement().begin(), x_);
  x_prev_ = x_;
  wall_ = sim_.walls().add(make_wall_mesh(surface_, x_), prm_.wall_material, prm_.wall_name);
  sim_.walls().walls[std::size_t(wall_)].record_contacts = true;
  sim_.invalidate_lists();
  balance_.momentum_initial = balance_.momentum = to_vec3(obstacle_.scheme_momentum());
  balance_.energy_initial = obstacle_.kinetic_energy() + obstacle_.strain_energy();
  // the wall starts where the structure is; in the first interval it moves toward the target
  IntervalResult unused;
  hand_back_surface_motion(unused);
  move_wall(target_);
}

void CoupledSolver::set_domain(std::shared_ptr<dem::Domain> domain) {
  domain_ = domain && domain->size() > 1 ? std::move(domain) : nullptr;
  // every process computed the same first target; the root's is the one
  move_wall(target_);
}

void CoupledSolver::move_wall(std::vector<dem::Vec3>& target) {
  if (domain_) {  // the root's target on every process (a sum of it and zeros: exact)
    std::vector<double> v(3 * target.size(), 0.0);
    if (domain_->rank() == 0)
      for (std::size_t k = 0; k < target.size(); ++k)
        for (int c = 0; c < 3; ++c) v[3 * k + c] = target[k][c];
    domain_->sum_all(v.data(), int(v.size()));
    for (std::size_t k = 0; k < target.size(); ++k) target[k] = dem::Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  }
  set_wall_motion(wall_mesh(), target, interval());
}

double CoupledSolver::interval() const { return prm_.substeps * sim_.params().dt; }

dem::TriangleMesh& CoupledSolver::wall_mesh() {
  return sim_.walls().meshes[std::size_t(sim_.walls().walls[std::size_t(wall_)].index)];
}

IntervalResult CoupledSolver::advance(const std::function<void()>& beside) {
  const bool synchronous = prm_.motion == WallMotion::synchronous;
  const double dt = sim_.params().dt, H = interval();
  if (synchronous) {
    // the structure first, t_j -> t_{j+1} under F_j (the loads set at the end of the previous
    // interval); the wall then moves from u_j to u_{j+1} over the interval
    std::swap(x_prev_, x_);
    if (stepping()) {
      obstacle_.do_timestep(H);
      surface_.evaluate(obstacle_.displacement().begin(), x_);
    }
    move_wall(x_);
  }
  // n DEM steps, the contacts' impulses summed
  impulse_.clear();
  for (int k = 0; k < prm_.substeps; ++k) {
    sim_.step();
    const dem::Wall& w = sim_.walls().walls[std::size_t(wall_)];
    impulse_.add_step(w.contacts, surface_, sim_.walls().meshes[std::size_t(w.index)], dt);
    if (observer_) observer_(sim_, w);
  }
  // the load J / H (summed over the processes): the structure's step (grains first) or its
  // second half kick (synchronous), then the wall's motion for the next interval
  if (domain_) impulse_.sum_over(*domain_);
  IntervalResult r;
  auto structure_part = [&] {
    if (synchronous) {
      obstacle_.apply_load_change(H);
    } else {
      obstacle_.do_timestep(H);
      hand_back_surface_motion(r);
    }
  };
  // (over several processes the root alone steps the structure; the others wait for its wall)
  if (stepping()) impulse_.apply_to(obstacle_, surface_, H);
  if (stepping() && beside) {
    // the caller's work beside the structure's: a task that the team's second thread takes;
    // the structure's sparse products and the caller's are row-block tasks either thread may
    // take, so the two threads share all of it; an exception is rethrown here
    std::exception_ptr error[2];
#pragma omp parallel num_threads(2) if (omp_get_max_threads() > 1)
#pragma omp single
    {
#pragma omp task shared(error, beside)
      {
        try {
          beside();
        } catch (...) {
          error[1] = std::current_exception();
        }
      }
      try {
        structure_part();
      } catch (...) {
        error[0] = std::current_exception();
      }
#pragma omp taskwait
    }
    for (const auto& e : error)
      if (e) std::rethrow_exception(e);
  } else if (stepping()) {
    structure_part();
  }
  if (!synchronous) move_wall(target_);  // (outside the threads: MPI from the main thread only)
  ++intervals_;
  r.time = sim_.time();
  r.mean_force = impulse_.impulse() / H;
  r.max_contacts = impulse_.max_contacts();
  balance_.contact_impulse += impulse_.impulse();
  if (synchronous) balance_.pending_impulse = 0.5 * impulse_.impulse();
  balance_.clamp_impulse += H * to_vec3(obstacle_.clamp_reaction());
  balance_.dem_work += impulse_.dem_work();
  update_balance();
  if (synchronous && stepping())
    r.interface_gap = interface_gap();  // round-off: the wall is where the structure is
  return r;
}

double CoupledSolver::interface_gap() {
  surface_.evaluate(obstacle_.displacement().begin(), x_);
  const dem::TriangleMesh& mesh = wall_mesh();
  double gap = 0;
  for (std::size_t k = 0; k < x_.size(); ++k) gap = std::max(gap, (x_[k] - mesh.vertices[k]).norm());
  return gap;
}

void CoupledSolver::run_until(double t) {
  const double eps = 1e-9 * sim_.params().dt;
  while (sim_.time() + interval() <= t + eps) advance();
}

void CoupledSolver::hand_back_surface_motion(IntervalResult& r) {
  const double H = interval();
  std::swap(x_prev_, x_);
  // interface error estimate: where the wall is now against where the structure is
  r.interface_gap = interface_gap();  // also evaluates x_ = X + u_{j+1}
  if (prm_.motion == WallMotion::predicted) {
    target_.resize(x_.size());
    for (std::size_t k = 0; k < x_.size(); ++k) target_[k] = 2.0 * x_[k] - x_prev_[k];
  } else if (prm_.motion == WallMotion::trial_step) {
    // the load of the next interval: held, F_{j+1} (prm_.trial_load_order 0), extrapolated
    // linearly, 2 F_{j+1} - F_j (order 1), or quadratically, 3 F_{j+1} - 3 F_j + F_{j-1}
    // (order 2); an order falls back to the one its history allows in the first intervals
    const dealii::Vector<double>& F = obstacle_.load();
    dealii::Vector<double> load(F);
    const bool have1 = previous_load_.size() == F.size();
    const bool have2 = have1 && previous_load2_.size() == F.size();
    if (prm_.trial_load_order == 2 && have2) {
      for (unsigned i = 0; i < F.size(); ++i)
        load[i] = 3.0 * (F[i] - previous_load_[i]) + previous_load2_[i];
    } else if (prm_.trial_load_order >= 1 && have1) {
      for (unsigned i = 0; i < F.size(); ++i) load[i] = 2.0 * F[i] - previous_load_[i];
    }
    previous_load2_.swap(previous_load_);
    previous_load_.assign(F.begin(), F.end());
    dealii::Vector<double> u_next;
    obstacle_.trial_displacement(H, load, u_next);
    surface_.evaluate(u_next.begin(), target_);
  } else {
    target_ = x_;
  }
}

CouplingBalance CoupledSolver::balance() const {
  CouplingBalance b = balance_;
  b.momentum = to_vec3(obstacle_.scheme_momentum());
  b.kinetic = obstacle_.kinetic_energy();
  b.strain = obstacle_.strain_energy();
  return b;
}

void CoupledSolver::update_balance() {
  balance_.structure_work = obstacle_.external_work();
  balance_.damping = obstacle_.damping_dissipation();
  const double work = sim_.walls().walls[std::size_t(wall_)].work;  // this process's grains'
  balance_.engine_wall_work = -(domain_ ? dem::sum_over(*domain_, work) : work);
}

void CoupledSolver::save_state(dem::io::Writer& out) const {
  out.vec(x_), out.vec(x_prev_);
  out.vec(previous_load_), out.vec(previous_load2_);
  out.pod(balance_);
  out.pod(intervals_);
}

void CoupledSolver::load_state(dem::io::Reader& in) {
  std::vector<dem::Vec3> x, x_prev;
  std::vector<double> previous_load, previous_load2;
  in.vec(x), in.vec(x_prev), in.vec(previous_load), in.vec(previous_load2);
  if (x.size() != x_.size() || x_prev.size() != x_.size())
    throw dem::Error("checkpoint '" + in.name() + "': the coupling state has " +
                     std::to_string(x.size()) + " surface vertices, this coupling " +
                     std::to_string(x_.size()) + " (set up the same obstacle and coupling first)");
  CouplingBalance b;
  long n = 0;
  in.pod(b), in.pod(n);
  x_ = std::move(x), x_prev_ = std::move(x_prev);
  previous_load_ = std::move(previous_load);
  previous_load2_ = std::move(previous_load2);
  balance_ = b;
  intervals_ = n;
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
