#pragma once
// The drag study of Favier et al. 2009: build the canal, deposit the beads behind the gate, open
// it, let the flow hit the obstacle, sample the paper's measurements, and at the end pick the
// steady phase and reduce the samples to the paper's numbers (h_top, profiles, D_c, Cd, Fr).
// The physics is in dem/ (engine and measure.h) and apps/common (paper_rules.h); this class only
// schedules, stores and writes. Its phases, one source file each:
//   study_scene.cpp       the canal, the windows and the schedules (setup_scene)
//   study_run.cpp         the time loop: deposition, gate, flow, progress (run)
//   study_sampling.cpp    load, thickness and profile samples, VTK snapshots
//   study_checkpoint.cpp  the study's checkpoint next to the engine's
//   study_analysis.cpp    steady phase, time averages, D_c, Cd by eq. (8), Fr by eq. (2) (reduce)
//   study_output.cpp      CSV files, summary.json, the console report, the plots (write_results)
#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "canal_scene.h"
#include "dem/gather.h"
#include "dem/measure.h"
#include "paper_rules.h"
#include "results_io.h"
#include "study_parameters.h"
#include "vtk_output.h"
#include "inflow.h"

#include <memory>

namespace drag_study {

using canal::StudyParams;

/// The samples a profile sample time holds, in the order of the windows.
struct ProfileSample {
  double t = 0;                               ///< s since the gate opened
  std::vector<dem::BinnedProfile> wall;       ///< 2 per paper window: z = 0, z = W
  std::vector<dem::BinnedProfile> centre;     ///< per paper window
  std::vector<dem::BinnedProfile> basal;      ///< per paper window
  std::vector<dem::SliceProfile> phi;         ///< per paper window
  std::vector<dem::BinnedProfile> fine_v;     ///< per fine window
  std::vector<dem::SliceProfile> fine_phi;    ///< per fine window
  /// basal lateral profiles for D_c: [length][influence window, then reference window]
  std::vector<std::vector<dem::BinnedProfile>> dc_basal;
};

/// Everything the study accumulates (saved in the app's checkpoint next to the engine's).
struct StudyState {
  int phase = 0;                 ///< 0 deposition, 1 flow, 2 done
  long gate_step = -1;           ///< step at which the gate opened
  double gate_time = 0;          ///< s
  double deposit_bulk = 0, deposit_solid = 0;  ///< the deposit when the gate opened (m^3)
  double wall_seconds = 0;       ///< wall time of the runs before the last --resume (s)
  // load samples (every sample interval of the flow phase)
  std::vector<double> t;                   ///< s since the gate opened
  std::vector<double> f_normal;            ///< x component of the resultant normal force (N)
  std::vector<dem::Vec3> f_total;          ///< resultant force of all contacts (N)
  std::vector<int> n_contacts;
  std::vector<double> tractions;           ///< 6 faces x (pressure, shear xyz) per sample
  std::vector<std::vector<double>> h_paper;  ///< [window][sample] h_top (m), NaN if none
  std::vector<std::vector<double>> h_fine;   ///< [fine window][sample]
  std::vector<ProfileSample> profiles;
  std::vector<std::pair<double, std::string>> vtk_particles, vtk_obstacle;
  // mass balance
  std::vector<double> mass_of_id;
  std::vector<char> present;
  std::size_t mb_inserted = 0, mb_removed = 0;
  double mb_mass_inserted = 0, mb_mass_removed = 0;
};

/// The samples reduced to the paper's numbers (study_analysis.cpp); NaN where not measurable.
struct Reduction {
  double wall_total = 0;                    ///< s, the runs before a --resume included
  std::vector<double> avg;                  ///< moving average of the normal load (N)
  drag::SteadyPhase steady;
  std::string steady_source;
  dem::SeriesStats Fs, As;                  ///< raw load and its moving average over the phase
  double scatter = 0;                       ///< raw scatter around the moving average
  std::vector<drag::ThicknessRow> trows;    ///< h_top per paper window
  // time averages over the steady phase (per paper window, per fine window)
  std::vector<dem::ProfileAverage> wall, centre, basal, fine_v;
  std::vector<dem::SliceProfileAverage> phi, fine_phi;
  std::size_t n_prof = 0;                   ///< profile samples in the steady phase
  // centre line at the fine windows
  std::vector<double> dist, ucl, hcl, hcl_std;
  std::optional<double> dc;                 ///< detected D_c (m), the paper's rule
  std::string dc_note;
  /// the paper's rule per window length (first: the headline) and drop (3, 5 -> influence_drop,
  /// 10 %): D_c (m, NaN when not detected); the shape indices and the reference, per length
  std::vector<std::array<double, 3>> dc_by_length;
  std::vector<std::vector<double>> shape;   ///< [length][influence window]
  std::vector<double> shape_ref;            ///< [length]
  std::optional<double> dc_centreline;      ///< the centre-line velocity rule (secondary)
  double Dc = 0;                            ///< D_c used (m)
  std::size_t kdc = 0;                      ///< fine window nearest D_c
  // eq. (8) and eq. (2) at D_c
  double h_top = 0, h_ref = 0, ux = 0, uf = 0, phim = 0, Cd = 0, Fr = 0, Fr_gcos = 0;
  std::string cd_note;
  bool in_steady(double t) const { return t >= steady.t0 && t <= steady.t1; }
};

class DragStudy {
 public:
  DragStudy(const StudyParams& prm, const std::string& output_dir, const std::string& prm_text);
  /// Runs (or, with resume, continues from the checkpoint in the output folder) and writes the
  /// results. Returns the summary path.
  std::string run(bool resume);
  /// summary.json's entries, once run() has written them.
  const drag::Summary& summary() const { return summary_; }

