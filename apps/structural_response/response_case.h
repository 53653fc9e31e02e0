#pragma once
// One case of the structural-response study (response_run.h: run_case), as the phases of a class,
// one source file each:
//   response_scene.cpp       the canal, the plate, the sub-cycling n, the schedules, the coupler
//   response_loop.cpp        the time loop: deposition, gate, plain DEM flow, coupled intervals
//   response_sampling.cpp    load, response and flow samples, VTK snapshots
//   response_checkpoint.cpp  the case's checkpoint (engine, plate, coupler, bins, CaseState)
//   response_reduction.cpp   steady phase, approaching flow (alpha, Fr), quasi-static reference
//   response_output.cpp      CSV histories, the summary and the console report
// App-internal: the tests and main use response_run.h.
#include <structure/elastic_obstacle.h>

#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "background_job.h"
#include "canal_scene.h"
#include "coupling/coupled_solver.h"
#include "coupling/load_recording.h"
#include "dem/measure.h"
#include "paper_rules.h"
#include "response_analysis.h"
#include "response_run.h"

namespace structural_response {

/// The histories sampled every Measurements/Sample interval of the flow, and the window's profiles.
struct Samples {
  std::vector<double> t, fx, fy, fz, fn, contacts, rx, ry, rz, ux, uy, uz, vm, h_top;
  /// clamp moments about the base centre: bending |(M_x, M_z)| and torque M_y (N m)
  std::vector<double> bending, torque;
  /// the upstream face's nominal root stress 6 M_b / (w t^2) and the hot-spot stress of largest
  /// magnitude at the clamp (structure/stress_recovery.h; Pa, tension > 0)
  std::vector<double> nominal_root, hot_spot;
  std::vector<double> profile_t;
  std::vector<dem::BinnedProfile> velocity;
  std::vector<dem::SliceProfile> phi;
};

// Everything a case accumulates besides what the engine, the plate, the coupler and the load bins
// hold (they save their own state): the contents of <case>/checkpoint/case.ckpt.
struct CaseState {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int phase = 0;                ///< 0 deposition, 1 flow
  long gate_step = -1;          ///< step at which the gate opened
  double gate_time = 0;         ///< s
  double coupling_time = kNaN;  ///< s after the gate when the coupling started
  double potential_scale = 0;   ///< sum m |g| d_mean of the beads at the start (deposition rule)
  Samples S;
  dem::Vec3 impulse = dem::Vec3::Zero();  ///< sum of F dt over the flow's DEM steps (N s)
  double peak_force = 0, peak_force_t = kNaN;
  double max_defl = 0, max_defl_x = 0, max_defl_t = kNaN, max_reaction = 0, max_gap = 0;
  /// largest base bending moment and torque over the coupled intervals (N m)
  double max_bending = 0, max_torque = 0;
  /// largest |nominal root stress| over the coupled intervals (Pa); the recovered stress's
  /// envelope (peak, hot-spot stress and range) is the plate's own state
  double max_nominal_root = 0;
  std::uint64_t recording_bytes = 0;  ///< size of interface_loads.bin at the checkpoint
  structure::StressPeak peak_vm;
  double peak_vm_t = kNaN;
  std::vector<std::pair<double, std::string>> vtk_particles;
  std::vector<std::pair<double, std::string>> vtk_surface;  ///< contact tractions on the plate
  std::vector<dem::Vec3> surface_J;  ///< per interface triangle: impulse since the last snapshot (N s)
  double surface_T = 0;              ///< time those impulses cover (s)
  long next_vtk = 0, next_sample = 0, next_profile = 0;  ///< steps of the next events
  double wall_seconds = 0;      ///< wall time of the runs before the last --resume (s)
  // canal::MassBalance's checkpoint fields (as drag_study saves them)
  std::vector<double> mass_of_id;
  std::vector<char> present;
  std::size_t mb_inserted = 0, mb_removed = 0;
  double mb_mass_inserted = 0, mb_mass_removed = 0;
  double mass_in_canal = 0;     ///< at the last MassBalance::check (restore() does not take it)
};

/// The case's checkpoint in `dir` (response_checkpoint.cpp): engine-<step>.ckpt,
/// structure-<step>.ckpt (when there is a plate), case.ckpt, each through a temporary file,
/// case.ckpt last (it names the step), then the other steps' files removed.
void save_case(const std::string& dir, const std::string& prm_text, const dem::Simulation& sim,
               const structure::ElasticObstacle* plate, const coupling::CoupledSolver* coupler,
               const LoadBins& bins, const CaseState& st, double wall_total, bool rigid_mesh);
/// Continues a case from its checkpoint in `dir`, in the resume order of coupled_solver.h;
/// add_rigid_mesh() is called before the engine loads when the case had added its static mesh.
void load_case(const std::string& dir, const std::string& prm_text, const std::string& tag,
               dem::Simulation& sim, structure::ElasticObstacle* plate,
               const std::function<coupling::CoupledSolver&()>& make_coupler,
               const std::function<void()>& add_rigid_mesh, LoadBins& bins, CaseState& st);

/// The samples reduced to the designer's numbers (response_reduction.cpp); NaN where not
/// measurable.
struct CaseReduction {
  std::vector<double> avg;           ///< moving average of the x contact force (N)
  drag::SteadyPhase steady;
  std::string steady_source;
  dem::SeriesStats Fs, Fns;          ///< x force of all contacts, of their normal parts
  // approaching flow at the window
  double h_top = 0, h_ref = 0, ux = 0, uf = 0, phim = 0, alpha = 0, alpha_full = 0, Fr = 0;
  std::string flow_note;
  // quasi-static reference and dynamic amplification
  StaticResponse qs;
  double pf = 0, pf_stress = 0, pf_steady = 0;
  double bending_steady = 0;  ///< mean base bending moment over the steady phase (N m)
  std::vector<LoadPoint> loads;      ///< steady-phase mean interface loads
  coupling::CouplingBalance bal;
};

class ResponseCase {
 public:
  /// elastic = false: the rigid box reference. resume: continue from out/checkpoint.
  ResponseCase(const ResponseParams& p, const std::string& out, bool elastic,
               const std::string& prm_text, bool resume);
  CaseResult run();

