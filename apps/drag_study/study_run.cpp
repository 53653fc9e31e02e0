// The drag study's time loop: deposition behind the closed gate until the kinetic energy falls
// below Deposition kinetic energy ratio x sum(m) |g| d_mean, then the flow for Flow time; between
// two events (sample, profile, snapshot, end) the engine runs in one Simulation::run call.
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>

#include "checkpoint_file.h"
#include "study.h"
#include "text_format.h"

namespace drag_study {

using apps_text::hms;
using apps_text::num;

std::string DragStudy::run(bool resume) {
  setup_scene();
  auto& sim = *scene_.sim;
  if (root())
    std::cout << "[drag_study] preset " << prm_.preset << ": " << sim.particles().size()
              << " beads, canal " << prm_.scene.tank_length << " + " << prm_.scene.flow_length
              << " m x " << prm_.scene.width << " m at " << prm_.scene.slope_deg << " deg, obstacle "
              << (prm_.scene.obstacle ? prm_.scene.obstacle_shape : std::string("none"))
              << " h_o = " << prm_.scene.h_o << " m, l_o = " << prm_.scene.l_o << " m\n"
              << "[drag_study] dt = " << sim.params().dt << " s = " << prm_.scene.dt_fraction
              << " x critical " << scene_.dt_critical << " s (" << scene_.dt_reason << "); "
              << omp_get_max_threads() << " threads"
              << (domain_ ? " x " + std::to_string(domain_->size()) + " processes (slabs along x)"
                          : std::string())
              << std::endl;
  if (root()) std::filesystem::create_directories(out_ + "/vtk");
  if (resume) {
    load_checkpoint();
  } else {
    if (prm_.deposit_file.empty()) {
      sim.setup();  // the lattice behind the gate (or a replay's empty short canal)
    } else {
      // the deposit's beads and state; this run's obstacle in place of the deposit's (read
      // before anything is written: a deposit that does not fit leaves the folder as it was)
      sim.load_checkpoint(prm_.deposit_file, {"obstacle"});
      if (root())
        std::cout << "[drag_study] deposit " << prm_.deposit_file << ": " << sim.particles().size()
                  << " beads at t = " << num(sim.time()) << " s" << std::endl;
    }
    if (root()) apps_ckpt::write_text(out_ + "/parameters.prm", prm_text_);
    const auto& P = observe();
    if (root()) balance_.init(P);
    if (k_vtk_ > 0) write_snapshot();
    if (!prm_.deposit_file.empty()) open_gate();
    if (source_) {  // the flow starts at once, at the recorded run's gate opening
      st_.phase = 1;
      st_.gate_step = sim.step_count();
      st_.gate_time = sim.time();
    }
  }
  start_ = last_progress_ = last_checkpoint_ = std::chrono::steady_clock::now();
  steps_at_last_progress_ = sim.step_count();
  progress(true);
  while (st_.phase < 2) {
    // the replayed grains due at this call (every Inflow interval): entered just before the
    // engine runs on (the lists are rebuilt there), after this step's measurements and checkpoint
    // (a resumed run enters them here again; a second call at the same step adds none)
    if (source_ && st_.phase == 1 && (sim.step_count() - st_.gate_step) % k_inflow_ == 0)
      balance_.insert_last(sim, source_->inject(sim));
    sim.run(steps_to_next_event());
    const long s = sim.step_count();
    if (st_.phase == 0 && s % k_sample_ == 0) deposition_check();
    if (st_.phase == 1) {
      const long sf = s - st_.gate_step;
      if (recorder_ && sf % k_inflow_ == 0) recorder_->observe(sim);
      if (sf % k_sample_ == 0) sample_load_and_thickness();
      if (sf % k_profile_ == 0) sample_profiles();
      if (flow_time_now() >= prm_.flow_time - 0.5 * sim.params().dt) st_.phase = 2;
    }
    if (k_vtk_ > 0 && s % k_vtk_ == 0) write_snapshot();
    progress(false);
    if (checkpoint_due()) save_checkpoint();
  }
  progress(true);
  save_checkpoint();
  const auto& P = observe();  // the end state for the results (obstacle faces, counts)
  if (root()) balance_.check(P, sim.time(), removed_seen(), inserted_seen());
  audit_momentum();
  if (root()) write_results(reduce());
  return out_ + "/summary.json";
}

bool DragStudy::checkpoint_due() {
  if (!(prm_.checkpoint_minutes > 0)) return false;
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count();
  const bool due = since >= 60 * prm_.checkpoint_minutes;
  // every process must save at the same step: the root's clock decides
  return domain_ ? dem::sum_over(*domain_, root() && due ? 1.0 : 0.0) > 0 : due;
}

void DragStudy::audit_momentum() {
  auto& sim = *scene_.sim;
  if (domain_) {
    end_momentum_ = dem::sum_momentum(sim, *domain_, end_p_);
  } else {
    end_momentum_ = sim.momentum();
    end_p_ = sim.total_momentum();
  }
}

void DragStudy::deposition_check() {
  const double t = scene_.sim->time();
  const double ke = kinetic_energy();
  const bool settled = t >= prm_.deposition_min_time && ke < prm_.deposition_ke_ratio * potential_scale_;
  if (settled || t >= prm_.deposition_max_time) {
    if (root())
      std::cout << "[drag_study] deposition over at t = " << num(t) << " s: kinetic energy "
              << num(ke) << " J = " << num(ke / potential_scale_) << " x the potential scale "
              << num(potential_scale_) << " J (criterion " << prm_.deposition_ke_ratio << ")"
              << (settled ? "" : "; maximum time reached") << "; the gate opens" << std::endl;
    open_gate();
  }
}

void DragStudy::open_gate() {
  auto& sim = *scene_.sim;
  const auto& P = observe();
  const canal::DepositVolume v = canal::deposit_volume(P, scene_.geom, 2 * d_mean_);
  st_.deposit_bulk = v.bulk, st_.deposit_solid = v.solid;  // (the root's counts)
  if (root())
    std::cout << "[drag_study] deposit: bulk volume " << num(1e3 * v.bulk) << " l, solid "
            << num(1e3 * v.solid) << " l (solid fraction " << num(v.solid / v.bulk)
            << "); the gate rises to " << num(prm_.scene.gate_opening) << " m in "
            << num(prm_.scene.gate_opening_time) << " s" << std::endl;
  if (root()) std::filesystem::create_directories(out_ + "/checkpoint");
  sim.save_checkpoint(out_ + "/checkpoint/deposit.ckpt");
  canal::open_gate(sim, prm_.scene, scene_.geom);
  st_.phase = 1;
  st_.gate_step = sim.step_count();
  st_.gate_time = sim.time();
}

long DragStudy::steps_to_next_event() const {
  const auto& sim = *scene_.sim;
  const long s = sim.step_count();
  long k = k_sample_ - s % k_sample_;
  if (st_.phase == 1) {
    const long sf = s - st_.gate_step;
    k = std::min(k_sample_ - sf % k_sample_, k_profile_ - sf % k_profile_);
    if (recorder_ || source_) k = std::min(k, k_inflow_ - sf % k_inflow_);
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
  if (!root() || (!force && since < prm_.progress_seconds)) return;
  const auto& sim = *scene_.sim;
  // the rate since the previous line, not since the start: a step's cost changes as the canal
  // fills and empties, and the ETA follows the current one
  const long steps = sim.step_count();
  const double rate = since > 0 && steps > steps_at_last_progress_
                          ? double(steps - steps_at_last_progress_) / since : 0;
  steps_at_last_progress_ = steps;
  const double dt = sim.params().dt;
  double remaining;  // simulated seconds left (deposition: up to its maximum time)
  if (st_.phase == 0)
    remaining = std::max(0.0, prm_.deposition_max_time - sim.time()) + prm_.flow_time;
  else
    remaining = std::max(0.0, prm_.flow_time - flow_time_now());
  const double eta = rate > 0 ? remaining / dt / rate : std::numeric_limits<double>::quiet_NaN();
  // over several processes: the counts of the last observation (a sample, a snapshot)
  const std::size_t in_canal = domain_ ? seen_.particles.size() : sim.particles().size();
  const std::size_t removed = removed_seen();
  std::cout << "[drag_study] t = " << std::fixed << std::setprecision(4) << sim.time() << " s  "
            << (st_.phase == 0 ? "deposition" : "flow t_gate+" + num(flow_time_now(), 3) + " s")
            << std::defaultfloat << "  in canal " << in_canal << " (removed " << removed << ")  " << std::lround(rate) << " steps/s  "
            << "ETA " << (st_.phase == 0 ? "<= " : "") << hms(eta) << std::endl;
  last_progress_ = now;
}

}  // namespace drag_study