 private:
  // scene
  void setup_scene();
  double kinetic_energy() const;
  double flow_time_now() const;
  // processes (apps/common/processes.h): over several every call below that reads the state is
  // collective, and only the root measures and writes
  bool root() const { return !domain_ || domain_->rank() == 0; }
  /// The whole scene's particles at this step: the simulation's own on one process; over
  /// several, gathered on the root (empty elsewhere; once a step).
  const dem::ParticleStore& observe();
  /// The obstacle's recorded contacts and load, the removal and insertion counts, of the last
  /// observe() (on the root).
  const std::vector<dem::WallContactRecord>& obstacle_contacts() const;
  dem::Vec3 obstacle_force() const;
  int obstacle_contacts_count() const;
  std::size_t removed_seen() const;
  std::size_t inserted_seen() const;
  /// Whether the checkpoint interval has passed (decided by the root for all processes).
  bool checkpoint_due();
  // run
  void deposition_check();
  void open_gate();
  void progress(bool force);
  /// Steps until the next one after which the loop observes something (a sample, a profile, a
  /// snapshot, the end of the flow phase): the loop runs them in one Simulation::run call.
  long steps_to_next_event() const;
  // sampling
  void sample_load_and_thickness();
  void sample_profiles();
  void write_snapshot();
  // checkpoint
  void save_checkpoint();
  void load_checkpoint();
  // analysis
  Reduction reduce() const;
  void reduce_profiles(Reduction& r) const;
  void reduce_at_influence_zone(Reduction& r) const;
  // output
  void write_results(const Reduction& r) const;
  void write_tables(const Reduction& r) const;
  void write_obstacle_faces(const Reduction& r) const;
  void write_summary(const Reduction& r) const;
  void report(const Reduction& r) const;
  void plots() const;
  /// The engine's impulse audit at the end, over all processes (collective).
  void audit_momentum();

  StudyParams prm_;  // a copy: a replay sets its scene's domain_start
  std::string out_, prm_text_;
  canal::CanalScene scene_;
  canal::MassBalance balance_;
  /// Measurements/Inflow record distance > 0: the grains crossing its section (inflow.bin)
  std::unique_ptr<inflow::InflowRecorder> recorder_;
  /// Time/Inflow file: the replayed inflow of the short canal
  std::unique_ptr<inflow::InflowSource> source_;
  double section_x_ = 0;  ///< a replay's recorded section (m)
  StudyState st_;
  std::shared_ptr<dem::Domain> domain_;  ///< the slabs over several processes, else null
  dem::GatheredState seen_;              ///< observe()'s gathered state (several processes)
  long seen_step_ = -1;                  ///< the step of the last observe()
  dem::MomentumLedger end_momentum_;     ///< audit_momentum(): the ledger and the momentum now
  dem::Vec3 end_p_ = dem::Vec3::Zero();
  dem::Box box_;
  double d_mean_ = 0;
  std::vector<drag::MeasurementWindow> paper_w_, fine_w_;
  /// D_c windows: [length][influence windows, then reference windows]
  std::vector<std::vector<drag::MeasurementWindow>> dc_w_;
  long k_sample_ = 1, k_profile_ = 1, k_vtk_ = 0;
  long k_inflow_ = 1;  ///< steps between the inflow's recording or replay calls
  std::chrono::steady_clock::time_point start_, last_progress_, last_checkpoint_;
  long steps_at_last_progress_ = 0;  // the step of the last progress line (its rate)
  double potential_scale_ = 0;
  mutable drag::Summary summary_;  ///< what write_summary wrote
};

}  // namespace drag_study