 private:
  // scene
  void print_setup() const;
  void start();
  /// The deposit is settled (or loaded): checkpoint/deposit.ckpt when settled here, the rigid
  /// mesh wall added, the gate opened, the flow phase begins.
  void open_gate(bool save_deposit);
  void add_rigid_mesh();
  coupling::CoupledSolver& make_coupler();
  void refresh_wall();
  double flow_t() const;
  double wall_total() const;  ///< s, the runs before a --resume included
  // loop
  void advance();
  void deposition_check(long s);
  void flow_events(long s);
  void on_step(const dem::Wall& w);
  void progress(bool force);
  // sampling
  void sample();
  void snapshot();
  void surface_snapshot(int k);
  // checkpoint
  void save_checkpoint();
  // reduction
  CaseReduction reduce() const;
  void reduce_flow(CaseReduction& r) const;
  void reduce_structure(CaseReduction& r) const;
  // output
  void write_histories(const CaseReduction& r) const;
  CaseResult result(const CaseReduction& r) const;
  void fill_summary(const CaseReduction& r, CaseResult& res) const;
  void report(const CaseReduction& r, CaseResult& res) const;

  const std::chrono::steady_clock::time_point wall_start_;
  ResponseParams p_;
  const std::string out_;
  const bool elastic_;
  const std::string prm_text_;
  const bool resume_;
  const std::string tag_, ckpt_dir_;
  canal::CanalScene scene_;
  double dt_ = 0, d_mean_ = 0;
  // the structure and the sub-cycling
  structure::Parameters sp_;
  std::unique_ptr<structure::ElasticObstacle> plate_;
  std::vector<double> modes_hz_;  ///< the plate's six lowest natural frequencies (Hz)
  double T_c_ = 0;  ///< grain-obstacle contact duration (s)
  int n_ = 1;       ///< DEM steps per structure step
  double H_ = 0;    ///< structure step n dt (s)
  std::unique_ptr<coupling::CoupledSolver> coupler_;
  coupling::LoadRecorder recorder_;  ///< Coupling/Record loads
  bool loading_ = false;             ///< in load_case (the recorder resumes, not opens)
  int rigid_mesh_wall_ = -1;         ///< Response/Rigid obstacle = mesh: the static mesh wall
  int rigid_wall() const;            ///< the rigid case's obstacle wall
  std::string recording_path() const;
  LoadBins bins_;
  // schedules (multiples of n, so coupled intervals hit them) and the flow window
  long k_sample_ = 1, k_profile_ = 1, k_vtk_ = 0;
  dem::Window window_;
  double dy_ = 0, dyp_ = 0;
  std::size_t nb_ = 0, nl_ = 0;
  // state of the run (saved in the checkpoint with the engine's, the plate's, the coupler's)
  CaseState st_;
  canal::MassBalance mass_;
  const dem::Wall* obstacle_wall_ = nullptr;
  // the stress envelope (every coupled interval's new state, once): the state an interval starts
  // from is folded in on the background thread (background_job.h) while that interval runs, from
  // a copy of its displacement; envelope_pending_: the current state is not in the envelope yet
  // (flush_envelope waits for the background job and folds it in before anything reads or saves
  // the envelope: a snapshot, a checkpoint, the reduction)
  bool envelope_pending_ = false;
  dealii::Vector<double> envelope_u_;
  void flush_envelope();
  std::chrono::steady_clock::time_point last_checkpoint_, last_progress_;
  long steps_at_last_progress_ = 0;  // the step of the last progress line (its rate)
  // last: joined before the plate it works on is destroyed
  apps_bg::BackgroundJob envelope_job_;
};

}  // namespace structural_response
