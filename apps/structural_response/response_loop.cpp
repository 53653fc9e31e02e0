// A structural-response case's time loop:
//   1. deposition behind the closed gate with the plain DEM scene (no obstacle wall: no grain can
//      reach it), gate opened when KE < ratio * sum(m) |g| d_mean (as drag_study);
//   2. flow: plain DEM steps until the first bead is Coupling/Start distance upstream of the
//      plate's face, then coupled intervals (n DEM steps + one Newmark step of H = n dt);
//   3. the reduction (response_reduction.cpp) after the final checkpoint.
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>

#include "checkpoint_file.h"
#include "response_case.h"
#include "text_format.h"

namespace structural_response {

using apps_text::hms;
using apps_text::num;
using dem::Vec3;

namespace {
Vec3 vec(const dealii::Tensor<1, 3>& t) { return {t[0], t[1], t[2]}; }
}  // namespace

CaseResult ResponseCase::run() {
  dem::Simulation& sim = *scene_.sim;
  last_checkpoint_ = std::chrono::steady_clock::now();
  start();
  last_progress_ = std::chrono::steady_clock::now();
  steps_at_last_progress_ = sim.step_count();
  if (!resume_ && k_vtk_ > 0) snapshot();
  progress(true);
  while (true) {
    if (st_.phase == 1 && flow_t() >= p_.flow_time - 0.5 * dt_) break;
    advance();
    const long s = sim.step_count();
    if (st_.phase == 0)
      deposition_check(s);
    else
      flow_events(s);
    if (k_vtk_ > 0 && s >= st_.next_vtk) {
      snapshot();
      while (s >= st_.next_vtk) st_.next_vtk += k_vtk_;
    }
    progress(false);
    if (p_.checkpoint_minutes > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count() >=
            60 * p_.checkpoint_minutes)
      save_checkpoint();
    if (p_.stop_at_step > 0 && s >= p_.stop_at_step) {  // test hook: an interruption
      save_checkpoint();
      std::cout << tag_ << "stopped at step " << s << " (stop_at_step); checkpoint in "
                << ckpt_dir_ << std::endl;
      CaseResult stopped;
      stopped.stopped = true;
      return stopped;
    }
  }
  progress(true);
  save_checkpoint();  // a finished case resumes straight into this reduction
  return result(reduce());
}

// One coupled interval, or the deposition's steps up to the next check, or one DEM step of the
// uncoupled flow.
void ResponseCase::advance() {
  dem::Simulation& sim = *scene_.sim;
  if (coupler_) {
    const double t0 = plate_->time();
    // the recovered stress's envelope of the state this interval starts from (the previous
    // interval's result), every interval, on the background thread while this interval runs
    if (envelope_pending_) {
      envelope_job_.wait();  // the previous one is folded in: its copy is free
      envelope_u_ = plate_->displacement();
      envelope_job_.start([this, t0] { plate_->update_stress_envelope(envelope_u_, t0); });
    }
    const coupling::IntervalResult r = coupler_->advance();
    envelope_pending_ = true;
    if (recorder_.is_open()) recorder_.append(t0, coupler_->last_impulse());
    bins_.add(coupler_->last_impulse(), H_, flow_t());
    // for the surface traction series (mean since the last snapshot)
    coupler_->last_impulse().add_by_triangle(st_.surface_J);
    st_.surface_T += H_;
    const Vec3 u = vec(plate_->tip_displacement());
    if (u.norm() > st_.max_defl) st_.max_defl = u.norm(), st_.max_defl_t = flow_t();
    st_.max_defl_x = std::max(st_.max_defl_x, std::abs(u.x()));
    st_.max_reaction = std::max(st_.max_reaction, vec(plate_->clamp_reaction()).norm());
    const Vec3 M = vec(plate_->clamp_moment());
    st_.max_bending = std::max(st_.max_bending, std::hypot(M.x(), M.z()));
    st_.max_torque = std::max(st_.max_torque, std::abs(M.y()));
    st_.max_nominal_root = std::max(st_.max_nominal_root, std::abs(plate_->nominal_root_stress()));
    st_.max_gap = std::max(st_.max_gap, r.interface_gap);
  } else if (st_.phase == 0) {
    // deposition: nothing looks at the grains between the checks below, so one run() to the
    // next of them (its fused kicks, bitwise the same as step by step)
    const long now = sim.step_count();
    long k = k_sample_ - now % k_sample_;
    if (k_vtk_ > 0) k = std::min(k, std::max(1L, st_.next_vtk - now));
    if (p_.stop_at_step > 0) k = std::min(k, std::max(1L, p_.stop_at_step - now));
    sim.run(k);
  } else {
    sim.step();
    if (obstacle_wall_) on_step(*obstacle_wall_);
  }
}

void ResponseCase::flush_envelope() {
  if (!plate_) return;
  envelope_job_.wait();
  if (!envelope_pending_) return;
  plate_->update_stress_envelope();
  envelope_pending_ = false;
}

// every DEM step of the flow: impulse and peak of the grains' force on the obstacle
void ResponseCase::on_step(const dem::Wall& w) {
  st_.impulse += w.force * dt_;
  if (w.force.x() > st_.peak_force) st_.peak_force = w.force.x(), st_.peak_force_t = flow_t();
}

void ResponseCase::deposition_check(long s) {
  if (s % k_sample_ != 0) return;
  dem::Simulation& sim = *scene_.sim;
  double ke = 0;
  const auto& P = sim.particles();
  for (std::size_t i = 0; i < P.size(); ++i) ke += 0.5 * P.m[i] * P.v[i].squaredNorm();
  const bool settled = sim.time() >= p_.deposition_min_time &&
                       ke < p_.deposition_ke_ratio * st_.potential_scale;
  if (settled || sim.time() >= p_.deposition_max_time) {
    std::cout << tag_ << "deposition over at t = " << num(sim.time()) << " s (KE " << num(ke)
              << " J = " << num(ke / st_.potential_scale) << " x the potential scale"
              << (settled ? "" : "; maximum time reached") << "); the gate opens" << std::endl;
    open_gate(true);
  }
}

void ResponseCase::open_gate(bool save_deposit) {
  dem::Simulation& sim = *scene_.sim;
  if (save_deposit) {  // the deposit as drag_study writes it: before any mesh wall
    std::filesystem::create_directories(ckpt_dir_);
    apps_ckpt::atomic_write(ckpt_dir_ + "/deposit.ckpt",
                            [&](const std::string& tmp) { sim.save_checkpoint(tmp); });
  }
  if (!elastic_ && p_.rigid_mesh) add_rigid_mesh();
  canal::open_gate(sim, p_.scene, scene_.geom);
  const long s = sim.step_count();
  st_.phase = 1, st_.gate_step = s, st_.gate_time = sim.time();
  st_.next_sample = s + k_sample_, st_.next_profile = s + k_profile_;
}

// the flow: the coupling switched on when the first bead nears the plate, samples, profiles
void ResponseCase::flow_events(long s) {
  const auto& P = scene_.sim->particles();
  if (elastic_ && !coupler_ && (s - st_.gate_step) % k_sample_ == 0) {
    bool near = false;
    for (std::size_t i = 0; i < P.size() && !near; ++i)
      near = P.x[i].x() > scene_.geom.face_x - p_.start_distance;
    if (near) {
      make_coupler();
      st_.coupling_time = flow_t();
      std::cout << tag_ << "coupling on at t_gate+" << num(st_.coupling_time)
                << " s (a bead within " << p_.start_distance << " m of the plate)" << std::endl;
    }
  }
  while (s >= st_.next_sample) sample(), st_.next_sample += k_sample_;
  if (s >= st_.next_profile) {
    st_.S.profile_t.push_back(flow_t());
    st_.S.velocity.push_back(dem::velocity_profile(P, window_, dy_, nb_));
    st_.S.phi.push_back(dem::solid_fraction_profile(P, window_, dyp_, nl_));
    while (s >= st_.next_profile) st_.next_profile += k_profile_;
  }
}

void ResponseCase::progress(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_progress_).count();
  if (!force && since < p_.progress_seconds) return;
  last_progress_ = now;
  const dem::Simulation& sim = *scene_.sim;
  // the rate since the previous line, not since the start: a step's cost changes as the canal
  // fills and empties and when the coupling starts, and the ETA follows the current one
  const long steps = sim.step_count();
  const double rate = since > 0 && steps > steps_at_last_progress_
                          ? double(steps - steps_at_last_progress_) / since : 0;
  steps_at_last_progress_ = steps;
  const double remaining = st_.phase == 0
      ? std::max(0.0, p_.deposition_max_time - sim.time()) + p_.flow_time
      : std::max(0.0, p_.flow_time - flow_t());
  std::cout << tag_ << "t = " << std::fixed << std::setprecision(4) << sim.time() << " s  "
            << (st_.phase == 0 ? std::string("deposition") : "flow t_gate+" + num(flow_t(), 3) + " s")
            << std::defaultfloat << (coupler_ ? "  coupled" : "") << "  in canal "
            << sim.particles().size() << "  F_x "
            << num(obstacle_wall_ ? obstacle_wall_->force.x() : 0.0) << " N";
  if (plate_) std::cout << "  tip u_x " << num(plate_->tip_displacement()[0]) << " m";
  std::cout << "  " << std::lround(rate) << " steps/s  ETA " << (st_.phase == 0 ? "<= " : "")
            << hms(rate > 0 ? remaining / dt_ / rate : CaseState::kNaN) << std::endl;
}

}  // namespace structural_response
