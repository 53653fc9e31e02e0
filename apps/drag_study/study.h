#pragma once
// The drag study of Favier et al. 2009: build the canal, deposit the beads behind the gate, open
// it, let the flow hit the obstacle, sample the paper's measurements, and at the end pick the
// steady phase and reduce the samples to the paper's numbers (h_top, profiles, D_c, Cd, Fr).
// The physics is in dem/ (engine and measure.h) and apps/common (paper_rules.h); this
// class only schedules, stores and writes.
#include <chrono>
#include <string>
#include <vector>

#include "canal_scene.h"
#include "dem/measure.h"
#include "paper_rules.h"
#include "study_parameters.h"
#include "vtk_output.h"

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
};

/// Everything the study accumulates (saved in the app's checkpoint next to the engine's).
struct StudyState {
  int phase = 0;                 ///< 0 deposition, 1 flow, 2 done
  long gate_step = -1;           ///< step at which the gate opened
  double gate_time = 0;          ///< s
  double wall_seconds = 0;       ///< wall time of the previous sessions (s)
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

class DragStudy {
 public:
  DragStudy(const StudyParams& prm, const std::string& output_dir, const std::string& prm_text);
  /// Runs (or, with resume, continues from the checkpoint in the output folder) and writes the
  /// results. Returns the summary path.
  std::string run(bool resume);

 private:
  void setup_scene();
  void deposition_check();
  void open_gate();
  void sample_load_and_thickness();
  void sample_profiles();
  void write_snapshot();
  void progress(bool force);
  void save_checkpoint();
  void load_checkpoint();
  void finish();
  double kinetic_energy() const;
  double flow_time_now() const;
  /// Steps until the next one after which the loop observes something (a sample, a profile, a
  /// snapshot, the end of the flow phase): the loop runs them in one Simulation::run call.
  long steps_to_next_event() const;

  const StudyParams& prm_;
  std::string out_, prm_text_;
  canal::CanalScene scene_;
  canal::MassBalance balance_;
  StudyState st_;
  dem::Box box_;
  double d_mean_ = 0;
  std::vector<drag::MeasurementWindow> paper_w_, fine_w_;
  long k_sample_ = 1, k_profile_ = 1, k_vtk_ = 0;
  std::chrono::steady_clock::time_point start_, last_progress_, last_checkpoint_;
  long steps_at_start_ = 0;
  double potential_scale_ = 0;
};

}  // namespace drag_study
