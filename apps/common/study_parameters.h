#pragma once
// The canal study's parameters (canal, grains, contacts, phases, measurements, output), shared by
// both apps: a deal.II ParameterHandler with validated, documented entries (patterns with ranges,
// defaults built in), two presets, and the plain struct the drag study reads; structural_response
// declares its own sections in the same handler (handler()).
// Order of precedence: built-in defaults (= the paper preset) < --preset < --prm file < --set.
#include <deal.II/base/parameter_handler.h>

#include <map>
#include <string>
#include <vector>

#include "canal_scene.h"

namespace canal {

struct StudyParams {
  canal::CanalParams scene;
  std::string preset = "paper";
  // phases
  double deposition_min_time = 0.1;    ///< s
  double deposition_max_time = 1.0;    ///< s
  double deposition_ke_ratio = 1e-4;   ///< stop when KE < ratio * sum(m) |g| d_mean
  double flow_time = 3.0;              ///< s after the gate opens
  std::string deposit_file;            ///< engine checkpoint of a settled deposit; empty: settle
  std::string inflow_file;             ///< a recorded inflow (inflow.bin) replayed into a short canal
  double inflow_shift = 2;             ///< radii a blocked replayed grain may enter upstream; 0: wait
  std::string inflow_mode = "slab";    ///< the replay: slab (the frames drive the slab) | crossings
  double inflow_record_distance = 0;   ///< m upstream of the obstacle's face; 0: no recording
  double inflow_slab_grains = 2;       ///< the recorded slab's length in mean diameters; 0: none
  // measurements
  double sample_interval = 1e-3;       ///< force and thickness samples (s)
  double inflow_interval = 1e-4;       ///< the inflow's recording and replay calls (s)
  double profile_interval = 1e-2;      ///< velocity and solid-fraction profile samples (s)
  double moving_average = 0.05;        ///< moving-average window of the load (s)
  std::vector<double> ds_over_lo{2.5, 5, 7.5, 10, 12.5};
  double fine_ds_step = 0.25;          ///< D_s/l_o step of the centre-line samples for D_c
  double fine_ds_min = 0.5, fine_ds_max = 12.5;
  double window_grains = 8;            ///< window side in mean diameters
  double d_out_grains = 0.8;           ///< lateral-wall band D_out in mean diameters
  double profile_dy_grains = 0.5;      ///< velocity bin height in mean diameters
  double phi_dy_grains = 0.1;          ///< solid-fraction slice step in mean diameters
  double profile_height = 0.1;         ///< profiles cover y in [0, this) (m)
  double basal_layer_grains = 1.0;     ///< basal profile: grains with y_centre < this * d
  double basal_dz_grains = 1.0;        ///< basal profile bin width in mean diameters
  double influence_drop = 0.05;        ///< D_c: relative drop of the centre-to-flank ratio
  std::vector<double> influence_ds{2.5, 3, 3.5, 3.75, 4, 4.5, 5};  ///< D_c windows (D_s/l_o)
  std::vector<double> influence_ref_ds{7.5, 10, 12.5};  ///< undisturbed reference (D_s/l_o)
  std::vector<double> influence_lengths{8, 4, 2};       ///< window lengths (mean diameters)
  double influence_wall_margin = 2;    ///< flank bins this close to a wall left out (diameters)
  double steady_tolerance = 0.10;      ///< steady phase: allowed |avg - level| / level
  // output
  double vtk_interval = 0.05;          ///< particle/obstacle VTK snapshots (s); 0: none
  double checkpoint_minutes = 10;      ///< wall time between checkpoints; 0: none
  double progress_seconds = 5;         ///< wall time between progress lines
  bool plots = true;
};

/// Declares every entry (and remembers its pattern for error messages).
class StudyParameters {
 public:
  StudyParameters();
  /// Applies a preset ("quick" or "paper") as overrides of the defaults.
  void apply_preset(const std::string& name);
  /// Reads a .prm file; errors name the file, the entry, its value and the allowed pattern.
  void parse_file(const std::string& path);
  /// "Section/Sub/Entry=value"; errors name the entry, the value and the allowed pattern.
  void set(const std::string& assignment);
  /// Every entry with its documentation, in PRM format.
  void print(std::ostream& out) const;
  /// The struct, with cross-checks (canal::validate, windows inside the flow zone, ...).
  StudyParams get() const;
  dealii::ParameterHandler& handler() { return prm_; }

 private:
  void set_path(const std::string& path, const std::string& value, const std::string& origin);
  mutable dealii::ParameterHandler prm_;
  std::map<std::string, std::string> pattern_of_;
  std::string preset_ = "paper";
};

}  // namespace canal
